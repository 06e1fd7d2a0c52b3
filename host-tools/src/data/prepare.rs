//! `corpus prepare`: from an imported corpus to training data.
//!
//! Per video frame: the runtime's MFSC (r audio frames) z-scored with training-set statistics,
//! the phone at the frame's centre, the shape-space landmarks and their PCA parameters. Windows
//! around a frame (r·Ka audio frames, Kp phones, Kv output frames; centred, or with the short
//! futures of `--lookahead-ms`, [`Windows`]) are cut at training time by
//! [`Prepared::audio_window`], [`Prepared::phone_window`] and [`Prepared::target_window`], edges
//! padded by repetition.
//!
//! A prepared folder holds `pipeline.json` (everything inference needs besides weights: MFSC
//! settings, z-score statistics, windows, phone inventory, shape model; plus the speaker split)
//! and `data.bin` (postcard-encoded [`PreparedData`]).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use speechface::landmarks::LANDMARK_COUNT;
use speechface::mfsc::{MfscConfig, VideoClock};
use speechface::phones::{PHONE_COUNT, PHONE_NAMES};

use crate::data::augment::{self, AugmentOptions};
use crate::data::corpus::{CorpusError, Emotion, Manifest, Utterance};
use crate::data::features;
use crate::data::shape::{DIM, ShapeModel};
use crate::io::labels::phone_at;
use crate::io::wav;

/// Format version of `pipeline.json` and `data.bin`.
pub const PIPELINE_VERSION: u32 = 1;

/// MFSC settings as stored in `pipeline.json`: the model file's own form of the runtime's
/// [`MfscConfig`] (upper edge resolved), so the two cannot drift apart.
pub use speechface::model::MfscParams as MfscSettings;

/// Window lengths, in frames, and where they lie around the predicted frame.
///
/// Without `future` the windows are centred (the paper's; `audio` is `r` times an odd number,
/// the others odd). With it, each window ends its future's frames after the predicted frame,
/// as [`speechface::model::Windows`] defines it; `corpus prepare --lookahead-ms` sets it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Windows {
    /// Audio frames (`r·Ka`).
    pub audio: usize,
    /// Phone frames `Kp`.
    pub phones: usize,
    /// Output frames `Kv`.
    pub output: usize,
    /// How much of each window lies after the predicted frame (absent: centred).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub future: Option<Future>,
}

/// The future parts of [`Windows`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Future {
    /// Audio frames after the predicted video frame's last one.
    pub audio: usize,
    /// Phone frames after the predicted frame.
    pub phones: usize,
    /// Output frames after the centre.
    pub output: usize,
}

impl Windows {
    /// Centred windows of these lengths.
    pub fn centred(audio: usize, phones: usize, output: usize) -> Windows {
        Windows {
            audio,
            phones,
            output,
            future: None,
        }
    }

    /// The paper's defaults: (28, 11, 5) at 25 fps, (30, 7, 3) at 60 fps.
    pub fn default_for(fps: f64) -> Windows {
        if fps > 40.0 {
            Windows::centred(30, 7, 3)
        } else {
            Windows::centred(28, 11, 5)
        }
    }

    /// The future parts, with `r` audio frames per video frame (centred: each the half).
    pub fn futures(&self, ratio: usize) -> Future {
        self.future.unwrap_or(Future {
            audio: self.audio.saturating_sub(ratio) / 2,
            phones: self.phones.saturating_sub(1) / 2,
            output: self.output.saturating_sub(1) / 2,
        })
    }

    /// The past parts (phone and output frames before the predicted one; audio frames up to
    /// and including the predicted video frame's).
    pub fn pasts(&self, ratio: usize) -> Future {
        let f = self.futures(ratio);
        Future {
            audio: self.audio - f.audio,
            phones: self.phones - 1 - f.phones,
            output: self.output - 1 - f.output,
        }
    }

    /// Windows with the same past parts as these but futures short enough for a lookahead of
    /// at most `ms` milliseconds: audio frames of `hop_ms` after a frame's end, analysis
    /// windows reaching `overhang_ms` past their frame, video frames of `frame_ms`, and an
    /// output window wholly in the future of its centre, so that a frame's temporal mean
    /// takes only predictions already made. Fails when `ms` is shorter than the overhang
    /// itself.
    pub fn with_lookahead(
        &self,
        ratio: usize,
        ms: f64,
        hop_ms: f64,
        overhang_ms: f64,
        uses_audio: bool,
    ) -> Result<Windows, String> {
        let past = self.pasts(ratio);
        let room = if uses_audio { ms - overhang_ms } else { ms };
        if room.is_nan() || room < 0.0 || !ms.is_finite() {
            return Err(format!(
                "a lookahead of {ms} ms is shorter than the analysis window's overhang past its                  frame ({overhang_ms} ms): ask for at least that"
            ));
        }
        let fa = (room / hop_ms + 1e-9).floor() as usize;
        let fp = fa / ratio.max(1);
        Ok(Windows {
            audio: past.audio + fa,
            phones: past.phones + 1 + fp,
            output: self.output,
            future: Some(Future {
                audio: fa,
                phones: fp,
                output: self.output - 1,
            }),
        })
    }

    /// The lookahead of an audio model with these windows, in ms (the runtime's
    /// `Requirements::lookahead_ms` for it).
    pub fn lookahead_ms(&self, ratio: usize, hop_ms: f64, overhang_ms: f64) -> f64 {
        let rows = self.pasts(ratio).output * ratio + self.futures(ratio).audio;
        rows as f64 * hop_ms + overhang_ms
    }

    fn check(&self, ratio: usize) -> Result<(), String> {
        if let Some(f) = self.future {
            if self.audio == 0 || self.phones == 0 || self.output == 0 {
                return Err("windows must be at least one frame long".into());
            }
            if f.audio >= self.audio || f.phones >= self.phones || f.output >= self.output {
                return Err(format!(
                    "each window's future part must be shorter than the window: audio {} of {}, \
                     phones {} of {}, output {} of {}",
                    f.audio, self.audio, f.phones, self.phones, f.output, self.output
                ));
            }
            return Ok(());
        }
        let ka = self.audio / ratio.max(1);
        if !self.audio.is_multiple_of(ratio) || ka.is_multiple_of(2) {
            return Err(format!(
                "audio window {} must be the ratio {ratio} times an odd number of video frames",
                self.audio
            ));
        }
        if self.phones.is_multiple_of(2) || self.output.is_multiple_of(2) {
            return Err(format!(
                "phone and output windows must be odd (got {}, {})",
                self.phones, self.output
            ));
        }
        Ok(())
    }

    /// The runtime's form (`u16` lengths, futures explicit).
    pub fn to_runtime(&self, ratio: usize) -> Result<speechface::model::Windows, String> {
        let f = self.futures(ratio);
        let u =
            |x: usize, what: &str| u16::try_from(x).map_err(|_| format!("{what} {x} is too long"));
        Ok(speechface::model::Windows {
            audio: u(self.audio, "audio window")?,
            phones: u(self.phones, "phone window")?,
            output: u(self.output, "output window")?,
            audio_future: u(f.audio, "audio future")?,
            phones_future: u(f.phones, "phone future")?,
            output_future: u(f.output, "output future")?,
        })
    }

    /// From the runtime's form (`future` absent when centred).
    pub fn from_runtime(w: &speechface::model::Windows, ratio: usize) -> Windows {
        let centred = w.is_centred(u16::try_from(ratio).unwrap_or(0));
        Windows {
            audio: usize::from(w.audio),
            phones: usize::from(w.phones),
            output: usize::from(w.output),
            future: (!centred).then_some(Future {
                audio: usize::from(w.audio_future),
                phones: usize::from(w.phones_future),
                output: usize::from(w.output_future),
            }),
        }
    }
}

impl std::str::FromStr for Windows {
    type Err = String;

    /// `r·Ka,Kp,Kv`, e.g. `28,11,5`.
    fn from_str(s: &str) -> Result<Windows, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let n = |i: usize| -> Result<usize, String> {
            parts[i]
                .parse()
                .map_err(|_| format!("window `{}` in `{s}` is not a whole number", parts[i]))
        };
        if parts.len() != 3 {
            return Err(format!(
                "windows `{s}`: give three numbers r·Ka,Kp,Kv (audio frames, phones, outputs), \
                 e.g. 28,11,5"
            ));
        }
        Ok(Windows::centred(n(0)?, n(1)?, n(2)?))
    }
}

/// Z-score statistics per band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ZScore {
    /// Means.
    pub mean: Vec<f32>,
    /// Standard deviations (floored at 1e-3).
    pub std: Vec<f32>,
}

/// Speakers of each split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Split {
    /// Training speakers.
    pub train: Vec<String>,
    /// Validation speakers (early stopping).
    pub val: Vec<String>,
    /// Test speakers (evaluation).
    pub test: Vec<String>,
    /// How utterances were assigned (absent in older files: by speaker).
    #[serde(default, skip_serializing_if = "SplitBy::is_speakers")]
    pub by: SplitBy,
}

/// How `prepare` splits a corpus ([`PrepareOptions::split`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SplitBy {
    /// Whole speakers held out for validation and test (speaker-independent figures); the
    /// default.
    #[default]
    Speakers,
    /// The paper's protocol: within every speaker, a seeded draw of its utterances for test and
    /// for validation, the rest for training (the [`Split`]'s three lists then all hold every
    /// speaker).
    Utterances {
        /// Seed of the draw.
        seed: u64,
        /// Fraction of each speaker's utterances for test.
        test: f64,
        /// Fraction of each speaker's utterances for validation.
        val: f64,
    },
}

impl SplitBy {
    /// The paper's split: 10 % of each speaker's utterances for test, 10 % for validation.
    pub fn paper(seed: u64) -> SplitBy {
        SplitBy::Utterances {
            seed,
            test: 0.1,
            val: 0.1,
        }
    }

    fn is_speakers(&self) -> bool {
        *self == SplitBy::Speakers
    }
}

/// The part of each utterance under a within-speaker split: per speaker (its utterances in
/// corpus order), a seeded shuffle; the first `round(test · n)` go to test, the next
/// `round(val · n)` to validation (each at least one for a speaker with three utterances or
/// more), the rest to training. The same seed gives the same parts on every machine.
pub fn split_utterances(
    speakers: &[&str],
    seed: u64,
    test: f64,
    val: f64,
) -> Result<Vec<Part>, String> {
    if !(0.0..1.0).contains(&test) || !(0.0..1.0).contains(&val) || test + val >= 1.0 {
        return Err(format!(
            "test {test} and validation {val} fractions must be in [0, 1) and leave utterances to train on"
        ));
    }
    let mut parts = vec![Part::Train; speakers.len()];
    let mut by_speaker: std::collections::BTreeMap<&str, Vec<usize>> = Default::default();
    for (i, s) in speakers.iter().enumerate() {
        by_speaker.entry(s).or_default().push(i);
    }
    let rng = crate::data::synth::rng::Rng::new(seed);
    for (k, (_, mut idx)) in by_speaker.into_iter().enumerate() {
        let mut r = rng.fork(k as u64);
        for i in (1..idx.len()).rev() {
            idx.swap(i, r.below(i + 1));
        }
        let n = idx.len();
        let at_least = |f: f64| {
            let c = (f * n as f64).round() as usize;
            if f > 0.0 && n >= 3 { c.max(1) } else { c }
        };
        let (nt, nv) = (at_least(test), at_least(val));
        if nt + nv >= n {
            continue; // too few to split: all training
        }
        for &i in &idx[..nt] {
            parts[i] = Part::Test;
        }
        for &i in &idx[nt..nt + nv] {
            parts[i] = Part::Val;
        }
    }
    Ok(parts)
}

/// Which split an utterance is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// Training.
    Train,
    /// Validation.
    Val,
    /// Test.
    Test,
}

/// `pipeline.json`: everything inference needs besides the weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pipeline {
    /// Always `speechface-pipeline`.
    pub format: String,
    /// [`PIPELINE_VERSION`].
    pub version: u32,
    /// MFSC settings.
    pub mfsc: MfscSettings,
    /// Z-score statistics of the training set.
    pub zscore: ZScore,
    /// Windows.
    pub windows: Windows,
    /// Phone inventory (index order).
    pub phones: Vec<String>,
    /// Landmarks per frame.
    pub landmarks: usize,
    /// The Active Shape Model.
    pub shape: ShapeModel,
    /// Speaker split.
    pub split: Split,
    /// Whether each speaker's mean face was moved onto the training mean (see
    /// [`PrepareOptions::speaker_norm`]).
    pub speaker_normalised: bool,
    /// Where the data came from.
    pub corpus: String,
    /// How the training audio was augmented (`None`: clean; absent in older files).
    #[serde(default)]
    pub augment: Option<AugmentOptions>,
}

/// One utterance, per video frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreparedUtterance {
    /// Id.
    pub id: String,
    /// Speaker.
    pub speaker: String,
    /// Emotion.
    pub emotion: Emotion,
    /// Split.
    pub part: Part,
    /// Video frames `T`.
    pub frames: usize,
    /// Z-scored MFSC, `[T·r, bands]` row-major.
    pub mfsc: Vec<f32>,
    /// Phone index per video frame, `[T]`.
    pub phones: Vec<u8>,
    /// PCA parameters per frame, `[T, k]` (zeros outside the pieces).
    pub targets: Vec<f32>,
    /// Shape-space landmarks per frame, `[T, 72]` (zeros outside the pieces).
    pub shapes: Vec<f32>,
    /// Frame ranges with landmarks, `[start, end)`.
    pub pieces: Vec<[usize; 2]>,
}

impl PreparedUtterance {
    /// The piece `[start, end)` holding frame `v` (`[v, v + 1]` when none does).
    pub fn piece_of(&self, v: usize) -> [usize; 2] {
        self.pieces
            .iter()
            .copied()
            .find(|&[a, b]| (a..b).contains(&v))
            .unwrap_or([v, v + 1])
    }
}

/// `data.bin`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreparedData {
    /// Always `speechface-prepared`.
    pub format: String,
    /// [`PIPELINE_VERSION`].
    pub version: u32,
    /// Utterances.
    pub utterances: Vec<PreparedUtterance>,
}

/// A prepared folder, loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// `pipeline.json`.
    pub pipeline: Pipeline,
    /// `data.bin`.
    pub data: PreparedData,
}

/// Preparation settings.
#[derive(Debug, Clone)]
pub struct PrepareOptions {
    /// Audio frames per video frame (default: 4 at 25 fps, 2 at 60 fps).
    pub ratio: Option<u32>,
    /// Windows (default: [`Windows::default_for`]).
    pub windows: Option<Windows>,
    /// Shorten the windows' futures to this lookahead, ms ([`Windows::with_lookahead`]).
    pub lookahead_ms: Option<f64>,
    /// Validation speakers (default: one in eight, at least one).
    pub val_speakers: Option<usize>,
    /// Test speakers (default: one in eight, at least one).
    pub test_speakers: Option<usize>,
    /// By speakers (the default, with `val_speakers` and `test_speakers`) or within speakers.
    pub split: SplitBy,
    /// Variance the shape model keeps.
    pub variance: f64,
    /// At most this many components.
    pub max_components: usize,
    /// Move each speaker's mean face onto the training mean before PCA (the default): models
    /// then predict articulation, which transfers to unseen speakers, not face proportions,
    /// which does not.
    pub speaker_norm: bool,
    /// Augment the training split's audio ([`crate::data::augment`]); `None` keeps it clean.
    /// Validation and test speakers stay clean.
    pub augment: Option<AugmentOptions>,
    /// Progress bar.
    pub progress: bool,
}

impl Default for PrepareOptions {
    fn default() -> Self {
        PrepareOptions {
            ratio: None,
            windows: None,
            lookahead_ms: None,
            val_speakers: None,
            test_speakers: None,
            split: SplitBy::Speakers,
            variance: 0.98,
            max_components: 40,
            speaker_norm: true,
            augment: None,
            progress: false,
        }
    }
}

fn bad(path: &Path, message: impl Into<String>) -> CorpusError {
    CorpusError::Layout {
        path: path.to_owned(),
        message: message.into(),
    }
}

/// Splits speakers (sorted by name) into train, val and test: the last ones are held out.
pub fn split_speakers(
    speakers: &[String],
    val: Option<usize>,
    test: Option<usize>,
) -> Result<Split, String> {
    let n = speakers.len();
    let default = (n / 8).max(1);
    let (nv, nt) = (
        val.unwrap_or(if n >= 3 { default } else { 0 }),
        test.unwrap_or(if n >= 3 { default } else { 0 }),
    );
    if nv + nt >= n {
        return Err(format!(
            "{n} speakers cannot give {nv} validation and {nt} test speakers and still train"
        ));
    }
    let mut s = speakers.to_vec();
    s.sort();
    let test: Vec<String> = s.split_off(n - nt);
    let val: Vec<String> = s.split_off(n - nt - nv);
    Ok(Split {
        train: s,
        val,
        test,
        by: SplitBy::Speakers,
    })
}

/// An audio frame's hop and its analysis window's overhang past its frame, in ms.
pub fn geometry_ms(g: &speechface::mfsc::Geometry, sample_rate: u32) -> (f64, f64) {
    let ms = |samples: i64| samples as f64 * 1000.0 / f64::from(sample_rate);
    (
        ms(g.hop as i64),
        ms((g.window as i64 + g.offset as i64 - g.hop as i64).max(0)),
    )
}

/// `utt` with its landmark track — video frames at the corpus's nominal `fps`, as the camera
/// recorded them — moved onto the audio's video-frame clock ([`VideoClock`]): frame `v` takes
/// the landmarks of the nominal frame that contains its centre, `⌊clock.centre(v) · fps⌋`, and
/// the pieces follow. A frame's target is then the face at its audio's time, within half a
/// nominal frame, however long the utterance, instead of drifting by the hop's rounding (0.25 %
/// at 16 kHz and 60 fps: a frame every 6.7 s). Where the clock is the nominal one (16 kHz and
/// 25 fps) the utterance is returned as it is.
pub fn on_clock(utt: Utterance, clock: &VideoClock, fps: f64) -> Utterance {
    if clock.drift(fps) == 0.0 || fps.is_nan() || fps <= 0.0 {
        return utt;
    }
    let len = utt.landmarks.len();
    // The nominal frame under frame v's centre (non-decreasing in v).
    let nominal = |v: usize| (clock.centre(v as u64) * fps).floor().max(0.0) as usize;
    // The first clock frame whose nominal frame is at or after `u`.
    let first_at = |u: usize| {
        let mut v = ((u as f64 / fps) / clock.period()).floor().max(0.0) as usize;
        while v > 0 && nominal(v - 1) >= u {
            v -= 1;
        }
        while nominal(v) < u {
            v += 1;
        }
        v
    };
    let frames = first_at(len);
    let mut out = utt;
    out.landmarks = (0..frames).map(|v| out.landmarks[nominal(v)]).collect();
    out.entry.frames = frames;
    out.entry.pieces = out
        .entry
        .pieces
        .iter()
        .map(|&[a, b]| [first_at(a).min(frames), first_at(b).min(frames)])
        .filter(|[a, b]| a < b)
        .collect();
    out
}

/// Prepares the imported corpus in `corpus_dir` into `out`.
pub fn prepare(
    corpus_dir: &Path,
    out: &Path,
    opts: &PrepareOptions,
) -> Result<Prepared, CorpusError> {
    let manifest = Manifest::read(corpus_dir)?;
    let fps = manifest.fps;
    let ratio = opts.ratio.unwrap_or(if fps > 40.0 { 2 } else { 4 });
    let windows = opts.windows.unwrap_or(Windows::default_for(fps));
    windows
        .check(ratio as usize)
        .map_err(|m| bad(corpus_dir, m))?;
    let rates: BTreeSet<u32> = manifest.utterances.iter().map(|u| u.sample_rate).collect();
    let rate = match rates.iter().collect::<Vec<_>>().as_slice() {
        [r] => **r,
        many => {
            return Err(bad(
                corpus_dir,
                format!(
                    "utterances have sample rates {many:?} Hz: resample them to one rate (e.g. `sox IN -r 16000 OUT`) and re-import"
                ),
            ));
        }
    };
    let config = MfscConfig::new(rate, fps as f32, ratio);
    let geometry = config.geometry().map_err(|source| {
        CorpusError::Audio(crate::Error::Runtime {
            path: corpus_dir.to_owned(),
            source,
        })
    })?;
    // Video frames on the audio's clock: frame v is audio frames r·v … r·v + r − 1.
    let clock = geometry.clock(rate);
    let windows = match opts.lookahead_ms {
        None => windows,
        Some(ms) => {
            let (hop_ms, overhang_ms) = geometry_ms(&geometry, rate);
            windows
                .with_lookahead(ratio as usize, ms, hop_ms, overhang_ms, true)
                .map_err(|m| bad(corpus_dir, m))?
        }
    };
    let speakers: Vec<String> = manifest
        .utterances
        .iter()
        .map(|u| u.speaker.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let (split, utterance_parts) = match opts.split {
        SplitBy::Speakers => (
            split_speakers(&speakers, opts.val_speakers, opts.test_speakers)
                .map_err(|m| bad(corpus_dir, m))?,
            None,
        ),
        SplitBy::Utterances { seed, test, val } => {
            if opts.val_speakers.is_some() || opts.test_speakers.is_some() {
                return Err(bad(
                    corpus_dir,
                    "a split within speakers holds out utterances, not speakers: leave out --val-speakers and --test-speakers",
                ));
            }
            let of: Vec<&str> = manifest
                .utterances
                .iter()
                .map(|u| u.speaker.as_str())
                .collect();
            let parts = split_utterances(&of, seed, test, val).map_err(|m| bad(corpus_dir, m))?;
            let split = Split {
                train: speakers.clone(),
                val: speakers.clone(),
                test: speakers.clone(),
                by: opts.split,
            };
            (split, Some(parts))
        }
    };
    let part_of = |i: usize| {
        if let Some(parts) = &utterance_parts {
            return parts[i];
        }
        let spk = manifest.utterances[i].speaker.as_str();
        if split.val.iter().any(|s| s == spk) {
            Part::Val
        } else if split.test.iter().any(|s| s == spk) {
            Part::Test
        } else {
            Part::Train
        }
    };

    // Pass 1: load utterances, MFSC, phones; gather training shapes and MFSC statistics.
    let bar = crate::io::progress::bar(manifest.utterances.len() as u64, "features", opts.progress);
    let r = ratio as usize;
    let mut loaded = Vec::new();
    let mut train_shapes = Vec::new();
    let bands = usize::from(config.bands);
    let (mut sum, mut sum2, mut count) = (vec![0f64; bands], vec![0f64; bands], 0usize);
    let babble = match opts.augment {
        Some(a) if a.parts.noise => babble_pool(corpus_dir, &manifest, &part_of)?,
        _ => Vec::new(),
    };
    for i in 0..manifest.utterances.len() {
        bar.inc(1);
        let utt = on_clock(manifest.load(corpus_dir, i)?, &clock, fps);
        let audio = wav::read(&utt.audio_path)?;
        let part = part_of(i);
        // The clean audio, or (training split, with augmentation) its augmented copies.
        let versions: Vec<(wav::Audio, Option<usize>)> = match opts.augment {
            Some(a) if part == Part::Train && a.copies > 0 => {
                let clean = audio.to_f64();
                let rng = crate::data::synth::rng::Rng::new(a.seed).fork(i as u64);
                (0..a.copies)
                    .map(|c| {
                        let (pcm, _) = augment::augment(
                            &clean,
                            f64::from(audio.sample_rate),
                            a.parts,
                            &babble,
                            &mut rng.fork(c as u64),
                        );
                        let copy = wav::Audio {
                            path: audio.path.clone(),
                            sample_rate: audio.sample_rate,
                            pcm: wav::Pcm::I16(pcm),
                        };
                        (copy, Some(c))
                    })
                    .collect()
            }
            _ => vec![(audio, None)],
        };
        for (audio, copy) in versions {
            let feats = features::compute(&audio, &config)?;
            let audio_video_frames = feats.frames().div_ceil(r);
            let t = utt.landmarks.len().min(audio_video_frames);
            let phones: Vec<u8> = (0..t)
                .map(|v| phone_at(&utt.phones, clock.centre(v as u64)).index() as u8)
                .collect();
            let primary = copy.is_none_or(|c| c == 0);
            if part == Part::Train {
                if primary {
                    for piece in utt.pieces() {
                        train_shapes.extend(
                            utt.landmarks[piece.start.min(t)..piece.end.min(t)]
                                .iter()
                                .flatten()
                                .copied(),
                        );
                    }
                }
                for j in 0..feats.frames() {
                    for (b, &v) in feats.frame(j).iter().enumerate() {
                        sum[b] += f64::from(v);
                        sum2[b] += f64::from(v) * f64::from(v);
                    }
                    count += 1;
                }
            }
            let mut utt = utt.clone();
            if let Some(c) = copy {
                utt.entry.id = format!("{}+aug{c}", utt.entry.id);
            }
            // The shape model is fitted on one copy of each utterance: augmentation changes
            // the sound, not the faces.
            loaded.push((utt, feats, phones, t, part, primary));
        }
    }
    bar.finish_and_clear();
    if count == 0 || train_shapes.len() < 2 {
        return Err(bad(corpus_dir, "the training split has no usable frames"));
    }
    let degenerate = || bad(corpus_dir, "the training shapes are degenerate");
    let frame = ShapeModel::frame(&train_shapes).ok_or_else(degenerate)?;
    // Every frame in shape space; with speaker normalisation, each speaker's mean face is moved
    // onto the training speakers' mean, so targets hold articulation, not face proportions.
    let mut vectors: Vec<Vec<Option<[f64; DIM]>>> = Vec::with_capacity(loaded.len());
    for (utt, _, _, t, _, _) in &loaded {
        let mut v = vec![None; *t];
        for piece in utt.pieces() {
            let range = piece.start.min(*t)..piece.end.min(*t);
            for (slot, lm) in v[range.clone()].iter_mut().zip(&utt.landmarks[range]) {
                *slot = lm.as_ref().and_then(|lm| frame.to_shape_space(lm));
            }
        }
        vectors.push(v);
    }
    if opts.speaker_norm {
        let mut sums: std::collections::BTreeMap<&str, ([f64; DIM], usize)> = Default::default();
        let (mut global, mut gn) = ([0.0; DIM], 0usize);
        for ((utt, _, _, _, part, _), vs) in loaded.iter().zip(&vectors) {
            let entry = sums
                .entry(utt.entry.speaker.as_str())
                .or_insert(([0.0; DIM], 0));
            for x in vs.iter().flatten() {
                entry.0.iter_mut().zip(x).for_each(|(a, b)| *a += b);
                entry.1 += 1;
                if *part == Part::Train {
                    global.iter_mut().zip(x).for_each(|(a, b)| *a += b);
                    gn += 1;
                }
            }
        }
        global.iter_mut().for_each(|a| *a /= gn.max(1) as f64);
        for ((utt, _, _, _, _, _), vs) in loaded.iter().zip(vectors.iter_mut()) {
            let (sum, n) = sums[utt.entry.speaker.as_str()];
            for x in vs.iter_mut().flatten() {
                for c in 0..DIM {
                    x[c] += global[c] - sum[c] / n.max(1) as f64;
                }
            }
        }
    }
    let train_vectors: Vec<[f64; DIM]> = loaded
        .iter()
        .zip(&vectors)
        .filter(|((_, _, _, _, part, primary), _)| *part == Part::Train && *primary)
        .flat_map(|(_, vs)| vs.iter().flatten().copied())
        .collect();
    let shape = frame
        .with_pca(&train_vectors, opts.variance, opts.max_components)
        .ok_or_else(degenerate)?;
    let mean: Vec<f32> = sum.iter().map(|s| (s / count as f64) as f32).collect();
    let std: Vec<f32> = sum2
        .iter()
        .zip(&sum)
        .map(|(s2, s)| {
            let m = s / count as f64;
            ((s2 / count as f64 - m * m).max(0.0).sqrt() as f32).max(1e-3)
        })
        .collect();

    // Pass 2: z-score, targets, shapes.
    let k = shape.k();
    let mut utterances = Vec::new();
    for ((utt, feats, phones, t, part, _), vs) in loaded.into_iter().zip(vectors) {
        let mfsc = feats.zscored(t * r, &mean, &std);
        let mut targets = vec![0f32; t * k];
        let mut shapes = vec![0f32; t * DIM];
        let mut pieces = Vec::new();
        for piece in utt.pieces() {
            let (a, b) = (piece.start.min(t), piece.end.min(t));
            if a >= b {
                continue;
            }
            for v in a..b {
                let Some(x) = vs[v] else {
                    continue;
                };
                for (o, &p) in targets[v * k..(v + 1) * k]
                    .iter_mut()
                    .zip(&shape.project(&x))
                {
                    *o = p as f32;
                }
                for (o, &p) in shapes[v * DIM..(v + 1) * DIM].iter_mut().zip(&x) {
                    *o = p as f32;
                }
            }
            pieces.push([a, b]);
        }
        utterances.push(PreparedUtterance {
            id: utt.entry.id.clone(),
            speaker: utt.entry.speaker.clone(),
            emotion: utt.entry.emotion,
            part,
            frames: t,
            mfsc,
            phones,
            targets,
            shapes,
            pieces,
        });
    }
    let pipeline = Pipeline {
        format: "speechface-pipeline".into(),
        version: PIPELINE_VERSION,
        mfsc: config.into(),
        zscore: ZScore { mean, std },
        windows,
        phones: PHONE_NAMES.iter().map(|s| (*s).to_owned()).collect(),
        landmarks: LANDMARK_COUNT,
        shape,
        split,
        speaker_normalised: opts.speaker_norm,
        augment: opts.augment,
        corpus: format!(
            "{} ({} utterances, {})",
            corpus_dir.display(),
            manifest.utterances.len(),
            manifest.source
        ),
    };
    let prepared = Prepared {
        pipeline,
        data: PreparedData {
            format: "speechface-prepared".into(),
            version: PIPELINE_VERSION,
            utterances,
        },
    };
    prepared.write(out)?;
    Ok(prepared)
}

/// Clean audio of up to 32 training utterances, spread over the corpus, for babble noise.
fn babble_pool(
    corpus_dir: &Path,
    manifest: &Manifest,
    part_of: &impl Fn(usize) -> Part,
) -> Result<Vec<Vec<f64>>, CorpusError> {
    let train: Vec<usize> = (0..manifest.utterances.len())
        .filter(|&i| part_of(i) == Part::Train)
        .collect();
    let step = train.len().div_ceil(32).max(1);
    let mut pool = Vec::new();
    for &i in train.iter().step_by(step) {
        let utt = manifest.load(corpus_dir, i)?;
        pool.push(wav::read(&utt.audio_path)?.to_f64());
    }
    Ok(pool)
}

impl Pipeline {
    /// Reads `pipeline.json`: the file `path`, or the one in the folder `path` (a prepared
    /// folder or a run folder). The one reader of the file: it checks the format and the
    /// [`PIPELINE_VERSION`], and names the file and the fix otherwise.
    pub fn read(path: &Path) -> Result<Pipeline, CorpusError> {
        let p = if path.is_dir() {
            path.join("pipeline.json")
        } else {
            path.to_owned()
        };
        let text = std::fs::read_to_string(&p).map_err(|source| CorpusError::Io {
            path: p.clone(),
            source,
        })?;
        let pipeline: Pipeline = serde_json::from_str(&text).map_err(|e| {
            bad(
                &p,
                format!("not a pipeline file ({e}); make one with `speechface corpus prepare`"),
            )
        })?;
        if pipeline.format != "speechface-pipeline" || pipeline.version != PIPELINE_VERSION {
            return Err(bad(
                &p,
                format!(
                    "pipeline version {} is not {PIPELINE_VERSION}: prepare the corpus again",
                    pipeline.version
                ),
            ));
        }
        Ok(pipeline)
    }
}

impl Prepared {
    /// Writes `pipeline.json` and `data.bin` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), CorpusError> {
        let io = |path: PathBuf| move |source| CorpusError::Io { path, source };
        std::fs::create_dir_all(dir).map_err(io(dir.to_owned()))?;
        let p = dir.join("pipeline.json");
        let text =
            serde_json::to_string_pretty(&self.pipeline).map_err(|e| bad(&p, e.to_string()))?;
        std::fs::write(&p, text).map_err(io(p.clone()))?;
        let d = dir.join("data.bin");
        let bytes = postcard::to_stdvec(&self.data).map_err(|e| bad(&d, e.to_string()))?;
        std::fs::write(&d, bytes).map_err(io(d.clone()))
    }

    /// Reads a prepared folder.
    pub fn read(dir: &Path) -> Result<Prepared, CorpusError> {
        let pipeline = Pipeline::read(dir)?;
        let d = dir.join("data.bin");
        let bytes = std::fs::read(&d).map_err(|source| CorpusError::Io {
            path: d.clone(),
            source,
        })?;
        let data: PreparedData = postcard::from_bytes(&bytes).map_err(|e| {
            bad(
                &d,
                format!("corrupt prepared data ({e}): prepare the corpus again"),
            )
        })?;
        if data.format != "speechface-prepared" || data.version != PIPELINE_VERSION {
            return Err(bad(
                &d,
                "not prepared data of this version: prepare the corpus again",
            ));
        }
        Ok(Prepared { pipeline, data })
    }

    /// `(utterance, frame)` of every frame with landmarks in `part`.
    pub fn samples(&self, part: Part) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (u, utt) in self
            .data
            .utterances
            .iter()
            .enumerate()
            .filter(|(_, u)| u.part == part)
        {
            for &[a, b] in &utt.pieces {
                out.extend((a..b).map(|v| (u, v)));
            }
        }
        out
    }

    /// Audio window of video frame `v` of utterance `u` (centred, or as its future says):
    /// `[r·Ka, bands]` row-major (audio frame-major), audio frames clamped to the utterance.
    pub fn audio_window(&self, u: usize, v: usize, out: &mut [f32]) {
        let utt = &self.data.utterances[u];
        let r = self.pipeline.mfsc.ratio as usize;
        let bands = usize::from(self.pipeline.mfsc.bands);
        let n = utt.frames * r;
        let w = self.pipeline.windows;
        let first = ((v + 1) * r + w.futures(r).audio) as isize - w.audio as isize;
        for (i, row) in out
            .chunks_mut(bands)
            .take(self.pipeline.windows.audio)
            .enumerate()
        {
            let j = (first + i as isize).clamp(0, n as isize - 1) as usize;
            row.copy_from_slice(&utt.mfsc[j * bands..(j + 1) * bands]);
        }
    }

    /// One-hot phone window of `v`: `[Kp, 41]`, frames clamped to the utterance.
    pub fn phone_window(&self, u: usize, v: usize, out: &mut [f32]) {
        let utt = &self.data.utterances[u];
        let r = self.pipeline.mfsc.ratio as usize;
        let half = self.pipeline.windows.pasts(r).phones;
        out.fill(0.0);
        for (i, row) in out
            .chunks_mut(PHONE_COUNT)
            .take(self.pipeline.windows.phones)
            .enumerate()
        {
            let f = (v as isize + i as isize - half as isize).clamp(0, utt.frames as isize - 1)
                as usize;
            row[usize::from(utt.phones[f])] = 1.0;
        }
    }

    /// Target window of the prediction at `v`: `[Kv, k]`, frames clamped to the piece holding
    /// `v`.
    pub fn target_window(&self, u: usize, v: usize, out: &mut [f32]) {
        let utt = &self.data.utterances[u];
        let k = self.pipeline.shape.k();
        let [a, b] = utt.piece_of(v);
        let r = self.pipeline.mfsc.ratio as usize;
        let half = self.pipeline.windows.pasts(r).output;
        for (i, row) in out
            .chunks_mut(k)
            .take(self.pipeline.windows.output)
            .enumerate()
        {
            let f = (v as isize + i as isize - half as isize).clamp(a as isize, b as isize - 1)
                as usize;
            row.copy_from_slice(&utt.targets[f * k..(f + 1) * k]);
        }
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn a_within_speaker_split_is_seeded_per_speaker_and_keeps_the_fractions() {
        let speakers: Vec<&str> = (0..60)
            .map(|i| if i % 3 == 0 { "a" } else { "b" })
            .collect();
        let parts = split_utterances(&speakers, 1, 0.1, 0.1).unwrap();
        for who in ["a", "b"] {
            let mine: Vec<Part> = speakers
                .iter()
                .zip(&parts)
                .filter(|(s, _)| **s == who)
                .map(|(_, p)| *p)
                .collect();
            let n = mine.len();
            let count = |p| mine.iter().filter(|&&q| q == p).count();
            let want = (0.1 * n as f64).round() as usize;
            assert_eq!((count(Part::Test), count(Part::Val)), (want, want), "{who}");
            assert_eq!(count(Part::Train), n - 2 * want);
        }
        // The same seed, the same parts; another seed, others.
        assert_eq!(split_utterances(&speakers, 1, 0.1, 0.1).unwrap(), parts);
        assert_ne!(split_utterances(&speakers, 2, 0.1, 0.1).unwrap(), parts);
        // A speaker with three utterances still gives one to test and one to validation; with
        // two, both train.
        let few = split_utterances(&["x", "x", "x", "y", "y"], 3, 0.1, 0.1).unwrap();
        assert_eq!(few[..3].iter().filter(|&&p| p == Part::Train).count(), 1);
        assert!(few[3..].iter().all(|&p| p == Part::Train));
        assert!(split_utterances(&["x"], 1, 0.6, 0.5).is_err());
        assert!(split_utterances(&["x"], 1, -0.1, 0.1).is_err());
    }

    use super::*;

    fn toy() -> Prepared {
        // One utterance of 6 video frames, r = 2, 1 band, k = 1; landmarks on frames 1..5.
        let frames = 6;
        let utt = PreparedUtterance {
            id: "u".into(),
            speaker: "s".into(),
            emotion: Emotion::Neutral,
            part: Part::Train,
            frames,
            mfsc: (0..12).map(|j| j as f32).collect(),
            phones: vec![39, 6, 0, 21, 0, 39],
            targets: (0..6).map(|v| 10.0 * v as f32).collect(),
            shapes: vec![0.0; 6 * DIM],
            pieces: vec![[1, 5]],
        };
        let shape = ShapeModel {
            mean: vec![0.0; DIM],
            basis: vec![vec![0.0; DIM]],
            variances: vec![1.0],
            total_variance: 1.0,
            target_fraction: 0.98,
            components_needed: 1,
            scale: 1.0,
            offset: [0.0; 2],
            aligned_mean: vec![0.0; DIM],
        };
        let config = MfscConfig::new(16_000, 60.0, 2).with_bands(1);
        Prepared {
            pipeline: Pipeline {
                format: "speechface-pipeline".into(),
                version: PIPELINE_VERSION,
                mfsc: config.into(),
                zscore: ZScore {
                    mean: vec![0.0],
                    std: vec![1.0],
                },
                windows: Windows::centred(6, 3, 3),
                phones: PHONE_NAMES.iter().map(|s| (*s).to_owned()).collect(),
                landmarks: LANDMARK_COUNT,
                shape,
                split: Split {
                    train: vec!["s".into()],
                    val: vec![],
                    test: vec![],
                    by: SplitBy::Speakers,
                },
                speaker_normalised: true,
                corpus: "toy".into(),
                augment: None,
            },
            data: PreparedData {
                format: "speechface-prepared".into(),
                version: PIPELINE_VERSION,
                utterances: vec![utt],
            },
        }
    }

    #[test]
    fn windows_are_centred_and_repeat_at_the_edges() {
        let p = toy();
        let mut a = [0f32; 6];
        p.audio_window(0, 0, &mut a);
        assert_eq!(
            a,
            [0.0, 0.0, 0.0, 1.0, 2.0, 3.0],
            "video frames −1, 0, 1 → audio 0,0 | 0,1 | 2,3"
        );
        p.audio_window(0, 5, &mut a);
        assert_eq!(a, [8.0, 9.0, 10.0, 11.0, 11.0, 11.0]);
        p.audio_window(0, 2, &mut a);
        assert_eq!(a, [2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);

        let mut ph = [0f32; 3 * PHONE_COUNT];
        p.phone_window(0, 0, &mut ph);
        let hot: Vec<usize> = ph
            .chunks(PHONE_COUNT)
            .map(|r| r.iter().position(|&x| x == 1.0).unwrap())
            .collect();
        assert_eq!(hot, [39, 39, 6]);
        assert_eq!(ph.iter().sum::<f32>(), 3.0);

        // Targets repeat at the piece's edges (frames 1..5), not the utterance's.
        let mut t = [0f32; 3];
        p.target_window(0, 1, &mut t);
        assert_eq!(t, [10.0, 10.0, 20.0]);
        p.target_window(0, 4, &mut t);
        assert_eq!(t, [30.0, 40.0, 40.0]);
        assert_eq!(p.samples(Part::Train), [(0, 1), (0, 2), (0, 3), (0, 4)]);
        assert!(p.samples(Part::Val).is_empty());
    }

    #[test]
    fn windows_with_futures_end_where_they_say() {
        let mut p = toy();
        // r = 2: audio 5 frames ending 1 audio frame after video frame v's end; phones 2 with
        // 0 after; output 3 wholly after the centre.
        p.pipeline.windows = Windows {
            audio: 5,
            phones: 2,
            output: 3,
            future: Some(Future {
                audio: 1,
                phones: 0,
                output: 2,
            }),
        };
        let mut a = [0f32; 5];
        // Frame 2 is audio frames 4, 5: the window is 2..=6.
        p.audio_window(0, 2, &mut a);
        assert_eq!(a, [2.0, 3.0, 4.0, 5.0, 6.0]);
        p.audio_window(0, 0, &mut a);
        assert_eq!(a, [0.0, 0.0, 0.0, 1.0, 2.0]);
        p.audio_window(0, 5, &mut a);
        assert_eq!(a, [8.0, 9.0, 10.0, 11.0, 11.0]);
        let mut ph = [0f32; 2 * PHONE_COUNT];
        p.phone_window(0, 2, &mut ph);
        let hot: Vec<usize> = ph
            .chunks(PHONE_COUNT)
            .map(|r| r.iter().position(|&x| x == 1.0).unwrap())
            .collect();
        assert_eq!(hot, [6, 0], "frames 1 and 2");
        // The prediction at 1 is frames 1, 2, 3; at 4, frames 4 and the piece's end repeated.
        let mut t = [0f32; 3];
        p.target_window(0, 1, &mut t);
        assert_eq!(t, [10.0, 20.0, 30.0]);
        p.target_window(0, 4, &mut t);
        assert_eq!(t, [40.0, 40.0, 40.0]);
        // The runtime reads the same windows.
        let rt = p.pipeline.windows.to_runtime(2).unwrap();
        assert_eq!(
            (rt.audio_future, rt.phones_future, rt.output_future),
            (1, 0, 2)
        );
        assert_eq!(Windows::from_runtime(&rt, 2), p.pipeline.windows);
        let centred = Windows::centred(6, 3, 3);
        assert_eq!(
            Windows::from_runtime(&centred.to_runtime(2).unwrap(), 2),
            centred
        );
    }

    #[test]
    fn a_lookahead_shortens_only_the_futures() {
        // 16 kHz, 25 fps, r = 4: hop 10 ms, overhang 7.5 ms.
        let w = Windows::centred(28, 11, 5);
        let (hop, over) = (10.0, 7.5);
        assert_eq!(w.lookahead_ms(4, hop, over), 207.5);
        let live = w.with_lookahead(4, 60.0, hop, over, true).unwrap();
        assert_eq!((live.audio, live.phones, live.output), (21, 7, 5));
        assert_eq!(
            live.future,
            Some(Future {
                audio: 5,
                phones: 1,
                output: 4
            })
        );
        let (a, b) = (live.pasts(4), w.pasts(4));
        assert_eq!(
            (a.audio, a.phones),
            (b.audio, b.phones),
            "the inputs' pasts are kept"
        );
        assert_eq!(a.output, 0, "the output window lies after its centre");
        assert_eq!(live.lookahead_ms(4, hop, over), 57.5);
        assert!(live.check(4).is_ok());
        // The shortest: only the overhang; shorter is refused with the minimum named.
        let min = w.with_lookahead(4, 7.5, hop, over, true).unwrap();
        assert_eq!((min.audio, min.lookahead_ms(4, hop, over)), (16, 7.5));
        let e = w.with_lookahead(4, 5.0, hop, over, true).unwrap_err();
        assert!(e.contains("7.5 ms"), "{e}");
        assert!(w.with_lookahead(4, f64::NAN, hop, over, true).is_err());
        // More than the centred windows had is allowed: the future grows.
        let long = w.with_lookahead(4, 200.0, hop, over, true).unwrap();
        assert_eq!((long.audio, long.lookahead_ms(4, hop, over)), (35, 197.5));
        // Bad futures are named.
        let mut bad = live;
        bad.future = Some(Future {
            audio: 21,
            phones: 0,
            output: 0,
        });
        assert!(
            bad.check(4)
                .unwrap_err()
                .contains("shorter than the window")
        );
    }

    #[test]
    fn centred_windows_keep_the_pipeline_file_as_it_was() {
        let json = serde_json::to_string(&Windows::centred(28, 11, 5)).unwrap();
        assert_eq!(json, r#"{"audio":28,"phones":11,"output":5}"#);
        let old: Windows = serde_json::from_str(&json).unwrap();
        assert_eq!(old.future, None);
    }

    #[test]
    fn windows_parse_from_the_command_line_form() {
        let w: Windows = "28,11,5".parse().unwrap();
        assert_eq!(w, Windows::centred(28, 11, 5));
        assert_eq!("28, 11, 1".parse::<Windows>().unwrap().output, 1);
        assert!(
            "28,11"
                .parse::<Windows>()
                .unwrap_err()
                .contains("three numbers")
        );
        assert!("28,x,5".parse::<Windows>().unwrap_err().contains("`x`"));
    }

    #[test]
    fn prepared_data_round_trips_through_disk() {
        let p = toy();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        p.write(dir).unwrap();
        assert_eq!(Prepared::read(dir).unwrap(), p);
        std::fs::write(dir.join("data.bin"), b"garbage").unwrap();
        let e = Prepared::read(dir).unwrap_err().to_string();
        assert!(
            e.contains("data.bin") && e.contains("prepare the corpus again"),
            "{e}"
        );
    }

    #[test]
    fn speakers_split_deterministically() {
        let s: Vec<String> = (1..=8).map(|i| format!("s{i}")).collect();
        let sp = split_speakers(&s, None, None).unwrap();
        assert_eq!(
            (sp.train.len(), sp.val, sp.test),
            (6, vec!["s7".to_string()], vec!["s8".to_string()])
        );
        assert!(split_speakers(&s[..2], Some(1), Some(1)).is_err());
        let sp = split_speakers(&s[..2], Some(1), Some(0)).unwrap();
        assert_eq!(
            (sp.train, sp.val),
            (vec!["s1".to_string()], vec!["s2".to_string()])
        );
        assert!(Windows::centred(28, 11, 5).check(4).is_ok());
        assert!(
            Windows::centred(24, 11, 5).check(4).is_err(),
            "6 video frames: even"
        );
        assert!(Windows::centred(30, 7, 4).check(2).is_err());
    }

    /// An utterance of `frames` nominal video frames, frame `u`'s landmarks all `u`, with
    /// landmarks in `pieces` only.
    fn track(frames: usize, pieces: &[[usize; 2]]) -> Utterance {
        let mut landmarks = vec![None; frames];
        for &[a, b] in pieces {
            for (u, slot) in landmarks.iter_mut().enumerate().take(b).skip(a) {
                *slot = Some([[u as f64; 2]; LANDMARK_COUNT]);
            }
        }
        Utterance {
            entry: crate::data::corpus::UtteranceEntry {
                id: "s_u".into(),
                speaker: "s".into(),
                emotion: Emotion::Neutral,
                audio: PathBuf::from("u.wav"),
                sample_rate: 16_000,
                samples: 0,
                transcript: None,
                phones: Vec::new(),
                frames,
                pieces: pieces.to_vec(),
            },
            audio_path: PathBuf::from("u.wav"),
            phones: Vec::new(),
            landmarks,
        }
    }

    #[test]
    fn landmarks_move_onto_the_audio_s_clock() {
        // 16 kHz, 25 fps: the clock is the nominal one; nothing moves.
        let grid = MfscConfig::grid(16_000).clock().unwrap();
        let u = track(500, &[[0, 200], [210, 500]]);
        assert_eq!(on_clock(u.clone(), &grid, 25.0), u);
        // 16 kHz, 60 fps: frames of 16.625 ms against 16.667: ten minutes of landmarks (36 000
        // nominal frames) cover 36 090 frames of the audio's clock.
        let savee = MfscConfig::savee(16_000).clock().unwrap();
        let n = 36_000;
        let u = track(n, &[[0, 1000], [1003, n]]);
        let c = on_clock(u, &savee, 60.0);
        assert_eq!(c.landmarks.len(), 36_090);
        assert_eq!(c.entry.frames, c.landmarks.len());
        for (v, lm) in c.landmarks.iter().enumerate() {
            // Frame v shows the nominal frame under its centre: within half a nominal frame of
            // its time, at the start as after ten minutes.
            let centre = savee.centre(v as u64);
            let u = (centre * 60.0).floor() as usize;
            assert!(((u as f64 + 0.5) / 60.0 - centre).abs() <= 0.5 / 60.0);
            match lm {
                Some(p) => assert_eq!(p[0][0], u as f64, "frame {v}"),
                None => assert!((1000..1003).contains(&u), "frame {v}"),
            }
        }
        // The pieces follow: frames under nominal 0..1000 and 1003..36 000.
        let first = |u: usize| (0..).find(|&v| (savee.centre(v) * 60.0).floor() as usize >= u);
        let [a, b] = [first(1000).unwrap() as usize, first(1003).unwrap() as usize];
        assert_eq!(c.entry.pieces, vec![[0, a], [b, 36_090]]);
        assert!(c.landmarks[..a].iter().all(Option::is_some));
        assert!(c.landmarks[a..b].iter().all(Option::is_none));
        assert!(c.landmarks[b..].iter().all(Option::is_some));
        // Before, frame v showed nominal frame v: 90 frames (1.5 s) late after ten minutes.
        assert_eq!(c.landmarks[36_089].unwrap()[0][0], 35_999.0);
        // A rate whose frames are longer than the nominal ones skips a nominal frame now and
        // then (44.1 kHz, 60 fps: 736 samples, 16.69 ms).
        let cd = MfscConfig::savee(44_100).clock().unwrap();
        let c = on_clock(track(n, &[[0, n]]), &cd, 60.0);
        assert_eq!(c.landmarks.len(), 35_951);
        assert_eq!(c.entry.pieces, vec![[0, 35_951]]);
        let shown =
            |w: &[Option<crate::io::landmarks::Shape>]| w[1].unwrap()[0][0] - w[0].unwrap()[0][0];
        assert!(c.landmarks.windows(2).any(|w| shown(w) == 2.0));
        assert!(
            c.landmarks
                .windows(2)
                .all(|w| (1.0..=2.0).contains(&shown(w)))
        );
    }
}
