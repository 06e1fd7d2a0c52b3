//! `speechface`: the command-line front-end of the host tools.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use speechface::mfsc::MfscConfig;
use speechface_host::{features, wav};

/// speechface: speech-driven lower-face animation for microcontrollers — desktop tools.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train a text, speech or multimodal network on prepared data (feature `train`).
    #[cfg(feature = "train")]
    Train {
        /// Prepared data (from `corpus prepare`).
        prepared: PathBuf,
        /// Which inputs the network uses.
        #[arg(long, value_enum)]
        arch: speechface_host::train::model::Arch,
        /// Layer sizes: paper or tiny.
        #[arg(long, default_value = "tiny")]
        preset: String,
        /// Most epochs.
        #[arg(long, default_value_t = 50)]
        epochs: usize,
        /// Early stopping: epochs without a better validation loss.
        #[arg(long, default_value_t = 5)]
        patience: usize,
        /// Mini-batch size.
        #[arg(long, default_value_t = 128)]
        batch: usize,
        /// Adam learning rate.
        #[arg(long, default_value_t = 1e-3)]
        lr: f64,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Training frames per epoch (default: all).
        #[arg(long)]
        samples_per_epoch: Option<usize>,
        /// Validation frames (default: all).
        #[arg(long)]
        val_samples: Option<usize>,
        /// Where to train: flex (CPU), wgpu or cuda (GPU builds).
        #[arg(long, value_enum, default_value = "flex")]
        device: speechface_host::train::training::DeviceChoice,
        /// Weight of the inner-lip gap's squared error added to the loss (0: plain MSE on the
        /// PCA parameters, as the paper).
        #[arg(long, default_value_t = 0.0)]
        gap_weight: f64,
        /// Gap errors that leave the lips more open than the face's count 1 + this times in
        /// the gap term (0: symmetric; needs --gap-weight): under doubt, closed rather than
        /// half open.
        #[arg(long, default_value_t = 0.0)]
        open_penalty: f64,
        /// Spectral augmentation: stretch the mel axis of each training window by a factor
        /// drawn from 1 ± this (0.1: ±10 %; vocal-tract-length perturbation).
        #[arg(long, default_value_t = 0.0)]
        freq_warp: f64,
        /// Spectral augmentation: this many masks of up to 8 mel bands per training window.
        #[arg(long, default_value_t = 0)]
        freq_masks: usize,
        /// Spectral augmentation: this many masks of up to 4 audio frames per training window.
        #[arg(long, default_value_t = 0)]
        time_masks: usize,
        /// int8-aware training: uniform noise of this many int8 steps at the input and at every
        /// hidden layer, so that `convert`'s int8 file stays within parity's bounds (0.5: the
        /// rounding error itself; 0: none).
        #[arg(long, default_value_t = 0.0)]
        quant_noise: f64,
        /// Continue the run in OUT.
        #[arg(long)]
        resume: bool,
        /// Run folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Evaluate trained runs on the prepared data's test speakers: REPORT.json and REPORT.md.
    #[cfg(feature = "train")]
    Eval {
        /// Prepared data.
        prepared: PathBuf,
        /// Run folders (from `train`).
        #[arg(long = "run", required = true)]
        runs: Vec<PathBuf>,
        /// Report path without extension.
        #[arg(long)]
        out: PathBuf,
    },
    /// Reproduce the paper's study on the synthetic corpora: synthesise, import, prepare, train
    /// the three networks on each, evaluate, and write Table I.
    #[cfg(feature = "train")]
    Study {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Layer sizes: paper or tiny.
        #[arg(long, default_value = "paper")]
        preset: String,
        /// Most epochs per network.
        #[arg(long, default_value_t = 30)]
        epochs: usize,
        /// Training frames per epoch (default: all).
        #[arg(long)]
        samples_per_epoch: Option<usize>,
        /// A small corpus and few epochs: minutes, for checking the pipeline.
        #[arg(long)]
        quick: bool,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Corpora: import real datasets (GRID, SAVEE, a plain folder).
    Corpus {
        #[command(subcommand)]
        command: CorpusCommand,
    },
    /// Convert trained weights (a `speechface train` run folder) into a runtime model file.
    Convert {
        /// A run folder (run.json + best.bpk; needs feature `train`).
        input: PathBuf,
        /// The pipeline the model was trained with (pipeline.json, or its prepared folder).
        #[arg(long)]
        pipeline: PathBuf,
        /// Output model file (.sfm).
        #[arg(long)]
        out: PathBuf,
        /// Storage precision.
        #[arg(long, value_enum, default_value = "int8")]
        quant: speechface_host::convert::Quant,
        /// Prepared data for the int8 activation scales (default: the pipeline's folder).
        #[arg(long)]
        calibrate: Option<PathBuf>,
        /// At most this many calibration frames (spread over the training split).
        #[arg(long, default_value_t = speechface_host::convert::DEFAULT_CALIBRATION_FRAMES)]
        calibration_frames: usize,
        /// Name written into the model (default: the output file's stem).
        #[arg(long)]
        name: Option<String>,
        /// Store the training speech's long-term spectrum in the model (format version 3), so
        /// that the animator moves a microphone's or a line's colour towards it as it streams
        /// (audio models; read from the prepared data, as calibration is).
        #[arg(long)]
        colour: bool,
        /// Also write the report as JSON here.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Check that the runtime (f32 and int8) computes what the float reference computed;
    /// exits non-zero when a bound is exceeded.
    #[cfg(any(feature = "train", feature = "onnx"))]
    Parity {
        /// The model file (.sfm).
        model: PathBuf,
        /// The float reference: the run folder (feature `train`) or ONNX file (feature `onnx`)
        /// it was converted from.
        #[arg(long)]
        reference: PathBuf,
        /// Prepared data (its test split, or all of it when it has none), or WAV files (phones
        /// from STEM.lab / STEM.TextGrid / STEM.tsv beside each; no truth, so no MSE).
        #[arg(long, num_args = 1.., required = true)]
        data: Vec<PathBuf>,
        /// Also write the report as JSON here.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Animate a WAV file with a model: landmarks (CSV, JSON), an animation (GIF; MP4 with the
    /// audio where ffmpeg is installed) and a plot of the PCA parameters, through the same
    /// runtime code the device runs.
    Animate {
        /// The model file (.sfm), e.g. models/tiny-multimodal.sfm.
        model: PathBuf,
        /// Mono WAV at the model's sample rate.
        input: PathBuf,
        /// Phone alignment: .TextGrid (MFA), .lab (HTK/HTS), .tsv (`start end PHONE`, seconds)
        /// or .segs (Festival). Needed by models that read phones.
        #[arg(long)]
        phones: Option<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// The runtime's float path (an int8 model's weights dequantised) instead of int8.
        #[arg(long)]
        f32: bool,
        /// The MFSC front-end: f32 (cores with an FPU, hosts) or fixed (the integer one of cores
        /// without an FPU: what a Cortex-M0+ or M3 computes).
        #[arg(long, value_enum, default_value = "f32")]
        front_end: speechface_host::runtime::FrontEnd,
        /// Also write visemes.csv (15 OVR visemes per frame) from the phones or the landmarks.
        #[arg(long, value_enum)]
        visemes: Option<speechface_host::visemes::Source>,
        /// Frame of the landmarks in the outputs, WIDTHxHEIGHT px (the model's is 150x150).
        #[arg(long, default_value = "150x150", value_parser = parse_frame)]
        frame: (f32, f32),
        /// Samples per push into the animator (default: 10 ms).
        #[arg(long)]
        chunk: Option<usize>,
        /// Width of the animation in px.
        #[arg(long, default_value_t = 320)]
        video_width: u32,
        /// No GIF or MP4.
        #[arg(long)]
        no_video: bool,
        /// The ffmpeg to use for the MP4 (default: ffmpeg on PATH, if any).
        #[arg(long)]
        ffmpeg: Option<PathBuf>,
    },
    /// Animate speech as it comes and send each frame's ARKit blendshapes to an avatar app over
    /// the VMC protocol (OSC over UDP: /VMC/Ext/Blend/Val, /VMC/Ext/Blend/Apply)
    Live {
        /// The model file (.sfm), e.g. models/tiny-audio-live.sfm (57.5 ms lookahead).
        model: PathBuf,
        /// A mono WAV at the model's sample rate, played in real time; or `-` for raw signed
        /// 16-bit little-endian mono PCM on standard input (e.g. from `arecord -f S16_LE -r
        /// 16000 -c 1 -t raw`).
        input: PathBuf,
        /// Where the VMC receiver listens, HOST:PORT.
        #[arg(long, default_value = "127.0.0.1:39539")]
        to: String,
        /// Read the WAV as fast as possible instead of at its own pace.
        #[arg(long)]
        fast: bool,
        /// Phone alignment, for models that read phones (with a WAV only).
        #[arg(long)]
        phones: Option<PathBuf>,
        /// Samples per push into the animator (default: 10 ms).
        #[arg(long)]
        chunk: Option<usize>,
    },
    /// Make an Ed25519 key pair for signing models: NAME.secret (keep it) and NAME.public (for
    /// the devices)
    Keygen {
        /// NAME: writes NAME.secret and NAME.public (never over existing files).
        #[arg(long)]
        out: PathBuf,
    },
    /// Sign a model file with a secret key: devices that require it load it with
    /// `Model::from_bytes_signed`; it still loads everywhere else
    Sign {
        /// The model file (.sfm), signed or not (an earlier signature is replaced).
        model: PathBuf,
        /// The secret key (`keygen`'s NAME.secret).
        #[arg(long)]
        key: PathBuf,
        /// The signed model file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Check a model's signature against a public key, as a device that requires it does; exits
    /// non-zero when it is missing or does not match
    Verify {
        /// The model file (.sfm).
        model: PathBuf,
        /// The public key (`keygen`'s NAME.public).
        #[arg(long)]
        public_key: PathBuf,
    },
    /// Write a model card (NAME.md) from a model file and the reports that made it.
    Card {
        /// The model file (.sfm).
        model: PathBuf,
        /// The training run folder (run.json, pipeline.json).
        #[arg(long)]
        run: PathBuf,
        /// The evaluation report (report.json from `eval` or `study`).
        #[arg(long)]
        eval: PathBuf,
        /// The parity report (`parity --report`).
        #[arg(long)]
        parity: PathBuf,
        /// The conversion report (`convert --report`), for the calibration it used.
        #[arg(long)]
        convert: Option<PathBuf>,
        /// The command that regenerates the model, quoted in the card.
        #[arg(long)]
        command: String,
        /// Output Markdown file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Measure a model on real speech: each NAME.wav in the folders with its phone alignment
    /// (NAME.phones.tsv, .tsv, .TextGrid, .lab): p/b/m and pause closure, viseme class
    /// agreement, AUC, best lag, per clip and pooled with 95% bootstrap intervals.
    EvalSpeech {
        /// The model file (.sfm).
        model: PathBuf,
        /// Folders of clips.
        #[arg(long = "clips", required = true)]
        clips: Vec<PathBuf>,
        /// Output folder: report.json, report.md, openness.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// Quality against lookahead: models trained with different lookaheads (`corpus prepare
    /// --lookahead-ms`), each measured on real clips as `eval-speech` does and, if given, by its
    /// run's synthetic test MSE: curve.md, curve.json, curve.png.
    LookaheadCurve {
        /// Model files (.sfm), one per lookahead.
        #[arg(required = true)]
        models: Vec<PathBuf>,
        /// Folders of clips.
        #[arg(long = "clips", required = true)]
        clips: Vec<PathBuf>,
        /// `speechface eval` reports (REPORT.json) of the models' runs, one per model in the
        /// same order.
        #[arg(long = "synthetic")]
        synthetic: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// The main job on a bundled real clip: CMU ARCTIC a0009 and its real phone labels through
    /// the shipped multimodal model, as `animate` runs it.
    Demo {
        /// Where to write the outputs.
        #[arg(long, default_value = "speechface-demo")]
        out: PathBuf,
    },
    /// Compute MFSC features (log mel filterbank energies) of a WAV file, one CSV row per audio
    /// frame, with the runtime's own front-end.
    Features {
        /// Mono WAV file (8000 … 48000 Hz; nothing is resampled).
        input: PathBuf,
        /// Video frame rate (GRID 25, SAVEE 60).
        #[arg(long, default_value_t = 25.0)]
        fps: f32,
        /// Audio frames per video frame (GRID 4, SAVEE 2).
        #[arg(long, default_value_t = 4)]
        ratio: u32,
        /// Number of mel bands.
        #[arg(long, default_value_t = 40)]
        bands: u16,
        /// Analysis window in milliseconds.
        #[arg(long, default_value_t = 25.0)]
        window_ms: f32,
        /// Lower filterbank edge in Hz.
        #[arg(long, default_value_t = 0.0)]
        f_lo: f32,
        /// Upper filterbank edge in Hz (default: half the sample rate).
        #[arg(long)]
        f_hi: Option<f32>,
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum CorpusCommand {
    /// Import a corpus from its own layout into OUT (corpus.json + 36-point landmarks).
    Import {
        /// The dataset's root folder.
        dir: PathBuf,
        /// Its layout: grid (GRID: audio_25k/sN/, alignments/sN/, phones/sN/, landmarks/sN/),
        /// savee (AudioData/ACTOR/, Annotation/ACTOR/, landmarks/ACTOR/), or folder (NAME.wav,
        /// NAME.TextGrid|.lab|.tsv|.segs, NAME.landmarks.csv).
        #[arg(long, value_enum)]
        format: ImportFormat,
        /// Video frame rate of the landmarks (default: GRID 25, SAVEE 60, folder 25).
        #[arg(long)]
        fps: Option<f64>,
        /// Interpolate gaps (frames without a face) up to this long.
        #[arg(long, default_value_t = 200.0)]
        max_gap_ms: f64,
        /// Drop pieces shorter than this.
        #[arg(long, default_value_t = 400.0)]
        min_piece_ms: f64,
        /// Speaker name for a flat folder (default: the folder's name).
        #[arg(long)]
        speaker: Option<String>,
        /// Emotion of a folder's utterances (neutral, anger, disgust, fear, happiness, sadness,
        /// surprise).
        #[arg(long, default_value = "neutral")]
        emotion: String,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Synthesise a GRID-like or SAVEE-like corpus with Festival and the articulatory face model,
    /// in the real dataset's layout (import it with `corpus import --format grid|savee`).
    Synth {
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Which dataset to imitate.
        #[arg(long, value_enum)]
        preset: SynthPreset,
        /// Speakers (default: grid 8, savee 4).
        #[arg(long)]
        speakers: Option<usize>,
        /// Sentences per speaker (default: grid 200, savee 105, i.e. 15 per emotion).
        #[arg(long)]
        sentences: Option<usize>,
        /// What the speakers say: GRID's six-word commands, varied everyday English (p, b and m
        /// in many words and places, for models meant for real speech), or half of each.
        #[arg(long, value_enum, default_value_t = SynthText::Grid)]
        text: SynthText,
        /// How the faces' lips rest in pauses: `relaxed` (the phones around a short pause hold
        /// them apart; the study's corpora) or `closed` (they come together, as the real-speech
        /// benchmark expects of pauses of 150 ms or more; the shipped models' corpus).
        #[arg(long, value_enum, default_value_t = RestArg::Relaxed)]
        rest: RestArg,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Festival processes at once.
        #[arg(long, default_value_t = 2)]
        jobs: usize,
    },
    /// Real recordings with aligned phones as GRID-layout training utterances, their faces from
    /// the articulatory model: each folder's NAME.wav (16 kHz) with NAME.phones.tsv (or .tsv,
    /// .TextGrid, .lab), one speaker per folder unless its speakers.tsv (NAME<TAB>SPEAKER) says
    /// otherwise; added after any speakers already in OUT.
    Faces {
        /// Folders of recordings.
        #[arg(long = "clips", required = true)]
        clips: Vec<PathBuf>,
        /// Output folder (may already hold a synthetic GRID-like corpus).
        #[arg(long)]
        out: PathBuf,
        /// Seed of the faces.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// How the faces' lips rest in pauses: `relaxed` (the phones around a short pause hold
        /// them apart; the study's corpora) or `closed` (they come together, as the real-speech
        /// benchmark expects of pauses of 150 ms or more; the shipped models' corpus).
        #[arg(long, value_enum, default_value_t = RestArg::Relaxed)]
        rest: RestArg,
    },
    /// Fit the shape model (GPA + PCA) and compute training features of an imported corpus:
    /// writes PREPARED/pipeline.json and PREPARED/data.bin.
    Prepare {
        /// An imported corpus (a folder with corpus.json).
        dir: PathBuf,
        /// Audio frames per video frame (default: 4 at 25 fps, 2 at 60 fps).
        #[arg(long)]
        ratio: Option<u32>,
        /// Windows r·Ka,Kp,Kv (default: 28,11,5 at 25 fps; 30,7,3 at 60 fps).
        #[arg(long)]
        windows: Option<speechface_host::prepare::Windows>,
        /// Live models: keep the windows' past parts but only as much future as a lookahead
        /// of at most this many ms allows (at least the analysis window's 7.5 ms overhang at
        /// 25 fps); the output window then lies wholly after its centre.
        #[arg(long)]
        lookahead_ms: Option<f64>,
        /// Validation speakers (held out; default one in eight).
        #[arg(long)]
        val_speakers: Option<usize>,
        /// Test speakers (held out; default one in eight).
        #[arg(long)]
        test_speakers: Option<usize>,
        /// Variance the shape model keeps.
        #[arg(long, default_value_t = 0.98)]
        variance: f64,
        /// Cap on the number of shape components.
        #[arg(long, default_value_t = 40)]
        max_components: usize,
        /// Keep each speaker's face proportions in the targets (by default each speaker's mean
        /// face is moved onto the training mean, so models learn articulation).
        #[arg(long)]
        no_speaker_norm: bool,
        /// Augment the training speakers' audio with these stages of a recording chain: `all`,
        /// `none`, a list of reverb, noise, channel, gain, floor, or `all,-STAGE` (validation
        /// and test speakers stay clean).
        #[arg(long, default_value = "none")]
        augment: speechface_host::augment::Parts,
        /// Augmented copies of each training utterance (they replace the clean one).
        #[arg(long, default_value_t = 2)]
        augment_copies: usize,
        /// Seed of the augmentation.
        #[arg(long, default_value_t = 1)]
        augment_seed: u64,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SynthPreset {
    Grid,
    Savee,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum RestArg {
    Relaxed,
    Closed,
}

impl From<RestArg> for speechface_host::synth::Rest {
    fn from(r: RestArg) -> Self {
        match r {
            RestArg::Relaxed => speechface_host::synth::Rest::Relaxed,
            RestArg::Closed => speechface_host::synth::Rest::Closed,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SynthText {
    Grid,
    Varied,
    Mixed,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ImportFormat {
    Grid,
    Savee,
    Folder,
}

/// `WIDTHxHEIGHT` in px.
fn parse_frame(s: &str) -> Result<(f32, f32), String> {
    let bad = || format!("`{s}`: expected WIDTHxHEIGHT in px, e.g. 640x480");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: f32 = w.trim().parse().map_err(|_| bad())?;
    let h: f32 = h.trim().parse().map_err(|_| bad())?;
    if !(w.is_finite() && h.is_finite() && w >= 1.0 && h >= 1.0 && w <= 1e5 && h <= 1e5) {
        return Err(bad());
    }
    Ok((w, h))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn write_json(
    path: &std::path::Path,
    value: &impl serde::Serialize,
) -> Result<(), Box<dyn std::error::Error>> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

fn run(command: Command) -> Result<(), Box<dyn std::error::Error>> {
    match command {
        Command::Convert {
            input,
            pipeline,
            out,
            quant,
            calibrate,
            calibration_frames,
            name,
            colour,
            report,
        } => {
            use speechface_host::convert::{self, ConvertJob};
            let name = name.unwrap_or_else(|| {
                out.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "speechface model".into())
            });
            let converted = convert::run(&ConvertJob {
                input,
                pipeline,
                quant,
                calibrate,
                calibration_frames,
                name,
                colour,
            })?;
            std::fs::write(&out, &converted.bytes)
                .map_err(|e| format!("{}: {e}", out.display()))?;
            println!(
                "{}
wrote {}",
                converted.report,
                out.display()
            );
            if let Some(r) = report {
                write_json(&r, &converted.report)?;
            }
            Ok(())
        }
        #[cfg(any(feature = "train", feature = "onnx"))]
        Command::Parity {
            model,
            reference,
            data,
            report,
        } => {
            let r = speechface_host::parity::run(&model, &reference, &data)?;
            println!("{r}");
            if let Some(path) = report {
                write_json(&path, &r)?;
            }
            if r.passed() {
                Ok(())
            } else {
                Err("parity bounds exceeded (see the FAIL lines above)".into())
            }
        }
        #[cfg(feature = "train")]
        Command::Train {
            prepared,
            arch,
            preset,
            epochs,
            patience,
            batch,
            lr,
            seed,
            samples_per_epoch,
            val_samples,
            device,
            gap_weight,
            open_penalty,
            freq_warp,
            freq_masks,
            time_masks,
            quant_noise,
            resume,
            out,
        } => {
            use speechface_host::train::{model::Sizes, training};
            let sizes = Sizes::preset(&preset)
                .ok_or_else(|| format!("--preset {preset:?}: use paper or tiny"))?;
            let mut opts = training::TrainOptions::new(arch, sizes);
            opts.epochs = epochs;
            opts.patience = patience;
            opts.batch = batch;
            opts.learning_rate = lr;
            opts.seed = seed;
            opts.samples_per_epoch = samples_per_epoch;
            opts.val_samples = val_samples;
            opts.device = device;
            opts.gap_weight = gap_weight;
            // `train` refuses a penalty without a gap weight, or past 100, with a message.
            opts.open_penalty = open_penalty;
            if !(0.0..=16.0).contains(&quant_noise) {
                return Err(format!(
                    "--quant-noise {quant_noise}: use 0 (none) up to 16 int8 steps"
                )
                .into());
            }
            opts.quant_noise = quant_noise;
            if !(0.0..0.5).contains(&freq_warp) {
                return Err(format!("--freq-warp {freq_warp}: use 0 (none) up to 0.5").into());
            }
            opts.spec_augment = speechface_host::train::data::SpecAugment {
                warp: freq_warp,
                freq_masks,
                time_masks,
            };
            let s = training::train(&prepared, &out, &opts, resume, true)?;
            let params = s.info.model.parameters()?;
            let last = s.log.last();
            println!(
                "{} / {}: {} parameters, {} epochs{}, best epoch {} with validation MSE {:.4} (PCA px²){}",
                arch.name(),
                preset,
                params,
                s.log.len(),
                if s.stopped_early {
                    " (stopped early)"
                } else {
                    ""
                },
                s.info.best_epoch,
                s.info.best_val_mse,
                last.map_or(String::new(), |e| format!(
                    "; {:.0} training samples/s",
                    e.samples_per_second
                ))
            );
            println!(
                "run: {} (loss curve: {})",
                out.display(),
                out.join("loss.png").display()
            );
            Ok(())
        }
        #[cfg(feature = "train")]
        Command::Eval {
            prepared,
            runs,
            out,
        } => {
            let report = speechface_host::study::evaluate_runs(&prepared, &runs)?;
            report.write(&out)?;
            print!("{}", report.markdown());
            println!(
                "wrote {} and {}",
                out.with_extension("json").display(),
                out.with_extension("md").display()
            );
            Ok(())
        }
        #[cfg(feature = "train")]
        Command::Study {
            out,
            preset,
            epochs,
            samples_per_epoch,
            quick,
            seed,
        } => {
            let opts = speechface_host::study::StudyOptions {
                preset,
                epochs,
                samples_per_epoch,
                quick,
                seed,
                progress: true,
            };
            let table = speechface_host::study::run(&out, &opts)?;
            println!("{table}");
            println!("wrote {}", out.join("study.md").display());
            Ok(())
        }
        Command::Corpus { command } => corpus(command),
        Command::Animate {
            model,
            input,
            phones,
            out,
            f32,
            front_end,
            visemes,
            frame,
            chunk,
            video_width,
            no_video,
            ffmpeg,
        } => {
            let bytes = speechface_host::runtime::read_model(&model)?;
            let opts = speechface_host::animate::Options {
                phones,
                f32,
                front_end,
                visemes,
                frame,
                chunk,
                no_video,
                ffmpeg,
                video_width,
                progress: true,
                // Streamed: memory does not grow with the recording.
                keep_frames: false,
            };
            let o = speechface_host::animate::run(&bytes, &model, &input, &opts, &out)?;
            print!("{}", o.summary());
            Ok(())
        }
        Command::Live {
            model,
            input,
            to,
            fast,
            phones,
            chunk,
        } => {
            use speechface_host::live;
            let source = if input.as_os_str() == "-" {
                live::Input::Stdin
            } else {
                live::Input::Wav(input)
            };
            let opts = live::Options {
                to,
                realtime: !fast,
                phones,
                chunk,
            };
            let s = live::live(&model, &source, &opts)?;
            println!(
                "sent {} frames ({} bytes) of VMC blendshapes to {} from {:.2} s of audio, lookahead {} ms",
                s.frames, s.bytes, s.to, s.audio_seconds, s.lookahead_ms
            );
            Ok(())
        }
        Command::Keygen { out } => {
            let (secret, public) = speechface_host::signing::keygen(&out)?;
            println!(
                "wrote {} (keep it to yourself) and {} (for the devices)",
                secret.display(),
                public.display()
            );
            Ok(())
        }
        Command::Sign { model, key, out } => {
            let bytes = speechface_host::runtime::read_model(&model)?;
            let signed = speechface_host::signing::sign(&bytes, &model, &key)?;
            std::fs::write(&out, signed).map_err(|e| format!("{}: {e}", out.display()))?;
            println!("wrote {} (signed with {})", out.display(), key.display());
            Ok(())
        }
        Command::Verify { model, public_key } => {
            let bytes = speechface_host::runtime::read_model(&model)?;
            let key = speechface_host::signing::verify(&bytes, &model, &public_key)?;
            println!("{}: signed with the key {key}", model.display());
            Ok(())
        }
        Command::Card {
            model,
            run,
            eval,
            parity,
            convert,
            command,
            out,
        } => {
            use speechface_host::card;
            let convert = convert.map(|c| card::read_json(&c)).transpose()?;
            let bytes = speechface_host::runtime::read_model(&model)?;
            let file_name = model
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let text = card::write(&card::Sources {
                file_name: &file_name,
                bytes: &bytes,
                run: &card::read_json(&run.join("run.json"))?,
                pipeline: &card::read_json(&run.join("pipeline.json"))?,
                eval: &card::read_json(&eval)?,
                parity: &card::read_json(&parity)?,
                convert: convert.as_ref(),
                command: &command,
            })
            .map_err(|e| format!("{}: {e}", model.display()))?;
            std::fs::write(&out, text).map_err(|e| format!("{}: {e}", out.display()))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::EvalSpeech { model, clips, out } => {
            let o = speechface_host::speech_eval::run(&model, &clips, &out, true)?;
            print!("{}", o.markdown());
            println!("\nwrote {}", out.display());
            Ok(())
        }
        Command::LookaheadCurve {
            models,
            clips,
            synthetic,
            out,
        } => {
            let c = speechface_host::lookahead::run(&models, &clips, &synthetic, &out)?;
            print!("{}", c.markdown());
            println!("\nwrote {}", out.display());
            Ok(())
        }
        Command::Demo { out } => {
            use speechface_host::demo;
            println!("speechface demo: \"{}\"", demo::SENTENCE);
            println!(
                "(CMU ARCTIC a0009 with its phone labels, through the shipped model {})\n",
                demo::MODEL_NAME
            );
            let o = demo::run(&out, true)?;
            print!("{}", o.summary());
            if let Some(gif) = &o.gif {
                println!(
                    "\nOpen the animation in a browser or image viewer (e.g. `xdg-open {}`); \
                     pca.png shows the shape parameters and the lip gap with the phones.",
                    gif.display()
                );
            }
            Ok(())
        }
        Command::Features {
            input,
            fps,
            ratio,
            bands,
            window_ms,
            f_lo,
            f_hi,
            out,
        } => {
            let audio = wav::read(&input)?;
            let config = MfscConfig {
                sample_rate: audio.sample_rate,
                fps,
                ratio,
                bands,
                window_ms,
                f_lo,
                f_hi,
            };
            let feats = features::compute(&audio, &config)?;
            feats.write_csv(&out)?;
            eprintln!(
                "{}: {:.2} s at {} Hz -> {} frames x {} bands -> {}",
                input.display(),
                audio.seconds(),
                audio.sample_rate,
                feats.frames(),
                feats.bands,
                out.display()
            );
            Ok(())
        }
    }
}

fn corpus(command: CorpusCommand) -> Result<(), Box<dyn std::error::Error>> {
    use speechface_host::corpus::{Emotion, import};
    match command {
        CorpusCommand::Import {
            dir,
            format,
            fps,
            max_gap_ms,
            min_piece_ms,
            speaker,
            emotion,
            out,
        } => {
            let format = match format {
                ImportFormat::Grid => import::Format::Grid,
                ImportFormat::Savee => import::Format::Savee,
                ImportFormat::Folder => import::Format::Folder,
            };
            let mut opts = import::ImportOptions::new(format);
            if let Some(fps) = fps {
                opts.fps = fps;
            }
            opts.max_gap_ms = max_gap_ms;
            opts.min_piece_ms = min_piece_ms;
            opts.speaker = speaker;
            opts.emotion = Emotion::parse(&emotion).ok_or_else(|| {
                format!("--emotion {emotion:?}: use neutral, anger, disgust, fear, happiness, sadness or surprise")
            })?;
            opts.progress = true;
            let m = import::import(&dir, format, &opts, &out)?;
            let r = &m.report;
            let speakers: std::collections::BTreeSet<&str> =
                m.utterances.iter().map(|u| u.speaker.as_str()).collect();
            println!(
                "imported {} utterances of {} speakers from {} ({} layout) into {}",
                r.utterances,
                speakers.len(),
                dir.display(),
                format.name(),
                out.display()
            );
            println!(
                "landmarks: {} frames without a face, {} interpolated, {} dropped, {} pieces; {} frames past the audio cut",
                r.gaps.missing,
                r.gaps.interpolated,
                r.gaps.dropped,
                r.gaps.pieces,
                r.frames_past_audio
            );
            for s in &r.skipped {
                println!("skipped: {s}");
            }
            Ok(())
        }
        CorpusCommand::Faces {
            clips,
            out,
            seed,
            rest,
        } => {
            let r = speechface_host::synth::recordings::faces_for_recordings(
                &clips,
                &out,
                seed,
                rest.into(),
            )?;
            println!(
                "wrote {} recordings ({:.1} min) of {} speakers with articulatory faces into {}",
                r.utterances,
                r.seconds / 60.0,
                r.speakers.len(),
                out.display()
            );
            for (folder, (who, dir)) in &r.speakers {
                println!("  {folder}: {who} ({})", dir.display());
            }
            println!(
                "next: speechface corpus import {} --format grid --out CORPUS",
                out.display()
            );
            Ok(())
        }
        CorpusCommand::Synth {
            out,
            preset,
            speakers,
            sentences,
            text,
            rest,
            seed,
            jobs,
        } => {
            use speechface_host::synth::{Preset, SynthOptions, synth};
            let preset = match preset {
                SynthPreset::Grid => Preset::Grid,
                SynthPreset::Savee => Preset::Savee,
            };
            let (default_speakers, default_sentences) = match preset {
                Preset::Grid => (8, 200),
                Preset::Savee => (4, 105),
            };
            let opts = SynthOptions {
                preset,
                speakers: speakers.unwrap_or(default_speakers),
                sentences: sentences.unwrap_or(default_sentences),
                text: match text {
                    SynthText::Grid => speechface_host::synth::Text::Grid,
                    SynthText::Varied => speechface_host::synth::Text::Varied,
                    SynthText::Mixed => speechface_host::synth::Text::Mixed,
                },
                rest: rest.into(),
                seed,
                jobs,
                progress: true,
            };
            let start = std::time::Instant::now();
            let r = synth(&out, &opts)?;
            let format = if preset == Preset::Grid {
                "grid"
            } else {
                "savee"
            };
            println!(
                "synthesised {} utterances ({:.1} min of speech) of {} speakers in {:.0} s into {}",
                r.utterances,
                r.seconds / 60.0,
                r.speakers.len(),
                start.elapsed().as_secs_f64(),
                out.display()
            );
            println!(
                "next: speechface corpus import {} --format {format} --out CORPUS",
                out.display()
            );
            Ok(())
        }
        CorpusCommand::Prepare {
            dir,
            ratio,
            windows,
            lookahead_ms,
            val_speakers,
            test_speakers,
            variance,
            max_components,
            no_speaker_norm,
            augment,
            augment_copies,
            augment_seed,
            out,
        } => {
            use speechface_host::prepare::{Part, PrepareOptions, prepare};
            let augment = augment
                .any()
                .then_some(speechface_host::augment::AugmentOptions {
                    parts: augment,
                    copies: augment_copies,
                    seed: augment_seed,
                });
            let opts = PrepareOptions {
                ratio,
                windows,
                lookahead_ms,
                val_speakers,
                test_speakers,
                variance,
                max_components,
                speaker_norm: !no_speaker_norm,
                augment,
                progress: true,
            };
            let p = prepare(&dir, &out, &opts)?;
            let s = &p.pipeline.shape;
            let split = &p.pipeline.split;
            println!(
                "shape model: k = {} components keep {:.2}% of the variance (asked {:.0}%, needed {}; the paper's k is 18)",
                s.k(),
                100.0 * s.explained(),
                100.0 * variance,
                s.components_needed
            );
            for (name, part, speakers) in [
                ("train", Part::Train, &split.train),
                ("val", Part::Val, &split.val),
                ("test", Part::Test, &split.test),
            ] {
                let utts = p.data.utterances.iter().filter(|u| u.part == part).count();
                println!(
                    "{name:>5}: {} speakers, {utts} utterances, {} frames {:?}",
                    speakers.len(),
                    p.samples(part).len(),
                    speakers
                );
            }
            let fig = out.join("shape_modes.png");
            speechface_host::plot::shape_modes(s, &fig)?;
            println!(
                "plot of the mean shape and the first modes: {}",
                fig.display()
            );
            let w = p.pipeline.windows;
            let r = p.pipeline.mfsc.ratio as usize;
            let f = w.futures(r);
            let (hop_ms, overhang_ms) = speechface_host::prepare::geometry_ms(
                &p.pipeline.mfsc.config().geometry()?,
                p.pipeline.mfsc.sample_rate,
            );
            println!(
                "windows: {} audio frames ({} after the frame), {} phones ({} after), {} outputs \
                 ({} after the centre); an audio model's lookahead {:.1} ms; wrote {}",
                w.audio,
                f.audio,
                w.phones,
                f.phones,
                w.output,
                f.output,
                w.lookahead_ms(r, hop_ms, overhang_ms),
                out.display()
            );
            Ok(())
        }
    }
}
