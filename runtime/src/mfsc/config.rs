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

    /// The video-frame clock of this geometry for audio at `sample_rate` Hz ([`VideoClock`]).
    pub const fn clock(&self, sample_rate: u32) -> VideoClock {
        VideoClock {
            frame_samples: (self.ratio * self.hop) as u32,
            sample_rate,
        }
    }
}

impl MfscConfig {
    /// The video-frame clock ([`VideoClock`]) of the configuration's geometry.
    pub fn clock(&self) -> Result<VideoClock, Error> {
        Ok(self.geometry()?.clock(self.sample_rate))
    }
}

/// The video-frame clock, taken from the audio: video frame `v` is audio frames
/// `r·v … r·v + r − 1`, so it covers samples `[v·r·H, (v + 1)·r·H)` and lasts `r·H / R` seconds.
///
/// The hop `H = round(R / (F·r))` is rounded to whole samples, so that period is the nominal
/// `1 / F` only where `F·r` divides `R` (16 kHz and 25 fps: 640 samples, 40 ms). Elsewhere the
/// two differ — 16 kHz and 60 fps: `r·H` = 266 samples, 16.625 ms against 16.667 ms, 0.25 % —
/// and times counted in nominal frames (`v / F`) drift from the audio by that fraction: 9 s an
/// hour. Every time of a video frame (its start, its centre, the frame a phone event or a time
/// falls in) is this clock's, on the host and on the device, so frames never drift from the
/// audio they come from.
///
/// Times are `f64` seconds; each is one rounding of an exact ratio of integers (for frames below
/// 2³⁶, 36 years at 60 fps), so where `F·r` divides `R` they have the bits of the nominal
/// `(v + ½) / F`.
///
/// ```
/// use speechface::mfsc::MfscConfig;
/// let grid = MfscConfig::grid(16_000).clock().unwrap();
/// assert_eq!(grid.centre(10), 10.5 / 25.0); // exact: 640 samples a frame
/// let savee = MfscConfig::savee(16_000).clock().unwrap();
/// assert_eq!(savee.frame_samples, 266);
/// // After an hour of audio, frame 216 541 is playing, not the nominal 216 000.
/// assert_eq!(savee.frame_at(3600.0), 216_541);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct VideoClock {
    /// Samples per video frame, `r·H` (below 50 000 for every accepted configuration: see
    /// [`MIN_FPS`]).
    pub frame_samples: u32,
    /// Audio sample rate `R`, Hz.
    pub sample_rate: u32,
}

impl VideoClock {
    /// The first sample of video frame `v`, `v·r·H` (saturating).
    pub const fn start_sample(&self, v: u64) -> u64 {
        v.saturating_mul(self.frame_samples as u64)
    }

    /// The video frame sample `n` belongs to, `⌊n / (r·H)⌋`.
    pub const fn frame_of_sample(&self, n: u64) -> u64 {
        match n.checked_div(self.frame_samples as u64) {
            Some(v) => v,
            None => 0,
        }
    }

    /// Seconds from the start of the signal to `samples` samples.
    fn seconds(&self, samples: f64) -> f64 {
        samples / f64::from(self.sample_rate)
    }

    /// Video frame `v`'s start, seconds: `v·r·H / R`.
    pub fn start(&self, v: u64) -> f64 {
        self.seconds(v as f64 * f64::from(self.frame_samples))
    }

    /// Video frame `v`'s centre, seconds: `(v + ½)·r·H / R`. The time the host and the animator
    /// give a frame, and the time its phone is read at.
    pub fn centre(&self, v: u64) -> f64 {
        self.seconds((v as f64 + 0.5) * f64::from(self.frame_samples))
    }

    /// The video frame period, seconds: `r·H / R`.
    pub fn period(&self) -> f64 {
        self.seconds(f64::from(self.frame_samples))
    }

    /// Video frames per second, `R / (r·H)`: the nominal `F` where `F·r` divides `R`, else
    /// close to it (60.150… at 16 kHz for 60 fps). The rate to play the frames at.
    pub fn rate(&self) -> f64 {
        f64::from(self.sample_rate) / f64::from(self.frame_samples)
    }

    /// How much longer a frame of this clock is than a nominal one at `fps`, as a fraction:
    /// `F·r·H / R − 1` (0 where the hop divides exactly; −0.0025 at 16 kHz and 60 fps). Nominal
    /// frame times `v / F` are off from the audio by about this fraction of the time elapsed:
    /// ahead of it where the drift is negative (the clock's frames are shorter), behind where it
    /// is positive.
    pub fn drift(&self, fps: f64) -> f64 {
        fps * f64::from(self.frame_samples) / f64::from(self.sample_rate) - 1.0
    }

    /// The video frame that contains time `t` (seconds): the `v` with
    /// `start(v) ≤ t < start(v + 1)`; 0 for times before the start (and NaN).
    pub fn frame_at(&self, t: f64) -> u64 {
        if t.is_nan() || t <= 0.0 || self.frame_samples == 0 {
            return 0;
        }
        let mut v = libm::floor(t / self.period()) as u64;
        while v > 0 && self.start(v) > t {
            v -= 1;
        }
        while v < u64::MAX && self.start(v + 1) <= t {
            v += 1;
        }
        v
    }

    /// The first video frame whose centre is at or after time `t` (seconds): the `v` with
    /// `centre(v − 1) < t ≤ centre(v)`: `t` lies in the first half of `v` or in the second half
    /// of the frame before, less than a period before `v`'s centre. A frame's phone is the one
    /// sounding at its centre, so this is the frame where a phone starting at `t` is first read.
    pub fn first_centre_from(&self, t: f64) -> u64 {
        if t.is_nan() || t <= 0.0 || self.frame_samples == 0 {
            return 0;
        }
        let mut v = libm::ceil(t / self.period() - 0.5).max(0.0) as u64;
        while v > 0 && self.centre(v - 1) >= t {
            v -= 1;
        }
        while v < u64::MAX && self.centre(v) < t {
            v += 1;
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frame rates the tests sweep: every whole rate from `MIN_FPS` to `MAX_FPS` and the
    /// NTSC ones.
    fn frame_rates() -> impl Iterator<Item = f32> {
        (1..=240)
            .map(|f| f as f32)
            .chain([23.976, 29.97, 59.94, 119.88])
    }

    /// Every configuration the front-end accepts at a sample rate in `SUPPORTED_SAMPLE_RATES`, a
    /// rate of `frame_rates` and a ratio of 1 to 8 (the presets use 4 and 2).
    fn accepted() -> impl Iterator<Item = (MfscConfig, Geometry)> {
        SUPPORTED_SAMPLE_RATES.into_iter().flat_map(|rate| {
            frame_rates().flat_map(move |fps| {
                (1..=8).filter_map(move |ratio| {
                    let c = MfscConfig::new(rate, fps, ratio);
                    c.geometry().ok().map(|g| (c, g))
                })
            })
        })
    }

    #[test]
    fn the_clock_is_the_audio_s_and_exactly_the_nominal_where_the_hop_divides() {
        let grid = MfscConfig::grid(16_000).clock().unwrap();
        assert_eq!(
            (grid.frame_samples, grid.rate(), grid.drift(25.0)),
            (640, 25.0, 0.0)
        );
        for v in [0u64, 1, 2, 77, 90_000, 1 << 30] {
            // The nominal times' bits: the golden outputs at 16 kHz and 25 fps stay.
            assert_eq!(
                grid.centre(v).to_bits(),
                ((v as f64 + 0.5) / 25.0).to_bits()
            );
            assert_eq!(grid.start(v).to_bits(), (v as f64 / 25.0).to_bits());
        }
        // The issue's settings: 133 samples at 16 kHz, 368 at 44.1 kHz, for 60 fps.
        let savee = MfscConfig::savee(16_000).clock().unwrap();
        assert_eq!(savee.frame_samples, 266);
        assert!((savee.drift(60.0) + 0.0025).abs() < 1e-12);
        assert!((savee.rate() - 16_000.0 / 266.0).abs() < 1e-12);
        let cd = MfscConfig::savee(44_100).clock().unwrap();
        assert_eq!(cd.frame_samples, 736);
        assert!((cd.drift(60.0) - 1.0 / 735.0).abs() < 1e-12);
        // Before: nominal times ran 150 ms a minute ahead at 16 kHz / 60 fps.
        let minute = savee.frame_at(60.0);
        assert!((minute as f64 / 60.0 - 60.0 - 0.15).abs() < 1.0 / 60.0);
        assert!((savee.start(minute) - 60.0).abs() < savee.period());
    }

    #[test]
    fn an_hour_of_streaming_stays_within_a_frame_at_every_accepted_setting() {
        const HOUR: u64 = 3600;
        let (mut configs, mut drifting, mut worst_before) = (0, 0, 0f64);
        for (c, g) in accepted() {
            configs += 1;
            let clock = g.clock(c.sample_rate);
            let rate = f64::from(c.sample_rate);
            let p = u64::from(clock.frame_samples);
            assert_eq!(p, (g.ratio * g.hop) as u64);
            let last = clock.frame_of_sample(HOUR * u64::from(c.sample_rate) - 1);
            // Frames spread over the hour, and its last.
            let frames = (0..64u64)
                .map(|i| i * last / 63)
                .chain([1, 2, last, last + 1]);
            for v in frames {
                // The k-th frame's time is the time of the audio it came from, samples
                // [v·r·H, (v + 1)·r·H): its centre, to rounding — well within half a frame.
                let audio_centre = (v * p) as f64 / rate + p as f64 / (2.0 * rate);
                let t = clock.centre(v);
                assert!((t - audio_centre).abs() < 1e-9, "{c:?} frame {v}");
                assert!((t - audio_centre).abs() < 0.5 * clock.period());
                assert_eq!(clock.start_sample(v), v * p);
                assert_eq!(clock.frame_of_sample(v * p), v);
                assert_eq!(clock.frame_of_sample(v * p + p - 1), v);
                // A time lands in the frame that contains it.
                let s = clock.start(v);
                assert!(s <= t && t < clock.start(v + 1), "{c:?} frame {v}");
                assert_eq!(clock.frame_at(s), v, "{c:?} start of {v}");
                assert_eq!(clock.frame_at(t), v, "{c:?} centre of {v}");
                assert_eq!(
                    clock.frame_at(clock.start(v + 1).next_down()),
                    v,
                    "{c:?} {v}"
                );
                // A phone starting at t is first read in the frame whose centre is the first at
                // or after t: the frame containing t or the next, less than a period later.
                assert_eq!(clock.first_centre_from(t), v, "{c:?} centre {v}");
                assert_eq!(clock.first_centre_from(t.next_up()), v + 1, "{c:?} {v}");
                assert_eq!(clock.first_centre_from(s), v, "{c:?} start {v}");
                for x in [s, t, 0.5 * (s + t), 0.5 * (t + clock.start(v + 1))] {
                    let w = clock.first_centre_from(x);
                    let at = clock.frame_at(x);
                    assert!(w == at || w == at + 1, "{c:?} {x}");
                    assert!(x <= clock.centre(w) && clock.centre(w) - x < clock.period());
                    assert!(w == 0 || clock.centre(w - 1) < x, "{c:?} {x}");
                    // In the first half of its frame it is read in that frame.
                    if x <= t {
                        assert_eq!(w, at, "{c:?} {x}");
                    }
                }
            }
            // The frame playing at the end of the hour is the audio's, within one frame; its
            // nominal time (v / F) is off by the drift: |d|·v frames.
            let end = clock.frame_at(HOUR as f64);
            assert!(
                (clock.start(end) - HOUR as f64).abs() < clock.period(),
                "{c:?}"
            );
            let fps = f64::from(c.fps);
            let before = (end as f64 / fps - clock.start(end)).abs() * fps;
            let d = clock.drift(fps);
            assert!(
                (before - d.abs() * end as f64).abs() < 1e-6 * end as f64,
                "{c:?}"
            );
            if d.abs() > 1e-9 {
                drifting += 1;
                worst_before = worst_before.max(before);
            }
        }
        assert_eq!(
            configs,
            9 * 1_625,
            "every whole and NTSC rate, ratios 1 to 8"
        );
        assert!(drifting > configs / 2, "most settings round the hop");
        assert!(
            worst_before > 1_000.0,
            "before: {worst_before} frames an hour"
        );
    }

    #[test]
    fn the_clock_takes_any_time() {
        let c = MfscConfig::savee(16_000).clock().unwrap();
        for t in [f64::NAN, f64::NEG_INFINITY, -1.0, -0.0, 0.0] {
            assert_eq!((c.frame_at(t), c.first_centre_from(t)), (0, 0), "{t}");
        }
        assert_eq!(c.frame_at(f64::INFINITY), u64::MAX);
        assert_eq!(c.first_centre_from(f64::INFINITY), u64::MAX);
        assert_eq!(c.frame_at(1e300), u64::MAX);
        assert_eq!(c.start_sample(u64::MAX), u64::MAX);
        let none = VideoClock {
            frame_samples: 0,
            sample_rate: 16_000,
        };
        assert_eq!((none.frame_at(5.0), none.frame_of_sample(5)), (0, 0));
    }
}
