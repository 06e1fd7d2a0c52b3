//! `speechface features`: MFSC features of a WAV file as CSV.

use std::path::PathBuf;

use speechface::mfsc::MfscConfig;

use super::CliError;
use crate::data::features;
use crate::io::wav;

/// The flags of `speechface features`.
#[derive(clap::Args, Debug, Clone, PartialEq)]
pub struct FeaturesArgs {
    /// Mono WAV file (8000 … 48000 Hz; nothing is resampled).
    pub input: PathBuf,
    /// Video frame rate (GRID 25, SAVEE 60).
    #[arg(long, default_value_t = 25.0)]
    pub fps: f32,
    /// Audio frames per video frame (GRID 4, SAVEE 2).
    #[arg(long, default_value_t = 4)]
    pub ratio: u32,
    /// Number of mel bands.
    #[arg(long, default_value_t = 40)]
    pub bands: u16,
    /// Analysis window in milliseconds.
    #[arg(long, default_value_t = 25.0)]
    pub window_ms: f32,
    /// Lower filterbank edge in Hz.
    #[arg(long, default_value_t = 0.0)]
    pub f_lo: f32,
    /// Upper filterbank edge in Hz (default: half the sample rate).
    #[arg(long)]
    pub f_hi: Option<f32>,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

impl FeaturesArgs {
    /// The front-end's settings for audio at `sample_rate` Hz.
    pub fn config(&self, sample_rate: u32) -> MfscConfig {
        MfscConfig {
            sample_rate,
            fps: self.fps,
            ratio: self.ratio,
            bands: self.bands,
            window_ms: self.window_ms,
            f_lo: self.f_lo,
            f_hi: self.f_hi,
        }
    }

    /// Computes the features, writes the CSV and says what it did on standard error.
    pub fn run(self) -> Result<(), CliError> {
        let audio = wav::read(&self.input)?;
        let feats = features::compute(&audio, &self.config(audio.sample_rate))?;
        feats.write_csv(&self.out)?;
        eprintln!(
            "{}: {:.2} s at {} Hz -> {} frames x {} bands -> {}",
            self.input.display(),
            audio.seconds(),
            audio.sample_rate,
            feats.frames(),
            feats.bands,
            self.out.display()
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Command, parse};

    fn args(a: &[&str]) -> Result<FeaturesArgs, clap::Error> {
        parse(a).map(|c| match c {
            Command::Features(f) => f,
            _ => panic!("not features"),
        })
    }

    #[test]
    fn the_defaults_are_grids_settings() {
        let a = args(&["features", "a.wav", "--out", "a.csv"]).unwrap();
        assert_eq!(
            a,
            FeaturesArgs {
                input: "a.wav".into(),
                fps: 25.0,
                ratio: 4,
                bands: 40,
                window_ms: 25.0,
                f_lo: 0.0,
                f_hi: None,
                out: "a.csv".into(),
            }
        );
        assert_eq!(a.config(16000), MfscConfig::grid(16000));
    }

    #[test]
    fn every_flag() {
        let a = args(&[
            "features",
            "a.wav",
            "--out",
            "a.csv",
            "--fps",
            "60",
            "--ratio",
            "2",
            "--bands",
            "32",
            "--window-ms",
            "20",
            "--f-lo",
            "50",
            "--f-hi",
            "7000",
        ])
        .unwrap();
        assert_eq!(
            a.config(44100),
            MfscConfig {
                sample_rate: 44100,
                fps: 60.0,
                ratio: 2,
                bands: 32,
                window_ms: 20.0,
                f_lo: 50.0,
                f_hi: Some(7000.0),
            }
        );
        let e = args(&["features", "a.wav", "--out", "a.csv", "--bands", "70000"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation);
        let e = args(&["features", "a.wav"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::MissingRequiredArgument);
    }
}
