//! The paper's three networks, with sizes as configuration.
//!
//! # Shapes
//! - text input: one-hot phone window `[batch, 41·Kp]`
//! - speech input: MFSC window as a 40 × 1 image with `r·Ka` channels: `[batch, r·Ka, 40]`
//! - output: a window of PCA parameters `[batch, k·Kv]`, divided by the run's `target_scale`
//!
//! Text: `L` × [Linear, tanh, dropout] → Linear. Speech: Conv1d (filters of `kernel` along the
//! bands), tanh, max-pool → Conv1d, tanh, max-pool → flatten → `L` × [Linear, tanh, dropout] →
//! Linear. Multimodal: both branches without their output layers, their last hidden layers
//! concatenated → Linear.

use burn::nn::conv::{Conv1d, Conv1dConfig};
use burn::nn::pool::{MaxPool1d, MaxPool1dConfig};
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

/// Which inputs the network uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Arch {
    /// Phones only (the paper's text-based model).
    Text,
    /// MFSC only (speech-based).
    Speech,
    /// Both (multimodal).
    Multimodal,
}

impl Arch {
    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Arch::Text => "text",
            Arch::Speech => "speech",
            Arch::Multimodal => "multimodal",
        }
    }

    /// Whether the phone branch is used.
    pub fn uses_text(self) -> bool {
        self != Arch::Speech
    }

    /// Whether the speech branch is used.
    pub fn uses_speech(self) -> bool {
        self != Arch::Text
    }
}

/// One convolution stage of the speech branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ConvStage {
    /// Filters.
    pub filters: usize,
    /// Kernel length (bands).
    pub kernel: usize,
    /// Max-pool width.
    pub pool: usize,
    /// Max-pool stride.
    pub stride: usize,
}

/// Layer sizes: a preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sizes {
    /// Preset name.
    pub name: String,
    /// Hidden layers of the text branch.
    pub text_hidden: Vec<usize>,
    /// The two convolution stages.
    pub conv: [ConvStage; 2],
    /// Hidden layers of the speech branch after the convolutions.
    pub speech_hidden: Vec<usize>,
    /// Dropout after each hidden layer.
    pub dropout: f64,
}

impl Sizes {
    /// The paper's sizes: text 3 × 1024; speech 64 filters of 7, pool 4/2, 128 of 5, pool 2/2,
    /// 2 × 1024; dropout 0.5.
    pub fn paper() -> Sizes {
        Sizes {
            name: "paper".into(),
            text_hidden: vec![1024; 3],
            conv: [
                ConvStage {
                    filters: 64,
                    kernel: 7,
                    pool: 4,
                    stride: 2,
                },
                ConvStage {
                    filters: 128,
                    kernel: 5,
                    pool: 2,
                    stride: 2,
                },
            ],
            speech_hidden: vec![1024; 2],
            dropout: 0.5,
        }
    }

    /// Sized for a Cortex-M4F (about 130 k weights for the multimodal model): text 2 × 128;
    /// speech 16 filters of 7, pool 4/2, 32 of 5, pool 2/2, 2 × 128; dropout 0.2.
    pub fn tiny() -> Sizes {
        Sizes {
            name: "tiny".into(),
            text_hidden: vec![128; 2],
            conv: [
                ConvStage {
                    filters: 16,
                    kernel: 7,
                    pool: 4,
                    stride: 2,
                },
                ConvStage {
                    filters: 32,
                    kernel: 5,
                    pool: 2,
                    stride: 2,
                },
            ],
            speech_hidden: vec![128; 2],
            dropout: 0.2,
        }
    }

    /// A preset by name.
    pub fn preset(name: &str) -> Option<Sizes> {
        match name {
            "paper" => Some(Sizes::paper()),
            "tiny" => Some(Sizes::tiny()),
            _ => None,
        }
    }
}

/// Everything needed to build a network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    /// Inputs used.
    pub arch: Arch,
    /// Layer sizes.
    pub sizes: Sizes,
    /// Text input width, `41·Kp`.
    pub phones_in: usize,
    /// Speech input channels, `r·Ka`.
    pub audio_channels: usize,
    /// Bands per audio frame.
    pub bands: usize,
    /// Output width, `k·Kv`.
    pub output: usize,
    /// Outputs are PCA parameters divided by this.
    pub target_scale: f32,
}

impl ModelConfig {
    /// Length along the bands after each convolution and pooling stage.
    pub fn conv_lengths(&self) -> Result<[usize; 4], String> {
        let mut len = self.bands;
        let mut out = [0; 4];
        for (i, s) in self.sizes.conv.iter().enumerate() {
            if s.kernel == 0
                || s.pool == 0
                || s.stride == 0
                || len < s.kernel
                || len - s.kernel + 1 < s.pool
            {
                return Err(format!(
                    "speech branch: {} bands are too few for stage {} ({s:?})",
                    self.bands,
                    i + 1
                ));
            }
            len = len - s.kernel + 1;
            out[2 * i] = len;
            len = speechface::kernels::pooled_len(len, s.pool, s.stride);
            out[2 * i + 1] = len;
        }
        Ok(out)
    }

    /// Width of the flattened convolution output.
    pub fn conv_flat(&self) -> Result<usize, String> {
        Ok(self.conv_lengths()?[3] * self.sizes.conv[1].filters)
    }

    /// Builds the network on `device`.
    pub fn init(&self, device: &Device) -> Result<Net, String> {
        let dropout = DropoutConfig::new(self.sizes.dropout).init();
        let stack = |input: usize, hidden: &[usize]| -> Vec<Linear> {
            let mut layers = Vec::new();
            let mut d = input;
            for &h in hidden {
                layers.push(LinearConfig::new(d, h).init(device));
                d = h;
            }
            layers
        };
        let text = self.arch.uses_text().then(|| TextBranch {
            layers: stack(self.phones_in, &self.sizes.text_hidden),
            dropout: dropout.clone(),
        });
        let speech = if self.arch.uses_speech() {
            let [c1, c2] = self.sizes.conv;
            let flat = self.conv_flat()?;
            Some(SpeechBranch {
                conv1: Conv1dConfig::new(self.audio_channels, c1.filters, c1.kernel).init(device),
                pool1: MaxPool1dConfig::new(c1.pool).with_stride(c1.stride).init(),
                conv2: Conv1dConfig::new(c1.filters, c2.filters, c2.kernel).init(device),
                pool2: MaxPool1dConfig::new(c2.pool).with_stride(c2.stride).init(),
                layers: stack(flat, &self.sizes.speech_hidden),
                dropout: dropout.clone(),
            })
        } else {
            None
        };
        let fused = self.hidden_width()?;
        Ok(Net {
            text,
            speech,
            output: LinearConfig::new(fused, self.output).init(device),
        })
    }

    /// Width of the layer the output layer reads (both branches' last hidden layers).
    pub fn hidden_width(&self) -> Result<usize, String> {
        let last = |h: &[usize], input: usize| h.last().copied().unwrap_or(input);
        let mut w = 0;
        if self.arch.uses_text() {
            w += last(&self.sizes.text_hidden, self.phones_in);
        }
        if self.arch.uses_speech() {
            w += last(&self.sizes.speech_hidden, self.conv_flat()?);
        }
        Ok(w)
    }

    /// Number of weights and biases.
    pub fn parameters(&self) -> Result<usize, String> {
        let dense = |input: usize, hidden: &[usize]| {
            let mut d = input;
            let mut n = 0;
            for &h in hidden {
                n += d * h + h;
                d = h;
            }
            n
        };
        let mut n = 0;
        if self.arch.uses_text() {
            n += dense(self.phones_in, &self.sizes.text_hidden);
        }
        if self.arch.uses_speech() {
            let [c1, c2] = self.sizes.conv;
            n += self.audio_channels * c1.filters * c1.kernel + c1.filters;
            n += c1.filters * c2.filters * c2.kernel + c2.filters;
            n += dense(self.conv_flat()?, &self.sizes.speech_hidden);
        }
        Ok(n + self.hidden_width()? * self.output + self.output)
    }
}

/// Training-time noise standing in for the int8 converter's rounding (`train --quant-noise`):
/// uniform noise of half-width `input` on the z-scored MFSC window, `pre` on every hidden
/// pre-activation and `act` after every `tanh`. A network trained with it learns not to
/// amplify perturbations of that size, so its int8 conversion stays close to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantNoise {
    /// Half-width at the input.
    pub input: f64,
    /// Half-width at each pre-activation.
    pub pre: f64,
    /// Half-width after each `tanh`.
    pub act: f64,
}

/// `x` plus uniform noise in `[−a, a]` (burn's generator), or `x` when `a` is 0.
fn jitter<const D: usize>(x: Tensor<D>, a: f64) -> Tensor<D> {
    if a > 0.0 {
        let n = x.random_like(burn::tensor::Distribution::Uniform(-a, a));
        x + n
    } else {
        x
    }
}

/// `tanh` of the (jittered) pre-activation, jittered.
fn noisy_tanh<const D: usize>(pre: Tensor<D>, noise: Option<QuantNoise>) -> Tensor<D> {
    match noise {
        Some(n) => jitter(jitter(pre, n.pre).tanh(), n.act),
        None => pre.tanh(),
    }
}

/// The text branch.
#[derive(Module, Debug)]
pub struct TextBranch {
    /// Hidden layers.
    pub layers: Vec<Linear>,
    /// Dropout after each.
    pub dropout: Dropout,
}

impl TextBranch {
    /// `[batch, 41·Kp]` → `[batch, last hidden]`, with `noise` where training asks for it.
    pub fn forward(&self, x: Tensor<2>, noise: Option<QuantNoise>) -> Tensor<2> {
        let mut x = x;
        for layer in &self.layers {
            x = self.dropout.forward(noisy_tanh(layer.forward(x), noise));
        }
        x
    }
}

/// The speech branch.
#[derive(Module, Debug)]
pub struct SpeechBranch {
    /// First convolution.
    pub conv1: Conv1d,
    /// First pooling.
    pub pool1: MaxPool1d,
    /// Second convolution.
    pub conv2: Conv1d,
    /// Second pooling.
    pub pool2: MaxPool1d,
    /// Hidden layers.
    pub layers: Vec<Linear>,
    /// Dropout after each.
    pub dropout: Dropout,
}

impl SpeechBranch {
    /// `[batch, r·Ka, bands]` → `[batch, last hidden]`, with `noise` where training asks for it.
    pub fn forward(&self, x: Tensor<3>, noise: Option<QuantNoise>) -> Tensor<2> {
        let x = jitter(x, noise.map_or(0.0, |n| n.input));
        let x = self.pool1.forward(noisy_tanh(self.conv1.forward(x), noise)); // [batch, f1, p1]
        let x = self.pool2.forward(noisy_tanh(self.conv2.forward(x), noise)); // [batch, f2, p2]
        let mut x: Tensor<2> = x.flatten(1, 2); // [batch, f2·p2]
        for layer in &self.layers {
            x = self.dropout.forward(noisy_tanh(layer.forward(x), noise));
        }
        x
    }
}

/// A network: one or both branches and the output layer.
#[derive(Module, Debug)]
pub struct Net {
    /// Text branch (text and multimodal).
    pub text: Option<TextBranch>,
    /// Speech branch (speech and multimodal).
    pub speech: Option<SpeechBranch>,
    /// Output layer.
    pub output: Linear,
}

impl Net {
    /// The last hidden layer (both branches concatenated).
    pub fn hidden(
        &self,
        phones: Option<Tensor<2>>,
        audio: Option<Tensor<3>>,
        noise: Option<QuantNoise>,
    ) -> Tensor<2> {
        let mut parts = Vec::new();
        if let (Some(t), Some(x)) = (&self.text, phones) {
            parts.push(t.forward(x, noise));
        }
        if let (Some(s), Some(x)) = (&self.speech, audio) {
            parts.push(s.forward(x, noise));
        }
        Tensor::cat(parts, 1)
    }

    /// `[batch, k·Kv]` scaled PCA windows.
    pub fn forward(&self, phones: Option<Tensor<2>>, audio: Option<Tensor<3>>) -> Tensor<2> {
        self.forward_noisy(phones, audio, None)
    }

    /// [`forward`](Self::forward) with training-time [`QuantNoise`].
    pub fn forward_noisy(
        &self,
        phones: Option<Tensor<2>>,
        audio: Option<Tensor<3>>,
        noise: Option<QuantNoise>,
    ) -> Tensor<2> {
        self.output.forward(self.hidden(phones, audio, noise))
    }
}
