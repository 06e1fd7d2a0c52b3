//! Corpora: utterances with audio, phone segments and lower-face landmarks, imported from real
//! datasets' own layouts (GRID, SAVEE, a plain folder) into one manifest that `prepare` reads.
//!
//! An imported corpus is a folder with `corpus.json` (speakers, emotions, phones, pieces, the
//! import report, paths to the audio) and `landmarks/ID.csv` (36 points per video frame, empty
//! cells where a frame was dropped).

pub mod import;

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use speechface::phones::Phone;

use crate::io::labels::PhoneSegment;
use crate::io::landmarks::{GapReport, Shape};

/// Format version of `corpus.json`.
pub const CORPUS_VERSION: u32 = 1;

/// The emotion an utterance was spoken with (SAVEE's seven classes; GRID is all neutral).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Emotion {
    /// Neutral (SAVEE code `n`).
    Neutral,
    /// Anger (`a`).
    Anger,
    /// Disgust (`d`).
    Disgust,
    /// Fear (`f`).
    Fear,
    /// Happiness (`h`).
    Happiness,
    /// Sadness (`sa`).
    Sadness,
    /// Surprise (`su`).
    Surprise,
}

impl Emotion {
    /// All seven, neutral first.
    pub const ALL: [Emotion; 7] = [
        Emotion::Neutral,
        Emotion::Anger,
        Emotion::Disgust,
        Emotion::Fear,
        Emotion::Happiness,
        Emotion::Sadness,
        Emotion::Surprise,
    ];

    /// SAVEE's file-name code.
    pub fn savee_code(self) -> &'static str {
        match self {
            Emotion::Neutral => "n",
            Emotion::Anger => "a",
            Emotion::Disgust => "d",
            Emotion::Fear => "f",
            Emotion::Happiness => "h",
            Emotion::Sadness => "sa",
            Emotion::Surprise => "su",
        }
    }

    /// The emotion of a SAVEE code.
    pub fn from_savee_code(code: &str) -> Option<Emotion> {
        Emotion::ALL.into_iter().find(|e| e.savee_code() == code)
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Emotion::Neutral => "neutral",
            Emotion::Anger => "anger",
            Emotion::Disgust => "disgust",
            Emotion::Fear => "fear",
            Emotion::Happiness => "happiness",
            Emotion::Sadness => "sadness",
            Emotion::Surprise => "surprise",
        }
    }

    /// The emotion called `name`.
    pub fn parse(name: &str) -> Option<Emotion> {
        Emotion::ALL.into_iter().find(|e| e.name() == name)
    }
}

impl fmt::Display for Emotion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A phone segment as stored in `corpus.json`: `[start, end, "name"]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredPhone(pub f64, pub f64, pub String);

/// One utterance in `corpus.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UtteranceEntry {
    /// Unique id (`SPEAKER_NAME`).
    pub id: String,
    /// Speaker.
    pub speaker: String,
    /// Emotion.
    pub emotion: Emotion,
    /// Audio file, relative to the corpus folder when inside it (or beside it), else absolute.
    pub audio: PathBuf,
    /// Its sample rate.
    pub sample_rate: u32,
    /// Its length in samples.
    pub samples: usize,
    /// Words, when the source has them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transcript: Option<String>,
    /// Phone segments.
    pub phones: Vec<StoredPhone>,
    /// Video frames in the landmark track.
    pub frames: usize,
    /// Ranges of frames with landmarks (after mending), `[start, end)`.
    pub pieces: Vec<[usize; 2]>,
}

/// What an import found.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImportReport {
    /// Utterances imported.
    pub utterances: usize,
    /// Utterances left out, with the reason.
    pub skipped: Vec<String>,
    /// Landmark gaps mended, dropped and split, over all utterances.
    pub gaps: GapReport,
    /// Landmark frames beyond the end of the audio, cut off.
    pub frames_past_audio: usize,
}

/// `corpus.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always `speechface-corpus`.
    pub format: String,
    /// [`CORPUS_VERSION`].
    pub version: u32,
    /// Where it came from (`grid`, `savee`, `folder`).
    pub source: String,
    /// Video frame rate of the landmark tracks.
    pub fps: f64,
    /// The utterances.
    pub utterances: Vec<UtteranceEntry>,
    /// What the import found.
    pub report: ImportReport,
}

/// An error reading or writing a corpus.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CorpusError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// `corpus.json` is not a corpus manifest this version reads.
    #[error("{}: {message}", path.display())]
    Manifest {
        /// The file.
        path: PathBuf,
        /// What was wrong, and the fix.
        message: String,
    },
    /// A label file was wrong.
    #[error(transparent)]
    Label(#[from] crate::io::labels::LabelError),
    /// A landmark file was wrong.
    #[error(transparent)]
    Landmarks(#[from] crate::io::landmarks::LandmarkError),
    /// An audio file was wrong.
    #[error(transparent)]
    Audio(#[from] crate::Error),
    /// The parts of an utterance do not fit together, or the layout is not what was expected.
    #[error("{}: {message}", path.display())]
    Layout {
        /// The file or folder.
        path: PathBuf,
        /// What was wrong, and the fix.
        message: String,
    },
}

/// An utterance loaded from an imported corpus.
#[derive(Debug, Clone, PartialEq)]
pub struct Utterance {
    /// Its manifest entry.
    pub entry: UtteranceEntry,
    /// Its audio file (resolved).
    pub audio_path: PathBuf,
    /// Phone segments.
    pub phones: Vec<PhoneSegment>,
    /// Landmarks per video frame (`None` outside the pieces).
    pub landmarks: Vec<Option<Shape>>,
}

impl Utterance {
    /// The pieces as ranges.
    pub fn pieces(&self) -> impl Iterator<Item = Range<usize>> + '_ {
        self.entry.pieces.iter().map(|&[a, b]| a..b)
    }
}

impl Manifest {
    /// Reads `DIR/corpus.json`.
    pub fn read(dir: &Path) -> Result<Manifest, CorpusError> {
        let path = dir.join("corpus.json");
        let text = std::fs::read_to_string(&path).map_err(|source| CorpusError::Io {
            path: path.clone(),
            source,
        })?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| CorpusError::Manifest {
            path: path.clone(),
            message: format!(
                "not a corpus manifest ({e}); make one with `speechface corpus import`"
            ),
        })?;
        if m.format != "speechface-corpus" || m.version != CORPUS_VERSION {
            return Err(CorpusError::Manifest {
                path,
                message: format!(
                    "format {:?} version {} is not speechface-corpus version {CORPUS_VERSION}; re-import it",
                    m.format, m.version
                ),
            });
        }
        Ok(m)
    }

    /// Writes `DIR/corpus.json`.
    pub fn write(&self, dir: &Path) -> Result<(), CorpusError> {
        let path = dir.join("corpus.json");
        let text = serde_json::to_string_pretty(self).map_err(|e| CorpusError::Manifest {
            path: path.clone(),
            message: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(|source| CorpusError::Io { path, source })
    }

    /// Loads utterance `i` (its phones and landmarks) from the corpus in `dir`.
    pub fn load(&self, dir: &Path, i: usize) -> Result<Utterance, CorpusError> {
        let entry = self.utterances[i].clone();
        let lm_path = dir.join("landmarks").join(format!("{}.csv", entry.id));
        let track = crate::io::landmarks::read_csv(&lm_path)?;
        let audio_path = if entry.audio.is_absolute() {
            entry.audio.clone()
        } else {
            dir.join(&entry.audio)
        };
        let mut phones = Vec::with_capacity(entry.phones.len());
        for StoredPhone(start, end, name) in &entry.phones {
            let phone = Phone::parse(name).ok_or_else(|| CorpusError::Manifest {
                path: dir.join("corpus.json"),
                message: format!(
                    "utterance {}: unknown phone {name:?}; re-import the corpus",
                    entry.id
                ),
            })?;
            phones.push(PhoneSegment {
                start: *start,
                end: *end,
                phone,
            });
        }
        if track.frames.len() != entry.frames {
            return Err(CorpusError::Layout {
                path: lm_path,
                message: format!(
                    "{} frames, the manifest says {}; re-import the corpus",
                    track.frames.len(),
                    entry.frames
                ),
            });
        }
        Ok(Utterance {
            entry,
            audio_path,
            phones,
            landmarks: track.frames,
        })
    }
}
