//! MFSC configuration and the frame geometry derived from it.

use crate::Error;

/// Sample rates the front-end accepts, in Hz. Audio at any other rate must be resampled by the
/// caller: nothing is resampled silently.
pub const SUPPORTED_SAMPLE_RATES: [u32; 9] = [
    8_000, 11_025, 16_000, 22_050, 24_000, 25_000, 32_000, 44_100, 48_000,
];

/// The largest FFT the front-end supports: a window of up to 128 ms at 16 kHz, 46.4 ms at
/// 44.1 kHz, 42.6 ms at 48 kHz. It matches the FFT tables the runtime compiles (microfft's
/// `size-2048`), and [`crate::with_fft_len!`] has an arm for every length up to it.
pub const MAX_FFT_LEN: usize = 2048;

/// The lowest video frame rate accepted, frames per second. With it, every size the runtime
/// derives from a configuration (hop, `ratio · hop`, window spans in samples) stays far below
/// `u32::MAX`, so all size arithmetic is exact on 32-bit targets.
pub const MIN_FPS: f32 = 1.0;

/// The highest video frame rate accepted, frames per second. It bounds the network's work per
/// second of audio: at most `MAX_FPS` network runs (GRID runs 25, SAVEE 60).
pub const MAX_FPS: f32 = 240.0;

/// The most audio frames per second (`fps · ratio`) accepted: a hop of at least 1 ms. It bounds
/// the front-end's work per second of audio to `MAX_AUDIO_FPS` FFTs.
pub const MAX_AUDIO_FPS: f32 = 1000.0;

/// The smallest FFT the front-end supports.
pub const MIN_FFT_LEN: usize = 8;

/// The largest number of mel bands.
pub const MAX_BANDS: usize = 128;

/// Pre-emphasis coefficient: `y[n] = x[n] − 0.97·x[n−1]`.
pub const PREEMPHASIS: f32 = 0.97;

/// Floor applied to band energies before the logarithm: `ln(max(E, 1e-10))`.
pub const ENERGY_FLOOR: f32 = 1e-10;

/// How to compute MFSC frames. Every field is public; [`MfscConfig::geometry`] checks them.
///
/// The presets [`MfscConfig::grid`] and [`MfscConfig::savee`] give the paper's two settings.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MfscConfig {
    /// Audio sample rate `R` in Hz; one of [`SUPPORTED_SAMPLE_RATES`].
    pub sample_rate: u32,
    /// Video frame rate `F` in frames per second (GRID 25, SAVEE 60).
    pub fps: f32,
    /// Audio frames per video frame `r` (GRID 4, SAVEE 2).
    pub ratio: u32,
    /// Number of mel bands (the paper: 40).
    pub bands: u16,
    /// Analysis window length in milliseconds (default 25).
    pub window_ms: f32,
    /// Lower edge of the filterbank in Hz (default 0).
    pub f_lo: f32,
    /// Upper edge of the filterbank in Hz; `None` means half the sample rate.
    pub f_hi: Option<f32>,
}

impl MfscConfig {
    /// A configuration with the defaults: 40 bands, 25 ms window, 0 Hz to `R/2`.
    pub const fn new(sample_rate: u32, fps: f32, ratio: u32) -> Self {
        MfscConfig {
            sample_rate,
            fps,
            ratio,
            bands: 40,
            window_ms: 25.0,
            f_lo: 0.0,
            f_hi: None,
        }
    }

    /// The GRID setting of the paper: 25 video frames per second, 4 audio frames per video frame.
    pub const fn grid(sample_rate: u32) -> Self {
        Self::new(sample_rate, 25.0, 4)
    }

    /// The SAVEE setting of the paper: 60 video frames per second, 2 audio frames per video frame.
    pub const fn savee(sample_rate: u32) -> Self {
        Self::new(sample_rate, 60.0, 2)
    }

    /// The same configuration with `bands` mel bands.
    pub const fn with_bands(mut self, bands: u16) -> Self {
        self.bands = bands;
        self
    }

    /// The same configuration with a window of `window_ms` milliseconds.
    pub const fn with_window_ms(mut self, window_ms: f32) -> Self {
        self.window_ms = window_ms;
        self
    }

    /// The same configuration with the filterbank spanning `f_lo` to `f_hi` Hz.
    pub const fn with_freq_range(mut self, f_lo: f32, f_hi: f32) -> Self {
        self.f_lo = f_lo;
        self.f_hi = Some(f_hi);
        self
    }

    /// The upper filterbank edge in Hz, `R/2` when not set.
    pub fn f_hi_hz(&self) -> f32 {
        match self.f_hi {
            Some(f) => f,
            None => self.sample_rate as f32 / 2.0,
        }
    }

    /// Checks the configuration and derives the frame geometry from it.
    pub fn geometry(&self) -> Result<Geometry, Error> {
        let rate = self.sample_rate;
        if !SUPPORTED_SAMPLE_RATES.contains(&rate) {
            return Err(Error::UnsupportedSampleRate { rate });
        }
        if !(self.fps >= MIN_FPS && self.fps <= MAX_FPS) {
            return Err(Error::InvalidFrameRate);
        }
        if self.ratio == 0 {
            return Err(Error::InvalidRatio);
        }
        // In f64 the product is exact; `ratio` may be any u32.
        if f64::from(self.fps) * f64::from(self.ratio) > f64::from(MAX_AUDIO_FPS) {
            return Err(Error::HopTooShort);
        }
        let r = f64::from(rate);
        // H = round(R / (F·r)), ties away from zero.
        let hop = libm::round(r / (f64::from(self.fps) * f64::from(self.ratio)));
        if hop < 1.0 {
            return Err(Error::HopTooShort);
        }
        // fps ≥ 1 and ratio ≥ 1 give hop ≤ R + ½ ≤ 48 000, and fps · ratio ≤ 1000 gives
        // ratio ≤ 1000, so ratio · hop ≤ R / fps + ratio / 2 < 50 000 samples.
        if !(self.window_ms.is_finite() && self.window_ms > 0.0) {
            return Err(Error::InvalidWindow);
        }
        // W = round(window_ms·R / 1000): the product is exact in f64, so 25 ms at 44.1 kHz is the
        // exact tie 1102.5 and rounds away from zero to 1103.
        let window = libm::round(f64::from(self.window_ms) * r / 1000.0);
        if window < 2.0 {
            return Err(Error::InvalidWindow);
        }
        if window > MAX_FFT_LEN as f64 {
            let window = if window >= f64::from(u32::MAX) {
                u32::MAX
            } else {
                window as u32
            };
            return Err(Error::WindowTooLong { window });
        }
        // Both are now positive integers that fit in 32 bits, and the window in the largest FFT.
        let hop = hop as usize;
        let window = window as usize;
        let fft_len = window.next_power_of_two().max(MIN_FFT_LEN);
        let bands = usize::from(self.bands);
        if bands == 0 || bands > MAX_BANDS {
            return Err(Error::InvalidBands { bands: self.bands });
        }
        let nyquist = rate as f32 / 2.0;
        let f_hi = self.f_hi_hz();
        if !(self.f_lo >= 0.0 && self.f_lo < f_hi && f_hi <= nyquist) {
            return Err(Error::InvalidFrequencyRange {
                f_lo: self.f_lo,
                f_hi,
                nyquist,
            });
        }
        Ok(Geometry {
            hop,
            window,
            fft_len,
            offset: (hop / 2) as isize - (window / 2) as isize,
            ratio: self.ratio as usize,
            bands,
        })
    }
}

/// Frame geometry derived from an [`MfscConfig`] (all lengths in samples).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Geometry {
    /// Hop `H` between audio frames.
    pub hop: usize,
    /// Analysis window length `W`.
    pub window: usize,
    /// FFT length `N`: the next power of two at or above `W`.
    pub fft_len: usize,
    /// Where frame `j` starts relative to `j·H`: `⌊H/2⌋ − ⌊W/2⌋`.
    pub offset: isize,
    /// Audio frames per video frame `r`.
    pub ratio: usize,
    /// Number of mel bands.
    pub bands: usize,
}

impl Geometry {
    /// Number of audio frames a signal of `len` samples gives: the frames whose hop start `j·H`
    /// lies inside the signal, `⌈len / H⌉`.
    pub const fn frames_for(&self, len: u64) -> u64 {
        len.div_ceil(self.hop as u64)
    }

    /// Index of the first sample of frame `j` (negative before the signal starts).
    pub const fn frame_start(&self, j: u64) -> i64 {
        j as i64 * self.hop as i64 + self.offset as i64
    }
}
