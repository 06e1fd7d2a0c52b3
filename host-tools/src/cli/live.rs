//! `speechface live`: speech as it comes, as ARKit blendshapes over the VMC protocol.

use std::path::{Path, PathBuf};

use super::CliError;
use crate::animate::live;

/// The `input` that means standard input (raw signed 16-bit little-endian mono PCM).
pub const STDIN_INPUT: &str = "-";

/// The flags of `speechface live`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct LiveArgs {
    /// The model file (.sfm), e.g. models/tiny-audio-live.sfm (57.5 ms lookahead).
    pub model: PathBuf,
    /// A mono WAV at the model's sample rate, played in real time; or `-` for raw signed
    /// 16-bit little-endian mono PCM on standard input (e.g. from `arecord -f S16_LE -r
    /// 16000 -c 1 -t raw`).
    pub input: PathBuf,
    /// Where the VMC receiver listens, HOST:PORT.
    #[arg(long, default_value = "127.0.0.1:39539")]
    pub to: String,
    /// Read the WAV as fast as possible instead of at its own pace.
    #[arg(long)]
    pub fast: bool,
    /// Phone alignment, for models that read phones (with a WAV only).
    #[arg(long)]
    pub phones: Option<PathBuf>,
    /// Samples per push into the animator (default: 10 ms).
    #[arg(long)]
    pub chunk: Option<usize>,
}

/// Where `live` reads the audio given as `input`: standard input for [`STDIN_INPUT`], else the
/// WAV file.
pub fn source_of(input: &Path) -> live::Input {
    if input.as_os_str() == STDIN_INPUT {
        live::Input::Stdin
    } else {
        live::Input::Wav(input.to_path_buf())
    }
}

impl LiveArgs {
    /// The streaming options these flags ask for (real time unless `--fast`).
    pub fn options(&self) -> live::Options {
        live::Options {
            to: self.to.clone(),
            realtime: !self.fast,
            phones: self.phones.clone(),
            chunk: self.chunk,
        }
    }

    /// Streams the audio to the receiver and prints what it sent.
    pub fn run(self) -> Result<(), CliError> {
        let s = live::live(&self.model, &source_of(&self.input), &self.options())?;
        println!(
            "sent {} frames ({} bytes) of VMC blendshapes to {} from {:.2} s of audio, lookahead {} ms",
            s.frames, s.bytes, s.to, s.audio_seconds, s.lookahead_ms
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    fn args(a: &[&str]) -> LiveArgs {
        match parse(a).unwrap() {
            Command::Live(l) => l,
            _ => panic!("not live"),
        }
    }

    #[test]
    fn defaults_and_flags() {
        let a = args(&["live", "m.sfm", "-"]);
        assert_eq!(
            a,
            LiveArgs {
                model: "m.sfm".into(),
                input: "-".into(),
                to: "127.0.0.1:39539".into(),
                fast: false,
                phones: None,
                chunk: None,
            }
        );
        assert!(a.options().realtime);
        let a = args(&[
            "live",
            "m.sfm",
            "a.wav",
            "--to",
            "10.0.0.2:1",
            "--fast",
            "--phones",
            "a.lab",
            "--chunk",
            "80",
        ]);
        assert_eq!(a.to, "10.0.0.2:1");
        assert_eq!(
            (a.phones.clone(), a.chunk),
            (Some("a.lab".into()), Some(80))
        );
        let o = a.options();
        assert!(!o.realtime);
        assert_eq!((o.to.as_str(), o.chunk), ("10.0.0.2:1", Some(80)));
    }

    #[test]
    fn a_dash_is_standard_input() {
        assert_eq!(source_of(Path::new("-")), live::Input::Stdin);
        assert_eq!(
            source_of(Path::new("a.wav")),
            live::Input::Wav("a.wav".into())
        );
        assert_eq!(source_of(Path::new("./-")), live::Input::Wav("./-".into()));
        assert_eq!(source_of(Path::new("--")), live::Input::Wav("--".into()));
    }

    #[test]
    fn refuses_a_missing_input() {
        let e = parse(&["live", "m.sfm"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::MissingRequiredArgument);
    }
}
