//! The crate's error type.

use core::fmt;

use crate::mfsc::{MAX_BANDS, MAX_FFT_LEN, SUPPORTED_SAMPLE_RATES};

/// Everything that can go wrong in `speechface`. Each variant says what was wrong and, in its
/// `Display` text, what to do about it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Error {
    /// The audio sample rate is not one of [`SUPPORTED_SAMPLE_RATES`].
    UnsupportedSampleRate {
        /// The rate that was asked for, in Hz.
        rate: u32,
    },
    /// The video frame rate is not a number from [`MIN_FPS`](crate::mfsc::MIN_FPS) to
    /// [`MAX_FPS`](crate::mfsc::MAX_FPS) (1 to 240 frames per second).
    InvalidFrameRate,
    /// The audio-to-video frame ratio is zero.
    InvalidRatio,
    /// Audio frames would come more often than [`MAX_AUDIO_FPS`](crate::mfsc::MAX_AUDIO_FPS)
    /// times a second (`F·r` above 1000: a hop under 1 ms), or the hop `round(R / (F·r))` comes
    /// out as zero samples.
    HopTooShort,
    /// The analysis window is not a finite duration giving at least two samples.
    InvalidWindow,
    /// The analysis window is longer than [`MAX_FFT_LEN`] samples.
    WindowTooLong {
        /// Window length in samples (`u32::MAX` for any window at least that long).
        window: u32,
    },
    /// An [`Mfsc`](crate::mfsc::Mfsc) was instantiated with an FFT length other than the one its
    /// configuration needs (the next power of two at or above the window length).
    FftLenMismatch {
        /// The FFT length the configuration needs.
        required: u32,
        /// The FFT length the extractor was compiled for.
        compiled: u32,
    },
    /// The number of mel bands is zero or above [`MAX_BANDS`].
    InvalidBands {
        /// The number that was asked for.
        bands: u16,
    },
    /// The filterbank's frequency range is not `0 ≤ f_lo < f_hi ≤ R/2`.
    InvalidFrequencyRange {
        /// Lower edge asked for, in Hz.
        f_lo: f32,
        /// Upper edge asked for, in Hz.
        f_hi: f32,
        /// Half the sample rate, in Hz.
        nyquist: f32,
    },
    /// There were no samples to analyse.
    EmptyInput,
    /// The model file does not start with the magic bytes `SFMD`.
    ModelBadMagic,
    /// The model file's format version is not the one this runtime reads.
    ModelVersion {
        /// Version in the file.
        found: u16,
        /// Newest version this runtime reads (it reads every one from 1).
        supported: u16,
    },
    /// The model file is shorter than its header says.
    ModelTruncated {
        /// Bytes the header announces.
        expected: u32,
        /// Bytes there are.
        actual: u32,
    },
    /// The payload's CRC-32 is not the one stored in the header.
    ModelChecksum {
        /// CRC-32 in the header.
        stored: u32,
        /// CRC-32 of the payload.
        computed: u32,
    },
    /// The payload does not decode as a model.
    ModelCorrupt,
    /// The model decodes but its parts do not fit together.
    ModelInconsistent {
        /// What does not fit.
        what: &'static str,
    },
    /// A stored number is outside the loader's bounds (see the `model` module's "Bounded
    /// values"): so large or small that some input could make a landmark non-finite.
    ModelOutOfRange {
        /// Which numbers.
        what: &'static str,
    },
    /// A signature was required ([`Model::from_bytes_signed`](crate::model::Model)) but the
    /// file has none.
    ModelUnsigned,
    /// The file's signature is not the given public key's over its bytes: changed after signing,
    /// or signed with another key.
    ModelSignature,
    /// The model uses a layer or activation this runtime does not implement.
    UnsupportedOperator {
        /// Which.
        what: &'static str,
    },
    /// The model's sizes are outside what this runtime supports.
    UnsupportedPreset {
        /// Which size.
        what: &'static str,
    },
    /// A caller-provided buffer is too small.
    BufferTooSmall {
        /// Units needed (bytes for model files, `u32` words for scratch and workspaces).
        needed: u32,
        /// Units given.
        actual: u32,
    },
    /// An input has the wrong length for the model.
    InputMismatch {
        /// Which input.
        what: &'static str,
        /// Length the model needs.
        expected: u32,
        /// Length given.
        actual: u32,
    },
    /// A phone index is not one of the 41 symbols.
    UnknownPhone {
        /// The index.
        index: u8,
    },
    /// The forward pass asked for is not the model's precision (int8 vs f32).
    WrongPrecision,
    /// A phone event starts before the previous one.
    PhoneOutOfOrder,
    /// A phone event arrived after the animator had already used the frames it covers.
    PhoneTooLate {
        /// First video frame the event covers.
        frame: u64,
        /// First video frame whose phone is still open.
        open_from: u64,
    },
    /// More phone events are waiting than the animator's queue holds.
    PhoneQueueFull,
    /// A time is negative, not finite, or beyond 10⁹ s.
    InvalidTime,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::UnsupportedSampleRate { rate } => {
                write!(f, "unsupported sample rate {rate} Hz (supported: ")?;
                for (i, r) in SUPPORTED_SAMPLE_RATES.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{r}")?;
                }
                f.write_str(" Hz); resample the audio first, e.g. `sox in.wav -r 16000 out.wav`")
            }
            Error::InvalidFrameRate => f.write_str(
                "video frame rate must be from 1 to 240 frames per second (GRID: 25, SAVEE: 60)",
            ),
            Error::InvalidRatio => {
                f.write_str("audio-to-video frame ratio must be at least 1 (GRID: 4, SAVEE: 2)")
            }
            Error::HopTooShort => f.write_str(
                "more than 1000 audio frames per second (fps * ratio; a hop under 1 ms): lower the frame rate or the ratio",
            ),
            Error::InvalidWindow => f.write_str(
                "analysis window must be a finite duration of at least two samples (default 25 ms)",
            ),
            Error::WindowTooLong { window } => {
                if window == u32::MAX {
                    f.write_str("analysis window of 2^32 samples or more")?;
                } else {
                    write!(f, "analysis window of {window} samples")?;
                }
                write!(
                    f,
                    " is longer than the largest FFT supported ({MAX_FFT_LEN} points: 128 ms at \
                     16 kHz, 42 ms at 48 kHz); shorten the window (the paper uses 25 ms) or lower \
                     the sample rate"
                )
            }
            Error::FftLenMismatch { required, compiled } => write!(
                f,
                "this configuration needs a {required}-point FFT but the front-end was compiled \
                 for {compiled} points: instantiate Mfsc or Animator with N = {required}"
            ),
            Error::InvalidBands { bands } => {
                write!(
                    f,
                    "{bands} mel bands requested: use 1 to {MAX_BANDS} (the paper uses 40)"
                )
            }
            Error::InvalidFrequencyRange {
                f_lo,
                f_hi,
                nyquist,
            } => write!(
                f,
                "filterbank range {f_lo}..{f_hi} Hz is invalid: need 0 <= f_lo < f_hi <= {nyquist} Hz \
                 (half the sample rate)"
            ),
            Error::EmptyInput => f.write_str("no audio samples to analyse"),
            Error::ModelBadMagic => f.write_str(
                "not a speechface model (no `SFMD` magic): convert one with `speechface convert`",
            ),
            Error::ModelVersion { found, supported } => write!(
                f,
                "model format version {found}, but this runtime reads versions 1 to {supported}: \
                 convert the model again with the matching `speechface convert`"
            ),
            Error::ModelTruncated { expected, actual } => write!(
                f,
                "model file truncated: {actual} bytes of {expected}; copy or flash it again"
            ),
            Error::ModelChecksum { stored, computed } => write!(
                f,
                "model checksum mismatch (stored {stored:#010x}, computed {computed:#010x}): the \
                 file is damaged; copy or flash it again"
            ),
            Error::ModelCorrupt => f.write_str(
                "model payload does not decode: the file is damaged or was not written by \
                 `speechface convert`",
            ),
            Error::ModelInconsistent { what } => write!(
                f,
                "model is inconsistent ({what}); convert it again with `speechface convert`"
            ),
            Error::ModelOutOfRange { what } => write!(
                f,
                "model value out of range ({what}): no trained model comes near these limits; \
                 convert it again with `speechface convert`"
            ),
            Error::ModelUnsigned => f.write_str(
                "model is not signed, and a signature is required: sign it with `speechface \
                 sign MODEL --key KEY.secret`",
            ),
            Error::ModelSignature => f.write_str(
                "model signature does not match the public key: the file was changed after \
                 signing, or signed with another key; do not load it",
            ),
            Error::UnsupportedOperator { what } => {
                write!(f, "model uses an operator this runtime lacks: {what}")
            }
            Error::UnsupportedPreset { what } => {
                write!(f, "model size not supported by this runtime: {what}")
            }
            Error::BufferTooSmall { needed, actual } => write!(
                f,
                "buffer too small: {needed} needed, {actual} given (see the function's docs for \
                 the unit)"
            ),
            Error::InputMismatch {
                what,
                expected,
                actual,
            } => write!(f, "{what}: the model needs {expected}, got {actual}"),
            Error::UnknownPhone { index } => write!(
                f,
                "phone index {index} is not one of the 41 symbols (0..=40, see `phones`)"
            ),
            Error::WrongPrecision => f.write_str(
                "this forward pass does not match the model's precision: use forward_i8 for int8 \
                 models and forward_f32 for f32 models",
            ),
            Error::PhoneOutOfOrder => {
                f.write_str("phone events must be pushed in order of their start times")
            }
            Error::PhoneTooLate { frame, open_from } => write!(
                f,
                "phone event for video frame {frame} arrived after frames up to {open_from} were \
                 used: push phone events before the audio they cover"
            ),
            Error::PhoneQueueFull => f.write_str(
                "too many phone events waiting: push audio up to their start times first",
            ),
            Error::InvalidTime => {
                f.write_str("times must be finite, not negative and at most 1e9 s")
            }
        }
    }
}

impl core::error::Error for Error {}
