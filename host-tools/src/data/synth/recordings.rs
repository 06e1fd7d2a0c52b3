//! `corpus faces`: real recordings with aligned phones become training utterances whose faces
//! come from the articulatory model, so a model can learn what real voices sound like while its
//! targets stay the synthetic corpus's faces.
//!
//! Each input folder holds `NAME.wav` (mono, 16 kHz, as the synthetic corpus) with a phone
//! alignment beside it (`NAME.phones.tsv`, `.tsv`, `.TextGrid`, `.lab`; as `eval-speech` finds
//! them), and optionally `speakers.tsv` (`NAME<TAB>SPEAKER` per line) naming who speaks each clip;
//! without it a folder is one speaker. Every speaker gets a face ([`Identity::random`]) and the
//! next free GRID speaker folder (`sN`) of the output, which may already hold a synthetic corpus:
//! import the result with `corpus import --format grid`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::face::{Anchor, Expression, Identity};
use super::rng::Rng;
use super::{SynthError, face_track, io};
use crate::io::labels::{self, clips_in};
use crate::io::{landmarks, wav};

/// The sample rate recordings must have (the synthetic corpus's).
pub const RATE: u32 = 16_000;

/// Video frame rate of the faces (GRID's).
pub const FPS: f64 = 25.0;

/// What was written.
#[derive(Debug, Clone, Serialize)]
pub struct RecordingsReport {
    /// Utterances written.
    pub utterances: usize,
    /// Seconds of audio.
    pub seconds: f64,
    /// Speaker folder → the speaker's name in the input, and its clips' folder.
    pub speakers: BTreeMap<String, (String, PathBuf)>,
}

/// Writes each clip of `dirs` into `out` in GRID's layout, with articulatory faces.
pub fn faces_for_recordings(
    dirs: &[PathBuf],
    out: &Path,
    seed: u64,
    rest: super::face::Rest,
) -> Result<RecordingsReport, SynthError> {
    let anchor = Anchor::carphone();
    let mut next = first_free_speaker(out);
    let root = Rng::new(seed);
    let mut report = RecordingsReport {
        utterances: 0,
        seconds: 0.0,
        speakers: BTreeMap::new(),
    };
    let neutral = Expression {
        open_gain: 1.0,
        ..Expression::default()
    };
    for dir in dirs {
        let clips = clips_in(dir)?;
        let names = speaker_names(dir)?;
        // Speaker name in the input → (folder, face).
        let mut folders: BTreeMap<String, (String, Identity)> = BTreeMap::new();
        for clip in &clips {
            let who = names
                .get(&clip.name)
                .cloned()
                .unwrap_or_else(|| dir.display().to_string());
            let (folder, id) = folders
                .entry(who.clone())
                .or_insert_with(|| {
                    let folder = format!("s{next}");
                    next += 1;
                    let id = Identity::random(&mut root.fork(5000 + next as u64));
                    report
                        .speakers
                        .insert(folder.clone(), (who.clone(), dir.clone()));
                    (folder, id)
                })
                .clone();
            let audio = wav::read(&clip.wav)?;
            if audio.sample_rate != RATE {
                return Err(SynthError::Recordings(format!(
                    "{}: {} Hz, but the corpus is at {RATE} Hz: `sox {} -r {RATE} OUT.wav`",
                    clip.wav.display(),
                    audio.sample_rate,
                    clip.wav.display()
                )));
            }
            let phones = labels::read_any(&clip.phones)?;
            let files = |sub: &str, ext: &str| {
                out.join(sub)
                    .join(&folder)
                    .join(format!("{}.{ext}", clip.name))
            };
            let (wav_path, phone_path, lm_path) = (
                files("audio", "wav"),
                files("phones", "tsv"),
                files("landmarks", "csv"),
            );
            for path in [&wav_path, &phone_path, &lm_path] {
                if let Some(d) = path.parent() {
                    std::fs::create_dir_all(d).map_err(io(d))?;
                }
            }
            std::fs::copy(&clip.wav, &wav_path).map_err(io(&wav_path))?;
            let mut tsv = String::new();
            for s in &phones {
                let _ = writeln!(tsv, "{:.6}\t{:.6}\t{}", s.start, s.end, s.phone.name());
            }
            std::fs::write(&phone_path, tsv).map_err(io(&phone_path))?;
            let frames = (audio.seconds() * FPS).ceil() as usize;
            let track = face_track(
                &phones,
                frames,
                FPS,
                &super::Speaker {
                    anchor: &anchor,
                    id: &id,
                    rest,
                },
                root.fork(report.utterances as u64).next_u64(),
                |_| neutral,
            );
            landmarks::write_csv(&lm_path, &track).map_err(io(&lm_path))?;
            report.utterances += 1;
            report.seconds += audio.seconds();
        }
    }
    let path = out.join("recordings.json");
    let text = serde_json::to_string_pretty(&report).unwrap_or_default();
    std::fs::write(&path, text).map_err(io(&path))?;
    Ok(report)
}

/// The first `sN` above every speaker folder already in `out/audio`.
fn first_free_speaker(out: &Path) -> usize {
    std::fs::read_dir(out.join("audio"))
        .map(|entries| {
            entries
                .filter_map(|e| {
                    e.ok()?
                        .file_name()
                        .to_str()?
                        .strip_prefix('s')?
                        .parse::<usize>()
                        .ok()
                })
                .max()
                .map_or(1, |n| n + 1)
        })
        .unwrap_or(1)
}

/// `DIR/speakers.tsv`: clip name → speaker (empty when there is none).
fn speaker_names(dir: &Path) -> Result<BTreeMap<String, String>, SynthError> {
    let path = dir.join("speakers.tsv");
    if !path.is_file() {
        return Ok(BTreeMap::new());
    }
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    let mut map = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((name, who)) = line.split_once('\t') else {
            return Err(SynthError::Recordings(format!(
                "{}:{}: expected `NAME<TAB>SPEAKER`",
                path.display(),
                i + 1
            )));
        };
        map.insert(name.trim().to_owned(), who.trim().to_owned());
    }
    Ok(map)
}
