//! The model blob's payload: the types, as `postcard` encodes them.
//!
//! Every tensor is a byte slice borrowed from the blob (`&'a [u8]`): int8 weights are the bytes
//! of `i8`; `f32` and `i32` values are little-endian. Nothing is copied when a model is loaded,
//! so the weights stay in flash. Dense weights are `[out][in]` row-major. Convolutions work
//! position-major: input `[length][channels]`, weights `[filters][kernel][channels]` (so each
//! output is one contiguous dot product of `kernel · channels` values), output
//! `[length][filters]`; the flattened speech features are `[position][filter]` (the converter
//! permutes the first speech dense layer's columns from PyTorch's and burn's `[filter][position]`).
//!
//! The encoding is postcard 1.x's (varint integers, length-prefixed slices and strings, enums as
//! a varint variant index), so the format is fixed by these declarations: changing one means a
//! new [`FORMAT_VERSION`](super::FORMAT_VERSION).

use serde::{Deserialize, Serialize};

/// The most hidden dense layers per branch.
pub const MAX_DENSE: usize = 4;

/// Which inputs a model uses (the paper's three models).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Arch {
    /// Phones only (the paper's text-based model).
    Text,
    /// MFSC only (speech-based; audio-only animation).
    Speech,
    /// Phones and MFSC (multimodal).
    Multimodal,
}

impl Arch {
    /// Whether the model reads phones.
    pub const fn uses_phones(self) -> bool {
        !matches!(self, Arch::Speech)
    }

    /// Whether the model reads audio.
    pub const fn uses_audio(self) -> bool {
        !matches!(self, Arch::Text)
    }

    /// Lower-case name (`text`, `speech`, `multimodal`).
    pub const fn name(self) -> &'static str {
        match self {
            Arch::Text => "text",
            Arch::Speech => "speech",
            Arch::Multimodal => "multimodal",
        }
    }
}

/// A layer's activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Activation {
    /// `tanh` (every hidden layer).
    Tanh,
    /// None (the output layer).
    Linear,
}

/// MFSC settings (the runtime's [`MfscConfig`](crate::mfsc::MfscConfig), `f_hi` resolved).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MfscParams {
    /// Sample rate, Hz.
    pub sample_rate: u32,
    /// Video frames per second.
    pub fps: f32,
    /// Audio frames per video frame.
    pub ratio: u32,
    /// Mel bands.
    pub bands: u16,
    /// Analysis window, ms.
    pub window_ms: f32,
    /// Filterbank lower edge, Hz.
    pub f_lo: f32,
    /// Filterbank upper edge, Hz.
    pub f_hi: f32,
}

impl MfscParams {
    /// The runtime's configuration.
    pub fn config(&self) -> crate::mfsc::MfscConfig {
        crate::mfsc::MfscConfig::new(self.sample_rate, self.fps, self.ratio)
            .with_bands(self.bands)
            .with_window_ms(self.window_ms)
            .with_freq_range(self.f_lo, self.f_hi)
    }
}

impl From<crate::mfsc::MfscConfig> for MfscParams {
    fn from(c: crate::mfsc::MfscConfig) -> Self {
        MfscParams {
            sample_rate: c.sample_rate,
            fps: c.fps,
            ratio: c.ratio,
            bands: c.bands,
            window_ms: c.window_ms,
            f_lo: c.f_lo,
            f_hi: c.f_hi_hz(),
        }
    }
}

/// Window lengths in frames, centred on the predicted frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Windows {
    /// Audio frames `r·Ka` (`Ka` odd).
    pub audio: u16,
    /// Phone frames `Kp` (odd).
    pub phones: u16,
    /// Output frames `Kv` (odd).
    pub output: u16,
}

/// Per-band z-score statistics of the training set: `z = (x − mean) / std`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Normaliser<'a> {
    /// Means, `f32` × bands.
    pub mean: &'a [u8],
    /// Standard deviations, `f32` × bands.
    pub std: &'a [u8],
}

/// The Active Shape Model's linear part: `x = mean + Σᵢ bᵢ · basisᵢ`, in shape space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShapeParams<'a> {
    /// Side of the shape-space frame in pixels (150).
    pub frame_px: f32,
    /// PCA components `k`.
    pub components: u16,
    /// Mean shape, `f32` × 72 (`x0, y0, x1, …`).
    pub mean: &'a [u8],
    /// Principal directions, `f32` × `k` × 72.
    pub basis: &'a [u8],
}

/// A layer's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Params<'a> {
    /// Float weights.
    F32 {
        /// Weights, `f32`.
        weights: &'a [u8],
        /// Bias, `f32` × out.
        bias: &'a [u8],
    },
    /// Quantised weights (see [`crate::quant`]).
    Int8 {
        /// Weights, `i8`.
        weights: &'a [u8],
        /// Bias in accumulator units, `i32` × out.
        bias: &'a [u8],
        /// Per output channel, the real scale of the accumulator (`s_in · s_w[o]`), `f32`.
        scale: &'a [u8],
        /// `tanh` layers: per output channel, the requantiser to the pre-activation, 5 bytes each
        /// (multiplier `i32`, shift `u8`). Empty for the output layer.
        requant: &'a [u8],
        /// `tanh` layers: the 256-entry table from pre-activation (`q + 128`) to activation, `i8`.
        /// Empty for the output layer.
        table: &'a [u8],
    },
}

impl Params<'_> {
    /// Bytes of weights, biases and quantisation data.
    pub fn byte_len(&self) -> usize {
        match *self {
            Params::F32 { weights, bias } => weights.len() + bias.len(),
            Params::Int8 {
                weights,
                bias,
                scale,
                requant,
                table,
            } => weights.len() + bias.len() + scale.len() + requant.len() + table.len(),
        }
    }
}

/// A dense (fully connected) layer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dense<'a> {
    /// Input width.
    pub inputs: u32,
    /// Output width.
    pub outputs: u32,
    /// Activation.
    pub activation: Activation,
    /// Weights, bias and quantisation.
    #[serde(borrow)]
    pub params: Params<'a>,
}

/// A 1-D convolution along the mel bands (stride 1, no padding), activation, then max-pooling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Conv<'a> {
    /// Input channels.
    pub channels: u32,
    /// Input length.
    pub length: u32,
    /// Filters (output channels).
    pub filters: u32,
    /// Kernel length.
    pub kernel: u16,
    /// Max-pool width.
    pub pool: u16,
    /// Max-pool stride.
    pub stride: u16,
    /// Activation (before pooling).
    pub activation: Activation,
    /// Weights, bias and quantisation.
    #[serde(borrow)]
    pub params: Params<'a>,
}

/// The network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Network<'a> {
    /// Which inputs it uses.
    pub arch: Arch,
    /// Int8 models: `1 / s` of the z-scored MFSC input (`q = ⌊z · this + ½⌋`); 1 otherwise.
    pub audio_inv_scale: f32,
    /// Text branch: the first layer reads the one-hot phone window `[Kp, 41]`.
    #[serde(borrow)]
    pub text: heapless::Vec<Dense<'a>, MAX_DENSE>,
    /// Speech branch convolutions (two, or none).
    #[serde(borrow)]
    pub conv: heapless::Vec<Conv<'a>, 2>,
    /// Speech branch dense layers after the flattened convolutions.
    #[serde(borrow)]
    pub speech: heapless::Vec<Dense<'a>, MAX_DENSE>,
    /// Output layer on the concatenated last hidden layers (text first): `[Kv, k]` PCA
    /// parameters, in pixels.
    #[serde(borrow)]
    pub output: Dense<'a>,
}

/// The whole payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Blob<'a> {
    /// Human-readable name.
    pub name: &'a str,
    /// Size preset (`tiny`, `paper`, or a custom name).
    pub preset: &'a str,
    /// How it was made: training run, corpus, seed, converter.
    pub provenance: &'a str,
    /// MFSC front-end.
    pub mfsc: MfscParams,
    /// Input normalisation.
    #[serde(borrow)]
    pub zscore: Normaliser<'a>,
    /// Windows.
    pub windows: Windows,
    /// Phone inventory in index order, names separated by single spaces (must be the runtime's).
    pub phones: &'a str,
    /// Landmarks per frame (36).
    pub landmarks: u16,
    /// Shape model.
    #[serde(borrow)]
    pub shape: ShapeParams<'a>,
    /// Network.
    #[serde(borrow)]
    pub network: Network<'a>,
}
