//! Importers for GRID's and SAVEE's own layouts and for a plain folder.
//!
//! | format | audio | phones | landmarks | speaker, emotion |
//! |---|---|---|---|---|
//! | `grid` | `audio_25k/sN/ID.wav` (or `audio/sN/`, or `sN/`) | `phones/sN/ID.{TextGrid,lab,tsv,segs}`; words from `alignments/sN/ID.align` (or `align/sN/`) | `landmarks/sN/ID.csv` | `sN`, neutral |
//! | `savee` | `AudioData/ACTOR/CODEnn.wav` | `Annotation/ACTOR/CODEnn.*`, beside the audio, or `phones/ACTOR/` | `landmarks/ACTOR/CODEnn.csv` | `ACTOR`, from `CODE` (`a d f h n sa su`) |
//! | `folder` | `NAME.wav` (in `DIR`, or in `DIR/SPEAKER/`) | `NAME.{TextGrid,lab,tsv,segs}` beside it | `NAME.landmarks.csv` beside it | folder name (or `--speaker`), `--emotion` |
//!
//! Landmark CSVs may be dlib-68, OpenFace 2.0 or 36-point files ([`crate::io::landmarks`]).

use std::path::{Path, PathBuf};

use super::{
    CORPUS_VERSION, CorpusError, Emotion, ImportReport, Manifest, StoredPhone, UtteranceEntry,
};
use crate::io::{labels, landmarks, wav};

/// Which layout to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// GRID (25 fps).
    Grid,
    /// SAVEE (60 fps).
    Savee,
    /// A plain folder.
    Folder,
}

impl Format {
    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Grid => "grid",
            Format::Savee => "savee",
            Format::Folder => "folder",
        }
    }

    /// The dataset's video frame rate.
    pub fn default_fps(self) -> f64 {
        match self {
            Format::Savee => 60.0,
            Format::Grid | Format::Folder => 25.0,
        }
    }
}

/// Import settings.
#[derive(Debug, Clone)]
pub struct ImportOptions {
    /// Video frame rate of the landmark tracks.
    pub fps: f64,
    /// Gaps of at most this many milliseconds without a face are interpolated.
    pub max_gap_ms: f64,
    /// Pieces shorter than this many milliseconds are dropped.
    pub min_piece_ms: f64,
    /// Speaker name for a flat folder (default: the folder's name).
    pub speaker: Option<String>,
    /// Emotion for a folder import.
    pub emotion: Emotion,
    /// Show a progress bar.
    pub progress: bool,
}

impl ImportOptions {
    /// Defaults for a format: its frame rate, 200 ms gaps, 400 ms pieces.
    pub fn new(format: Format) -> Self {
        ImportOptions {
            fps: format.default_fps(),
            max_gap_ms: 200.0,
            min_piece_ms: 400.0,
            speaker: None,
            emotion: Emotion::Neutral,
            progress: false,
        }
    }
}

/// One utterance's files, found by a layout scanner.
#[derive(Debug, Clone)]
struct Source {
    id: String,
    speaker: String,
    emotion: Emotion,
    wav: PathBuf,
    phones: Option<PathBuf>,
    landmarks: Option<PathBuf>,
    words: Option<PathBuf>,
}

const PHONE_EXTS: [&str; 5] = ["TextGrid", "textgrid", "lab", "tsv", "segs"];

fn first_existing(candidates: impl IntoIterator<Item = PathBuf>) -> Option<PathBuf> {
    candidates.into_iter().find(|p| p.is_file())
}

fn with_phone_exts(dir: &Path, stem: &str) -> Vec<PathBuf> {
    PHONE_EXTS
        .iter()
        .map(|e| dir.join(format!("{stem}.{e}")))
        .collect()
}

fn list(dir: &Path) -> Result<Vec<PathBuf>, CorpusError> {
    let rd = std::fs::read_dir(dir).map_err(|source| CorpusError::Io {
        path: dir.to_owned(),
        source,
    })?;
    let mut out: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    out.sort();
    Ok(out)
}

fn wavs_in(dir: &Path) -> Result<Vec<PathBuf>, CorpusError> {
    Ok(list(dir)?
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("wav")))
        .collect())
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn layout_err(path: &Path, message: impl Into<String>) -> CorpusError {
    CorpusError::Layout {
        path: path.to_owned(),
        message: message.into(),
    }
}

fn scan_grid(root: &Path) -> Result<Vec<Source>, CorpusError> {
    let audio_root = [root.join("audio_25k"), root.join("audio"), root.to_owned()]
        .into_iter()
        .find(|d| list(d).is_ok_and(|l| l.iter().any(|p| is_grid_speaker(p))))
        .ok_or_else(|| {
            layout_err(
                root,
                "no GRID speaker folders (s1, s2, …) under audio_25k/, audio/ or the root",
            )
        })?;
    let mut out = Vec::new();
    for spk_dir in list(&audio_root)?
        .into_iter()
        .filter(|p| is_grid_speaker(p))
    {
        let spk = stem(&spk_dir);
        for wav in wavs_in(&spk_dir)? {
            let name = stem(&wav);
            let words = first_existing([
                root.join("alignments")
                    .join(&spk)
                    .join(format!("{name}.align")),
                root.join("align").join(&spk).join(format!("{name}.align")),
                spk_dir.join("align").join(format!("{name}.align")),
            ]);
            out.push(Source {
                id: format!("{spk}_{name}"),
                speaker: spk.clone(),
                emotion: Emotion::Neutral,
                phones: first_existing(with_phone_exts(&root.join("phones").join(&spk), &name)),
                landmarks: first_existing([root
                    .join("landmarks")
                    .join(&spk)
                    .join(format!("{name}.csv"))]),
                words,
                wav,
            });
        }
    }
    Ok(out)
}

fn is_grid_speaker(p: &Path) -> bool {
    let n = stem(p);
    p.is_dir() && n.len() > 1 && n.starts_with('s') && n[1..].chars().all(|c| c.is_ascii_digit())
}

fn scan_savee(root: &Path) -> Result<Vec<Source>, CorpusError> {
    let audio_root = root.join("AudioData");
    if !audio_root.is_dir() {
        return Err(layout_err(
            root,
            "no AudioData/ folder (SAVEE's layout: AudioData/DC/a01.wav …)",
        ));
    }
    let mut out = Vec::new();
    for actor_dir in list(&audio_root)?.into_iter().filter(|p| p.is_dir()) {
        let actor = stem(&actor_dir);
        for wav in wavs_in(&actor_dir)? {
            let name = stem(&wav);
            let code = name.trim_end_matches(|c: char| c.is_ascii_digit());
            let emotion = Emotion::from_savee_code(code).ok_or_else(|| {
                layout_err(
                    &wav,
                    format!("emotion code {code:?} is not one of a, d, f, h, n, sa, su"),
                )
            })?;
            let mut phone_candidates =
                with_phone_exts(&root.join("Annotation").join(&actor), &name);
            phone_candidates.extend(with_phone_exts(&actor_dir, &name));
            phone_candidates.extend(with_phone_exts(&root.join("phones").join(&actor), &name));
            out.push(Source {
                id: format!("{actor}_{name}"),
                speaker: actor.clone(),
                emotion,
                phones: first_existing(phone_candidates),
                landmarks: first_existing([root
                    .join("landmarks")
                    .join(&actor)
                    .join(format!("{name}.csv"))]),
                words: None,
                wav,
            });
        }
    }
    Ok(out)
}

fn scan_folder(root: &Path, opts: &ImportOptions) -> Result<Vec<Source>, CorpusError> {
    let mut groups = vec![];
    let top = wavs_in(root)?;
    if !top.is_empty() {
        let name = opts
            .speaker
            .clone()
            .unwrap_or_else(|| stem(&root.canonicalize().unwrap_or(root.to_owned())));
        groups.push((name, root.to_owned(), top));
    }
    for sub in list(root)?.into_iter().filter(|p| p.is_dir()) {
        let w = wavs_in(&sub)?;
        if !w.is_empty() {
            groups.push((stem(&sub), sub, w));
        }
    }
    let mut out = Vec::new();
    for (speaker, dir, wavs) in groups {
        for wav in wavs {
            let name = stem(&wav);
            out.push(Source {
                id: format!("{speaker}_{name}"),
                speaker: speaker.clone(),
                emotion: opts.emotion,
                phones: first_existing(with_phone_exts(&dir, &name)),
                landmarks: first_existing([dir.join(format!("{name}.landmarks.csv"))]),
                words: None,
                wav,
            });
        }
    }
    Ok(out)
}

/// Imports the corpus at `root` in `format` into `out` (`corpus.json` + `landmarks/`).
pub fn import(
    root: &Path,
    format: Format,
    opts: &ImportOptions,
    out: &Path,
) -> Result<Manifest, CorpusError> {
    let sources = match format {
        Format::Grid => scan_grid(root)?,
        Format::Savee => scan_savee(root)?,
        Format::Folder => scan_folder(root, opts)?,
    };
    if sources.is_empty() {
        return Err(layout_err(
            root,
            format!("no .wav files found in the {} layout", format.name()),
        ));
    }
    let lm_dir = out.join("landmarks");
    std::fs::create_dir_all(&lm_dir).map_err(|source| CorpusError::Io {
        path: lm_dir.clone(),
        source,
    })?;
    let mut report = ImportReport::default();
    let mut utterances = Vec::new();
    let bar = crate::io::progress::bar(sources.len() as u64, "importing", opts.progress);
    for src in &sources {
        bar.inc(1);
        let (Some(phones), Some(lm)) = (&src.phones, &src.landmarks) else {
            let what = if src.phones.is_none() {
                "phone alignment"
            } else {
                "landmarks"
            };
            report
                .skipped
                .push(format!("{}: no {what} found", src.wav.display()));
            continue;
        };
        match import_one(src, phones, lm, opts, out, &mut report)? {
            Some(entry) => utterances.push(entry),
            None => report.skipped.push(format!(
                "{}: no landmark piece long enough",
                src.wav.display()
            )),
        }
    }
    bar.finish_and_clear();
    if utterances.is_empty() {
        return Err(layout_err(
            root,
            format!(
                "no utterance could be imported: {}",
                report.skipped.first().map_or("", String::as_str)
            ),
        ));
    }
    report.utterances = utterances.len();
    let manifest = Manifest {
        format: "speechface-corpus".into(),
        version: CORPUS_VERSION,
        source: format.name().into(),
        fps: opts.fps,
        utterances,
        report,
    };
    manifest.write(out)?;
    Ok(manifest)
}

fn import_one(
    src: &Source,
    phones_path: &Path,
    lm_path: &Path,
    opts: &ImportOptions,
    out: &Path,
    report: &mut ImportReport,
) -> Result<Option<UtteranceEntry>, CorpusError> {
    let audio = wav::read(&src.wav)?;
    let duration = audio.seconds();
    let phones = labels::read_any(phones_path)?;
    if let Some(last) = phones.last()
        && last.end > duration + 0.05
    {
        return Err(layout_err(
            phones_path,
            format!(
                "phones run to {:.3} s but {} lasts {duration:.3} s: wrong pairing or time unit",
                last.end,
                src.wav.display()
            ),
        ));
    }
    let mut frames = landmarks::read_csv(lm_path)?.frames;
    let fits = (duration * opts.fps).ceil() as usize;
    if frames.len() > fits {
        let extra = frames.len() - fits;
        if extra as f64 > 0.5 * opts.fps {
            return Err(layout_err(
                lm_path,
                format!(
                    "{} landmark frames at {} fps last {:.2} s, but the audio lasts {duration:.2} s: \
                     wrong --fps or wrong pairing",
                    frames.len(),
                    opts.fps,
                    frames.len() as f64 / opts.fps
                ),
            ));
        }
        report.frames_past_audio += extra;
        frames.truncate(fits);
    }
    let max_gap = (opts.max_gap_ms / 1000.0 * opts.fps).round() as usize;
    let min_piece = (opts.min_piece_ms / 1000.0 * opts.fps).round() as usize;
    let (pieces, gaps) = landmarks::mend_gaps(&mut frames, max_gap, min_piece);
    report.gaps.add(&gaps);
    if pieces.is_empty() {
        return Ok(None);
    }
    let transcript = match &src.words {
        Some(p) => {
            let words = labels::read_grid_align(p)?;
            let w: Vec<&str> = words
                .iter()
                .map(|w| w.word.as_str())
                .filter(|w| *w != "sil" && *w != "sp")
                .collect();
            Some(w.join(" "))
        }
        None => None,
    };
    let lm_out = out.join("landmarks").join(format!("{}.csv", src.id));
    landmarks::write_csv(&lm_out, &frames).map_err(|source| CorpusError::Io {
        path: lm_out,
        source,
    })?;
    Ok(Some(UtteranceEntry {
        id: src.id.clone(),
        speaker: src.speaker.clone(),
        emotion: src.emotion,
        audio: relative_to(&src.wav, out),
        sample_rate: audio.sample_rate,
        samples: audio.len(),
        transcript,
        phones: phones
            .iter()
            .map(|p| StoredPhone(p.start, p.end, p.phone.name().into()))
            .collect(),
        frames: frames.len(),
        pieces: pieces.iter().map(|r| [r.start, r.end]).collect(),
    }))
}

/// `path` relative to `base` when both resolve (with `..` as needed), else `path` made absolute.
fn relative_to(path: &Path, base: &Path) -> PathBuf {
    let (Ok(p), Ok(b)) = (path.canonicalize(), base.canonicalize()) else {
        return std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    };
    let pc: Vec<_> = p.components().collect();
    let bc: Vec<_> = b.components().collect();
    let common = pc.iter().zip(&bc).take_while(|(a, b)| a == b).count();
    if common <= 1 {
        return p; // only the root in common: keep it absolute
    }
    let mut rel = PathBuf::new();
    for _ in common..bc.len() {
        rel.push("..");
    }
    for c in &pc[common..] {
        rel.push(c);
    }
    rel
}
