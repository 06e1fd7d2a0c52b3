//! The HTK mel scale and the triangular filterbank, tabulated per FFT bin.
//!
//! Each bin `k` (at `f = k·R/N`) whose mel value lies strictly between the lower edge `p_0` and
//! the upper edge `p_{B+1}` falls into one segment `[p_i, p_{i+1})` between two consecutive
//! filter points. There it weighs `1 − w` for the filter centred on `p_i` (band `i − 1`, when
//! `i ≥ 1`) and `w = (m − p_i)/(p_{i+1} − p_i)` for the filter centred on `p_{i+1}` (band `i`,
//! when `i < B`). So one segment index and one weight per bin describe the whole filterbank.
//! The tables are computed in `f64` and stored as `f32`.

/// Marks a bin outside the filterbank (the DC bin, and bins at or beyond its edges).
pub(crate) const NO_SEGMENT: u8 = u8::MAX;

/// HTK mel scale: `m(f) = 1127·ln(1 + f/700)`.
pub fn hz_to_mel(hz: f64) -> f64 {
    1127.0 * libm::log(1.0 + hz / 700.0)
}

/// Inverse of [`hz_to_mel`]: `f(m) = 700·(e^(m/1127) − 1)`.
pub fn mel_to_hz(mel: f64) -> f64 {
    700.0 * (libm::exp(mel / 1127.0) - 1.0)
}

/// Fills `segment[k]` and `rise[k]` for bins `k = 0..=fft_len/2` (both slices must hold at least
/// that many entries; shorter slices are filled as far as they go).
pub(crate) fn tabulate(
    segment: &mut [u8],
    rise: &mut [f32],
    fft_len: usize,
    sample_rate: u32,
    bands: usize,
    f_lo: f64,
    f_hi: f64,
) {
    let mel_lo = hz_to_mel(f_lo);
    let mel_hi = hz_to_mel(f_hi);
    // B + 2 points equally spaced in mel: p_0 = mel_lo, p_1 … p_B the centres, p_{B+1} = mel_hi.
    let delta = (mel_hi - mel_lo) / (bands as f64 + 1.0);
    let point = |i: usize| mel_lo + i as f64 * delta;
    let bin_hz = f64::from(sample_rate) / fft_len as f64;
    for (k, (seg, w)) in segment
        .iter_mut()
        .zip(rise.iter_mut())
        .enumerate()
        .take(fft_len / 2 + 1)
    {
        *seg = NO_SEGMENT;
        *w = 0.0;
        if k == 0 {
            continue; // the DC bin weighs 0
        }
        let m = hz_to_mel(k as f64 * bin_hz);
        if !(m > mel_lo && m < mel_hi) {
            continue;
        }
        let guess = libm::floor((m - mel_lo) / delta);
        let mut i = if guess <= 0.0 {
            0
        } else {
            (guess as usize).min(bands)
        };
        // Make p_i ≤ m < p_{i+1} exact in spite of rounding in the division.
        while i > 0 && m < point(i) {
            i -= 1;
        }
        while i < bands && m >= point(i + 1) {
            i += 1;
        }
        let lower = point(i);
        let upper = if i == bands { mel_hi } else { point(i + 1) };
        *seg = i as u8;
        *w = ((m - lower) / (upper - lower)) as f32;
    }
}

/// The weight of bin `k` in band `band` (0-based) as tabulated: for tests and inspection.
#[cfg(test)]
pub(crate) fn weight(segment: &[u8], rise: &[f32], k: usize, band: usize) -> f32 {
    let (Some(&s), Some(&w)) = (segment.get(k), rise.get(k)) else {
        return 0.0;
    };
    if s == NO_SEGMENT {
        return 0.0;
    }
    let s = usize::from(s);
    if s == band + 1 {
        1.0 - w
    } else if s == band {
        w
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mel_scale_round_trips_and_matches_htk() {
        // HTK's 2595·log10(1 + f/700) is the same scale: 2595/ln(10) ≈ 1127.0.
        for f in [0.0, 100.0, 700.0, 1000.0, 4000.0, 8000.0, 24000.0] {
            let m = hz_to_mel(f);
            assert!((mel_to_hz(m) - f).abs() < 1e-6 * (1.0 + f));
            let htk = 2595.0 * libm::log10(1.0 + f / 700.0);
            assert!((m - htk).abs() < 1e-3 * (1.0 + m), "{f} Hz: {m} vs {htk}");
        }
        assert!((hz_to_mel(700.0) - 1127.0 * core::f64::consts::LN_2).abs() < 1e-9);
    }

    fn tables(n: usize, rate: u32, bands: usize, lo: f64, hi: f64) -> (Vec<u8>, Vec<f32>) {
        let mut s = vec![0u8; n];
        let mut r = vec![0f32; n];
        tabulate(&mut s, &mut r, n, rate, bands, lo, hi);
        (s, r)
    }

    #[test]
    fn interior_bins_weigh_one_in_total() {
        let (s, r) = tables(512, 16_000, 40, 0.0, 8000.0);
        let p1 = mel_to_hz(hz_to_mel(8000.0) / 41.0);
        let p40 = mel_to_hz(hz_to_mel(8000.0) * 40.0 / 41.0);
        for k in 0..=256 {
            let f = k as f64 * 16_000.0 / 512.0;
            let total: f32 = (0..40).map(|b| weight(&s, &r, k, b)).sum();
            if f > p1 && f < p40 {
                assert!((total - 1.0).abs() < 1e-6, "bin {k}: {total}");
            }
            for b in 0..40 {
                let w = weight(&s, &r, k, b);
                assert!((0.0..=1.0).contains(&w), "bin {k} band {b}: {w}");
            }
        }
        assert_eq!(s[0], NO_SEGMENT, "DC weighs nothing");
        assert_eq!(
            (0..40).map(|b| weight(&s, &r, 256, b)).sum::<f32>(),
            0.0,
            "Nyquist = f_hi"
        );
    }

    #[test]
    fn triangles_are_linear_in_mel_and_peak_at_their_centres() {
        let (s, r) = tables(4096, 16_000, 10, 300.0, 6000.0);
        let (lo, hi) = (hz_to_mel(300.0), hz_to_mel(6000.0));
        let delta = (hi - lo) / 11.0;
        for k in 1..=2048 {
            let m = hz_to_mel(k as f64 * 16_000.0 / 4096.0);
            for b in 0..10 {
                let c = lo + (b as f64 + 1.0) * delta;
                let expect = (1.0 - (m - c).abs() / delta).max(0.0);
                let got = f64::from(weight(&s, &r, k, b));
                assert!(
                    (got - expect).abs() < 1e-6,
                    "bin {k} band {b}: {got} vs {expect}"
                );
            }
        }
    }

    #[test]
    fn bins_outside_the_range_weigh_nothing() {
        let (s, r) = tables(1024, 44_100, 40, 1000.0, 5000.0);
        for k in 0..=512 {
            let f = k as f64 * 44_100.0 / 1024.0;
            if f <= 1000.0 || f >= 5000.0 {
                assert_eq!(s[k], NO_SEGMENT, "bin {k} at {f} Hz");
                assert_eq!(r[k], 0.0);
            }
        }
    }
}
