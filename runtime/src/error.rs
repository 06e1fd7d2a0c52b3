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
    /// The video frame rate is not a finite number above zero.
    InvalidFrameRate,
    /// The audio-to-video frame ratio is zero.
    InvalidRatio,
    /// The hop `round(R / (F·r))` comes out as zero samples: the frame rate times the ratio
    /// exceeds twice the sample rate.
    HopTooShort,
    /// The analysis window is not a finite duration giving at least two samples.
    InvalidWindow,
    /// The analysis window needs an FFT longer than [`MAX_FFT_LEN`].
    WindowTooLong {
        /// Window length in samples.
        window: u32,
        /// FFT length that window would need.
        fft_len: u32,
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
                "video frame rate must be a finite number above 0 (GRID: 25, SAVEE: 60)",
            ),
            Error::InvalidRatio => {
                f.write_str("audio-to-video frame ratio must be at least 1 (GRID: 4, SAVEE: 2)")
            }
            Error::HopTooShort => f.write_str(
                "hop round(R / (fps * ratio)) is zero samples: lower the frame rate or the ratio",
            ),
            Error::InvalidWindow => f.write_str(
                "analysis window must be a finite duration of at least two samples (default 25 ms)",
            ),
            Error::WindowTooLong { window, fft_len } => write!(
                f,
                "window of {window} samples needs a {fft_len}-point FFT, above the largest \
                 supported ({MAX_FFT_LEN}); shorten the window or lower the sample rate"
            ),
            Error::FftLenMismatch { required, compiled } => write!(
                f,
                "this configuration needs a {required}-point FFT but the extractor was built for \
                 {compiled} points: use Mfsc::<{required}>"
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
        }
    }
}

impl core::error::Error for Error {}
