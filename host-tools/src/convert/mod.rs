//! `speechface convert`: from trained float weights to a runtime model file (`.sfm`).
//!
//! Importers (`burn` for `speechface train` runs, feature `train`; `onnx` for PyTorch and
//! Keras exports, feature `onnx`) produce a framework-neutral [`FloatNet`]; [`convert`]
//! quantises it (int8, calibrated on prepared data) or transcribes it (`f32`) and writes the
//! blob the runtime defines ([`speechface::model`]), with the pipeline's front-end settings,
//! normalisation, windows and shape model.
//!
//! # Quantisation
//! As [`speechface::quant`] describes: weights symmetric per output channel (`s_w = max|w|/127`);
//! hidden activations at the fixed scale 1/127 (they are `tanh` outputs); each `tanh` layer's
//! pre-activation scale from calibration, `s = min(max|x|, t_sat) / 127`, where
//! `t_sat = atanh(126.5/127) ≈ 3.11` is where the table output reaches 127 anyway, so clipping
//! beyond it costs nothing; the MFSC input scale from the 99.99th percentile of `|z|` on the
//! calibration frames.
//!
//! # This stage
//! Stage 4 of the host tools: the conversion itself (this module) with its importers (`burn`,
//! `onnx`) and the colour reference a model carries ([`colour`]), the device runtime run on the
//! host over the model files it writes ([`runtime`]), and signed models ([`signing`]).

#[cfg(feature = "train")]
pub mod burn;
pub mod colour;
#[cfg(feature = "onnx")]
pub mod onnx;
pub mod runtime;
pub mod signing;
mod unpack;

pub use unpack::to_f32;

use std::path::PathBuf;

use speechface::landmarks::LANDMARK_COUNT;
use speechface::model::{
    self, Activation, Arch, Blob, Conv, Dense, MfscParams, Model, Network, Normaliser, Params,
    ShapeParams, Windows,
};
use speechface::phones::{PHONE_COUNT, PHONE_NAMES};
use speechface::quant::Requantizer;

use crate::data::prepare::{Part, Pipeline, Prepared};

/// How many calibration frames `convert` uses unless told (`--calibration-frames`).
pub const DEFAULT_CALIBRATION_FRAMES: usize = 4000;

/// Where `tanh` saturates at int8 precision: `127 · tanh(x)` rounds to 127 for `x ≥ t_sat`.
pub fn t_sat() -> f64 {
    (126.5f64 / 127.0).atanh()
}

/// Conversion errors.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// An input file is unusable.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong and what to do.
        message: String,
    },
    /// The network does not fit the pipeline or the runtime.
    #[error("{0}")]
    Mismatch(String),
    /// The runtime refused the result.
    #[error("the runtime refuses the converted model: {0}")]
    Runtime(speechface::Error),
}

/// A dense layer in float: `y = W x + b`, `W` `[out][in]`.
#[derive(Debug, Clone, PartialEq)]
pub struct FDense {
    /// Input width.
    pub inputs: usize,
    /// Output width.
    pub outputs: usize,
    /// Weights `[out][in]`.
    pub w: Vec<f32>,
    /// Bias.
    pub b: Vec<f32>,
}

/// A convolution stage in float: valid 1-D convolution, `tanh`, max-pool.
#[derive(Debug, Clone, PartialEq)]
pub struct FConv {
    /// Input channels.
    pub channels: usize,
    /// Input length.
    pub length: usize,
    /// Filters.
    pub filters: usize,
    /// Kernel length.
    pub kernel: usize,
    /// Pool width.
    pub pool: usize,
    /// Pool stride.
    pub stride: usize,
    /// Weights `[filters][channels][kernel]`.
    pub w: Vec<f32>,
    /// Bias.
    pub b: Vec<f32>,
}

impl FConv {
    /// Length after the convolution.
    pub fn conv_len(&self) -> usize {
        (self.length + 1).saturating_sub(self.kernel)
    }

    /// Length after pooling.
    pub fn pooled_len(&self) -> usize {
        speechface::kernels::pooled_len(self.conv_len(), self.pool, self.stride)
    }
}

/// Layer widths of a stand-in network ([`FloatNet::placeholder`]): the two presets' shapes
/// (convolutions of 7 then 5 taps, pooled 4/2 then 2/2), sized here.
#[derive(Debug, Clone, PartialEq)]
pub struct Layers {
    /// Size preset name.
    pub name: &'static str,
    /// Hidden widths of the text branch.
    pub text: &'static [usize],
    /// Filters of the two convolution stages.
    pub filters: [usize; 2],
    /// Hidden widths of the speech branch after the convolutions.
    pub speech: &'static [usize],
}

impl Layers {
    /// The tiny preset: text 2 × 128; 16 and 32 filters; speech 2 × 128.
    pub const TINY: Layers = Layers {
        name: "tiny",
        text: &[128, 128],
        filters: [16, 32],
        speech: &[128, 128],
    };
    /// The paper's sizes: text 3 × 1024; 64 and 128 filters; speech 2 × 1024.
    pub const PAPER: Layers = Layers {
        name: "paper",
        text: &[1024, 1024, 1024],
        filters: [64, 128],
        speech: &[1024, 1024],
    };
}

/// A trained network, framework-neutral. The output layer predicts PCA parameters in pixels
/// (any training-time target scale folded in).
#[derive(Debug, Clone, PartialEq)]
pub struct FloatNet {
    /// Inputs used.
    pub arch: Arch,
    /// Size preset name.
    pub preset: String,
    /// Text branch (first layer on the one-hot window).
    pub text: Vec<FDense>,
    /// Speech branch convolutions.
    pub conv: Vec<FConv>,
    /// Speech branch dense layers.
    pub speech: Vec<FDense>,
    /// Output layer.
    pub output: FDense,
}

/// Values seen at one tensor during calibration.
#[derive(Debug, Clone, Default)]
struct Seen {
    abs: Vec<f32>,
}

impl Seen {
    fn add(&mut self, v: &[f64]) {
        self.abs.extend(v.iter().map(|x| x.abs() as f32));
    }

    fn max(&self) -> f64 {
        self.abs.iter().copied().fold(0.0, f32::max).into()
    }

    fn percentile(&mut self, p: f64) -> f64 {
        if self.abs.is_empty() {
            return 0.0;
        }
        self.abs.sort_by(f32::total_cmp);
        let i = ((self.abs.len() - 1) as f64 * p).round() as usize;
        f64::from(self.abs[i])
    }

    fn clip_rate(&self, limit: f64) -> f64 {
        if self.abs.is_empty() {
            return 0.0;
        }
        self.abs.iter().filter(|&&a| f64::from(a) > limit).count() as f64 / self.abs.len() as f64
    }
}

fn dense64(l: &FDense, x: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.extend((0..l.outputs).map(|o| {
        let row = &l.w[o * l.inputs..(o + 1) * l.inputs];
        row.iter()
            .zip(x)
            .map(|(&w, &v)| f64::from(w) * v)
            .sum::<f64>()
            + f64::from(l.b[o])
    }));
}

impl FloatNet {
    /// Width of the concatenated last hidden layers.
    pub fn fused_width(&self) -> usize {
        self.text.last().map_or(0, |l| l.outputs) + self.speech.last().map_or(0, |l| l.outputs)
    }

    /// Checks the layer chain against the pipeline's windows, bands and components.
    pub fn check(&self, pipeline: &Pipeline) -> Result<(), ConvertError> {
        let mismatch = |m: String| Err(ConvertError::Mismatch(m));
        let w = pipeline.windows;
        let bands = usize::from(pipeline.mfsc.bands);
        let k = pipeline.shape.k();
        if self.arch.uses_phones() {
            let want = PHONE_COUNT * w.phones;
            if self.text.first().map(|l| l.inputs) != Some(want) {
                return mismatch(format!(
                    "the text branch reads {:?} inputs but the pipeline's phone window is {} × 41 = {want}",
                    self.text.first().map(|l| l.inputs),
                    w.phones
                ));
            }
        }
        if self.arch.uses_audio() {
            match self.conv.first() {
                Some(c) if c.channels == w.audio && c.length == bands => {}
                c => {
                    return mismatch(format!(
                        "the speech branch reads {:?} (channels, bands) but the pipeline's audio window is {} × {bands}",
                        c.map(|c| (c.channels, c.length)),
                        w.audio
                    ));
                }
            }
        }
        for pair in self.text.windows(2).chain(self.speech.windows(2)) {
            if pair[0].outputs != pair[1].inputs {
                return mismatch(format!(
                    "dense layers of {} outputs feed a layer of {} inputs",
                    pair[0].outputs, pair[1].inputs
                ));
            }
        }
        if self.output.outputs != k * w.output {
            return mismatch(format!(
                "the output layer has {} outputs; the pipeline needs {k} PCA components × {} frames = {}: \
                 was the model trained on this prepared data?",
                self.output.outputs,
                w.output,
                k * w.output
            ));
        }
        if self.output.inputs != self.fused_width() {
            return mismatch(format!(
                "the output layer reads {} inputs but the branches give {}",
                self.output.inputs,
                self.fused_width()
            ));
        }
        Ok(())
    }

    /// The forward pass in `f64` (`phones`: a phone index per frame of the window; `audio`: the
    /// z-scored `[r·Ka, bands]` window). `seen`, when given, collects the input and every
    /// pre-activation, in layer order.
    fn forward_traced(
        &self,
        phones: &[u8],
        audio: &[f32],
        mut seen: Option<&mut Vec<Seen>>,
    ) -> Vec<f64> {
        let mut slot = 0usize;
        let mut note = |v: &[f64], seen: &mut Option<&mut Vec<Seen>>| {
            if let Some(s) = seen.as_deref_mut() {
                if s.len() <= slot {
                    s.push(Seen::default());
                }
                s[slot].add(v);
            }
            slot += 1;
        };
        let mut fused = Vec::new();
        let mut y = Vec::new();
        if self.arch.uses_phones() {
            let mut x = vec![0.0; phones.len() * PHONE_COUNT];
            for (i, &p) in phones.iter().enumerate() {
                x[i * PHONE_COUNT + usize::from(p)] = 1.0;
            }
            for l in &self.text {
                dense64(l, &x, &mut y);
                note(&y, &mut seen);
                x = y.iter().map(|v| v.tanh()).collect();
            }
            fused.extend(x);
        }
        if self.arch.uses_audio() {
            let mut x: Vec<f64> = audio.iter().map(|&v| f64::from(v)).collect();
            note(&x, &mut seen);
            for c in &self.conv {
                let lc = c.conv_len();
                let mut pre = vec![0.0; c.filters * lc];
                for f in 0..c.filters {
                    for p in 0..lc {
                        let mut s = f64::from(c.b[f]);
                        for ch in 0..c.channels {
                            for j in 0..c.kernel {
                                s += f64::from(c.w[(f * c.channels + ch) * c.kernel + j])
                                    * x[ch * c.length + p + j];
                            }
                        }
                        pre[f * lc + p] = s;
                    }
                }
                note(&pre, &mut seen);
                let lp = c.pooled_len();
                x = (0..c.filters * lp)
                    .map(|i| {
                        let (f, p) = (i / lp, i % lp);
                        let start = f * lc + p * c.stride;
                        pre[start..start + c.pool]
                            .iter()
                            .fold(f64::MIN, |m, &v| m.max(v))
                            .tanh()
                    })
                    .collect();
            }
            for l in &self.speech {
                dense64(l, &x, &mut y);
                note(&y, &mut seen);
                x = y.iter().map(|v| v.tanh()).collect();
            }
            fused.extend(x);
        }
        dense64(&self.output, &fused, &mut y);
        y
    }

    /// The forward pass in `f64`: the `[Kv, k]` PCA window.
    pub fn forward(&self, phones: &[u8], audio: &[f32]) -> Vec<f64> {
        self.forward_traced(phones, audio, None)
    }
}

/// Conv weights `[F][C][K]` (PyTorch, burn) → the runtime's `[F][K][C]`.
fn kernel_major(c: &FConv) -> Vec<f32> {
    let mut w = vec![0f32; c.w.len()];
    for f in 0..c.filters {
        for ch in 0..c.channels {
            for j in 0..c.kernel {
                w[(f * c.kernel + j) * c.channels + ch] = c.w[(f * c.channels + ch) * c.kernel + j];
            }
        }
    }
    w
}

/// A dense layer with its input columns reordered from `[a][b]` to `[b][a]` (unchanged unless
/// `a · b` is its input width). The first speech dense layer reads the flattened convolution
/// output: PyTorch and burn flatten `[filter][position]`, the runtime `[position][filter]`.
pub(crate) fn transposed_columns(l: &FDense, a: usize, b: usize) -> FDense {
    let mut out = l.clone();
    if a * b != l.inputs {
        return out;
    }
    for o in 0..l.outputs {
        for i in 0..a {
            for j in 0..b {
                out.w[o * l.inputs + j * a + i] = l.w[o * l.inputs + i * b + j];
            }
        }
    }
    out
}

/// Storage precision of a converted model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Quant {
    /// int8 weights and activations.
    Int8,
    /// `f32` (the reference path).
    F32,
}

/// One tensor's quantisation, for the report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TensorReport {
    /// Which tensor.
    pub name: String,
    /// Its int8 scale (real value of one step).
    pub scale: f64,
    /// Largest magnitude seen in calibration.
    pub max_abs: f64,
    /// Fraction of calibration values beyond the int8 range.
    pub clip_rate: f64,
    /// Whether that clipping changes the result (`false` for `tanh` inputs beyond `t_sat`).
    pub clipping_matters: bool,
}

/// What `convert` made.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConvertReport {
    /// int8 or f32.
    pub quant: String,
    /// Calibration frames (int8).
    pub calibration_frames: usize,
    /// Activation and input tensors (int8).
    pub tensors: Vec<TensorReport>,
    /// Weights and biases.
    pub parameters: usize,
    /// Bytes of the model file (flash).
    pub file_bytes: usize,
    /// Of which weights, biases and quantisation data.
    pub weight_bytes: usize,
    /// Runtime RAM: the animator's workspace.
    pub workspace_bytes: usize,
    /// Runtime RAM: the animator itself.
    pub state_bytes: usize,
    /// Lookahead, video frames.
    pub lookahead_frames: u32,
    /// Lookahead, ms.
    pub lookahead_ms: f32,
    /// Whether the model carries a colour reference ([`colour`]).
    pub colour: bool,
}

impl std::fmt::Display for ConvertReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "precision: {}", self.quant)?;
        if !self.tensors.is_empty() {
            writeln!(
                f,
                "calibration: {} frames\n{:<22} {:>12} {:>10} {:>10}",
                self.calibration_frames, "tensor", "scale", "max |x|", "clipped"
            )?;
            for t in &self.tensors {
                writeln!(
                    f,
                    "{:<22} {:>12.6e} {:>10.4} {:>9.4}%{}",
                    t.name,
                    t.scale,
                    t.max_abs,
                    100.0 * t.clip_rate,
                    if t.clipping_matters || t.clip_rate == 0.0 {
                        ""
                    } else {
                        " (beyond tanh saturation: lossless)"
                    }
                )?;
            }
        }
        writeln!(f, "parameters: {}", self.parameters)?;
        writeln!(
            f,
            "flash: {} bytes (model file; {} of weights and quantisation data)",
            self.file_bytes, self.weight_bytes
        )?;
        writeln!(
            f,
            "RAM: {} bytes of animator workspace + {} bytes of animator state = {} bytes",
            self.workspace_bytes,
            self.state_bytes,
            self.workspace_bytes + self.state_bytes
        )?;
        if self.colour {
            writeln!(
                f,
                "colour reference: the training speech's long-term spectrum (format version 3)"
            )?;
        }
        write!(
            f,
            "lookahead: {} video frames, {:.1} ms",
            self.lookahead_frames, self.lookahead_ms
        )
    }
}

/// A `tanh` layer's pre-activation scale: `min(max|x|, t_sat) / 127`.
fn pre_scale(s: Seen, name: String) -> (f64, TensorReport) {
    let max = s.max();
    let limit = max.min(t_sat()).max(1e-6);
    (
        limit / 127.0,
        TensorReport {
            name,
            scale: limit / 127.0,
            max_abs: max,
            clip_rate: s.clip_rate(limit),
            clipping_matters: false,
        },
    )
}

/// The calibration frames `--calibration-frames frames` picks: at most `frames`, evenly spaced
/// over the training split (the validation split when there is none).
pub fn calibration_samples(prepared: &Prepared, frames: usize) -> Vec<(usize, usize)> {
    let mut samples = prepared.samples(Part::Train);
    if samples.is_empty() {
        samples = prepared.samples(Part::Val);
    }
    let step = (samples.len() / frames.max(1)).max(1);
    samples.into_iter().step_by(step).take(frames).collect()
}

/// The MFSC input's int8 step for calibration windows holding `z` (z-scored values): the 99.99th
/// percentile of `|z|`, over 127.
pub fn input_step(z: &[f32]) -> f64 {
    let mut s = Seen::default();
    s.abs.extend(z.iter().map(|v| v.abs()));
    input_scale(s).0
}

/// The MFSC input scale: the 99.99th percentile of `|z|`, over 127.
fn input_scale(mut s: Seen) -> (f64, TensorReport) {
    let limit = s.percentile(0.9999).max(1e-6);
    let max = s.max();
    (
        limit / 127.0,
        TensorReport {
            name: "mfsc input (z-scored)".into(),
            scale: limit / 127.0,
            max_abs: max,
            clip_rate: s.clip_rate(limit),
            clipping_matters: true,
        },
    )
}

/// Owned bytes of one layer.
#[derive(Debug, Clone, Default)]
struct Store {
    weights: Vec<u8>,
    bias: Vec<u8>,
    scale: Vec<u8>,
    requant: Vec<u8>,
    table: Vec<u8>,
    int8: bool,
}

impl Store {
    fn params(&self) -> Params<'_> {
        if self.int8 {
            Params::Int8 {
                weights: &self.weights,
                bias: &self.bias,
                scale: &self.scale,
                requant: &self.requant,
                table: &self.table,
            }
        } else {
            Params::F32 {
                weights: &self.weights,
                bias: &self.bias,
            }
        }
    }

    fn float(w: &[f32], b: &[f32]) -> Store {
        Store {
            weights: le(w),
            bias: le(b),
            ..Store::default()
        }
    }

    /// int8: `fan_in` weights per output; input scale `s_in`; `pre`: the pre-activation scale of
    /// a `tanh` layer (`None` for the output layer).
    fn int8(
        w: &[f32],
        b: &[f32],
        fan_in: usize,
        s_in: f64,
        pre: Option<f64>,
    ) -> Result<Store, ConvertError> {
        let outputs = b.len();
        let mut st = Store {
            int8: true,
            ..Store::default()
        };
        for o in 0..outputs {
            let row = &w[o * fan_in..(o + 1) * fan_in];
            let max = row.iter().fold(0f32, |m, &v| m.max(v.abs()));
            let s_w = if max > 0.0 {
                f64::from(max) / 127.0
            } else {
                1.0
            };
            st.weights.extend(
                row.iter()
                    .map(|&v| (f64::from(v) / s_w).round().clamp(-127.0, 127.0) as i8 as u8),
            );
            let acc_scale = s_in * s_w;
            let bias = (f64::from(b[o]) / acc_scale).round();
            if bias.abs() > f64::from(1 << 30) {
                return Err(ConvertError::Mismatch(format!(
                    "bias {} of output {o} does not fit 32-bit accumulation at scale {acc_scale:e}",
                    b[o]
                )));
            }
            st.bias.extend((bias as i32).to_le_bytes());
            st.scale.extend((acc_scale as f32).to_le_bytes());
            if let Some(s_pre) = pre {
                let r = Requantizer::from_real(acc_scale / s_pre).ok_or_else(|| {
                    ConvertError::Mismatch(format!(
                        "requantisation factor {} of output {o} is out of range",
                        acc_scale / s_pre
                    ))
                })?;
                st.requant.extend(r.multiplier.to_le_bytes());
                st.requant.push(r.shift);
            }
        }
        if let Some(s_pre) = pre {
            st.table = (0..256)
                .map(|i| {
                    let x = (i as f64 - 128.0) * s_pre;
                    (127.0 * x.tanh()).round().clamp(-127.0, 127.0) as i8 as u8
                })
                .collect();
        }
        Ok(st)
    }
}

fn le(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The pipeline's parts of a blob, owned.
#[derive(Debug, Clone)]
pub struct PipelineParts {
    mfsc: MfscParams,
    mean: Vec<u8>,
    std: Vec<u8>,
    windows: Windows,
    frame_px: f32,
    components: u16,
    shape_mean: Vec<u8>,
    basis: Vec<u8>,
    phones: String,
}

impl FloatNet {
    /// A stand-in network of `layers` for `arch`, `windows` and `bands` MFSC bands, predicting
    /// `k` PCA parameters per output frame, for benchmarks and device runs that need a model of
    /// a size, not a trained one (sizes and instruction counts do not depend on the values):
    /// with `seed`, weights uniform in `±√(3 / fan-in)` (unit gain) and biases in `±0.1` from a
    /// seeded generator, the same on every machine; without, every weight 0.01 and every bias 0.
    pub fn placeholder(
        layers: &Layers,
        arch: Arch,
        windows: Windows,
        bands: usize,
        k: usize,
        seed: Option<u64>,
    ) -> FloatNet {
        let mut fill = Fill {
            state: seed.unwrap_or(0),
            seeded: seed.is_some(),
        };
        let mut text = Vec::new();
        let mut width = PHONE_COUNT * usize::from(windows.phones);
        if arch.uses_phones() {
            for &h in layers.text {
                text.push(fill.dense(width, h));
                width = h;
            }
        }
        let mut fused = if arch.uses_phones() { width } else { 0 };
        let (mut conv, mut speech) = (Vec::new(), Vec::new());
        if arch.uses_audio() {
            let channels = usize::from(windows.audio);
            let mut c1 = FConv {
                channels,
                length: bands,
                filters: layers.filters[0],
                kernel: 7,
                pool: 4,
                stride: 2,
                w: Vec::new(),
                b: Vec::new(),
            };
            let mut c2 = FConv {
                channels: layers.filters[0],
                length: c1.pooled_len(),
                filters: layers.filters[1],
                kernel: 5,
                pool: 2,
                stride: 2,
                w: Vec::new(),
                b: Vec::new(),
            };
            for c in [&mut c1, &mut c2] {
                let fan_in = c.channels * c.kernel;
                c.w = fill.values(c.filters * fan_in, fan_in, false);
                c.b = fill.values(c.filters, fan_in, true);
            }
            let mut width = c2.pooled_len() * c2.filters;
            conv = vec![c1, c2];
            for &h in layers.speech {
                speech.push(fill.dense(width, h));
                width = h;
            }
            fused += width;
        }
        FloatNet {
            arch,
            preset: layers.name.into(),
            text,
            conv,
            output: fill.dense(fused, k * usize::from(windows.output)),
            speech,
        }
    }
}

/// The values of [`FloatNet::placeholder`]: a 64-bit LCG (Knuth's MMIX constants), or constants.
struct Fill {
    state: u64,
    seeded: bool,
}

impl Fill {
    /// The generator's top 24 bits as a value in `[-1, 1)`.
    fn unit(&mut self) -> f32 {
        self.state = self
            .state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.state >> 40) as f32 / (1u32 << 23) as f32 - 1.0
    }

    /// `n` weights (or biases) of a layer with `fan_in` inputs.
    fn values(&mut self, n: usize, fan_in: usize, bias: bool) -> Vec<f32> {
        if !self.seeded {
            return vec![if bias { 0.0 } else { 0.01 }; n];
        }
        let scale = if bias {
            0.1
        } else {
            (3.0 / fan_in.max(1) as f32).sqrt()
        };
        (0..n).map(|_| self.unit() * scale).collect()
    }

    fn dense(&mut self, inputs: usize, outputs: usize) -> FDense {
        FDense {
            inputs,
            outputs,
            w: self.values(inputs * outputs, inputs, false),
            b: self.values(outputs, inputs, true),
        }
    }
}

impl PipelineParts {
    /// From a prepared pipeline.
    pub fn from_pipeline(p: &Pipeline) -> Result<PipelineParts, ConvertError> {
        let w = p.windows;
        let u16_of = |x: usize, what: &str| {
            u16::try_from(x).map_err(|_| ConvertError::Mismatch(format!("{what} {x} is too long")))
        };
        let shape_mean: Vec<f32> = p.shape.mean.iter().map(|&v| v as f32).collect();
        let basis: Vec<f32> = p.shape.basis.iter().flatten().map(|&v| v as f32).collect();
        if p.landmarks != LANDMARK_COUNT || shape_mean.len() != 2 * LANDMARK_COUNT {
            return Err(ConvertError::Mismatch(format!(
                "the pipeline has {} landmarks; the runtime draws {LANDMARK_COUNT}",
                p.landmarks
            )));
        }
        if p.phones
            .iter()
            .map(String::as_str)
            .ne(PHONE_NAMES.iter().copied())
        {
            return Err(ConvertError::Mismatch(
                "the pipeline's phone inventory is not the runtime's 41 symbols".into(),
            ));
        }
        Ok(PipelineParts {
            mfsc: p.mfsc,
            mean: le(&p.zscore.mean),
            std: le(&p.zscore.std),
            windows: w
                .to_runtime(p.mfsc.ratio as usize)
                .map_err(ConvertError::Mismatch)?,
            frame_px: crate::data::shape::FRAME_PX as f32,
            components: u16_of(p.shape.k(), "PCA components")?,
            shape_mean: le(&shape_mean),
            basis: le(&basis),
            phones: PHONE_NAMES.join(" "),
        })
    }

    /// A stand-in pipeline for benchmarks and tests that need a model file without a corpus:
    /// z-scores of 0 ± 1, a mean shape at 75 px, the first `k` unit vectors as the basis.
    pub fn placeholder(mfsc: MfscParams, windows: Windows, k: u16) -> PipelineParts {
        let bands = usize::from(mfsc.bands);
        let mut basis = vec![0f32; usize::from(k) * 2 * LANDMARK_COUNT];
        for i in 0..usize::from(k).min(2 * LANDMARK_COUNT) {
            basis[i * 2 * LANDMARK_COUNT + i] = 1.0;
        }
        PipelineParts {
            mfsc,
            mean: le(&vec![0.0; bands]),
            std: le(&vec![1.0; bands]),
            windows,
            frame_px: crate::data::shape::FRAME_PX as f32,
            components: k,
            shape_mean: le(&[75.0; 2 * LANDMARK_COUNT]),
            basis: le(&basis),
            phones: PHONE_NAMES.join(" "),
        }
    }

    /// From an existing model file's blob (to re-convert against the same pipeline).
    pub fn from_blob(b: &Blob<'_>) -> PipelineParts {
        PipelineParts {
            mfsc: b.mfsc,
            mean: b.zscore.mean.to_vec(),
            std: b.zscore.std.to_vec(),
            windows: b.windows,
            frame_px: b.shape.frame_px,
            components: b.shape.components,
            shape_mean: b.shape.mean.to_vec(),
            basis: b.shape.basis.to_vec(),
            phones: b.phones.to_owned(),
        }
    }
}

/// Name and provenance written into the model.
#[derive(Debug, Clone)]
pub struct Meta {
    /// Human-readable name.
    pub name: String,
    /// How it was made.
    pub provenance: String,
}

/// Calibration data for int8 conversion.
pub enum Calibration<'a> {
    /// Prepared frames (the training split; its pipeline must be the model's).
    Prepared {
        /// Prepared data.
        prepared: &'a Prepared,
        /// At most this many frames, spread evenly over the training split.
        frames: usize,
    },
    /// Explicit input windows: phone indices per window frame and the z-scored audio window.
    Windows(&'a [(Vec<u8>, Vec<f32>)]),
}

/// Inputs of one prepared frame: phone indices per window frame and the audio window.
pub fn frame_inputs(prepared: &Prepared, u: usize, v: usize) -> (Vec<u8>, Vec<f32>) {
    let w = prepared.pipeline.windows;
    let bands = usize::from(prepared.pipeline.mfsc.bands);
    let mut onehot = vec![0f32; w.phones * PHONE_COUNT];
    prepared.phone_window(u, v, &mut onehot);
    let phones = onehot
        .chunks(PHONE_COUNT)
        .map(|r| r.iter().position(|&x| x == 1.0).unwrap_or(39) as u8)
        .collect();
    let mut audio = vec![0f32; w.audio * bands];
    prepared.audio_window(u, v, &mut audio);
    (phones, audio)
}

/// The result of [`convert`].
#[derive(Debug, Clone)]
pub struct Converted {
    /// The `.sfm` file.
    pub bytes: Vec<u8>,
    /// The report.
    pub report: ConvertReport,
}

/// A boxed error of a whole command (files, conversion, calibration data).
pub type JobError = Box<dyn std::error::Error>;

/// What `speechface convert` does, as options: the CLI, the Python package and the tests call
/// [`run`] with one.
#[derive(Debug, Clone)]
pub struct ConvertJob {
    /// A run folder (run.json + best.bpk; feature `train`) or an ONNX file (feature `onnx`).
    pub input: std::path::PathBuf,
    /// The pipeline the model was trained with (pipeline.json, or its prepared folder).
    pub pipeline: std::path::PathBuf,
    /// Storage precision.
    pub quant: Quant,
    /// Prepared data for the int8 activation scales (default: the pipeline's folder).
    pub calibrate: Option<std::path::PathBuf>,
    /// At most this many calibration frames.
    pub calibration_frames: usize,
    /// Name written into the model.
    pub name: String,
    /// Add the training speech's long-term spectrum as the model's colour reference
    /// ([`colour`]; read from the prepared data, as calibration is).
    pub colour: bool,
}

/// Where `convert` reads prepared data (calibration, colour reference) without `--calibrate`:
/// the pipeline's own prepared folder, `pipeline` itself when it is a folder, else the folder
/// holding the `pipeline.json` it names.
pub fn default_calibration_dir(pipeline: &std::path::Path) -> std::path::PathBuf {
    if pipeline.is_dir() {
        pipeline.to_owned()
    } else {
        pipeline.parent().map(Into::into).unwrap_or_default()
    }
}

/// Imports, checks against the pipeline, calibrates (int8) and converts: the model file's bytes
/// and the report. Writes nothing.
pub fn run(job: &ConvertJob) -> Result<Converted, JobError> {
    let pipe = read_pipeline(&job.pipeline)?;
    let (net, provenance) = import(&job.input, usize::from(pipe.mfsc.bands))?;
    net.check(&pipe)?;
    let parts = PipelineParts::from_pipeline(&pipe)?;
    let prepared = if job.quant == Quant::Int8 || job.colour {
        let dir = job
            .calibrate
            .clone()
            .unwrap_or_else(|| default_calibration_dir(&job.pipeline));
        let prepared = crate::data::prepare::Prepared::read(&dir).map_err(|e| {
            format!(
                "{e} (int8 calibration and --colour read prepared data: pass `--calibrate PREPARED`)"
            )
        })?;
        check_same_pipeline(&pipe, &prepared, &dir)?;
        Some(prepared)
    } else {
        None
    };
    let cal = prepared
        .as_ref()
        .filter(|_| job.quant == Quant::Int8)
        .map(|p| Calibration::Prepared {
            prepared: p,
            frames: job.calibration_frames,
        });
    let meta = Meta {
        name: job.name.clone(),
        provenance: format!(
            "{provenance}; converted by speechface {} ({:?})",
            env!("CARGO_PKG_VERSION"),
            job.quant
        ),
    };
    let mut converted = convert(&net, &parts, job.quant, cal.as_ref(), &meta)?;
    if let Some(p) = prepared.as_ref().filter(|_| job.colour) {
        converted.bytes = colour::with_reference(&converted.bytes, &colour::reference(p)?)?;
        converted.report.file_bytes = converted.bytes.len();
        converted.report.colour = true;
    }
    Ok(converted)
}

/// Checks that `prepared` (read from `dir` to calibrate or for the colour reference) was
/// prepared with `pipe`, the pipeline the model is converted against: its activation scales and
/// long-term spectrum would otherwise describe other inputs.
pub fn check_same_pipeline(
    pipe: &Pipeline,
    prepared: &Prepared,
    dir: &std::path::Path,
) -> Result<(), ConvertError> {
    if &prepared.pipeline == pipe {
        return Ok(());
    }
    let p = &prepared.pipeline;
    let what = if p.mfsc != pipe.mfsc {
        "MFSC settings"
    } else if p.zscore != pipe.zscore {
        "z-scores"
    } else if p.windows != pipe.windows {
        "windows"
    } else if p.shape != pipe.shape {
        "shape model"
    } else {
        "pipeline"
    };
    Err(ConvertError::File {
        path: dir.to_owned(),
        message: format!(
            "prepared with another pipeline than the model's (its {what} differ): pass the prepared folder of the pipeline given to --pipeline as --calibrate"
        ),
    })
}

/// Converts `net` into a model file.
pub fn convert(
    net: &FloatNet,
    parts: &PipelineParts,
    quant: Quant,
    calibration: Option<&Calibration<'_>>,
    meta: &Meta,
) -> Result<Converted, ConvertError> {
    // The runtime's layouts (the float network keeps the frameworks').
    let conv_w: Vec<Vec<f32>> = net.conv.iter().map(kernel_major).collect();
    let speech: Vec<FDense> = net
        .speech
        .iter()
        .enumerate()
        .map(|(i, l)| match (i, net.conv.last()) {
            (0, Some(c)) => transposed_columns(l, c.filters, c.pooled_len()),
            _ => l.clone(),
        })
        .collect();
    let mut tensors = Vec::new();
    let mut calibration_frames = 0;
    // Stores in layer order: text, conv, speech, output.
    let (text, conv, speech_stores, output, audio_inv_scale) = match quant {
        Quant::F32 => (
            net.text
                .iter()
                .map(|l| Store::float(&l.w, &l.b))
                .collect::<Vec<_>>(),
            net.conv
                .iter()
                .zip(&conv_w)
                .map(|(c, w)| Store::float(w, &c.b))
                .collect::<Vec<_>>(),
            speech
                .iter()
                .map(|l| Store::float(&l.w, &l.b))
                .collect::<Vec<_>>(),
            Store::float(&net.output.w, &net.output.b),
            1.0f32,
        ),
        Quant::Int8 => {
            let cal = calibration.ok_or_else(|| {
                ConvertError::Mismatch(
                    "int8 conversion needs calibration data: pass `--calibrate PREPARED` (the \
                     prepared folder the model was trained on)"
                        .into(),
                )
            })?;
            let windows: Vec<(Vec<u8>, Vec<f32>)>;
            let windows: &[(Vec<u8>, Vec<f32>)] = match cal {
                Calibration::Windows(w) => w,
                Calibration::Prepared { prepared, frames } => {
                    windows = calibration_samples(prepared, *frames)
                        .into_iter()
                        .map(|(u, v)| frame_inputs(prepared, u, v))
                        .collect();
                    &windows
                }
            };
            if windows.is_empty() {
                return Err(ConvertError::Mismatch(
                    "the calibration data has no frames with landmarks".into(),
                ));
            }
            calibration_frames = windows.len();
            let mut seen: Vec<Seen> = Vec::new();
            for (phones, audio) in windows {
                net.forward_traced(phones, audio, Some(&mut seen));
            }
            let mut slots = seen.into_iter();
            fn next_pre(
                slots: &mut impl Iterator<Item = Seen>,
                name: String,
                tensors: &mut Vec<TensorReport>,
            ) -> f64 {
                let (scale, report) = pre_scale(slots.next().unwrap_or_default(), name);
                tensors.push(report);
                scale
            }
            let act = 1.0 / 127.0;
            let mut text = Vec::new();
            for (i, l) in net.text.iter().enumerate() {
                let s_pre = next_pre(&mut slots, format!("text.{i} pre-tanh"), &mut tensors);
                let s_in = if i == 0 { 1.0 } else { act };
                text.push(Store::int8(&l.w, &l.b, l.inputs, s_in, Some(s_pre))?);
            }
            let mut conv = Vec::new();
            let mut speech_st = Vec::new();
            let mut inv = 1.0f32;
            if net.arch.uses_audio() {
                let (s_audio, report) = input_scale(slots.next().unwrap_or_default());
                tensors.push(report);
                // The runtime multiplies by the inverse; the scale it implies is what the
                // weights must be folded with.
                inv = (1.0 / s_audio) as f32;
                let s_audio = 1.0 / f64::from(inv);
                for (i, c) in net.conv.iter().enumerate() {
                    let s_pre = next_pre(&mut slots, format!("conv.{i} pre-tanh"), &mut tensors);
                    let s_in = if i == 0 { s_audio } else { act };
                    conv.push(Store::int8(
                        &conv_w[i],
                        &c.b,
                        c.channels * c.kernel,
                        s_in,
                        Some(s_pre),
                    )?);
                }
                for (i, l) in speech.iter().enumerate() {
                    let s_pre = next_pre(&mut slots, format!("speech.{i} pre-tanh"), &mut tensors);
                    speech_st.push(Store::int8(&l.w, &l.b, l.inputs, act, Some(s_pre))?);
                }
            }
            let output = Store::int8(&net.output.w, &net.output.b, net.output.inputs, act, None)?;
            (text, conv, speech_st, output, inv)
        }
    };
    fn dense<'a>(l: &FDense, st: &'a Store, activation: Activation) -> Dense<'a> {
        Dense {
            inputs: l.inputs as u32,
            outputs: l.outputs as u32,
            activation,
            params: st.params(),
        }
    }
    let provenance = meta.provenance.clone();
    let blob = Blob {
        name: &meta.name,
        preset: &net.preset,
        provenance: &provenance,
        mfsc: parts.mfsc,
        zscore: Normaliser {
            mean: &parts.mean,
            std: &parts.std,
        },
        windows: parts.windows,
        phones: &parts.phones,
        landmarks: LANDMARK_COUNT as u16,
        shape: ShapeParams {
            frame_px: parts.frame_px,
            components: parts.components,
            mean: &parts.shape_mean,
            basis: &parts.basis,
        },
        network: Network {
            arch: net.arch,
            audio_inv_scale,
            text: net
                .text
                .iter()
                .zip(&text)
                .map(|(l, s)| dense(l, s, Activation::Tanh))
                .collect::<heapless::Vec<_, { model::MAX_DENSE }>>(),
            conv: net
                .conv
                .iter()
                .zip(&conv)
                .map(|(c, s)| Conv {
                    channels: c.channels as u32,
                    length: c.length as u32,
                    filters: c.filters as u32,
                    kernel: c.kernel as u16,
                    pool: c.pool as u16,
                    stride: c.stride as u16,
                    activation: Activation::Tanh,
                    params: s.params(),
                })
                .collect(),
            speech: net
                .speech
                .iter()
                .zip(&speech_stores)
                .map(|(l, s)| dense(l, s, Activation::Tanh))
                .collect(),
            output: dense(&net.output, &output, Activation::Linear),
        },
    };
    if net.text.len() > model::MAX_DENSE
        || net.speech.len() > model::MAX_DENSE
        || net.conv.len() > 2
    {
        return Err(ConvertError::Mismatch(format!(
            "the runtime holds at most {} dense layers per branch and two convolutions",
            model::MAX_DENSE
        )));
    }
    let size = blob_size_hint(&blob);
    let mut buf = vec![0u8; size];
    let n = model::encode(&blob, &mut buf).map_err(ConvertError::Runtime)?;
    buf.truncate(n);
    let report = {
        let m = Model::from_bytes(&buf).map_err(ConvertError::Runtime)?;
        let req = crate::convert::runtime::requirements(&m).map_err(ConvertError::Runtime)?;
        ConvertReport {
            quant: match quant {
                Quant::Int8 => "int8".into(),
                Quant::F32 => "f32".into(),
            },
            calibration_frames,
            tensors,
            parameters: m.dims().parameters,
            file_bytes: buf.len(),
            weight_bytes: m.weight_bytes(),
            workspace_bytes: req.workspace_bytes(),
            state_bytes: req.state_bytes,
            lookahead_frames: req.lookahead_frames,
            lookahead_ms: req.lookahead_ms,
            colour: m.colour_reference().is_some(),
        }
    };
    Ok(Converted { bytes: buf, report })
}

fn blob_size_hint(b: &Blob<'_>) -> usize {
    let n = &b.network;
    n.text
        .iter()
        .chain(&n.speech)
        .chain(std::iter::once(&n.output))
        .map(|d| d.params.byte_len())
        .sum::<usize>()
        + n.conv.iter().map(|c| c.params.byte_len()).sum::<usize>()
        + b.shape.basis.len()
        + b.shape.mean.len()
        + b.zscore.mean.len() * 2
        + b.name.len()
        + b.provenance.len()
        + b.phones.len()
        + b.preset.len()
        + 4096
}

/// Reads a pipeline: `pipeline.json`, or a folder holding one (a prepared folder or a run).
/// The one reader, [`Pipeline::read`]: it checks the format and version.
pub fn read_pipeline(path: &std::path::Path) -> Result<Pipeline, ConvertError> {
    Pipeline::read(path).map_err(|e| match e {
        crate::data::corpus::CorpusError::Io { path, source } => ConvertError::File {
            path,
            message: format!(
                "{source}; pass the pipeline.json written by `speechface corpus prepare`"
            ),
        },
        other => ConvertError::Mismatch(other.to_string()),
    })
}

/// A path as a model file may carry it: relative to the current folder when it lies below it,
/// otherwise its last three components after `…/`, so no file names the machine that made it.
pub fn portable(path: &std::path::Path) -> String {
    if !path.is_absolute() {
        return path.display().to_string();
    }
    if let Ok(cwd) = std::env::current_dir()
        && let Ok(rel) = path.strip_prefix(&cwd)
    {
        return rel.display().to_string();
    }
    let parts: Vec<_> = path.components().rev().take(3).collect();
    let tail: std::path::PathBuf = parts.into_iter().rev().collect();
    format!("…/{}", tail.display())
}

/// Loads a float network from a training run folder (feature `train`) or an ONNX file.
/// `bands`: the pipeline's MFSC bands (the ONNX importer needs the input length).
pub fn import(input: &std::path::Path, bands: usize) -> Result<(FloatNet, String), ConvertError> {
    let _ = bands;
    if input.is_dir() && input.join("run.json").is_file() {
        #[cfg(feature = "train")]
        {
            let (net, run) = burn::import(input)?;
            let o = &run.info.options;
            return Ok((
                net,
                format!(
                    "burn run {} (arch {}, preset {}, seed {}, best epoch {}, validation MSE {:.4}), \
                     prepared data {}",
                    portable(input),
                    o.arch.name(),
                    o.sizes.name,
                    o.seed,
                    run.info.best_epoch,
                    run.info.best_val_mse,
                    portable(&run.info.prepared)
                ),
            ));
        }
        #[cfg(not(feature = "train"))]
        return Err(ConvertError::File {
            path: input.to_owned(),
            message: "reading burn checkpoints needs the training stack: rebuild with \
                      `cargo build --release -p speechface-host --features train`"
                .into(),
        });
    }
    if input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("onnx"))
    {
        #[cfg(feature = "onnx")]
        {
            let net = onnx::import(input, bands)?;
            return Ok((
                net,
                format!("ONNX file {} (imported with tract-onnx)", portable(input)),
            ));
        }
        #[cfg(not(feature = "onnx"))]
        return Err(ConvertError::File {
            path: input.to_owned(),
            message: "ONNX import needs tract: rebuild with \
                      `cargo build --release -p speechface-host --features onnx`"
                .into(),
        });
    }
    Err(ConvertError::File {
        path: input.to_owned(),
        message: "not a training run folder (no run.json) nor an .onnx file".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::{FloatNet, Layers, portable};
    use speechface::model::{Arch, Windows};
    use std::path::Path;

    #[test]
    fn calibration_defaults_to_the_pipeline_s_prepared_folder() {
        let dir = std::env::temp_dir();
        assert_eq!(super::default_calibration_dir(&dir), dir);
        assert_eq!(
            super::default_calibration_dir(Path::new("prep/pipeline.json")),
            Path::new("prep")
        );
        assert_eq!(
            super::default_calibration_dir(Path::new("pipeline.json")),
            Path::new("")
        );
    }

    #[test]
    fn a_placeholder_network_has_its_preset_s_shapes_and_seeded_values_in_their_bounds() {
        let w = Windows::centred(28, 11, 5, 4);
        let n = FloatNet::placeholder(&Layers::PAPER, Arch::Multimodal, w, 40, 18, Some(1));
        let widths: Vec<(usize, usize)> = n.text.iter().map(|d| (d.inputs, d.outputs)).collect();
        assert_eq!(widths, [(41 * 11, 1024), (1024, 1024), (1024, 1024)]);
        assert_eq!((n.conv[0].channels, n.conv[0].filters), (28, 64));
        assert_eq!((n.conv[1].channels, n.conv[1].filters), (64, 128));
        // 40 bands: 34 after 7 taps, 16 after pooling 4/2; 12 after 5 taps, 6 after 2/2.
        assert_eq!(n.speech[0].inputs, 6 * 128);
        assert_eq!((n.output.inputs, n.output.outputs), (2048, 18 * 5));
        for d in n.text.iter().chain(&n.speech).chain([&n.output]) {
            let bound = (3.0 / d.inputs as f32).sqrt();
            assert!(d.w.iter().all(|v| v.abs() <= bound), "{bound}");
            assert!(d.b.iter().all(|v| v.abs() <= 0.1));
            // Not a constant: the generator moves.
            assert!(d.w.iter().any(|v| *v != d.w[0]));
        }
        // The same seed gives the same network, another seed another one.
        let again = FloatNet::placeholder(&Layers::PAPER, Arch::Multimodal, w, 40, 18, Some(1));
        assert!(again == n);
        let other = FloatNet::placeholder(&Layers::PAPER, Arch::Multimodal, w, 40, 18, Some(2));
        assert!(other != n);
        // Without a seed: the constants of the size table, and no text branch for audio only.
        let sizes = FloatNet::placeholder(&Layers::TINY, Arch::Speech, w, 40, 18, None);
        assert!(sizes.text.is_empty());
        assert!(sizes.speech.iter().all(|d| d.w.iter().all(|&v| v == 0.01)));
        assert!(sizes.speech.iter().all(|d| d.b.iter().all(|&v| v == 0.0)));
    }

    #[test]
    fn provenance_paths_name_no_machine() {
        assert_eq!(portable(Path::new("runs/a")), "runs/a");
        let cwd = std::env::current_dir().unwrap();
        assert_eq!(portable(&cwd.join("target/run")), "target/run");
        assert_eq!(
            portable(Path::new("/somewhere/else/deep/study/grid/prepared")),
            "…/study/grid/prepared"
        );
    }
}
