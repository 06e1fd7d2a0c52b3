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

/// Window lengths in frames, and how many of each lie after the predicted video frame.
///
/// For the prediction at video frame `c` (`r` audio frames per video frame):
/// - audio frames `[(c + 1)·r + audio_future − audio, (c + 1)·r + audio_future)`: the window
///   ends `audio_future` audio frames after the end of frame `c`;
/// - phone frames `[c + phones_future + 1 − phones, c + phones_future]`;
/// - the output predicts frames `[c + output_future + 1 − output, c + output_future]`, and the
///   temporal mean of frame `v` averages the predictions of centres
///   `v − output_future ..= v + output − 1 − output_future`.
///
/// Centred windows ([`Windows::centred`], the paper's, all of format version 1) have each
/// future the odd length's half: `audio_future = (audio − r) / 2`, `phones_future =
/// (phones − 1) / 2`, `output_future = (output − 1) / 2`. A live model has short futures (the
/// animator's lookahead follows from them) and `output_future = output − 1`, so that a
/// frame's mean takes only predictions already made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Windows {
    /// Audio frames.
    pub audio: u16,
    /// Phone frames.
    pub phones: u16,
    /// Output frames.
    pub output: u16,
    /// Audio frames after the predicted video frame's last one (less than `audio`).
    pub audio_future: u16,
    /// Phone frames after the predicted frame (less than `phones`).
    pub phones_future: u16,
    /// Output frames after the centre (less than `output`).
    pub output_future: u16,
}

impl Windows {
    /// Centred windows of these lengths (`audio` is `ratio` times an odd number of video
    /// frames; `phones` and `output` odd).
    pub const fn centred(audio: u16, phones: u16, output: u16, ratio: u16) -> Windows {
        Windows {
            audio,
            phones,
            output,
            audio_future: audio.saturating_sub(ratio) / 2,
            phones_future: phones.saturating_sub(1) / 2,
            output_future: output.saturating_sub(1) / 2,
        }
    }

    /// Whether these are the centred windows of their lengths, as format version 1 stores them.
    pub fn is_centred(&self, ratio: u16) -> bool {
        let odd = |x: u16| x % 2 == 1;
        ratio > 0
            && self.audio.is_multiple_of(ratio)
            && odd(self.audio / ratio)
            && odd(self.phones)
            && odd(self.output)
            && *self == Windows::centred(self.audio, self.phones, self.output, ratio)
    }
}

/// Format version 1's windows: lengths only, centred on the predicted frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct WindowsV1 {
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

/// The whole payload. `W` is the windows' encoding: [`Windows`] (format version 2), or
/// [`WindowsV1`] for version 1 files (the loader reads them, [`super::encode`] writes them for
/// centred windows, so that such files stay byte for byte what they were).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Blob<'a, W = Windows> {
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
    pub windows: W,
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

impl<'a, W> Blob<'a, W> {
    /// The same payload with its windows mapped by `f`.
    pub fn map_windows<V>(self, f: impl FnOnce(W) -> V) -> Blob<'a, V> {
        Blob {
            name: self.name,
            preset: self.preset,
            provenance: self.provenance,
            mfsc: self.mfsc,
            zscore: self.zscore,
            windows: f(self.windows),
            phones: self.phones,
            landmarks: self.landmarks,
            shape: self.shape,
            network: self.network,
        }
    }
}

/// Format version 3's additions, encoded after the [`Blob`] in the same payload (a version 1 or
/// 2 payload ends with the blob, and reads as [`Extras::NONE`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extras<'a> {
    /// The training speech's long-term spectrum, one little-endian `f32` per band (the mean log
    /// energy of its speech frames, [`crate::colour`]), or empty: no colour normalisation.
    #[serde(borrow)]
    pub colour: &'a [u8],
}

impl Extras<'_> {
    /// None of the additions: what a version 1 or 2 file holds.
    pub const NONE: Extras<'static> = Extras { colour: &[] };

    /// Whether there are none.
    pub fn is_none(&self) -> bool {
        self.colour.is_empty()
    }
}
