//! `speechface parity`: does the runtime compute what the desktop computed?
//!
//! Runs the float reference (burn for `speechface train` runs), the runtime's `f32` path and its
//! int8 path on the same windows, and compares, per path: the raw PCA outputs (max and mean
//! absolute error, and the largest relative error `|a − r| / max(|r|, 1 px)`), the landmarks
//! after the temporal mean and the shape model (max and mean deviation in px, 150 px frame), and,
//! where the data has landmarks, the shape-space MSE against the truth.
//!
//! # Bounds
//! - runtime `f32` vs reference: relative error ≤ 1e-4 on every output;
//! - runtime int8 vs reference: landmark deviation ≤ 0.5 px, and shape-space MSE against truth at
//!   most 2% above the reference's.
//!
//! # This stage
//! Stage 5 of the host tools: this module, with its float references (a `speechface train` run,
//! feature `train`; an ONNX file run by tract, feature `onnx`).

use serde::Serialize;
use speechface::model::{Model, Precision};

use crate::convert::{self, ConvertError, FloatNet, Meta, PipelineParts, Quant};
use crate::data::prepare::{Part, Prepared};
use crate::data::shape::DIM;
use crate::train::eval;

/// What `speechface parity` does: the model file against its float reference (a `speechface
/// train` run folder, feature `train`, or the ONNX file it was converted from, feature `onnx`)
/// on `data` (one prepared folder, or WAV files with phones beside them, which also checks the
/// streaming animator against the batch windows). The CLI, the Python package and the tests call
/// it; the caller decides what a failed bound means ([`ParityReport::passed`]).
#[cfg(any(feature = "train", feature = "onnx"))]
pub fn run(
    model: &std::path::Path,
    reference: &std::path::Path,
    data: &[std::path::PathBuf],
) -> Result<ParityReport, convert::JobError> {
    let bytes = crate::convert::runtime::read_model(model)?;
    let m = crate::convert::runtime::open(model, &bytes)?;
    let reference: Box<dyn Reference> = if reference_kind(reference) == ReferenceKind::Onnx {
        #[cfg(feature = "onnx")]
        {
            Box::new(crate::convert::onnx::TractModel::load(
                reference,
                m.dims().bands,
            )?)
        }
        #[cfg(not(feature = "onnx"))]
        return Err("an ONNX reference needs tract: rebuild with `--features onnx`".into());
    } else {
        #[cfg(feature = "train")]
        {
            Box::new(BurnReference::load(reference)?)
        }
        #[cfg(not(feature = "train"))]
        return Err("a burn run reference needs `--features train`".into());
    };
    let wavs = are_recordings(data);
    let (prepared, truth) = if wavs {
        (prepared_from_recordings(&m, data)?, false)
    } else if let [dir] = data {
        (Prepared::read(dir)?, true)
    } else {
        return Err("--data takes one prepared folder or WAV files".into());
    };
    let samples = samples_of(&prepared);
    let mut r = compare(
        &model.display().to_string(),
        &m,
        reference.as_ref(),
        &prepared,
        &samples,
        truth,
    )?;
    if wavs {
        let d = animator_vs_batch(&m, &prepared, data)?;
        r.checks.push(Check {
            what: "streaming animator vs batch windows, PCA (px)".into(),
            value: d,
            limit: ANIMATOR_VS_BATCH_PX,
            ok: d <= ANIMATOR_VS_BATCH_PX,
        });
    }
    Ok(r)
}

/// What a parity reference file is: an ONNX export (`.onnx`, any case; read with tract) or a
/// `speechface train` run folder (anything else).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceKind {
    /// An ONNX file (feature `onnx`).
    Onnx,
    /// A burn run folder (feature `train`).
    BurnRun,
}

/// The kind of reference `path` names, by its extension.
pub fn reference_kind(path: &std::path::Path) -> ReferenceKind {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("onnx"))
    {
        ReferenceKind::Onnx
    } else {
        ReferenceKind::BurnRun
    }
}

/// Whether `data` is recordings (every path a `.wav`, any case), not one prepared folder.
pub fn are_recordings(data: &[std::path::PathBuf]) -> bool {
    data.iter()
        .all(|d| d.extension().is_some_and(|e| e.eq_ignore_ascii_case("wav")))
}

/// Bound on the streaming animator's PCA parameters against the batch windows' temporal mean
/// on the same recordings, px: the two compute the same sums (the batch mean in `f64`), so only
/// float rounding separates them.
pub const ANIMATOR_VS_BATCH_PX: f64 = 1e-4;

/// Bound on the `f32` path's relative error.
pub const F32_RELATIVE: f64 = 1e-4;
/// Bound on the int8 path's landmark deviation, px.
pub const INT8_LANDMARK_PX: f64 = 0.5;
/// Bound on the int8 path's shape-space MSE, relative to the reference's.
pub const INT8_SHAPE_MSE_RATIO: f64 = 1.02;

/// A float model to compare against.
pub trait Reference {
    /// What it is (for the report).
    fn describe(&self) -> String;
    /// Its weights, as converted.
    fn float_net(&self) -> &FloatNet;
    /// Its `[Kv, k]` PCA windows (pixels) at `samples`, row-major.
    fn predict(&self, prepared: &Prepared, samples: &[(usize, usize)]) -> Vec<f32>;
}

/// One path's figures against the reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathFigures {
    /// `runtime f32` or `runtime int8`.
    pub path: String,
    /// Max absolute error of the raw outputs (px).
    pub pca_max_abs: f64,
    /// Mean absolute error of the raw outputs (px).
    pub pca_mean_abs: f64,
    /// Largest `|a − r| / max(|r|, 1)`.
    pub max_relative: f64,
    /// Largest landmark deviation (px).
    pub landmark_max_px: f64,
    /// Mean landmark deviation (px).
    pub landmark_mean_px: f64,
    /// Shape-space MSE against the truth (px² per landmark), where there is truth.
    pub shape_mse: Option<f64>,
}

/// A bound and whether it held.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What is bounded.
    pub what: String,
    /// Measured.
    pub value: f64,
    /// Limit.
    pub limit: f64,
    /// `value ≤ limit`.
    pub ok: bool,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParityReport {
    /// The model file's name.
    pub model: String,
    /// The reference.
    pub reference: String,
    /// Frames compared.
    pub frames: usize,
    /// The reference's shape-space MSE against the truth.
    pub reference_shape_mse: Option<f64>,
    /// Per runtime path.
    pub paths: Vec<PathFigures>,
    /// The bounds.
    pub checks: Vec<Check>,
}

impl ParityReport {
    /// Whether every bound held.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.ok)
    }
}

impl std::fmt::Display for ParityReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "model: {}\nreference: {}\nframes: {}",
            self.model, self.reference, self.frames
        )?;
        if let Some(m) = self.reference_shape_mse {
            writeln!(f, "reference shape MSE vs truth: {m:.4} px²")?;
        }
        writeln!(
            f,
            "{:<14} {:>11} {:>11} {:>11} {:>10} {:>10} {:>10}",
            "path", "PCA max", "PCA mean", "max rel", "lm max px", "lm mean", "shape MSE"
        )?;
        for p in &self.paths {
            writeln!(
                f,
                "{:<14} {:>11.3e} {:>11.3e} {:>11.3e} {:>10.4} {:>10.4} {:>10}",
                p.path,
                p.pca_max_abs,
                p.pca_mean_abs,
                p.max_relative,
                p.landmark_max_px,
                p.landmark_mean_px,
                p.shape_mse.map_or("-".into(), |m| format!("{m:.4}"))
            )?;
        }
        for c in &self.checks {
            writeln!(
                f,
                "{} {}: {:.4e} (limit {:.4e})",
                if c.ok { "ok  " } else { "FAIL" },
                c.what,
                c.value,
                c.limit
            )?;
        }
        write!(
            f,
            "{}",
            if self.passed() {
                "parity: pass"
            } else {
                "parity: FAIL"
            }
        )
    }
}

/// Per-frame PCA estimates (the temporal mean of the windows) and their landmarks.
struct Frames {
    pca: Vec<Vec<f64>>,
    landmarks: Vec<Vec<f64>>,
}

impl Frames {
    fn of(prepared: &Prepared, samples: &[(usize, usize)], windows: &[f32]) -> Frames {
        let pca = eval::temporal_mean(prepared, samples, windows);
        let landmarks = pca
            .iter()
            .map(|b| prepared.pipeline.shape.reconstruct(b))
            .collect();
        Frames { pca, landmarks }
    }

    fn shape_mse(&self, prepared: &Prepared, samples: &[(usize, usize)]) -> f64 {
        eval::figures(prepared, samples, &self.pca).shape_mse
    }
}

fn figures(
    name: &str,
    prepared: &Prepared,
    samples: &[(usize, usize)],
    reference: &[f32],
    reference_lm: &[Vec<f64>],
    got: &[f32],
    truth: bool,
) -> PathFigures {
    let frames = Frames::of(prepared, samples, got);
    let (mut max, mut sum, mut rel) = (0f64, 0f64, 0f64);
    for (&a, &r) in got.iter().zip(reference) {
        let e = (f64::from(a) - f64::from(r)).abs();
        max = max.max(e);
        sum += e;
        rel = rel.max(e / f64::from(r).abs().max(1.0));
    }
    let (mut lmax, mut lsum, mut ln) = (0f64, 0f64, 0usize);
    for (a, r) in frames.landmarks.iter().zip(reference_lm) {
        for p in 0..DIM / 2 {
            let d = ((a[2 * p] - r[2 * p]).powi(2) + (a[2 * p + 1] - r[2 * p + 1]).powi(2)).sqrt();
            lmax = lmax.max(d);
            lsum += d;
            ln += 1;
        }
    }
    let shape_mse = truth.then(|| frames.shape_mse(prepared, samples));
    PathFigures {
        path: name.into(),
        pca_max_abs: max,
        pca_mean_abs: sum / got.len().max(1) as f64,
        max_relative: rel,
        landmark_max_px: lmax,
        landmark_mean_px: lsum / ln.max(1) as f64,
        shape_mse,
    }
}

/// Compares `model` (int8 or f32) and an `f32` transcription of the reference's weights with the
/// reference, on `samples` of `prepared` (`truth`: whether the samples have landmarks).
pub fn compare(
    model_name: &str,
    model: &Model<'_>,
    reference: &dyn Reference,
    prepared: &Prepared,
    samples: &[(usize, usize)],
    truth: bool,
) -> Result<ParityReport, ConvertError> {
    let float = convert::convert(
        reference.float_net(),
        &PipelineParts::from_blob(model.blob()),
        Quant::F32,
        None,
        &Meta {
            name: "parity f32".into(),
            provenance: "f32 transcription of the reference".into(),
        },
    )?;
    let f32_model = Model::from_bytes(&float.bytes).map_err(ConvertError::Runtime)?;
    let want = reference.predict(prepared, samples);
    let want_frames = Frames::of(prepared, samples, &want);
    let want_lm = &want_frames.landmarks;
    let run = |m: &Model<'_>| {
        crate::convert::runtime::predict(m, prepared, samples).map_err(ConvertError::Runtime)
    };
    let mut paths = vec![figures(
        "runtime f32",
        prepared,
        samples,
        &want,
        want_lm,
        &run(&f32_model)?,
        truth,
    )];
    if model.precision() == Precision::Int8 {
        paths.push(figures(
            "runtime int8",
            prepared,
            samples,
            &want,
            want_lm,
            &run(model)?,
            truth,
        ));
    }
    let reference_shape_mse = truth.then(|| want_frames.shape_mse(prepared, samples));
    let mut checks = vec![Check {
        what: "runtime f32 relative error vs reference".into(),
        value: paths[0].max_relative,
        limit: F32_RELATIVE,
        ok: paths[0].max_relative <= F32_RELATIVE,
    }];
    if let Some(p) = paths.get(1) {
        checks.push(Check {
            what: "runtime int8 landmark deviation vs reference (px)".into(),
            value: p.landmark_max_px,
            limit: INT8_LANDMARK_PX,
            ok: p.landmark_max_px <= INT8_LANDMARK_PX,
        });
        if let (Some(m), Some(r)) = (p.shape_mse, reference_shape_mse) {
            let limit = INT8_SHAPE_MSE_RATIO * r;
            checks.push(Check {
                what: "runtime int8 shape MSE vs truth (px²)".into(),
                value: m,
                limit,
                ok: m <= limit,
            });
        }
    }
    Ok(ParityReport {
        model: model_name.into(),
        reference: reference.describe(),
        frames: samples.len(),
        reference_shape_mse,
        paths,
        checks,
    })
}

/// The frames of `prepared` to compare: the test split, or all frames when it has none.
pub fn samples_of(prepared: &Prepared) -> Vec<(usize, usize)> {
    let test = prepared.samples(Part::Test);
    if !test.is_empty() {
        return test;
    }
    [Part::Val, Part::Train]
        .iter()
        .flat_map(|&p| prepared.samples(p))
        .collect()
}

#[cfg(feature = "train")]
mod burn_reference {
    use super::*;
    use crate::train::inference::Run;

    /// A `speechface train` run as the reference.
    pub struct BurnReference {
        /// The run.
        pub run: Run,
        /// Its weights.
        pub net: FloatNet,
    }

    impl BurnReference {
        /// Loads the run in `dir`.
        pub fn load(dir: &std::path::Path) -> Result<BurnReference, ConvertError> {
            let (net, run) = crate::convert::burn::import(dir)?;
            Ok(BurnReference { run, net })
        }
    }

    impl Reference for BurnReference {
        fn describe(&self) -> String {
            format!(
                "burn run {} (best epoch {})",
                self.run.dir.display(),
                self.run.info.best_epoch
            )
        }
        fn float_net(&self) -> &FloatNet {
            &self.net
        }
        fn predict(&self, prepared: &Prepared, samples: &[(usize, usize)]) -> Vec<f32> {
            self.run.predict(prepared, samples)
        }
    }
}

#[cfg(feature = "train")]
pub use burn_reference::BurnReference;

#[cfg(feature = "onnx")]
/// An ONNX file, run by tract, as the reference.
impl Reference for crate::convert::onnx::TractModel {
    fn describe(&self) -> String {
        format!("ONNX {} run by tract", self.path.display())
    }
    fn float_net(&self) -> &FloatNet {
        &self.net
    }
    fn predict(&self, prepared: &Prepared, samples: &[(usize, usize)]) -> Vec<f32> {
        let w = prepared.pipeline.windows;
        let bands = usize::from(prepared.pipeline.mfsc.bands);
        let mut onehot = vec![0f32; w.phones * speechface::phones::PHONE_COUNT];
        let mut audio = vec![0f32; w.audio * bands];
        let mut out = Vec::with_capacity(samples.len() * self.outputs);
        for &(u, v) in samples {
            prepared.phone_window(u, v, &mut onehot);
            prepared.audio_window(u, v, &mut audio);
            match self.run(&onehot, &audio) {
                Ok(y) => out.extend(y),
                Err(_) => out.extend(std::iter::repeat_n(f32::NAN, self.outputs)),
            }
        }
        out
    }
}

/// Phone labels beside a recording: the first of `STEM.lab`, `STEM_phone.lab`, `STEM.TextGrid`,
/// `STEM.tsv` that exists.
pub fn labels_beside(wav: &std::path::Path) -> Option<std::path::PathBuf> {
    let stem = wav.file_stem()?.to_string_lossy().into_owned();
    let dir = wav.parent()?;
    ["lab", "TextGrid", "tsv"]
        .iter()
        .flat_map(|ext| [format!("{stem}.{ext}"), format!("{stem}_phone.{ext}")])
        .map(|n| dir.join(n))
        .find(|p| p.is_file())
}

/// Recordings as prepared data for `model`: its MFSC (colour-normalised, as the animator does it,
/// when the model carries a colour reference) and z-scores, one utterance per file, each frame a
/// sample; phones from the labels beside each file ([`labels_beside`]) when the model reads
/// phones. No truth: targets are zeros.
pub fn prepared_from_recordings(
    model: &Model<'_>,
    wavs: &[std::path::PathBuf],
) -> Result<Prepared, Box<dyn std::error::Error>> {
    use crate::data::prepare::{Pipeline, PreparedData, PreparedUtterance, Split, Windows, ZScore};
    let b = model.blob();
    let f32s = |bytes: &[u8]| -> Vec<f32> { speechface::model::le_f32s(bytes).collect() };
    let k = usize::from(b.shape.components);
    let mean64: Vec<f64> = f32s(b.shape.mean).iter().map(|&v| f64::from(v)).collect();
    let basis: Vec<Vec<f64>> = f32s(b.shape.basis)
        .chunks(DIM)
        .map(|r| r.iter().map(|&v| f64::from(v)).collect())
        .collect();
    let pipeline = Pipeline {
        format: "speechface-pipeline".into(),
        version: crate::data::prepare::PIPELINE_VERSION,
        mfsc: b.mfsc,
        zscore: ZScore {
            mean: f32s(b.zscore.mean),
            std: f32s(b.zscore.std),
        },
        windows: Windows::from_runtime(&b.windows, b.mfsc.ratio as usize),
        phones: speechface::phones::PHONE_NAMES
            .iter()
            .map(|s| (*s).to_owned())
            .collect(),
        landmarks: DIM / 2,
        shape: crate::data::shape::ShapeModel {
            mean: mean64,
            basis,
            variances: vec![0.0; k],
            total_variance: 0.0,
            target_fraction: 0.0,
            components_needed: k,
            scale: 1.0,
            offset: [0.0; 2],
            aligned_mean: vec![0.0; DIM],
        },
        split: Split {
            train: vec![],
            val: vec![],
            test: vec!["recordings".into()],
            by: crate::data::prepare::SplitBy::Speakers,
        },
        speaker_normalised: false,
        corpus: "recordings given to parity".into(),
        augment: None,
    };
    let config = model.mfsc_config();
    let r = config.ratio as usize;
    let mut utterances = Vec::new();
    for wav in wavs {
        let audio = crate::io::wav::read(wav)?;
        if audio.sample_rate != config.sample_rate {
            return Err(crate::Error::ModelRate {
                path: wav.clone(),
                file: audio.sample_rate,
                model: config.sample_rate,
            }
            .into());
        }
        let mut feats = crate::data::features::compute(&audio, &config)?;
        // The model's colour normalisation, frame by frame as the animator runs it: the network
        // sees what it sees on the device.
        let mut estimate = vec![0f32; feats.bands];
        if let Some(mut colour) = speechface::colour::ColourNorm::of_model(model, &mut estimate) {
            for frame in feats.data.chunks_exact_mut(feats.bands) {
                colour.apply(frame);
            }
        }
        let n = feats.frames();
        let t = n.div_ceil(r);
        let mfsc = feats.zscored(t * r, &pipeline.zscore.mean, &pipeline.zscore.std);
        let segments = match labels_beside(wav) {
            Some(l) => crate::io::labels::read_any(&l)?,
            None if model.arch().uses_phones() => {
                return Err(format!(
                    "{}: the model reads phones but there are no labels beside the file \
                     (STEM.lab, STEM.TextGrid or STEM.tsv)",
                    wav.display()
                )
                .into());
            }
            None => vec![],
        };
        let clock = model.clock();
        let phones = (0..t)
            .map(|v| crate::io::labels::phone_at(&segments, clock.centre(v as u64)).index() as u8)
            .collect();
        utterances.push(PreparedUtterance {
            id: wav.display().to_string(),
            speaker: "recordings".into(),
            emotion: crate::data::corpus::Emotion::Neutral,
            part: Part::Test,
            frames: t,
            mfsc,
            phones,
            targets: vec![0.0; t * k],
            shapes: vec![0.0; t * DIM],
            pieces: vec![[0, t]],
        });
    }
    Ok(Prepared {
        pipeline,
        data: PreparedData {
            format: "speechface-prepared".into(),
            version: crate::data::prepare::PIPELINE_VERSION,
            utterances,
        },
    })
}

/// The streaming animator on each recording against the same model's batch windows and temporal
/// mean: the largest PCA difference (px). The two compute the same sums, the batch mean in `f64`,
/// so this is float rounding only.
pub fn animator_vs_batch(
    model: &Model<'_>,
    prepared: &Prepared,
    wavs: &[std::path::PathBuf],
) -> Result<f64, Box<dyn std::error::Error>> {
    let mut worst = 0f64;
    for (u, wav) in wavs.iter().enumerate() {
        let audio = crate::io::wav::read(wav)?;
        let events = match labels_beside(wav) {
            Some(l) => crate::convert::runtime::events(&crate::io::labels::read_any(&l)?),
            None => vec![],
        };
        let frames = crate::convert::runtime::animate(
            model,
            &audio,
            &events,
            speechface::animator::Viewport::IDENTITY,
            160,
            |_| {},
        )?;
        let utt = &prepared.data.utterances[u];
        let samples: Vec<(usize, usize)> = (0..utt.frames).map(|v| (u, v)).collect();
        let windows = crate::convert::runtime::predict(model, prepared, &samples)?;
        let batch = eval::temporal_mean(prepared, &samples, &windows);
        if frames.len() != batch.len() {
            return Err(format!(
                "{}: the animator gave {} frames, the batch {}",
                wav.display(),
                frames.len(),
                batch.len()
            )
            .into());
        }
        for (f, b) in frames.iter().zip(&batch) {
            for (x, y) in f.pca.iter().zip(b) {
                worst = worst.max((f64::from(*x) - y).abs());
            }
        }
    }
    Ok(worst)
}

#[cfg(test)]
mod choice_tests {
    use super::*;
    use std::path::{Path, PathBuf};

    #[test]
    fn the_reference_and_the_data_are_told_apart_by_their_extensions() {
        assert_eq!(reference_kind(Path::new("m.onnx")), ReferenceKind::Onnx);
        assert_eq!(reference_kind(Path::new("M.ONNX")), ReferenceKind::Onnx);
        assert_eq!(reference_kind(Path::new("runs/a")), ReferenceKind::BurnRun);
        assert_eq!(
            reference_kind(Path::new("a.onnx.d")),
            ReferenceKind::BurnRun
        );
        let p = |s: &str| PathBuf::from(s);
        assert!(are_recordings(&[p("a.wav"), p("B.WAV")]));
        assert!(!are_recordings(&[p("a.wav"), p("prepared")]));
        assert!(!are_recordings(&[p("prepared")]));
    }
}
