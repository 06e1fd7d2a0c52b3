//! `speechface`: the command-line front-end of the host tools.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use speechface::mfsc::MfscConfig;
use speechface_host::{features, wav};

mod demo;

/// speechface: speech-driven lower-face animation for microcontrollers — desktop tools.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the main job on a bundled real clip (CMU ARCTIC a0009). No face model is shipped yet,
    /// so for now this runs the audio front-end only and says so.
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

fn run(command: Command) -> Result<(), speechface_host::Error> {
    match command {
        Command::Demo { out } => demo::run(&out),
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
