//! The `speechface` command line: its parser ([`Cli`], [`Command`]), one module per command or
//! group of commands, each with the command's flags as a [`clap::Args`] struct and a `run`
//! method that does what the command does, and the helpers they share.
//!
//! The binary only parses and calls [`run`]; the tests parse argument lists with
//! [`clap::Parser::try_parse_from`] and call the helpers directly.
//!
//! # This stage
//! Stage 7 of the host tools, the last: the commands call into every stage before it.

use std::path::Path;

use clap::{Parser, Subcommand};

pub mod animate;
pub mod card;
pub mod convert;
pub mod corpus;
pub mod demo;
#[cfg(feature = "train")]
pub mod eval;
pub mod features;
pub mod live;
#[cfg(any(feature = "train", feature = "onnx"))]
pub mod parity;
pub mod signing;
pub mod speech;
#[cfg(feature = "train")]
pub mod study;
#[cfg(feature = "train")]
pub mod train;

/// The error every command returns: its message is what `speechface` prints after `error: `.
pub type CliError = Box<dyn std::error::Error>;

/// speechface: speech-driven lower-face animation for microcontrollers — desktop tools.
#[derive(Parser)]
#[command(version, about)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands of `speechface`, each with its flags.
#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum Command {
    /// Train a text, speech or multimodal network on prepared data (feature `train`).
    #[cfg(feature = "train")]
    Train(train::TrainArgs),
    /// Evaluate trained runs on the prepared data's test speakers: REPORT.json and REPORT.md.
    #[cfg(feature = "train")]
    Eval(eval::EvalArgs),
    /// Reproduce the paper's study on the synthetic corpora: synthesise, import, prepare, train
    /// the three networks on each, evaluate, and write Table I.
    #[cfg(feature = "train")]
    Study(study::StudyArgs),
    /// Corpora: import real datasets (GRID, SAVEE, a plain folder).
    Corpus(corpus::CorpusArgs),
    /// Convert trained weights (a `speechface train` run folder) into a runtime model file.
    Convert(convert::ConvertArgs),
    /// Check that the runtime (f32 and int8) computes what the float reference computed;
    /// exits non-zero when a bound is exceeded.
    #[cfg(any(feature = "train", feature = "onnx"))]
    Parity(parity::ParityArgs),
    /// Animate a WAV file with a model: landmarks (CSV, JSON), an animation (GIF; MP4 with the
    /// audio where ffmpeg is installed) and a plot of the PCA parameters, through the same
    /// runtime code the device runs.
    Animate(animate::AnimateArgs),
    /// Animate speech as it comes and send each frame's ARKit blendshapes to an avatar app over
    /// the VMC protocol (OSC over UDP: /VMC/Ext/Blend/Val, /VMC/Ext/Blend/Apply)
    Live(live::LiveArgs),
    /// Make an Ed25519 key pair for signing models: NAME.secret (keep it) and NAME.public (for
    /// the devices)
    Keygen(signing::KeygenArgs),
    /// Sign a model file with a secret key: devices that require it load it with
    /// `Model::from_bytes_signed`; it still loads everywhere else
    Sign(signing::SignArgs),
    /// Check a model's signature against a public key, as a device that requires it does; exits
    /// non-zero when it is missing or does not match
    Verify(signing::VerifyArgs),
    /// Write a model card (NAME.md) from a model file and the reports that made it.
    Card(card::CardArgs),
    /// Measure a model on real speech: each NAME.wav in the folders with its phone alignment
    /// (NAME.phones.tsv, .tsv, .TextGrid, .lab): p/b/m and pause closure, viseme class
    /// agreement, AUC, best lag, per clip and pooled with 95% bootstrap intervals.
    EvalSpeech(speech::EvalSpeechArgs),
    /// Quality against lookahead: models trained with different lookaheads (`corpus prepare
    /// --lookahead-ms`), each measured on real clips as `eval-speech` does and, if given, by its
    /// run's synthetic test MSE: curve.md, curve.json, curve.png.
    LookaheadCurve(speech::LookaheadCurveArgs),
    /// The main job on a bundled real clip: CMU ARCTIC a0009 and its real phone labels through
    /// the shipped multimodal model, as `animate` runs it.
    Demo(demo::DemoArgs),
    /// Compute MFSC features (log mel filterbank energies) of a WAV file, one CSV row per audio
    /// frame, with the runtime's own front-end.
    Features(features::FeaturesArgs),
}

/// Runs one parsed command: prints what it made and returns its error, if any.
pub fn run(command: Command) -> Result<(), CliError> {
    match command {
        #[cfg(feature = "train")]
        Command::Train(args) => args.run(),
        #[cfg(feature = "train")]
        Command::Eval(args) => args.run(),
        #[cfg(feature = "train")]
        Command::Study(args) => args.run(),
        Command::Corpus(args) => args.run(),
        Command::Convert(args) => args.run(),
        #[cfg(any(feature = "train", feature = "onnx"))]
        Command::Parity(args) => args.run(),
        Command::Animate(args) => args.run(),
        Command::Live(args) => args.run(),
        Command::Keygen(args) => args.run(),
        Command::Sign(args) => args.run(),
        Command::Verify(args) => args.run(),
        Command::Card(args) => args.run(),
        Command::EvalSpeech(args) => args.run(),
        Command::LookaheadCurve(args) => args.run(),
        Command::Demo(args) => args.run(),
        Command::Features(args) => args.run(),
    }
}

/// Writes `value` as pretty-printed JSON to `path`; a failed write names the file.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

/// Writes `bytes` to `path`; a failed write names the file.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), CliError> {
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

/// The smallest width or height `--frame` takes, px.
pub const MIN_FRAME_PX: f32 = 1.0;
/// The largest width or height `--frame` takes, px.
pub const MAX_FRAME_PX: f32 = 1e5;

/// Parses `--frame`: `WIDTHxHEIGHT` in px (`x` or `X`, spaces around the numbers allowed), each
/// finite and from [`MIN_FRAME_PX`] to [`MAX_FRAME_PX`].
pub fn parse_frame(s: &str) -> Result<(f32, f32), String> {
    let bad = || format!("`{s}`: expected WIDTHxHEIGHT in px, e.g. 640x480");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: f32 = w.trim().parse().map_err(|_| bad())?;
    let h: f32 = h.trim().parse().map_err(|_| bad())?;
    let fits = |v: f32| v.is_finite() && (MIN_FRAME_PX..=MAX_FRAME_PX).contains(&v);
    if !(fits(w) && fits(h)) {
        return Err(bad());
    }
    Ok((w, h))
}

// The value enums' variants carry `help = None`: their docs are for the library's readers, and
// `--help` lists the bare names (`[possible values: grid, savee]`), as it always has.

/// `corpus synth --preset`: which dataset to imitate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SynthPreset {
    /// GRID-like: six-word commands at 25 fps.
    #[value(help = None::<&str>)]
    Grid,
    /// SAVEE-like: sentences in seven emotions at 60 fps.
    #[value(help = None::<&str>)]
    Savee,
}

impl From<SynthPreset> for crate::data::synth::Preset {
    fn from(p: SynthPreset) -> Self {
        match p {
            SynthPreset::Grid => crate::data::synth::Preset::Grid,
            SynthPreset::Savee => crate::data::synth::Preset::Savee,
        }
    }
}

/// `--rest`: how the faces' lips rest in pauses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RestArg {
    /// The phones around a short pause hold the lips apart.
    #[value(help = None::<&str>)]
    Relaxed,
    /// The lips come together in pauses.
    #[value(help = None::<&str>)]
    Closed,
}

impl From<RestArg> for crate::data::synth::Rest {
    fn from(r: RestArg) -> Self {
        match r {
            RestArg::Relaxed => crate::data::synth::Rest::Relaxed,
            RestArg::Closed => crate::data::synth::Rest::Closed,
        }
    }
}

/// `corpus synth --text`: what the synthetic speakers say.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SynthText {
    /// GRID's six-word commands.
    #[value(help = None::<&str>)]
    Grid,
    /// Varied everyday English.
    #[value(help = None::<&str>)]
    Varied,
    /// Half of each.
    #[value(help = None::<&str>)]
    Mixed,
}

impl From<SynthText> for crate::data::synth::Text {
    fn from(t: SynthText) -> Self {
        match t {
            SynthText::Grid => crate::data::synth::Text::Grid,
            SynthText::Varied => crate::data::synth::Text::Varied,
            SynthText::Mixed => crate::data::synth::Text::Mixed,
        }
    }
}

/// `corpus import --format`: the layout of the dataset to import.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ImportFormat {
    /// GRID's layout.
    #[value(help = None::<&str>)]
    Grid,
    /// SAVEE's layout.
    #[value(help = None::<&str>)]
    Savee,
    /// A plain folder of NAME.wav files with phones and landmarks beside them.
    #[value(help = None::<&str>)]
    Folder,
}

impl From<ImportFormat> for crate::data::corpus::import::Format {
    fn from(f: ImportFormat) -> Self {
        use crate::data::corpus::import::Format;
        match f {
            ImportFormat::Grid => Format::Grid,
            ImportFormat::Savee => Format::Savee,
            ImportFormat::Folder => Format::Folder,
        }
    }
}

/// Parses `args` (the program name first) as `speechface` does; for the modules' tests.
#[cfg(test)]
pub(crate) fn parse(args: &[&str]) -> Result<Command, clap::Error> {
    Cli::try_parse_from(std::iter::once("speechface").chain(args.iter().copied()))
        .map(|c| c.command)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_parser_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn parse_frame_reads_width_and_height() {
        assert_eq!(parse_frame("150x150"), Ok((150.0, 150.0)));
        assert_eq!(parse_frame("640X480"), Ok((640.0, 480.0)));
        assert_eq!(parse_frame(" 2.5 x 1 "), Ok((2.5, 1.0)));
        assert_eq!(parse_frame("1x100000"), Ok((MIN_FRAME_PX, MAX_FRAME_PX)));
    }

    #[test]
    fn parse_frame_refuses_what_is_not_a_frame() {
        for s in [
            "", "640", "640x", "x480", "axb", "0x480", "640x0.5", "100001x1", "infxinf",
        ] {
            let e = parse_frame(s).unwrap_err();
            assert_eq!(
                e,
                format!("`{s}`: expected WIDTHxHEIGHT in px, e.g. 640x480")
            );
        }
        assert!(parse_frame("NaNx1").is_err());
        assert!(parse_frame("-5x5").is_err());
    }

    #[test]
    fn value_enums_map_onto_the_library() {
        use crate::data::corpus::import::Format;
        use crate::data::synth::{Preset, Rest, Text};
        assert_eq!(Preset::from(SynthPreset::Grid), Preset::Grid);
        assert_eq!(Preset::from(SynthPreset::Savee), Preset::Savee);
        assert_eq!(Rest::from(RestArg::Relaxed), Rest::Relaxed);
        assert_eq!(Rest::from(RestArg::Closed), Rest::Closed);
        assert_eq!(Text::from(SynthText::Grid), Text::Grid);
        assert_eq!(Text::from(SynthText::Varied), Text::Varied);
        assert_eq!(Text::from(SynthText::Mixed), Text::Mixed);
        assert_eq!(Format::from(ImportFormat::Grid), Format::Grid);
        assert_eq!(Format::from(ImportFormat::Savee), Format::Savee);
        assert_eq!(Format::from(ImportFormat::Folder), Format::Folder);
    }

    #[test]
    fn write_json_and_write_file_write_or_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.json");
        write_json(&path, &serde_json::json!({"k": [1, 2]})).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "{\n  \"k\": [\n    1,\n    2\n  ]\n}"
        );
        let bad = dir.path().join("missing").join("b.json");
        let e = write_json(&bad, &1).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: ", bad.display())), "{e}");
        let e = write_file(&bad, b"x").unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: ", bad.display())), "{e}");
        write_file(&dir.path().join("c"), b"xy").unwrap();
        assert_eq!(std::fs::read(dir.path().join("c")).unwrap(), b"xy");
    }

    #[test]
    fn unknown_commands_and_missing_ones_are_clap_errors() {
        use clap::error::ErrorKind;
        assert_eq!(
            parse(&["bogus"]).unwrap_err().kind(),
            ErrorKind::InvalidSubcommand
        );
        assert_eq!(
            parse(&[]).unwrap_err().kind(),
            ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
        );
        assert_eq!(
            parse(&["--version"]).unwrap_err().kind(),
            ErrorKind::DisplayVersion
        );
    }

    #[cfg(not(feature = "train"))]
    #[test]
    fn training_commands_need_the_train_feature() {
        use clap::error::ErrorKind;
        for c in ["train", "eval", "study"] {
            assert_eq!(
                parse(&[c]).unwrap_err().kind(),
                ErrorKind::InvalidSubcommand
            );
        }
    }
}
