//! MFSC: log mel-frequency spectral coefficients, the network's audio input.
//!
//! # Definition
//! Every implementation that follows these steps agrees with this one (the project's tests hold
//! it to a float64 reference and to kaldi's filterbank; see `docs/mfsc.md`).
//!
//! 1. **Input**: mono PCM at rate `R` (one of [`SUPPORTED_SAMPLE_RATES`]), `i16` (divided by
//!    32768) or `f32` in `[-1, 1)`.
//! 2. **Geometry**: video frame rate `F` and audio-to-video ratio `r` give the hop
//!    `H = round(R / (F·r))` samples; the window is `W = round(window_ms·R / 1000)` samples
//!    (25 ms by default); rounding is half away from zero.
//! 3. **Pre-emphasis** over the continuous signal: `y[n] = x[n] − 0.97·x[n−1]`, `x[−1] = 0`.
//! 4. **Framing**: audio frame `j` takes `y[j·H + ⌊H/2⌋ − ⌊W/2⌋ + n]` for `n = 0..W−1`, zero
//!    outside the signal, so audio frames `r·v … r·v+r−1` belong to video frame `v`, which
//!    starts at `v·r·H / R` seconds ([`VideoClock`]: the video frames' clock is the audio's, not
//!    the nominal `v / F`). A signal of `L` samples has `⌈L/H⌉` frames: the last is the one
//!    whose hop start `j·H` is inside it.
//! 5. **Window and spectrum**: symmetric Hamming window `0.54 − 0.46·cos(2πn/(W−1))`; zero-pad
//!    to `N`, the next power of two `≥ W`; power spectrum `|X[k]|²` for `k = 0..N/2`.
//! 6. **Filterbank**: `B` (40) triangular filters whose centres are equally spaced on the HTK mel
//!    scale `m(f) = 1127·ln(1 + f/700)`: `B + 2` points `p_0 = m(f_lo) … p_{B+1} = m(f_hi)`
//!    (`f_lo = 0`, `f_hi = R/2` by default), filter `b` rising linearly in mel from `p_{b−1}` to 1
//!    at `p_b` and falling to 0 at `p_{b+1}`. Bin `k` sits at `f = k·R/N`; the DC bin weighs 0.
//! 7. **Output**: `ln(max(E_b, 1e-10))` per band, with `E_b = Σ_k w_b(k)·|X[k]|²`.
//!
//! Z-score normalisation with training-set statistics is a separate step, not done here.
//!
//! # Numerics
//! Tables (window, filter weights) are computed once in `f64` with `libm` and stored as `f32`;
//! the per-frame work is `f32`, in a fixed order, with `libm::logf`, so the bits of every frame
//! are the same on every platform (the project's tests pin them). No heap: [`Mfsc`] holds its
//! whole state, its size fixed by the FFT length `N` it is compiled for.
//!
//! # Streaming
//! Pushing samples in chunks of any size (1, 37, 4096 …) yields exactly the frames, bit for bit,
//! of pushing the whole signal at once: frame `j` is computed when its last sample arrives (or
//! at [`Mfsc::finish`] for the frames that reach past the end). So the extractor's latency is
//! `⌊H/2⌋ + W − ⌊W/2⌋` samples after the hop start of a frame.

mod config;
mod extractor;
pub mod filterbank;
pub mod fixed;

pub use config::{
    ENERGY_FLOOR, Geometry, MAX_AUDIO_FPS, MAX_BANDS, MAX_FFT_LEN, MAX_FPS, MIN_FFT_LEN, MIN_FPS,
    MfscConfig, PREEMPHASIS, SUPPORTED_SAMPLE_RATES, VideoClock,
};
pub use extractor::{Frame, Mfsc, Repairs};
pub use fixed::MfscFixed;

/// A streaming front-end the [`Animator`](crate::animator::Animator) can run: [`Mfsc`] (`f32`,
/// the default) or [`MfscFixed`] (integers, for cores without an FPU). Sealed: the two are the
/// only ones.
pub trait FrontEnd: sealed::Sealed + Sized {
    /// The FFT length it is compiled for.
    const FFT_LEN: usize;
    #[doc(hidden)]
    fn checked(config: &MfscConfig) -> Result<Geometry, Error>;
    #[doc(hidden)]
    fn blank() -> Self;
    #[doc(hidden)]
    fn fill(&mut self, config: &MfscConfig, geometry: Geometry);
    /// Pushes 16-bit samples (see [`Mfsc::push_i16`]).
    fn push_i16(&mut self, samples: &[i16], on_frame: impl FnMut(Frame<'_>)) -> usize;
    /// Pushes `f32` samples (see [`Mfsc::push_f32`]).
    fn push_f32(&mut self, samples: &[f32], on_frame: impl FnMut(Frame<'_>)) -> usize;
    /// Ends the signal (see [`Mfsc::finish`]).
    fn finish(&mut self, on_frame: impl FnMut(Frame<'_>)) -> usize;
    /// Forgets the current signal (see [`Mfsc::reset`]).
    fn reset(&mut self);
    /// Builds it for `config` in place in `slot`, never moved (see [`Mfsc::new_in`]).
    fn new_in<'s>(slot: &'s mut Option<Self>, config: &MfscConfig) -> Result<&'s mut Self, Error> {
        let geometry = Self::checked(config)?;
        let m = slot.insert(Self::blank());
        m.fill(config, geometry);
        Ok(m)
    }
}

mod sealed {
    pub trait Sealed {}
    impl<const N: usize> Sealed for super::Mfsc<N> {}
    impl<const N: usize> Sealed for super::MfscFixed<N> {}
}

macro_rules! front_end {
    ($t:ident) => {
        impl<const N: usize> FrontEnd for $t<N> {
            const FFT_LEN: usize = N;
            fn checked(config: &MfscConfig) -> Result<Geometry, Error> {
                $t::<N>::checked(config)
            }
            fn blank() -> Self {
                $t::<N>::blank()
            }
            fn fill(&mut self, config: &MfscConfig, geometry: Geometry) {
                $t::<N>::fill(self, config, geometry)
            }
            fn push_i16(&mut self, samples: &[i16], on_frame: impl FnMut(Frame<'_>)) -> usize {
                $t::<N>::push_i16(self, samples, on_frame)
            }
            fn push_f32(&mut self, samples: &[f32], on_frame: impl FnMut(Frame<'_>)) -> usize {
                $t::<N>::push_f32(self, samples, on_frame)
            }
            fn finish(&mut self, on_frame: impl FnMut(Frame<'_>)) -> usize {
                $t::<N>::finish(self, on_frame)
            }
            fn reset(&mut self) {
                $t::<N>::reset(self)
            }
        }
    };
}
front_end!(Mfsc);
front_end!(MfscFixed);

use crate::Error;

/// A whole signal, for [`extract`].
#[derive(Debug, Clone, Copy)]
pub enum Samples<'a> {
    /// 16-bit PCM (divided by 32768).
    I16(&'a [i16]),
    /// Floating-point samples, nominally in `[-1, 1)`.
    F32(&'a [f32]),
}

impl Samples<'_> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        match self {
            Samples::I16(s) => s.len(),
            Samples::F32(s) => s.len(),
        }
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Computes every frame of a whole signal with the FFT length its configuration needs, calling
/// `on_frame` for each in order. Returns the samples repaired (see [`Mfsc`]'s "Bad samples").
///
/// A convenience for hosts: it places an [`Mfsc`] of the right size on the stack (up to about
/// 35 KB, for a 2048-point FFT). On a device, use `Mfsc::<N>` with the `N` of your configuration.
pub fn extract(
    config: &MfscConfig,
    samples: Samples<'_>,
    on_frame: impl FnMut(Frame<'_>),
) -> Result<Repairs, Error> {
    let geometry = config.geometry()?;
    if samples.is_empty() {
        return Err(Error::EmptyInput);
    }
    crate::with_fft_len!(geometry.fft_len, N => run::<N>(config, samples, on_frame)).unwrap_or(Err(
        Error::FftLenMismatch {
            required: geometry.fft_len as u32,
            compiled: 0,
        },
    ))
}

/// Evaluates `$body` with the constant `$n` bound to the FFT length `$len`, for every length the
/// front-end supports ([`MIN_FFT_LEN`](crate::mfsc::MIN_FFT_LEN) to
/// [`MAX_FFT_LEN`](crate::mfsc::MAX_FFT_LEN)): `Some(body)`, or `None` for any other length.
/// The one place where a run-time FFT length becomes the `N` of [`Mfsc`] and
/// [`Animator`](crate::animator::Animator), so that hosts and tests cover every size.
///
/// ```
/// use speechface::{animator::Animator, mfsc::MfscConfig};
/// let len = MfscConfig::grid(16_000).geometry().unwrap().fft_len;
/// let state = speechface::with_fft_len!(len, N => core::mem::size_of::<Animator<N>>());
/// assert!(state.is_some());
/// assert_eq!(speechface::with_fft_len!(4096, N => N), None);
/// ```
#[macro_export]
macro_rules! with_fft_len {
    ($len:expr, $n:ident => $body:expr) => {
        $crate::with_fft_len!(@arms $len, $n, $body; 8 16 32 64 128 256 512 1024 2048)
    };
    (@arms $len:expr, $n:ident, $body:expr; $($size:literal)*) => {
        match $len {
            $($size => {
                const $n: usize = $size;
                Some($body)
            })*
            _ => None,
        }
    };
}

#[inline(never)]
fn run<const N: usize>(
    config: &MfscConfig,
    samples: Samples<'_>,
    mut on_frame: impl FnMut(Frame<'_>),
) -> Result<Repairs, Error> {
    let mut mfsc = Mfsc::<N>::new(config)?;
    match samples {
        Samples::I16(s) => mfsc.push_i16(s, &mut on_frame),
        Samples::F32(s) => mfsc.push_f32(s, &mut on_frame),
    };
    mfsc.finish(&mut on_frame);
    Ok(mfsc.repairs())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speechlike(len: usize, rate: f32) -> Vec<f32> {
        // Harmonics of a gliding pitch with a syllable envelope plus a little noise.
        let mut seed = 12345u32;
        (0..len)
            .map(|n| {
                let t = n as f32 / rate;
                let f0 = 120.0 + 30.0 * libm::sinf(2.0 * core::f32::consts::PI * 1.5 * t);
                let env = 0.5 + 0.5 * libm::sinf(2.0 * core::f32::consts::PI * 4.0 * t);
                let mut v = 0.0;
                for h in 1..12 {
                    v += libm::sinf(2.0 * core::f32::consts::PI * f0 * h as f32 * t) / h as f32;
                }
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let noise = (seed >> 8) as f32 / (1 << 24) as f32 - 0.5;
                0.25 * env * v + 0.01 * noise
            })
            .collect()
    }

    fn frames_of<const N: usize>(
        cfg: &MfscConfig,
        x: &[f32],
        chunk: usize,
    ) -> Vec<(u64, Vec<u32>)> {
        let mut m = Mfsc::<N>::new(cfg).unwrap();
        let mut out = Vec::new();
        let mut collect =
            |f: Frame<'_>| out.push((f.index, f.bands.iter().map(|v| v.to_bits()).collect()));
        for c in x.chunks(chunk) {
            m.push_f32(c, &mut collect);
        }
        m.finish(&mut collect);
        out
    }

    #[test]
    fn built_in_place_it_computes_the_same_and_can_be_rebuilt() {
        let x = speechlike(5_000, 16_000.0);
        let cfg = MfscConfig::grid(16_000);
        let want = frames_of::<512>(&cfg, &x, 160);
        let mut slot = None;
        let mut out = Vec::new();
        {
            let m = Mfsc::<512>::new_in(&mut slot, &cfg).unwrap();
            let mut collect =
                |f: Frame<'_>| out.push((f.index, f.bands.iter().map(|v| v.to_bits()).collect()));
            for c in x.chunks(160) {
                m.push_f32(c, &mut collect);
            }
            m.finish(&mut collect);
        }
        assert_eq!(out, want);
        // Another configuration in the same slot; a wrong one leaves it as it was.
        let other = MfscConfig::savee(16_000);
        let m = Mfsc::<512>::new_in(&mut slot, &other).unwrap();
        assert_eq!(m.geometry().hop, 133);
        let e = Mfsc::<512>::new_in(&mut slot, &MfscConfig::grid(44_100)).map(|_| ());
        assert!(matches!(e, Err(Error::FftLenMismatch { .. })));
        assert_eq!(slot.as_ref().map(|m| m.geometry().hop), Some(133));
    }

    #[test]
    fn geometry_of_the_papers_settings() {
        let g = MfscConfig::grid(16_000).geometry().unwrap();
        assert_eq!(
            (g.hop, g.window, g.fft_len, g.offset),
            (160, 400, 512, 80 - 200)
        );
        let g = MfscConfig::savee(16_000).geometry().unwrap();
        assert_eq!((g.hop, g.window, g.fft_len), (133, 400, 512));
        let g = MfscConfig::grid(44_100).geometry().unwrap();
        assert_eq!((g.hop, g.window, g.fft_len), (441, 1103, 2048));
        let g = MfscConfig::grid(22_050).geometry().unwrap();
        assert_eq!((g.hop, g.window, g.fft_len), (221, 551, 1024)); // 220.5 rounds up
        let g = MfscConfig::savee(48_000).geometry().unwrap();
        assert_eq!((g.hop, g.window, g.fft_len), (400, 1200, 2048));
        let g = MfscConfig::grid(25_000).geometry().unwrap();
        assert_eq!((g.hop, g.window, g.fft_len), (250, 625, 1024));
        assert_eq!(g.frames_for(0), 0);
        assert_eq!(g.frames_for(1), 1);
        assert_eq!(g.frames_for(250), 1);
        assert_eq!(g.frames_for(251), 2);
    }

    #[test]
    fn every_supported_fft_length_computes_frames() {
        // One configuration per FFT length, MIN_FFT_LEN..=MAX_FFT_LEN, at 16 kHz: a window of 3/4
        // of the length. A 1 kHz tone must put its largest band where the filterbank centres it.
        let rate = 16_000.0;
        let tone: Vec<f32> = (0..8_000)
            .map(|n| 0.5 * libm::sinf(2.0 * core::f32::consts::PI * 1_000.0 * n as f32 / rate))
            .collect();
        let mut len = MIN_FFT_LEN;
        let mut lengths = 0;
        while len <= MAX_FFT_LEN {
            let window_ms = (len * 3 / 4) as f32 * 1000.0 / rate;
            let cfg = MfscConfig::grid(16_000)
                .with_window_ms(window_ms)
                .with_bands(if len < 64 { 4 } else { 40 });
            let g = cfg.geometry().unwrap();
            assert_eq!(g.fft_len, len);
            let (mut frames, mut peak) = (0, 0);
            extract(&cfg, Samples::F32(&tone), |f| {
                assert!(f.bands.iter().all(|e| e.is_finite()), "N = {len}");
                if f.index == 25 {
                    let max = f.bands.iter().copied().fold(f32::MIN, f32::max);
                    peak = f.bands.iter().position(|&e| e == max).unwrap();
                }
                frames += 1;
            })
            .unwrap();
            assert_eq!(frames, g.frames_for(tone.len() as u64), "N = {len}");
            if len >= 256 {
                // 40 HTK-mel bands over 0..8 kHz: 1 kHz (mel 1000) lies between the centres of
                // bands 13 and 14 (mel 970 and 1039).
                assert!(peak == 13 || peak == 14, "N = {len}: peak band {peak}");
            }
            assert!(crate::with_fft_len!(len, N => N == len).unwrap_or(false));
            lengths += 1;
            len *= 2;
        }
        assert_eq!(lengths, 9);
        assert_eq!(crate::with_fft_len!(MAX_FFT_LEN * 2, N => N), None);
        assert_eq!(crate::with_fft_len!(MIN_FFT_LEN / 2, N => N), None);
    }

    #[test]
    fn the_longest_window_is_that_of_the_largest_fft() {
        // 128 ms at 16 kHz is 2048 samples: accepted; 129 ms is refused, not computed.
        let ok = MfscConfig::grid(16_000).with_window_ms(128.0);
        assert_eq!(ok.geometry().unwrap().fft_len, MAX_FFT_LEN);
        let tone = [0.25f32; 4_000];
        assert!(extract(&ok, Samples::F32(&tone), |_| {}).is_ok());
        let long = MfscConfig::grid(16_000).with_window_ms(200.0);
        assert_eq!(long.geometry(), Err(Error::WindowTooLong { window: 3200 }));
        assert_eq!(
            extract(&long, Samples::F32(&tone), |_| {}).unwrap_err(),
            Error::WindowTooLong { window: 3200 }
        );
        let huge = MfscConfig::grid(16_000).with_window_ms(1e9);
        let e = huge.geometry().unwrap_err();
        assert_eq!(e, Error::WindowTooLong { window: u32::MAX });
        let text = format!("{e}");
        assert!(text.contains("2^32 samples or more"), "{text}");
        assert!(!text.contains("4294967295"), "{text}");
    }

    #[test]
    fn bad_configurations_are_refused_with_their_reason() {
        let e = |c: MfscConfig| c.geometry().unwrap_err();
        assert_eq!(
            e(MfscConfig::grid(16_001)),
            Error::UnsupportedSampleRate { rate: 16_001 }
        );
        assert_eq!(
            e(MfscConfig::new(16_000, f32::NAN, 4)),
            Error::InvalidFrameRate
        );
        assert_eq!(e(MfscConfig::new(16_000, 0.0, 4)), Error::InvalidFrameRate);
        assert_eq!(e(MfscConfig::new(16_000, 1e-9, 4)), Error::InvalidFrameRate);
        assert_eq!(e(MfscConfig::new(16_000, 25.0, 0)), Error::InvalidRatio);
        assert_eq!(e(MfscConfig::new(16_000, 0.99, 4)), Error::InvalidFrameRate);
        assert_eq!(
            e(MfscConfig::new(16_000, 241.0, 1)),
            Error::InvalidFrameRate
        );
        assert_eq!(
            e(MfscConfig::new(16_000, f32::INFINITY, 4)),
            Error::InvalidFrameRate
        );
        assert_eq!(e(MfscConfig::new(8_000, 240.0, 5)), Error::HopTooShort);
        assert_eq!(e(MfscConfig::new(8_000, 1.0, u32::MAX)), Error::HopTooShort);
        // The limits themselves are accepted: 1 fps (hop 1 s), 240 fps, 1000 audio frames/s.
        assert_eq!(
            MfscConfig::new(48_000, 1.0, 1).geometry().unwrap().hop,
            48_000
        );
        assert_eq!(
            MfscConfig::new(16_000, 240.0, 4).geometry().unwrap().hop,
            17
        );
        assert_eq!(
            MfscConfig::new(16_000, 200.0, 5).geometry().unwrap().hop,
            16
        );
        assert_eq!(
            e(MfscConfig::grid(16_000).with_window_ms(0.0)),
            Error::InvalidWindow
        );
        assert_eq!(
            e(MfscConfig::grid(16_000).with_window_ms(0.06)),
            Error::InvalidWindow
        );
        assert_eq!(
            e(MfscConfig::grid(16_000).with_window_ms(f32::INFINITY)),
            Error::InvalidWindow
        );
        assert_eq!(
            e(MfscConfig::grid(48_000).with_window_ms(100.0)),
            Error::WindowTooLong { window: 4800 }
        );
        assert_eq!(
            e(MfscConfig::grid(16_000).with_bands(0)),
            Error::InvalidBands { bands: 0 }
        );
        assert_eq!(
            e(MfscConfig::grid(16_000).with_bands(129)),
            Error::InvalidBands { bands: 129 }
        );
        assert!(matches!(
            e(MfscConfig::grid(16_000).with_freq_range(100.0, 9000.0)),
            Error::InvalidFrequencyRange { .. }
        ));
        assert!(matches!(
            e(MfscConfig::grid(16_000).with_freq_range(3000.0, 3000.0)),
            Error::InvalidFrequencyRange { .. }
        ));
        assert!(matches!(
            e(MfscConfig::grid(16_000).with_freq_range(f32::NAN, 3000.0)),
            Error::InvalidFrequencyRange { .. }
        ));
        assert_eq!(
            Mfsc::<1024>::new(&MfscConfig::grid(16_000)).err(),
            Some(Error::FftLenMismatch {
                required: 512,
                compiled: 1024
            })
        );
        let text = format!("{}", Error::UnsupportedSampleRate { rate: 16_001 });
        assert!(
            text.contains("16001") && text.contains("44100") && text.contains("sox"),
            "{text}"
        );
    }

    #[test]
    fn any_chunking_gives_the_same_bits() {
        for (cfg, len) in [
            (MfscConfig::grid(16_000), 9_001),
            (MfscConfig::savee(16_000), 5_000),
        ] {
            let x = speechlike(len, 16_000.0);
            let whole = frames_of::<512>(&cfg, &x, x.len());
            assert_eq!(
                whole.len() as u64,
                cfg.geometry().unwrap().frames_for(len as u64)
            );
            for chunk in [1, 2, 37, 160, 399, 4096] {
                assert_eq!(frames_of::<512>(&cfg, &x, chunk), whole, "chunk {chunk}");
            }
        }
        // A hop longer than the FFT (frames skip samples) streams the same way.
        let cfg = MfscConfig::new(16_000, 10.0, 1); // H = 1600, W = 400
        let x = speechlike(7_777, 16_000.0);
        let whole = frames_of::<512>(&cfg, &x, x.len());
        assert_eq!(whole.len(), 5);
        assert_eq!(frames_of::<512>(&cfg, &x, 13), whole);
    }

    #[test]
    fn i16_input_is_f32_input_divided_by_32768() {
        let cfg = MfscConfig::grid(16_000);
        let x: Vec<i16> = speechlike(3_000, 16_000.0)
            .iter()
            .map(|v| (v * 30000.0) as i16)
            .collect();
        let xf: Vec<f32> = x.iter().map(|&s| f32::from(s) / 32768.0).collect();
        let mut a = Vec::new();
        extract(&cfg, Samples::I16(&x), |f| {
            a.extend(f.bands.iter().map(|v| v.to_bits()))
        })
        .unwrap();
        let mut b = Vec::new();
        extract(&cfg, Samples::F32(&xf), |f| {
            b.extend(f.bands.iter().map(|v| v.to_bits()))
        })
        .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 19 * 40);
    }

    #[test]
    fn frames_carry_their_video_frame() {
        let cfg = MfscConfig::grid(16_000);
        let mut seen = Vec::new();
        extract(&cfg, Samples::F32(&speechlike(1_000, 16_000.0)), |f| {
            seen.push((f.index, f.video_frame, f.sub_frame))
        })
        .unwrap();
        assert_eq!(
            seen,
            [
                (0, 0, 0),
                (1, 0, 1),
                (2, 0, 2),
                (3, 0, 3),
                (4, 1, 0),
                (5, 1, 1),
                (6, 1, 2)
            ]
        );
    }

    #[test]
    fn bad_samples_are_repaired_locally_and_reported() {
        let cfg = MfscConfig::grid(16_000);
        let clean = speechlike(8_000, 16_000.0);
        let mut dirty = clean.clone();
        let mut zeroed = clean.clone();
        for (i, bad) in [
            (1_000, f32::NAN),
            (1_001, f32::INFINITY),
            (4_000, f32::NEG_INFINITY),
        ] {
            dirty[i] = bad;
            zeroed[i] = 0.0;
        }
        dirty[6_000] = 3.5;
        zeroed[6_000] = 1.0;
        let run = |x: &[f32]| {
            let mut out = Vec::new();
            let r = extract(&cfg, Samples::F32(x), |f| {
                assert!(f.bands.iter().all(|v| v.is_finite()));
                out.push((
                    f.repaired,
                    f.bands.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                ))
            });
            (r.unwrap(), out)
        };
        let (repairs, got) = run(&dirty);
        let (none, want) = run(&zeroed);
        assert_eq!(
            repairs,
            Repairs {
                non_finite: 3,
                clipped: 1
            }
        );
        assert_eq!(none, Repairs::default());
        // Same bits as if the bad samples had been 0 (or ±1 for the clipped one).
        assert!(got.iter().zip(&want).all(|(g, w)| g.1 == w.1));
        // Only frames whose window (or pre-emphasis) reaches a repaired sample are flagged.
        let g = cfg.geometry().unwrap();
        for (j, (flag, _)) in got.iter().enumerate() {
            let s = g.frame_start(j as u64) - 1;
            let e = s + g.window as i64 + 1;
            let hit = [1_000i64, 1_001, 4_000, 6_000]
                .iter()
                .any(|&t| t >= s && t < e);
            assert_eq!(*flag, hit, "frame {j}");
        }
        assert!(!want.iter().any(|f| f.0));
    }

    #[test]
    fn finish_resets_for_a_new_signal() {
        let cfg = MfscConfig::grid(16_000);
        let x = speechlike(2_345, 16_000.0);
        let mut m = Mfsc::<512>::new(&cfg).unwrap();
        let mut first = Vec::new();
        m.push_f32(&x, |f| first.push(f.bands.to_vec()));
        m.finish(|f| first.push(f.bands.to_vec()));
        assert_eq!(m.samples_pushed(), 0);
        let mut second = Vec::new();
        m.push_f32(&x, |f| second.push(f.bands.to_vec()));
        m.finish(|f| second.push(f.bands.to_vec()));
        assert_eq!(first, second);
        assert_eq!(first.len(), 15);
    }

    #[test]
    fn state_size_is_what_the_docs_say() {
        fn check<const N: usize>() {
            let size = core::mem::size_of::<Mfsc<N>>();
            let tables = 17 * N + 4 * MAX_BANDS;
            eprintln!("Mfsc<{N}>: {size} bytes");
            assert!(
                size >= tables && size <= tables + 160,
                "Mfsc<{N}>: {size} bytes"
            );
        }
        check::<512>();
        check::<1024>();
        check::<2048>();
    }

    #[test]
    fn empty_input_is_an_error() {
        assert_eq!(
            extract(&MfscConfig::grid(16_000), Samples::I16(&[]), |_| ()),
            Err(Error::EmptyInput)
        );
        // Streaming nothing simply yields nothing.
        let mut m = Mfsc::<512>::new(&MfscConfig::grid(16_000)).unwrap();
        assert_eq!(m.push_i16(&[], |_| ()), 0);
        assert_eq!(m.finish(|_| ()), 0);
    }

    #[test]
    fn silence_dc_and_nyquist_tones_land_where_they_should() {
        let cfg = MfscConfig::grid(16_000);
        let floor = libm::logf(ENERGY_FLOOR);
        extract(&cfg, Samples::I16(&[0; 1600]), |f| {
            assert!(f.bands.iter().all(|&v| v == floor))
        })
        .unwrap();
        // Bin N/2 (at R/2 ≥ f_hi) and bin 0 weigh nothing: microfft's packing of the Nyquist
        // value into bin 0's imaginary part must not leak into any band.
        let m = Mfsc::<512>::new(&cfg).unwrap();
        assert!((0..40).all(|b| m.weight(0, b) == 0.0 && m.weight(256, b) == 0.0));
        let loudest = |x: &[f32]| {
            let mut mid = Vec::new();
            extract(&cfg, Samples::F32(x), |f| {
                if f.index == 5 {
                    mid = f.bands.to_vec()
                }
            })
            .unwrap();
            (0..40).max_by(|&a, &b| mid[a].total_cmp(&mid[b])).unwrap()
        };
        let nyquist: Vec<f32> = (0..4000)
            .map(|n| if n % 2 == 0 { 0.5 } else { -0.5 })
            .collect();
        assert_eq!(
            loudest(&nyquist),
            39,
            "a tone at R/2 is loudest in the top band"
        );
        assert_eq!(
            loudest(&[0.5; 4000]),
            0,
            "DC (0.015 after pre-emphasis) in the lowest band"
        );
    }
}
