//! The host tools' error type: every variant names the file and says what to do.

use std::path::PathBuf;

/// Errors of the host tools.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is not a WAV file hound can read.
    #[error("{}: not a readable WAV file ({source}); convert it with `sox IN -b 16 OUT.wav`", path.display())]
    Wav {
        /// The file.
        path: PathBuf,
        /// What the WAV reader said.
        source: hound::Error,
    },
    /// The WAV file's data chunk ends before the length its header declares.
    #[error(
        "{}: truncated WAV: the header declares {declared} samples but the data ends after {read}; \
         the file was cut short (re-export or re-copy it)",
        path.display()
    )]
    TruncatedWav {
        /// The file.
        path: PathBuf,
        /// Samples the header declares.
        declared: u64,
        /// Samples actually present.
        read: u64,
    },
    /// The WAV file has more than one channel.
    #[error(
        "{}: {channels} channels; speechface needs mono audio: `sox IN -c 1 OUT.wav` mixes it down",
        path.display()
    )]
    NotMono {
        /// The file.
        path: PathBuf,
        /// Its channel count.
        channels: u16,
    },
    /// The WAV file's sample format is not 8/16/24/32-bit integer or 32-bit float PCM.
    #[error("{}: unsupported sample format ({bits}-bit {format}); convert it with `sox IN -b 16 OUT.wav`", path.display())]
    SampleFormat {
        /// The file.
        path: PathBuf,
        /// Bits per sample.
        bits: u16,
        /// `integer` or `float`.
        format: &'static str,
    },
    /// A floating-point sample is NaN or infinite.
    #[error(
        "{}: sample {index} (at {seconds:.3} s) is {value}; the audio is corrupt: regenerate it",
        path.display()
    )]
    NonFiniteSample {
        /// The file.
        path: PathBuf,
        /// Index of the first bad sample.
        index: usize,
        /// Its time.
        seconds: f64,
        /// Its value (`NaN`, `inf` or `-inf`).
        value: f32,
    },
    /// The audio's sample rate is not the model's.
    #[error(
        "{}: {file} Hz audio, but the model was trained at {model} Hz: resample it \
         (`sox IN -r {model} OUT.wav`)",
        path.display()
    )]
    ModelRate {
        /// The audio file.
        path: PathBuf,
        /// Its rate.
        file: u32,
        /// The model's rate.
        model: u32,
    },
    /// The runtime refused the input or the configuration.
    #[error("{}: {source}", path.display())]
    Runtime {
        /// The file being processed.
        path: PathBuf,
        /// What the runtime said.
        source: speechface::Error,
    },
    /// An output could not be written.
    #[error("{}: {message}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A model that reads phones was given none.
    #[error(
        "{}: this {arch} model reads phone labels: pass `--phones ALIGN` (a TextGrid from MFA, \
         an HTK/HTS .lab, or a `start end PHONE` .tsv), or animate without phones using the \
         audio-only model {audio_only}",
        path.display()
    )]
    NeedsPhones {
        /// The model file.
        path: PathBuf,
        /// Its architecture.
        arch: &'static str,
        /// The audio-only model to use instead.
        audio_only: String,
    },
    /// Frames could not be sent.
    #[error("sending to {to}: {message}")]
    Network {
        /// The destination as given.
        to: String,
        /// What went wrong and what to do.
        message: String,
    },
    /// Phone labels could not be read.
    #[error(transparent)]
    Labels(#[from] crate::io::labels::LabelError),
    /// A model could not be re-encoded.
    #[error("{}: {source}", path.display())]
    Convert {
        /// The model file.
        path: PathBuf,
        /// What failed.
        source: crate::convert::ConvertError,
    },
}
