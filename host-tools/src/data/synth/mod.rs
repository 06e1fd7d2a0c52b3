//! `corpus synth`: a synthetic GRID-like or SAVEE-like corpus, written in the real dataset's own
//! layout so that the importer reads it like the real thing.
//!
//! - Sentences follow GRID's grammar (command, colour, preposition, letter, digit, adverb), or
//!   are varied everyday English ([`text`]).
//! - Speech comes from Festival (a real synthesiser, run as a subprocess) with its exact phone
//!   timings (`utt.save.segs`); its diphone and HTS voices, with pitch level, range and speaking
//!   rate varied, make the first eight speakers. Speakers 9 to 12 of the GRID-like preset are
//!   Flite's four voices (awb, rms, slt, and kal at 8 kHz, upsampled), with their own phone
//!   timings (`-psdur`) and speaking rate varied; beyond 12 the voices repeat with other
//!   settings.
//! - Faces come from the articulatory model in [`face`], anchored on a real talking face; in
//!   pauses their lips rest as [`Rest`] says (`--rest relaxed|closed`).
//! - The `savee` preset adds six emotions to neutral: each changes the voice (pitch level and
//!   range, rate, loudness) and the face (mouth corners, width, opening, upper lip), with an
//!   intensity that varies across utterances and, slowly, within them; the loudness follows the
//!   intensity moment by moment, so part of the face is predictable from the sound and not from
//!   the phones. In both presets a per-utterance vocal effort raises loudness and jaw opening
//!   together (the Lombard effect).
//!
//! Deterministic for a seed (Festival is deterministic; all randomness here is seeded).

pub mod face;
pub mod recordings;
pub mod rng;
pub mod text;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Serialize;

use crate::data::corpus::Emotion;
use crate::io::labels::{self, PhoneSegment};
use crate::io::landmarks;
use crate::io::wav;
pub use face::Rest;
use face::{Anchor, Expression, Identity};
use rng::Rng;
pub use text::{Sentence, Text};

/// Which dataset to imitate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// GRID-like: neutral, 25 fps, GRID's layout.
    Grid,
    /// SAVEE-like: seven emotions, 60 fps, SAVEE's layout.
    Savee,
}

impl Preset {
    /// Video frame rate.
    pub fn fps(self) -> f64 {
        match self {
            Preset::Grid => 25.0,
            Preset::Savee => 60.0,
        }
    }
}

/// Synthesis settings.
#[derive(Debug, Clone)]
pub struct SynthOptions {
    /// Which dataset to imitate.
    pub preset: Preset,
    /// Number of speakers.
    pub speakers: usize,
    /// Sentences per speaker.
    pub sentences: usize,
    /// What they say.
    pub text: Text,
    /// How the faces' lips rest in pauses.
    pub rest: face::Rest,
    /// Seed.
    pub seed: u64,
    /// Festival processes at once.
    pub jobs: usize,
    /// Progress bar.
    pub progress: bool,
}

/// An error of synthesis.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// Festival is not installed or failed.
    #[error("{0}")]
    Festival(String),
    /// A file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Festival's output could not be read.
    #[error(transparent)]
    Label(#[from] labels::LabelError),
    /// Festival's audio could not be read.
    #[error(transparent)]
    Audio(#[from] crate::Error),
    /// A recording given to `corpus faces` cannot be used.
    #[error("{0}")]
    Recordings(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SynthError + '_ {
    move |source| SynthError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Standard deviation of the simulated tracker's jitter, per coordinate, in image pixels (faces
/// are about 120 px wide, as in GRID's 360 × 288 videos).
pub const TRACKER_NOISE_PX: f64 = 0.25;

/// The synthesiser a voice belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// Festival (`festival -b`, Scheme script).
    Festival,
    /// Flite (`flite -voice NAME -psdur`).
    Flite,
}

/// A speaker's voice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Voice {
    /// Synthesiser.
    pub engine: Engine,
    /// The engine's voice name.
    pub name: &'static str,
    /// Mean F0 (Hz; diphone voices).
    pub f0_mean: f64,
    /// F0 standard deviation (Hz).
    pub f0_std: f64,
    /// Duration stretch (diphone voices).
    pub stretch: f64,
}

const VOICES: [Voice; 12] = [
    Voice {
        engine: Engine::Festival,
        name: "kal_diphone",
        f0_mean: 100.0,
        f0_std: 14.0,
        stretch: 1.0,
    },
    Voice {
        engine: Engine::Festival,
        name: "ked_diphone",
        f0_mean: 95.0,
        f0_std: 12.0,
        stretch: 1.05,
    },
    Voice {
        engine: Engine::Festival,
        name: "kal_diphone",
        f0_mean: 130.0,
        f0_std: 20.0,
        stretch: 0.92,
    },
    Voice {
        engine: Engine::Festival,
        name: "ked_diphone",
        f0_mean: 125.0,
        f0_std: 18.0,
        stretch: 0.95,
    },
    Voice {
        engine: Engine::Festival,
        name: "cmu_us_slt_arctic_hts",
        f0_mean: 0.0,
        f0_std: 0.0,
        stretch: 1.0,
    },
    Voice {
        engine: Engine::Festival,
        name: "kal_diphone",
        f0_mean: 165.0,
        f0_std: 28.0,
        stretch: 1.08,
    },
    Voice {
        engine: Engine::Festival,
        name: "ked_diphone",
        f0_mean: 150.0,
        f0_std: 25.0,
        stretch: 1.12,
    },
    Voice {
        engine: Engine::Festival,
        name: "kal_diphone",
        f0_mean: 200.0,
        f0_std: 35.0,
        stretch: 0.97,
    },
    Voice {
        engine: Engine::Flite,
        name: "awb",
        f0_mean: 0.0,
        f0_std: 0.0,
        stretch: 1.0,
    },
    Voice {
        engine: Engine::Flite,
        name: "rms",
        f0_mean: 0.0,
        f0_std: 0.0,
        stretch: 1.05,
    },
    Voice {
        engine: Engine::Flite,
        name: "slt",
        f0_mean: 0.0,
        f0_std: 0.0,
        stretch: 0.95,
    },
    Voice {
        engine: Engine::Flite,
        name: "kal",
        f0_mean: 0.0,
        f0_std: 0.0,
        stretch: 1.0,
    },
];

/// Voice of speaker `i` (the HTS and Flite voices have no pitch control, so emotions skip
/// them).
pub fn voice(i: usize, preset: Preset) -> Voice {
    let pool: Vec<Voice> = VOICES
        .iter()
        .copied()
        .filter(|v| preset == Preset::Grid || v.f0_mean > 0.0)
        .collect();
    let mut v = pool[i % pool.len()];
    let round = (i / pool.len()) as f64;
    v.f0_mean *= 1.0 + 0.07 * round;
    v.stretch *= 1.0 + 0.04 * round * if i.is_multiple_of(2) { 1.0 } else { -1.0 };
    v
}

/// How an emotion changes voice and face (at full intensity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmotionStyle {
    /// Emotion.
    pub emotion: Emotion,
    /// F0 mean factor.
    pub f0: f64,
    /// F0 range factor.
    pub range: f64,
    /// Duration factor (above 1 is slower).
    pub rate: f64,
    /// Loudness factor.
    pub loudness: f64,
    /// Mouth-corner raise.
    pub corners: f64,
    /// Width offset.
    pub width: f64,
    /// Opening offset.
    pub open: f64,
    /// Opening gain.
    pub open_gain: f64,
    /// Upper-lip raise.
    pub upper_lip: f64,
}

/// The emotion table.
pub const STYLES: [EmotionStyle; 7] = [
    EmotionStyle {
        emotion: Emotion::Neutral,
        f0: 1.0,
        range: 1.0,
        rate: 1.0,
        loudness: 1.0,
        corners: 0.0,
        width: 0.0,
        open: 0.0,
        open_gain: 1.0,
        upper_lip: 0.0,
    },
    EmotionStyle {
        emotion: Emotion::Anger,
        f0: 1.15,
        range: 1.5,
        rate: 0.9,
        loudness: 1.6,
        corners: -0.4,
        width: -0.25,
        open: -0.05,
        open_gain: 1.15,
        upper_lip: 0.3,
    },
    EmotionStyle {
        emotion: Emotion::Disgust,
        f0: 0.92,
        range: 0.8,
        rate: 1.12,
        loudness: 0.9,
        corners: -0.5,
        width: -0.1,
        open: 0.0,
        open_gain: 0.85,
        upper_lip: 1.0,
    },
    EmotionStyle {
        emotion: Emotion::Fear,
        f0: 1.25,
        range: 1.3,
        rate: 0.88,
        loudness: 0.8,
        corners: -0.2,
        width: 0.45,
        open: 0.1,
        open_gain: 1.0,
        upper_lip: 0.2,
    },
    EmotionStyle {
        emotion: Emotion::Happiness,
        f0: 1.2,
        range: 1.45,
        rate: 0.95,
        loudness: 1.25,
        corners: 1.0,
        width: 0.45,
        open: 0.05,
        open_gain: 1.05,
        upper_lip: 0.0,
    },
    EmotionStyle {
        emotion: Emotion::Sadness,
        f0: 0.85,
        range: 0.6,
        rate: 1.25,
        loudness: 0.6,
        corners: -0.8,
        width: -0.15,
        open: -0.02,
        open_gain: 0.7,
        upper_lip: 0.0,
    },
    EmotionStyle {
        emotion: Emotion::Surprise,
        f0: 1.3,
        range: 1.8,
        rate: 1.0,
        loudness: 1.3,
        corners: 0.2,
        width: -0.3,
        open: 0.35,
        open_gain: 1.2,
        upper_lip: 0.5,
    },
];

/// One utterance to synthesise.
#[derive(Debug, Clone)]
struct Plan {
    speaker: String,
    name: String,
    sentence: Sentence,
    style: EmotionStyle,
    /// Emotion intensity of the utterance (0 for neutral).
    intensity: f64,
    /// Vocal effort.
    effort: f64,
    /// Slow intensity modulation: period (s) and phase.
    period: f64,
    phase: f64,
    voice: Voice,
    seed: u64,
}

impl Plan {
    /// Emotion intensity at time `t`.
    fn intensity_at(&self, t: f64) -> f64 {
        self.intensity * (0.7 + 0.3 * (std::f64::consts::TAU * t / self.period + self.phase).sin())
    }

    fn loudness_at(&self, t: f64) -> f64 {
        self.effort * (1.0 + (self.style.loudness - 1.0) * self.intensity_at(t))
    }
}

/// What was synthesised.
#[derive(Debug, Clone, Serialize)]
pub struct SynthReport {
    /// Preset.
    pub preset: Preset,
    /// Seed.
    pub seed: u64,
    /// What the speakers said.
    pub text: Text,
    /// How the faces' lips rested in pauses.
    pub rest: face::Rest,
    /// Utterances written.
    pub utterances: usize,
    /// Seconds of audio.
    pub seconds: f64,
    /// Speakers with their voices and faces.
    pub speakers: Vec<SpeakerInfo>,
    /// Emotion table used.
    pub styles: Vec<EmotionStyle>,
    /// Frames of the real track the face model is anchored on.
    pub anchor_frames: usize,
}

/// A speaker of the synthetic corpus.
#[derive(Debug, Clone, Serialize)]
pub struct SpeakerInfo {
    /// Name.
    pub name: String,
    /// Voice.
    pub voice: Voice,
    /// Face proportions: width, jaw, mouth width, lip thickness, articulation gain.
    pub face: [f64; 5],
}

fn speaker_name(preset: Preset, i: usize) -> String {
    match preset {
        Preset::Grid => format!("s{}", i + 1),
        Preset::Savee => {
            let a = (b'A' + (i / 26) as u8 % 26) as char;
            let b = (b'A' + (i % 26) as u8) as char;
            format!("S{a}{b}")
        }
    }
}

/// Checks that Flite is installed (for speakers with a Flite voice).
pub fn check_flite() -> Result<(), SynthError> {
    match Command::new("flite").arg("-lv").output() {
        Ok(o) if o.status.success() => Ok(()),
        _ => Err(SynthError::Festival(
            "cannot run `flite`, which speakers 9 to 12 of the GRID-like corpus need: \
             `apt-get install flite`, or ask for 8 speakers or fewer"
                .into(),
        )),
    }
}

/// Checks that Festival and its voices are installed.
pub fn check_festival() -> Result<(), SynthError> {
    let hint = "install Festival and its voices: `apt-get install festival festvox-kallpc16k festvox-kdlpc16k festvox-us-slt-hts`";
    match Command::new("festival").arg("--version").output() {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => Err(SynthError::Festival(format!(
            "`festival --version` failed ({}); {hint}",
            String::from_utf8_lossy(&o.stderr).trim()
        ))),
        Err(e) => Err(SynthError::Festival(format!(
            "cannot run `festival` ({e}); {hint}"
        ))),
    }
}

/// Synthesises a corpus into `out`.
pub fn synth(out: &Path, opts: &SynthOptions) -> Result<SynthReport, SynthError> {
    check_festival()?;
    if (0..opts.speakers).any(|s| voice(s, opts.preset).engine == Engine::Flite) {
        check_flite()?;
    }
    let root = Rng::new(opts.seed);
    let anchor = Anchor::carphone();
    let mut plans = Vec::new();
    let mut speakers = Vec::new();
    let mut ids: Vec<Identity> = Vec::new();
    for s in 0..opts.speakers {
        let mut rng = root.fork(1000 + s as u64);
        let name = speaker_name(opts.preset, s);
        let v = voice(s, opts.preset);
        let id = Identity::random(&mut rng);
        speakers.push(SpeakerInfo {
            name: name.clone(),
            voice: v,
            face: [
                id.face_width,
                id.jaw_length,
                id.mouth_width,
                id.lip_thickness,
                id.articulation,
            ],
        });
        ids.push(id);
        let mut used = std::collections::BTreeSet::new();
        let mut per_emotion = [0usize; 7];
        for u in 0..opts.sentences {
            let sentence = loop {
                let s = Sentence::random(opts.text, &mut rng, u);
                if used.len() >= 64_000 || used.insert(s.id.clone()) {
                    break s;
                }
            };
            let style = match opts.preset {
                Preset::Grid => STYLES[0],
                Preset::Savee => STYLES[u % 7],
            };
            let e = u % 7;
            per_emotion[e] += 1;
            let name = match opts.preset {
                Preset::Grid => sentence.id.clone(),
                Preset::Savee => format!("{}{:02}", style.emotion.savee_code(), per_emotion[e]),
            };
            let intensity = if style.emotion == Emotion::Neutral {
                0.0
            } else {
                rng.uniform(0.4, 1.0)
            };
            plans.push(Plan {
                speaker: speakers[s].name.clone(),
                name,
                sentence,
                style,
                intensity,
                effort: rng.uniform(0.8, 1.25),
                period: rng.uniform(1.0, 2.5),
                phase: rng.uniform(0.0, std::f64::consts::TAU),
                voice: v,
                seed: rng.next_u64(),
            });
        }
    }

    let tmp = out.join(".festival");
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    let bar = crate::io::progress::bar(plans.len() as u64, "synthesising", opts.progress);
    // Festival runs per speaker, `jobs` at a time.
    let by_speaker: Vec<Vec<&Plan>> = speakers
        .iter()
        .map(|s| plans.iter().filter(|p| p.speaker == s.name).collect())
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    // Seconds of audio each batch wrote, or its error.
    let results: std::sync::Mutex<Vec<Result<f64, SynthError>>> = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(batch) = by_speaker.get(i) else {
                        break;
                    };
                    let run = match batch.first().map(|p| p.voice.engine) {
                        Some(Engine::Flite) => run_flite,
                        _ => run_festival,
                    };
                    let r = run(&tmp, batch).and_then(|()| {
                        let mut seconds = 0.0;
                        for p in batch {
                            seconds += finish_utterance(
                                out,
                                &tmp,
                                p,
                                &anchor,
                                &ids[i],
                                opts.preset,
                                opts.rest,
                            )?;
                            bar.inc(1);
                        }
                        Ok(seconds)
                    });
                    if let Ok(mut v) = results.lock() {
                        v.push(r);
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut seconds = 0.0;
    for r in results.into_inner().unwrap_or_default() {
        seconds += r?;
    }
    let _ = std::fs::remove_dir_all(&tmp);
    let report = SynthReport {
        preset: opts.preset,
        seed: opts.seed,
        text: opts.text,
        rest: opts.rest,
        utterances: plans.len(),
        seconds,
        speakers,
        styles: match opts.preset {
            Preset::Grid => vec![STYLES[0]],
            Preset::Savee => STYLES.to_vec(),
        },
        anchor_frames: anchor.frames,
    };
    let path = out.join("synth.json");
    let text = serde_json::to_string_pretty(&report).unwrap_or_default();
    std::fs::write(&path, text).map_err(io(&path))?;
    Ok(report)
}

fn audio_path(out: &Path, p: &Plan, preset: Preset) -> PathBuf {
    match preset {
        Preset::Grid => out
            .join("audio")
            .join(&p.speaker)
            .join(format!("{}.wav", p.name)),
        Preset::Savee => out
            .join("AudioData")
            .join(&p.speaker)
            .join(format!("{}.wav", p.name)),
    }
}

fn tmp_stem(tmp: &Path, p: &Plan) -> PathBuf {
    tmp.join(format!("{}_{}", p.speaker, p.name))
}

/// Runs one Festival process for a batch of utterances of one speaker.
fn run_festival(tmp: &Path, batch: &[&Plan]) -> Result<(), SynthError> {
    let Some(first) = batch.first() else {
        return Ok(());
    };
    let mut script = format!("(voice_{})\n", first.voice.name);
    for p in batch {
        let stem = tmp_stem(tmp, p);
        let stem = stem.to_string_lossy();
        let v = p.voice;
        if v.f0_mean > 0.0 {
            let i = p.intensity;
            let f0 = v.f0_mean * (1.0 + (p.style.f0 - 1.0) * i);
            let std = v.f0_std * (1.0 + (p.style.range - 1.0) * i);
            let stretch = v.stretch * (1.0 + (p.style.rate - 1.0) * i);
            let _ = writeln!(script, "(Parameter.set 'Duration_Stretch {stretch:.4})");
            let _ = writeln!(
                script,
                "(set! int_lr_params '((target_f0_mean {f0:.2}) (target_f0_std {std:.2}) (model_f0_mean 170) (model_f0_std 34)))"
            );
        }
        let _ = writeln!(script, "(set! utt (SynthText \"{}\"))", p.sentence.text);
        let _ = writeln!(script, "(utt.wave.resample utt 16000)");
        let _ = writeln!(script, "(utt.save.wave utt \"{stem}.wav\" 'riff)");
        let _ = writeln!(script, "(utt.save.segs utt \"{stem}.segs\")");
        let _ = writeln!(script, "(utt.save.words utt \"{stem}.words\")");
    }
    let path = tmp.join(format!("{}.scm", first.speaker));
    std::fs::write(&path, script).map_err(io(&path))?;
    let o = Command::new("festival")
        .arg("-b")
        .arg(&path)
        .output()
        .map_err(|e| SynthError::Festival(format!("cannot run festival: {e}")))?;
    let missing = batch
        .iter()
        .find(|p| !tmp_stem(tmp, p).with_extension("segs").is_file());
    if !o.status.success() || missing.is_some() {
        return Err(SynthError::Festival(format!(
            "festival failed on {} (voice {}): {}; is the voice installed (festvox-kallpc16k, festvox-kdlpc16k, festvox-us-slt-hts)?",
            path.display(),
            first.voice.name,
            String::from_utf8_lossy(&o.stderr).trim()
        )));
    }
    Ok(())
}

/// Runs Flite once per utterance of a batch, writing each one's audio and its phone end times
/// (`-psdur`) as a Festival segment file, so the rest of the pipeline reads both engines alike.
/// Flite gives no word times: its utterances have no `.words` file.
fn run_flite(tmp: &Path, batch: &[&Plan]) -> Result<(), SynthError> {
    for p in batch {
        let stem = tmp_stem(tmp, p);
        let v = p.voice;
        let stretch = v.stretch * (1.0 + (p.style.rate - 1.0) * p.intensity);
        let wav_path = stem.with_extension("wav");
        let o = Command::new("flite")
            .args(["-voice", v.name, "--setf"])
            .arg(format!("duration_stretch={stretch:.4}"))
            .arg("-t")
            .arg(&p.sentence.text)
            .arg("-o")
            .arg(&wav_path)
            .arg("-psdur")
            .output()
            .map_err(|e| SynthError::Festival(format!("cannot run flite: {e}")))?;
        let stdout = String::from_utf8_lossy(&o.stdout);
        let segs = flite_segments(&stdout);
        if !o.status.success() || segs.is_empty() || !wav_path.is_file() {
            return Err(SynthError::Festival(format!(
                "flite failed on \"{}\" (voice {}): {}{}",
                p.sentence.text,
                v.name,
                String::from_utf8_lossy(&o.stderr).trim(),
                stdout.trim()
            )));
        }
        // Flite's kal voice stops its audio inside the final pause: pad it with the silence
        // the segments say is there.
        let audio = wav::read(&wav_path)?;
        let last = segs.last().map_or(0.0, |s| s.1);
        if let wav::Pcm::I16(pcm) = &audio.pcm
            && audio.seconds() < last
        {
            let mut pcm = pcm.clone();
            pcm.resize((last * f64::from(audio.sample_rate)).ceil() as usize, 0);
            wav::write_i16(&wav_path, audio.sample_rate, &pcm)?;
        }
        let mut text = String::from("#\n");
        for (phone, end) in segs {
            let _ = writeln!(text, "{end:.3} 100 {phone}");
        }
        let path = stem.with_extension("segs");
        std::fs::write(&path, text).map_err(io(&path))?;
    }
    Ok(())
}

/// Flite's `-psdur` line: `pau:0.220 b:0.309 …` (phone and end time, s).
fn flite_segments(stdout: &str) -> Vec<(&str, f64)> {
    stdout
        .split_whitespace()
        .filter_map(|item| {
            let (phone, end) = item.rsplit_once(':')?;
            Some((phone, end.parse().ok()?))
        })
        .collect()
}

/// Doubles the sample rate (8 → 16 kHz) by windowed-sinc interpolation: even outputs are the
/// input samples, odd ones the half-band interpolation of 32 neighbours (Blackman window).
fn upsample2(x: &[f64]) -> Vec<f64> {
    const HALF: usize = 16;
    let taps: Vec<f64> = (0..2 * HALF)
        .map(|k| {
            // Offset of input sample n - HALF + 1 + k from the midpoint n + 1/2.
            let d = k as f64 - (HALF as f64 - 0.5);
            let sinc = (std::f64::consts::PI * d).sin() / (std::f64::consts::PI * d);
            let w = (k as f64 + 0.5) / (2 * HALF) as f64;
            let tau = std::f64::consts::TAU;
            let blackman = 0.42 - 0.5 * (tau * w).cos() + 0.08 * (2.0 * tau * w).cos();
            sinc * blackman
        })
        .collect();
    let norm: f64 = taps.iter().sum();
    let at = |i: isize| {
        x.get(usize::try_from(i).unwrap_or(usize::MAX))
            .copied()
            .unwrap_or(0.0)
    };
    let mut y = Vec::with_capacity(2 * x.len());
    for (n, &v) in x.iter().enumerate() {
        y.push(v);
        let mid: f64 = taps
            .iter()
            .enumerate()
            .map(|(k, t)| t * at(n as isize - HALF as isize + 1 + k as isize))
            .sum();
        y.push(mid / norm);
    }
    y
}

/// Reads Festival's `utt.save.words` output: (end time, word) after the `#` line.
fn read_word_ends(path: &Path) -> Result<Vec<(f64, String)>, SynthError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let body = text.split_once("\n#\n").map_or(text.as_str(), |(_, b)| b);
    Ok(body
        .lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            let end = f.next()?.parse().ok()?;
            Some((end, f.nth(1).unwrap_or_default().to_lowercase()))
        })
        .collect())
}

/// Whose face [`face_track`] draws: the real track it is anchored on, the speaker's identity,
/// and how the lips rest in pauses.
#[derive(Debug, Clone, Copy)]
pub struct Speaker<'a> {
    /// The anchor.
    pub anchor: &'a Anchor,
    /// The speaker's face.
    pub id: &'a Identity,
    /// Lips in pauses.
    pub rest: face::Rest,
}

/// The articulatory model's face for `frames` video frames at `fps` driven by `phones`, with the
/// expression at each time from `expression`, a slow head pose and the simulated tracker's
/// jitter (seeded by `seed`), in image pixels; `who` says whose face and how its lips rest in
/// pauses.
pub fn face_track(
    phones: &[PhoneSegment],
    frames: usize,
    fps: f64,
    who: &Speaker<'_>,
    seed: u64,
    expression: impl Fn(f64) -> Expression,
) -> Vec<Option<landmarks::Shape>> {
    let (anchor, id, rest) = (who.anchor, who.id, who.rest);
    let mut rng = Rng::new(seed);
    let pose_phase: [f64; 4] = std::array::from_fn(|_| rng.uniform(0.0, std::f64::consts::TAU));
    let tilt = rng.uniform(-0.05, 0.05);
    (0..frames)
        .map(|f| {
            let t = (f as f64 + 0.5) / fps;
            let (open, width) = face::articulate_with(phones, t, rest);
            let v = face::face(anchor, id, open, width, &expression(t));
            let tau = std::f64::consts::TAU;
            let pose = [
                tilt + 0.015 * (tau * t / 1.7 + pose_phase[0]).sin(),
                1.0 + 0.01 * (tau * t / 2.3 + pose_phase[1]).sin(),
                2.0 * (tau * t / 3.1 + pose_phase[2]).sin(),
                1.5 * (tau * t / 2.7 + pose_phase[3]).sin(),
            ];
            Some(face::to_pixels(&v, id, pose, TRACKER_NOISE_PX, &mut rng))
        })
        .collect()
}

/// Turns one utterance's Festival output into the layout's files: audio with its loudness
/// contour, phones, words, landmarks. Returns the audio's length in seconds.
fn finish_utterance(
    out: &Path,
    tmp: &Path,
    p: &Plan,
    anchor: &Anchor,
    id: &Identity,
    preset: Preset,
    rest: face::Rest,
) -> Result<f64, SynthError> {
    let stem = tmp_stem(tmp, p);
    let mut audio = wav::read(&stem.with_extension("wav"))?;
    let phones: Vec<PhoneSegment> = labels::read_festival_segs(&stem.with_extension("segs"))?;
    let mut x = audio.to_f64();
    if audio.sample_rate == 8_000 {
        // Flite's kal voice: every speaker of a corpus is at 16 kHz.
        x = upsample2(&x);
        audio.sample_rate = 16_000;
        audio.pcm = wav::Pcm::F32(x.iter().map(|&v| v as f32).collect());
    }
    let rate = f64::from(audio.sample_rate);
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64)
        .sqrt()
        .max(1e-9);
    let pcm: Vec<i16> = x
        .iter()
        .enumerate()
        .map(|(n, v)| {
            let g = 0.05 / rms * p.loudness_at(n as f64 / rate);
            (v * g * 32768.0).clamp(-32767.0, 32767.0) as i16
        })
        .collect();
    // The layouts differ only in where the phone labels go.
    let phone_dir = if preset == Preset::Grid {
        "phones"
    } else {
        "Annotation"
    };
    let wav_path = audio_path(out, p, preset);
    let phone_path = out
        .join(phone_dir)
        .join(&p.speaker)
        .join(format!("{}.segs", p.name));
    let lm_path = out
        .join("landmarks")
        .join(&p.speaker)
        .join(format!("{}.csv", p.name));
    for path in [&wav_path, &phone_path, &lm_path] {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
    }
    wav::write_i16(&wav_path, audio.sample_rate, &pcm)?;
    std::fs::copy(stem.with_extension("segs"), &phone_path).map_err(io(&phone_path))?;
    let words = stem.with_extension("words");
    if preset == Preset::Grid && words.is_file() {
        // GRID's word alignment, in 25 kHz samples, silences at the ends.
        let ends = read_word_ends(&words)?;
        let speech_start = phones
            .first()
            .map_or(0.0, |s| if s.phone.is_silence() { s.end } else { s.start });
        let total = audio.seconds();
        let mut text = format!("0 {} sil\n", (speech_start * 25_000.0).round());
        let mut start = speech_start;
        // The sentence's own words where Festival kept them one for one (always for GRID's
        // grammar), else the words as Festival split them ("7" → "seven").
        let festival_words: Vec<&str> = ends.iter().map(|(_, w)| w.as_str()).collect();
        let words: Vec<&str> = if ends.len() == p.sentence.words.len() {
            p.sentence.words.iter().map(String::as_str).collect()
        } else {
            festival_words
        };
        for (w, (end, _)) in words.iter().zip(&ends) {
            let _ = writeln!(
                text,
                "{} {} {w}",
                (start * 25_000.0).round(),
                (end * 25_000.0).round()
            );
            start = *end;
        }
        let _ = writeln!(
            text,
            "{} {} sil",
            (start * 25_000.0).round(),
            (total * 25_000.0).round()
        );
        let path = out
            .join("alignments")
            .join(&p.speaker)
            .join(format!("{}.align", p.name));
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
        std::fs::write(&path, text).map_err(io(&path))?;
    }
    // The face, frame by frame.
    let fps = preset.fps();
    let frames = (audio.seconds() * fps).ceil() as usize;
    let who = Speaker { anchor, id, rest };
    let track = face_track(&phones, frames, fps, &who, p.seed, |t| {
        let i = p.intensity_at(t);
        let s = &p.style;
        Expression {
            corners: s.corners * i,
            width: s.width * i,
            open: s.open * i,
            open_gain: p.effort.powf(0.8) * (1.0 + (s.open_gain - 1.0) * i),
            upper_lip: s.upper_lip * i,
        }
    });
    landmarks::write_csv(&lm_path, &track).map_err(io(&lm_path))?;
    Ok(audio.seconds())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flite_segment_lines_give_phones_and_end_times() {
        let segs = flite_segments("pau:0.220 b:0.309 ih:0.373 n:0.429 pau:0.716 \n");
        assert_eq!(
            segs,
            [
                ("pau", 0.22),
                ("b", 0.309),
                ("ih", 0.373),
                ("n", 0.429),
                ("pau", 0.716)
            ]
        );
        assert!(flite_segments("no segments here").is_empty());
    }

    #[test]
    fn upsampling_keeps_the_samples_and_interpolates_a_tone() {
        let tone = |rate: f64, n: usize| {
            (0..n)
                .map(|i| (std::f64::consts::TAU * 440.0 * i as f64 / rate).sin())
                .collect::<Vec<f64>>()
        };
        let x = tone(8_000.0, 800);
        let y = upsample2(&x);
        assert_eq!(y.len(), 1600);
        assert!(y.iter().step_by(2).zip(&x).all(|(a, b)| a == b));
        let truth = tone(16_000.0, 1600);
        // Away from the edges the odd samples are the 16 kHz tone to within -60 dB.
        let err = y[64..1536]
            .iter()
            .zip(&truth[64..1536])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-3, "{err}");
    }

    #[test]
    fn speakers_nine_to_twelve_speak_with_flite() {
        let engines: Vec<Engine> = (0..12).map(|i| voice(i, Preset::Grid).engine).collect();
        assert!(engines[..8].iter().all(|&e| e == Engine::Festival));
        assert!(engines[8..].iter().all(|&e| e == Engine::Flite));
        assert!((0..20).all(|i| voice(i, Preset::Savee).engine == Engine::Festival));
    }
}
