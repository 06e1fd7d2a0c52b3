//! `speechface corpus import|synth|faces|prepare`: corpora in, training data out.

use std::path::PathBuf;

use clap::Subcommand;

use super::{CliError, ImportFormat, RestArg, SynthPreset, SynthText};
use crate::data::corpus::{Emotion, import};

/// The flags of `speechface corpus`: which corpus command.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct CorpusArgs {
    /// The corpus command to run.
    #[command(subcommand)]
    pub command: CorpusCommand,
}

/// The corpus commands, each with its flags.
#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum CorpusCommand {
    /// Import a corpus from its own layout into OUT (corpus.json + 36-point landmarks).
    Import(ImportArgs),
    /// Synthesise a GRID-like or SAVEE-like corpus with Festival and the articulatory face model,
    /// in the real dataset's layout (import it with `corpus import --format grid|savee`).
    Synth(SynthArgs),
    /// Real recordings with aligned phones as GRID-layout training utterances, their faces from
    /// the articulatory model: each folder's NAME.wav (16 kHz) with NAME.phones.tsv (or .tsv,
    /// .TextGrid, .lab), one speaker per folder unless its speakers.tsv (NAME<TAB>SPEAKER) says
    /// otherwise; added after any speakers already in OUT.
    // The text is also `--help`'s, where `<TAB>` is meant as written.
    #[allow(rustdoc::invalid_html_tags)]
    Faces(FacesArgs),
    /// Fit the shape model (GPA + PCA) and compute training features of an imported corpus:
    /// writes PREPARED/pipeline.json and PREPARED/data.bin.
    Prepare(PrepareArgs),
}

impl CorpusArgs {
    /// Runs the corpus command.
    pub fn run(self) -> Result<(), CliError> {
        match self.command {
            CorpusCommand::Import(args) => args.run(),
            CorpusCommand::Synth(args) => args.run(),
            CorpusCommand::Faces(args) => args.run(),
            CorpusCommand::Prepare(args) => args.run(),
        }
    }
}

/// The flags of `speechface corpus import`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct ImportArgs {
    /// The dataset's root folder.
    pub dir: PathBuf,
    /// Its layout: grid (GRID: audio_25k/sN/, alignments/sN/, phones/sN/, landmarks/sN/),
    /// savee (AudioData/ACTOR/, Annotation/ACTOR/, landmarks/ACTOR/), or folder (NAME.wav,
    /// NAME.TextGrid|.lab|.tsv|.segs, NAME.landmarks.csv).
    #[arg(long, value_enum)]
    pub format: ImportFormat,
    /// Video frame rate of the landmarks (default: GRID 25, SAVEE 60, folder 25).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Interpolate gaps (frames without a face) up to this long.
    #[arg(long, default_value_t = 200.0)]
    pub max_gap_ms: f64,
    /// Drop pieces shorter than this.
    #[arg(long, default_value_t = 400.0)]
    pub min_piece_ms: f64,
    /// Speaker name for a flat folder (default: the folder's name).
    #[arg(long)]
    pub speaker: Option<String>,
    /// Emotion of a folder's utterances (neutral, anger, disgust, fear, happiness, sadness,
    /// surprise).
    #[arg(long, default_value = "neutral")]
    pub emotion: String,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// The emotion `--emotion NAME` names, or the message `corpus import` refuses it with.
pub fn parse_emotion(name: &str) -> Result<Emotion, String> {
    Emotion::parse(name).ok_or_else(|| {
        format!(
            "--emotion {name:?}: use neutral, anger, disgust, fear, happiness, sadness or surprise"
        )
    })
}

impl ImportArgs {
    /// The import options these flags ask for (with a progress display), or the message of a
    /// bad `--emotion`.
    pub fn options(&self) -> Result<import::ImportOptions, String> {
        let mut opts = import::ImportOptions::new(self.format.into());
        if let Some(fps) = self.fps {
            opts.fps = fps;
        }
        opts.max_gap_ms = self.max_gap_ms;
        opts.min_piece_ms = self.min_piece_ms;
        opts.speaker = self.speaker.clone();
        opts.emotion = parse_emotion(&self.emotion)?;
        opts.progress = true;
        Ok(opts)
    }

    /// Imports the corpus into `--out` and prints what it found.
    pub fn run(self) -> Result<(), CliError> {
        let format = import::Format::from(self.format);
        let opts = self.options()?;
        let (dir, out) = (&self.dir, &self.out);
        let m = import::import(dir, format, &opts, out)?;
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
            r.gaps.missing, r.gaps.interpolated, r.gaps.dropped, r.gaps.pieces, r.frames_past_audio
        );
        for s in &r.skipped {
            println!("skipped: {s}");
        }
        Ok(())
    }
}

/// The flags of `speechface corpus synth`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct SynthArgs {
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Which dataset to imitate.
    #[arg(long, value_enum)]
    pub preset: SynthPreset,
    /// Speakers (default: grid 8, savee 4).
    #[arg(long)]
    pub speakers: Option<usize>,
    /// Sentences per speaker (default: grid 200, savee 105, i.e. 15 per emotion).
    #[arg(long)]
    pub sentences: Option<usize>,
    /// What the speakers say: GRID's six-word commands, varied everyday English (p, b and m
    /// in many words and places, for models meant for real speech), or half of each.
    #[arg(long, value_enum, default_value_t = SynthText::Grid)]
    pub text: SynthText,
    /// How the faces' lips rest in pauses: `relaxed` (the phones around a short pause hold
    /// them apart; the study's corpora) or `closed` (they come together, as the real-speech
    /// benchmark expects of pauses of 150 ms or more; the shipped models' corpus).
    #[arg(long, value_enum, default_value_t = RestArg::Relaxed)]
    pub rest: RestArg,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Festival processes at once.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
}

/// Speakers `corpus synth --preset grid` makes unless `--speakers` says otherwise.
pub const GRID_SPEAKERS: usize = 8;
/// Sentences per speaker of `corpus synth --preset grid` unless `--sentences` says otherwise.
pub const GRID_SENTENCES: usize = 200;
/// Speakers `corpus synth --preset savee` makes unless `--speakers` says otherwise.
pub const SAVEE_SPEAKERS: usize = 4;
/// Sentences per speaker of `corpus synth --preset savee` unless `--sentences` says otherwise
/// (15 per emotion).
pub const SAVEE_SENTENCES: usize = 105;

impl SynthPreset {
    /// The speakers and sentences per speaker `corpus synth` makes of this preset by default.
    pub fn default_counts(self) -> (usize, usize) {
        match self {
            SynthPreset::Grid => (GRID_SPEAKERS, GRID_SENTENCES),
            SynthPreset::Savee => (SAVEE_SPEAKERS, SAVEE_SENTENCES),
        }
    }

    /// The `corpus import --format` that reads what `corpus synth` wrote of this preset.
    pub fn import_format(self) -> &'static str {
        match self {
            SynthPreset::Grid => "grid",
            SynthPreset::Savee => "savee",
        }
    }
}

impl SynthArgs {
    /// The synthesis options these flags ask for (with a progress display).
    pub fn options(&self) -> crate::data::synth::SynthOptions {
        let (default_speakers, default_sentences) = self.preset.default_counts();
        crate::data::synth::SynthOptions {
            preset: self.preset.into(),
            speakers: self.speakers.unwrap_or(default_speakers),
            sentences: self.sentences.unwrap_or(default_sentences),
            text: self.text.into(),
            rest: self.rest.into(),
            seed: self.seed,
            jobs: self.jobs,
            progress: true,
        }
    }

    /// Synthesises the corpus into `--out` and prints what it made and the next step.
    pub fn run(self) -> Result<(), CliError> {
        let opts = self.options();
        let out = &self.out;
        let start = std::time::Instant::now();
        let r = crate::data::synth::synth(out, &opts)?;
        println!(
            "synthesised {} utterances ({:.1} min of speech) of {} speakers in {:.0} s into {}",
            r.utterances,
            r.seconds / 60.0,
            r.speakers.len(),
            start.elapsed().as_secs_f64(),
            out.display()
        );
        println!(
            "next: speechface corpus import {} --format {} --out CORPUS",
            out.display(),
            self.preset.import_format()
        );
        Ok(())
    }
}

/// The flags of `speechface corpus faces`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct FacesArgs {
    /// Folders of recordings.
    #[arg(long = "clips", required = true)]
    pub clips: Vec<PathBuf>,
    /// Output folder (may already hold a synthetic GRID-like corpus).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the faces.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How the faces' lips rest in pauses: `relaxed` (the phones around a short pause hold
    /// them apart; the study's corpora) or `closed` (they come together, as the real-speech
    /// benchmark expects of pauses of 150 ms or more; the shipped models' corpus).
    #[arg(long, value_enum, default_value_t = RestArg::Relaxed)]
    pub rest: RestArg,
}

impl FacesArgs {
    /// Writes the recordings with their faces into `--out` and prints the speakers and the
    /// next step.
    pub fn run(self) -> Result<(), CliError> {
        let out = &self.out;
        let r = crate::data::synth::recordings::faces_for_recordings(
            &self.clips,
            out,
            self.seed,
            self.rest.into(),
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
}

/// `corpus prepare --split`: how the corpus is split ([`crate::data::prepare::SplitBy`]).
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplitArg {
    /// Whole speakers held out.
    #[value(help = None::<&str>)]
    Speakers,
    /// Within every speaker (the paper's protocol).
    #[value(help = None::<&str>)]
    Utterances,
}

/// The flags of `speechface corpus prepare`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct PrepareArgs {
    /// An imported corpus (a folder with corpus.json).
    pub dir: PathBuf,
    /// Audio frames per video frame (default: 4 at 25 fps, 2 at 60 fps).
    #[arg(long)]
    pub ratio: Option<u32>,
    /// Windows r·Ka,Kp,Kv (default: 28,11,5 at 25 fps; 30,7,3 at 60 fps).
    #[arg(long)]
    pub windows: Option<crate::data::prepare::Windows>,
    /// Live models: keep the windows' past parts but only as much future as a lookahead
    /// of at most this many ms allows (at least the analysis window's 7.5 ms overhang at
    /// 25 fps); the output window then lies wholly after its centre.
    #[arg(long)]
    pub lookahead_ms: Option<f64>,
    /// Validation speakers (held out; default one in eight).
    #[arg(long)]
    pub val_speakers: Option<usize>,
    /// Test speakers (held out; default one in eight).
    #[arg(long)]
    pub test_speakers: Option<usize>,
    /// Hold out whole speakers (`speakers`, speaker-independent figures) or, as the paper does,
    /// 10 % of every speaker's utterances for test and 10 % for validation (`utterances`).
    #[arg(long, value_enum, default_value = "speakers")]
    pub split: SplitArg,
    /// Seed of the within-speaker draw (`--split utterances`).
    #[arg(long, default_value_t = 1)]
    pub split_seed: u64,
    /// Variance the shape model keeps.
    #[arg(long, default_value_t = 0.98)]
    pub variance: f64,
    /// Cap on the number of shape components.
    #[arg(long, default_value_t = 40)]
    pub max_components: usize,
    /// Keep each speaker's face proportions in the targets (by default each speaker's mean
    /// face is moved onto the training mean, so models learn articulation).
    #[arg(long)]
    pub no_speaker_norm: bool,
    /// Augment the training speakers' audio with these stages of a recording chain: `all`,
    /// `none`, a list of reverb, noise, channel, gain, floor, or `all,-STAGE` (validation
    /// and test speakers stay clean).
    #[arg(long, default_value = "none")]
    pub augment: crate::data::augment::Parts,
    /// Augmented copies of each training utterance (they replace the clean one).
    #[arg(long, default_value_t = 2)]
    pub augment_copies: usize,
    /// Seed of the augmentation.
    #[arg(long, default_value_t = 1)]
    pub augment_seed: u64,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

impl PrepareArgs {
    /// The augmentation these flags ask for: none unless `--augment` names a stage.
    pub fn augment_options(&self) -> Option<crate::data::augment::AugmentOptions> {
        self.augment
            .any()
            .then_some(crate::data::augment::AugmentOptions {
                parts: self.augment,
                copies: self.augment_copies,
                seed: self.augment_seed,
            })
    }

    /// The preparation options these flags ask for (with a progress display).
    pub fn options(&self) -> crate::data::prepare::PrepareOptions {
        crate::data::prepare::PrepareOptions {
            ratio: self.ratio,
            windows: self.windows,
            lookahead_ms: self.lookahead_ms,
            val_speakers: self.val_speakers,
            test_speakers: self.test_speakers,
            split: match self.split {
                SplitArg::Speakers => crate::data::prepare::SplitBy::Speakers,
                SplitArg::Utterances => crate::data::prepare::SplitBy::paper(self.split_seed),
            },
            variance: self.variance,
            max_components: self.max_components,
            speaker_norm: !self.no_speaker_norm,
            augment: self.augment_options(),
            progress: true,
        }
    }

    /// Prepares the corpus into `--out`, plots the shape modes and prints the shape model, the
    /// split and the windows.
    pub fn run(self) -> Result<(), CliError> {
        use crate::data::prepare::{Part, prepare};
        let out = &self.out;
        let p = prepare(&self.dir, out, &self.options())?;
        let s = &p.pipeline.shape;
        let split = &p.pipeline.split;
        println!(
            "shape model: k = {} components keep {:.2}% of the variance (asked {:.0}%, needed {}; the paper's k is 18)",
            s.k(),
            100.0 * s.explained(),
            100.0 * self.variance,
            s.components_needed
        );
        if let crate::data::prepare::SplitBy::Utterances { seed, test, val } = split.by {
            println!(
                "split within speakers (seed {seed}): {:.0} % of each speaker's utterances for test, {:.0} % for validation",
                100.0 * test,
                100.0 * val
            );
        }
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
        crate::animate::plot::shape_modes(s, &fig)?;
        println!(
            "plot of the mean shape and the first modes: {}",
            fig.display()
        );
        let w = p.pipeline.windows;
        let r = p.pipeline.mfsc.ratio as usize;
        let f = w.futures(r);
        let (hop_ms, overhang_ms) = crate::data::prepare::geometry_ms(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};
    use clap::error::ErrorKind;

    fn corpus(a: &[&str]) -> Result<CorpusCommand, clap::Error> {
        let mut all = vec!["corpus"];
        all.extend_from_slice(a);
        parse(&all).map(|c| match c {
            Command::Corpus(CorpusArgs { command }) => command,
            _ => panic!("not corpus"),
        })
    }

    #[test]
    fn import_defaults_and_flags() {
        let want = ImportArgs {
            dir: "GRID".into(),
            format: ImportFormat::Grid,
            fps: None,
            max_gap_ms: 200.0,
            min_piece_ms: 400.0,
            speaker: None,
            emotion: "neutral".into(),
            out: "C".into(),
        };
        let got = corpus(&["import", "GRID", "--format", "grid", "--out", "C"]).unwrap();
        assert_eq!(got, CorpusCommand::Import(want.clone()));
        let CorpusCommand::Import(a) = corpus(&[
            "import",
            "F",
            "--format",
            "folder",
            "--fps",
            "30",
            "--max-gap-ms",
            "100",
            "--min-piece-ms",
            "50",
            "--speaker",
            "me",
            "--emotion",
            "anger",
            "--out",
            "C",
        ])
        .unwrap() else {
            panic!("not import")
        };
        assert_eq!(a.format, ImportFormat::Folder);
        assert_eq!(
            (a.fps, a.max_gap_ms, a.min_piece_ms),
            (Some(30.0), 100.0, 50.0)
        );
        assert_eq!(a.speaker.as_deref(), Some("me"));
        let o = a.options().unwrap();
        assert_eq!(o.fps, 30.0);
        assert_eq!((o.max_gap_ms, o.min_piece_ms), (100.0, 50.0));
        assert_eq!(o.emotion, Emotion::Anger);
        assert!(o.progress);
        let e = corpus(&["import", "D", "--format", "lrs3", "--out", "C"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue);
        let e = corpus(&["import", "D", "--out", "C"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::MissingRequiredArgument);
    }

    #[test]
    fn emotions() {
        assert_eq!(parse_emotion("neutral"), Ok(Emotion::Neutral));
        assert_eq!(parse_emotion("surprise"), Ok(Emotion::Surprise));
        assert_eq!(
            parse_emotion("grumpy").unwrap_err(),
            "--emotion \"grumpy\": use neutral, anger, disgust, fear, happiness, sadness or surprise"
        );
        let CorpusCommand::Import(a) = corpus(&[
            "import",
            "D",
            "--format",
            "folder",
            "--emotion",
            "grumpy",
            "--out",
            "C",
        ])
        .unwrap() else {
            panic!("not import")
        };
        assert!(a.options().unwrap_err().starts_with("--emotion \"grumpy\""));
    }

    #[test]
    fn synth_defaults_and_flags() {
        let want = SynthArgs {
            out: "S".into(),
            preset: SynthPreset::Grid,
            speakers: None,
            sentences: None,
            text: SynthText::Grid,
            rest: RestArg::Relaxed,
            seed: 1,
            jobs: 2,
        };
        let got = corpus(&["synth", "--out", "S", "--preset", "grid"]).unwrap();
        assert_eq!(got, CorpusCommand::Synth(want.clone()));
        let o = want.options();
        assert_eq!((o.speakers, o.sentences), (8, 200));
        assert_eq!(o.preset, crate::data::synth::Preset::Grid);
        assert!(o.progress);
        let CorpusCommand::Synth(a) = corpus(&[
            "synth", "--out", "S", "--preset", "savee", "--text", "varied", "--rest", "closed",
            "--seed", "4", "--jobs", "1",
        ])
        .unwrap() else {
            panic!("not synth")
        };
        let o = a.options();
        assert_eq!((o.speakers, o.sentences), (4, 105));
        assert_eq!(o.text, crate::data::synth::Text::Varied);
        assert_eq!(o.rest, crate::data::synth::Rest::Closed);
        assert_eq!((o.seed, o.jobs), (4, 1));
        let CorpusCommand::Synth(a) = corpus(&[
            "synth",
            "--out",
            "S",
            "--preset",
            "savee",
            "--speakers",
            "2",
            "--sentences",
            "7",
        ])
        .unwrap() else {
            panic!("not synth")
        };
        assert_eq!((a.options().speakers, a.options().sentences), (2, 7));
        let e = corpus(&["synth", "--out", "S", "--preset", "foo"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue);
        let e = corpus(&["synth", "--out", "S", "--preset", "grid", "--rest", "open"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue);
    }

    #[test]
    fn synth_presets() {
        assert_eq!(
            SynthPreset::Grid.default_counts(),
            (GRID_SPEAKERS, GRID_SENTENCES)
        );
        assert_eq!(
            SynthPreset::Savee.default_counts(),
            (SAVEE_SPEAKERS, SAVEE_SENTENCES)
        );
        assert_eq!(SAVEE_SENTENCES % 7, 0, "15 per emotion");
        assert_eq!(SynthPreset::Grid.import_format(), "grid");
        assert_eq!(SynthPreset::Savee.import_format(), "savee");
        // What `corpus import --format` takes.
        for p in [SynthPreset::Grid, SynthPreset::Savee] {
            let c = corpus(&["import", "D", "--format", p.import_format(), "--out", "C"]);
            assert!(c.is_ok());
        }
    }

    #[test]
    fn faces_flags() {
        assert_eq!(
            corpus(&["faces", "--clips", "a", "--clips", "b", "--out", "O"]).unwrap(),
            CorpusCommand::Faces(FacesArgs {
                clips: vec!["a".into(), "b".into()],
                out: "O".into(),
                seed: 1,
                rest: RestArg::Relaxed,
            })
        );
        let CorpusCommand::Faces(a) = corpus(&[
            "faces", "--clips", "a", "--out", "O", "--seed", "3", "--rest", "closed",
        ])
        .unwrap() else {
            panic!("not faces")
        };
        assert_eq!((a.seed, a.rest), (3, RestArg::Closed));
        let e = corpus(&["faces", "--out", "O"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::MissingRequiredArgument);
    }

    #[test]
    fn prepare_defaults() {
        let CorpusCommand::Prepare(a) = corpus(&["prepare", "C", "--out", "P"]).unwrap() else {
            panic!("not prepare")
        };
        assert_eq!(
            a,
            PrepareArgs {
                dir: "C".into(),
                ratio: None,
                windows: None,
                lookahead_ms: None,
                val_speakers: None,
                test_speakers: None,
                split: SplitArg::Speakers,
                split_seed: 1,
                variance: 0.98,
                max_components: 40,
                no_speaker_norm: false,
                augment: "none".parse().unwrap(),
                augment_copies: 2,
                augment_seed: 1,
                out: "P".into(),
            }
        );
        assert_eq!(a.augment_options(), None);
        let o = a.options();
        assert!(o.speaker_norm && o.progress);
        assert_eq!(o.augment, None);
        assert_eq!(o.split, crate::data::prepare::SplitBy::Speakers);
        let CorpusCommand::Prepare(a) = corpus(&[
            "prepare",
            "C",
            "--out",
            "P",
            "--split",
            "utterances",
            "--split-seed",
            "7",
        ])
        .unwrap() else {
            panic!("not prepare")
        };
        assert_eq!(a.options().split, crate::data::prepare::SplitBy::paper(7));
        let e = corpus(&["prepare", "C", "--out", "P", "--split", "frames"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidValue);
        assert_eq!((o.variance, o.max_components), (0.98, 40));
    }

    #[test]
    fn prepare_flags() {
        let CorpusCommand::Prepare(a) = corpus(&[
            "prepare",
            "C",
            "--out",
            "P",
            "--ratio",
            "2",
            "--windows",
            "30,7,3",
            "--lookahead-ms",
            "57.5",
            "--val-speakers",
            "1",
            "--test-speakers",
            "2",
            "--variance",
            "0.9",
            "--max-components",
            "10",
            "--no-speaker-norm",
            "--augment",
            "all",
            "--augment-copies",
            "3",
            "--augment-seed",
            "5",
        ])
        .unwrap() else {
            panic!("not prepare")
        };
        assert_eq!(a.windows, Some("30,7,3".parse().unwrap()));
        let o = a.options();
        assert_eq!(o.ratio, Some(2));
        assert_eq!(o.lookahead_ms, Some(57.5));
        assert_eq!((o.val_speakers, o.test_speakers), (Some(1), Some(2)));
        assert_eq!((o.variance, o.max_components), (0.9, 10));
        assert!(!o.speaker_norm);
        assert_eq!(
            o.augment,
            Some(crate::data::augment::AugmentOptions {
                parts: "all".parse().unwrap(),
                copies: 3,
                seed: 5,
            })
        );
        let e = corpus(&["prepare", "C", "--out", "P", "--augment", "thunder"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ValueValidation);
        let e = corpus(&["prepare", "C", "--out", "P", "--windows", "1,2"]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ValueValidation);
    }

    #[test]
    fn corpus_needs_a_command() {
        let e = corpus(&[]).unwrap_err();
        assert_eq!(
            e.kind(),
            ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        );
        assert_eq!(
            corpus(&["export"]).unwrap_err().kind(),
            ErrorKind::InvalidSubcommand
        );
    }
}
