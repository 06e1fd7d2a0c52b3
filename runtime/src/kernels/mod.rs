//! The inner loops of the network and of the MFSC front-ends, each twice:
//! [`reference`](mod@reference), written for clarity, and [`fast`], the one the runtime runs,
//! written for speed. They agree bit for bit (tests below and the firmware example's self-test
//! compare them on random data; the firmware's MFSC hashes compare the integer front-end's loops
//! with the host's on every core), including the `f32` kernels: the fast ones change which outputs
//! are computed together, never the order in which one output's terms are added. The integer
//! front-end's arithmetic (`mfsc::MfscFixed`) is defined here too: [`reference::mulw`],
//! [`reference::fft_fixed`], [`reference::split_fixed`], [`reference::band_run_fixed`].
//!
//! # Layouts
//! - Dense weights `[out][in]` row-major (one output channel's weights contiguous); int8 as the
//!   bytes of `i8`, `f32` as little-endian bytes (read in place from flash, no alignment needed).
//! - Convolutions position-major: input `[length][channels]`, weights
//!   `[filters][kernel][channels]`, output `[length − kernel + 1][filters]` (no padding, stride
//!   1): each output is a dot product of `kernel · channels` contiguous values.
//!
//! Lengths are checked by the callers (the model loader and [`crate::network`]); a kernel given
//! inconsistent lengths computes over the overlap and never panics.
//!
//! # Modules
//! - [`reference`](mod@reference): the definitions.
//! - [`fast`]: what the runtime calls; it picks, per kernel and target, one of the forms below or
//!   its own plain-Rust loop.
//! - [`arm`]: every Arm `asm!` block: the int8 DSP instructions and word loops (Armv7E-M), the
//!   MFSC front-end's FPU loops, and [`arm::fixed`], the integer front-end's loops.
//! - `x86` (x86-64 builds): the portable int8 row loop compiled for AVX2 and AVX-512, picked at
//!   run time.
//! - [`dsp`]: the int8 kernels written for the DSP instructions, their structure written once
//!   over [`dsp::Isa`]: the instructions ([`arm`]) on Arm with the `dsp` feature, their
//!   plain-Rust [`models`] elsewhere (so the structure is tested on any host against the
//!   reference).
//! - [`simd32`]: the instructions' interface ([`simd32::Simd32`]) that [`arm`] and [`models`]
//!   implement and [`dsp`] runs.
//! - [`portable`]: the plain-Rust int8 row loops.
//!
//! The imports go one way: `fast` → `dsp`, `arm`, `x86`, `portable`; `dsp` → `arm` or `models`;
//! `arm`, `models` and `dsp` → `simd32`; `x86` → `portable`; all of them → `reference` and this
//! module.

pub mod arm;
pub mod dsp;
pub mod fast;
pub mod models;
pub mod portable;
pub mod reference;
pub mod simd32;
#[cfg(target_arch = "x86_64")]
pub mod x86;

/// The length of `len` positions max-pooled with windows of `pool` at steps of `stride`:
/// `(len − pool) / stride + 1`, one when `len < pool` (the window reaches past the end), and
/// `stride` 0 taken as 1. The one formula the loader, the network, the kernels and the host use.
#[inline]
pub const fn pooled_len(len: usize, pool: usize, stride: usize) -> usize {
    let stride = if stride == 0 { 1 } else { stride };
    len.saturating_sub(pool) / stride + 1
}

/// A value on an 8-byte boundary: the integer front-end's tables and buffers, which the Armv7E-M
/// loops read as words and pairs of words ([`arm::fixed`] declines unaligned tables).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(8))]
pub struct Aligned<T>(pub T);

/// A complex FFT bin (`#[repr(C)] { re, im }`), as [`microfft`] returns them: the input of the
/// filterbank kernels.
pub use microfft::Complex32;

/// The running sums of the MFSC filterbank over the bins of one frame, in bin order (see
/// [`crate::mfsc`]'s filterbank): bin `k` lies in segment `s`, between the centres of bands
/// `s − 1` and `s`, and adds `w·p` to band `s` (its rising edge) and `(1 − w)·p` to band `s − 1`
/// (its falling edge). Segments only grow with the bin, so two sums hold the two bands the
/// current segment `cur` feeds: `up` for band `cur`, `down` for band `cur − 1`. Each band's
/// terms are added in bin order starting from 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandSums {
    /// The segment of the bins being summed.
    pub cur: usize,
    /// Band `cur − 1` so far.
    pub down: f32,
    /// Band `cur` so far.
    pub up: f32,
}

impl BandSums {
    /// Before the first bin.
    pub const START: BandSums = BandSums {
        cur: 0,
        down: 0.0,
        up: 0.0,
    };

    /// Moves on to segment `next`: band `cur − 1` is complete (stored in `energies`), and band
    /// `cur` too (stored, when `cur < bands`) unless `next` follows `cur`.
    #[inline(always)]
    pub fn close(&mut self, energies: &mut [f32], bands: usize, next: usize) {
        if let Some(e) = self.cur.checked_sub(1).and_then(|b| energies.get_mut(b)) {
            *e = self.down;
        }
        if next == self.cur + 1 {
            self.down = self.up;
        } else {
            if let Some(e) = energies.get_mut(self.cur).filter(|_| self.cur < bands) {
                *e = self.up;
            }
            self.down = 0.0;
        }
        self.up = 0.0;
        self.cur = next;
    }

    /// Adds a bin of power `p`, in segment `seg`, weighing `w` towards its upper band and
    /// `fall` (`1 − w`, computed by the caller) towards its lower one.
    #[inline(always)]
    pub fn add(
        &mut self,
        energies: &mut [f32],
        bands: usize,
        seg: u8,
        [w, fall]: [f32; 2],
        p: f32,
    ) {
        if usize::from(seg) != self.cur {
            self.close(energies, bands, usize::from(seg));
        }
        self.up += w * p;
        self.down += fall * p;
    }
}

/// Reads the `i`-th little-endian `f32` of `bytes` (0 when out of range).
#[inline(always)]
pub(crate) fn f32_at(bytes: &[u8], i: usize) -> f32 {
    match bytes.get(4 * i..4 * i + 4) {
        Some(&[a, b, c, d]) => f32::from_le_bytes([a, b, c, d]),
        _ => 0.0,
    }
}

/// Reads the `i`-th little-endian `i32` of `bytes` (0 when out of range).
#[inline(always)]
pub(crate) fn i32_at(bytes: &[u8], i: usize) -> i32 {
    match bytes.get(4 * i..4 * i + 4) {
        Some(&[a, b, c, d]) => i32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::{fast, portable, reference};

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u32 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 33) as u32
        }
        /// Any 32-bit value.
        fn i32(&mut self) -> i32 {
            ((self.next() << 1) ^ self.next()) as i32
        }
        fn i8(&mut self) -> i8 {
            ((self.next() % 255) as i32 - 127) as i8
        }
        fn f32(&mut self) -> f32 {
            self.next() as f32 / (1u64 << 31) as f32 - 0.5
        }
    }

    fn f32_bytes(v: &[f32]) -> std::vec::Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    #[test]
    fn dense_kernels_agree_bit_for_bit() {
        let mut rng = Lcg(7);
        for (n_in, n_out) in [(1, 1), (3, 5), (41, 7), (128, 128), (193, 9), (1024, 18)] {
            let x: std::vec::Vec<i8> = (0..n_in).map(|_| rng.i8()).collect();
            let w: std::vec::Vec<u8> = (0..n_in * n_out).map(|_| rng.i8() as u8).collect();
            let (mut a, mut b) = (vec![0i32; n_out], vec![1i32; n_out]);
            reference::dense_i8(&x, &w, &mut a);
            fast::dense_i8(&x, &w, &mut b);
            assert_eq!(a, b, "{n_in}×{n_out}");
            // Each portable form, whichever this target dispatches to.
            portable::rows_scalar(&x, &w, &mut b);
            assert_eq!(a, b, "{n_in}×{n_out} scalar rows");
            b.fill(3);
            portable::rows_portable(&x, &w, &mut b);
            assert_eq!(a, b, "{n_in}×{n_out} lanes");
            // Extremes: every product −127·−127 must not overflow for these widths.
            let x = vec![-127i8; n_in];
            let w = vec![(-127i8) as u8; n_in * n_out];
            fast::dense_i8(&x, &w, &mut b);
            assert!(b.iter().all(|&v| v == 127 * 127 * n_in as i32));

            let xf: std::vec::Vec<f32> = (0..n_in).map(|_| rng.f32()).collect();
            let wf = f32_bytes(
                &(0..n_in * n_out)
                    .map(|_| rng.f32())
                    .collect::<std::vec::Vec<_>>(),
            );
            let (mut a, mut b) = (vec![0f32; n_out], vec![9f32; n_out]);
            reference::dense_f32(&xf, &wf, &mut a);
            fast::dense_f32(&xf, &wf, &mut b);
            assert_eq!(
                a.iter().map(|v| v.to_bits()).collect::<std::vec::Vec<_>>(),
                b.iter().map(|v| v.to_bits()).collect::<std::vec::Vec<_>>(),
                "{n_in}×{n_out} f32"
            );
        }
    }

    #[test]
    fn one_hot_kernels_agree_and_equal_a_dense_product() {
        let mut rng = Lcg(11);
        let (n_in, n_out) = (41 * 11, 37);
        let w: std::vec::Vec<u8> = (0..n_in * n_out).map(|_| rng.i8() as u8).collect();
        let hot: std::vec::Vec<u16> = (0..11)
            .map(|i| (i * 41 + rng.next() as usize % 41) as u16)
            .collect();
        let mut x = vec![0i8; n_in];
        hot.iter().for_each(|&h| x[usize::from(h)] = 1);
        let (mut a, mut b, mut d) = (vec![0; n_out], vec![0; n_out], vec![0; n_out]);
        reference::one_hot_i8(&hot, &w, n_in, &mut a);
        fast::one_hot_i8(&hot, &w, n_in, &mut b);
        reference::dense_i8(&x, &w, &mut d);
        assert_eq!(a, b);
        assert_eq!(a, d);
        let wf = f32_bytes(
            &(0..n_in * n_out)
                .map(|_| rng.f32())
                .collect::<std::vec::Vec<_>>(),
        );
        let (mut a, mut b) = (vec![0f32; n_out], vec![0f32; n_out]);
        reference::one_hot_f32(&hot, &wf, n_in, &mut a);
        fast::one_hot_f32(&hot, &wf, n_in, &mut b);
        assert_eq!(a, b);
    }

    #[test]
    fn convolution_kernels_agree_bit_for_bit() {
        let mut rng = Lcg(3);
        for (c, l, f, k) in [(1, 7, 1, 7), (28, 40, 16, 7), (16, 16, 32, 5), (3, 9, 5, 1)] {
            let lo = l - k + 1;
            let x: std::vec::Vec<i8> = (0..c * l).map(|_| rng.i8()).collect();
            let w: std::vec::Vec<u8> = (0..f * c * k).map(|_| rng.i8() as u8).collect();
            let (mut a, mut b) = (vec![0i32; f * lo], vec![5i32; f * lo]);
            reference::conv_i8(&x, c, l, &w, k, &mut a);
            fast::conv_i8(&x, c, l, &w, k, &mut b);
            assert_eq!(a, b, "{c}×{l} * {f}×{k}");

            let xf: std::vec::Vec<f32> = (0..c * l).map(|_| rng.f32()).collect();
            let wf = f32_bytes(
                &(0..f * c * k)
                    .map(|_| rng.f32())
                    .collect::<std::vec::Vec<_>>(),
            );
            let (mut a, mut b) = (vec![0f32; f * lo], vec![5f32; f * lo]);
            reference::conv_f32(&xf, c, l, &wf, k, &mut a);
            fast::conv_f32(&xf, c, l, &wf, k, &mut b);
            assert_eq!(
                a.iter().map(|v| v.to_bits()).collect::<std::vec::Vec<_>>(),
                b.iter().map(|v| v.to_bits()).collect::<std::vec::Vec<_>>()
            );
        }
    }

    #[test]
    fn transposes_agree() {
        let mut rng = Lcg(5);
        for (rows, cols) in [(28, 40), (4, 4), (8, 12), (3, 8), (6, 5), (1, 1)] {
            let x: std::vec::Vec<i8> = (0..rows * cols).map(|_| rng.i8()).collect();
            let (mut a, mut b) = (vec![0i8; rows * cols], vec![1i8; rows * cols]);
            reference::transpose(&x, rows, cols, &mut a);
            fast::transpose_i8(&x, rows, cols, &mut b);
            assert_eq!(a, b, "{rows}×{cols}");
            assert!((0..rows * cols).all(|i| a[(i % cols) * rows + i / cols] == x[i]));
        }
    }

    #[test]
    fn kernels_never_panic_on_inconsistent_lengths() {
        let mut out = [0i32; 3];
        fast::dense_i8(&[1, 2], &[1, 2, 3], &mut out);
        reference::dense_i8(&[1, 2], &[1, 2, 3], &mut out);
        fast::one_hot_i8(&[500], &[1, 2, 3], 2, &mut out);
        reference::one_hot_i8(&[500], &[1, 2, 3], 2, &mut out);
        fast::conv_i8(&[1, 2, 3], 2, 5, &[1; 4], 2, &mut out);
        reference::conv_i8(&[1, 2, 3], 2, 5, &[1; 4], 2, &mut out);
        fast::conv_i8(&[1, 2, 3], 1, 3, &[1; 4], 9, &mut out);
        let mut f = [0f32; 3];
        fast::dense_f32(&[1.0], &[0; 5], &mut f);
        fast::conv_f32(&[1.0], 1, 1, &[0; 5], 2, &mut f);
        let mut b = [0i8; 3];
        fast::transpose_i8(&[1; 16], 4, 4, &mut b);
        fast::max_pool_i8(&[1; 5], 9, 4, 2, 2, &mut b);
    }

    fn twiddles<const N: usize>() -> [i16; N] {
        let mut t = [0i16; N];
        reference::twiddles_fixed(&mut t);
        t
    }

    fn fft_agrees<const N: usize>(rng: &mut Lcg) {
        let tw = twiddles::<N>();
        for round in 0..20 {
            // Values of up to 27 bits, as the front-end gives the FFT; some rounds extreme.
            let mut x = [0i32; N];
            for v in x.iter_mut() {
                *v = match round {
                    0 => (1 << 27) - 1,
                    1 => -(1 << 27),
                    _ => rng.i32() >> 5,
                };
            }
            let (mut a, mut b) = (x, x);
            let sa = reference::fft_fixed::<N>(&mut a, &tw);
            let sb = fast::fft_fixed::<N>(&mut b, &tw);
            assert_eq!(sa, sb, "N = {N}");
            assert_eq!(sa, (N / 2).trailing_zeros() as i32);
            assert!(a == b, "N = {N}, round {round}");
        }
    }

    #[test]
    fn the_integer_fft_two_stages_at_a_time_is_the_radix_2_one_bit_for_bit() {
        let mut rng = Lcg(0x5EED_F00D);
        fft_agrees::<16>(&mut rng);
        fft_agrees::<32>(&mut rng);
        fft_agrees::<256>(&mut rng);
        fft_agrees::<512>(&mut rng);
        fft_agrees::<1024>(&mut rng);
        fft_agrees::<2048>(&mut rng);
    }

    #[test]
    fn the_integer_fft_is_a_scaled_dft() {
        // A complex exponential at bin 5 of 256: its energy lands there (256 × its amplitude,
        // scaled by 1/256), the other bins below 2·10⁻⁵ of it (the Q15 twiddles' spurs, about
        // −100 dB).
        const N: usize = 512;
        let tw = twiddles::<N>();
        let n = N / 2;
        let mut x = [0i32; N];
        for i in 0..n {
            let phase = 2.0 * core::f64::consts::PI * 5.0 * i as f64 / n as f64;
            let r = i.reverse_bits() >> (usize::BITS - n.trailing_zeros());
            x[2 * r] = libm::round(libm::cos(phase) * f64::from(1 << 26)) as i32;
            x[2 * r + 1] = libm::round(libm::sin(phase) * f64::from(1 << 26)) as i32;
        }
        let stages = fast::fft_fixed::<N>(&mut x, &tw);
        assert_eq!(stages, 8);
        for k in 0..n {
            let (re, im) = (f64::from(x[2 * k]), f64::from(x[2 * k + 1]));
            let expect = if k == 5 { f64::from(1 << 26) } else { 0.0 };
            let tol = 2e-5 * f64::from(1 << 26);
            assert!(
                (re - expect).abs() < tol && im.abs() < tol,
                "bin {k}: {re} {im}"
            );
        }
    }

    #[test]
    fn both_forms_of_the_half_product_agree() {
        use reference::{mulw, mulw_halves};
        let mut rng = Lcg(0x1234_5678);
        let wide = |x: i32, c: i32| ((i64::from(x) * i64::from(c)) >> 16) as i32;
        let edges = [
            0,
            1,
            -1,
            0xFFFF,
            0x1_0000,
            -0x1_0000,
            i32::MAX,
            i32::MIN,
            12_345_678,
        ];
        for &x in &edges {
            for c in [-32_767, -1, 0, 1, 23_170, 32_767] {
                assert_eq!(mulw_halves(x, c), wide(x, c), "{x} {c}");
                assert_eq!(mulw(x, c), wide(x, c), "{x} {c}");
            }
        }
        for _ in 0..200_000 {
            let x = rng.i32();
            let c = ((rng.next() % 65_535) as i32) - 32_767;
            assert_eq!(mulw_halves(x, c), wide(x, c), "{x} {c}");
            assert_eq!(mulw(x, c), wide(x, c), "{x} {c}");
        }
    }

    #[test]
    fn the_armv6m_forms_of_the_wide_products_are_exact() {
        use reference::{mul_u32, mul_u32_halves, square, square_halves};
        let mut rng = Lcg(0x9E37_79B9);
        for x in [0, 1, -1, i32::MAX, i32::MIN, 0xFFFF, 0x1_0000, -0x1_0000] {
            let wide = (i64::from(x) * i64::from(x)) as u64;
            assert_eq!(square_halves(x), wide, "{x}");
            assert_eq!(square(x), wide, "{x}");
        }
        for _ in 0..200_000 {
            let x = rng.i32();
            let wide = (i64::from(x) * i64::from(x)) as u64;
            assert_eq!(square_halves(x), wide, "{x}");
            assert_eq!(square(x), wide, "{x}");
            let a = rng.i32() as u32;
            let b = rng.next() % 65_537;
            assert_eq!(mul_u32_halves(a, b), u64::from(a) * u64::from(b), "{a} {b}");
            assert_eq!(mul_u32(a, b), u64::from(a) * u64::from(b));
        }
    }

    #[test]
    fn the_integer_window_and_band_kernels_agree() {
        let mut rng = Lcg(0xB0A7);
        for round in 0..50 {
            let pairs = 1 + round * 3;
            let y: std::vec::Vec<i32> = (0..2 * pairs).map(|_| rng.i32() >> 3).collect();
            let w: std::vec::Vec<u16> = (0..2 * pairs)
                .map(|_| (rng.next() % 32_768) as u16)
                .collect();
            let shift = if round % 2 == 0 {
                (round as u32 % 4, 0)
            } else {
                (0, round as u32 % 5)
            };
            let (mut a, mut b) = ([0i32; 512], [0i32; 512]);
            let from = round % 50;
            reference::window_fixed(&y, &w, shift, &mut a, from, 8);
            fast::window_fixed(&y, &w, shift, &mut b, from, 8);
            assert!(a == b, "window, round {round}");
            let bins: std::vec::Vec<i32> = (0..2 * pairs).map(|_| rng.i32() >> 1).collect();
            let rise: std::vec::Vec<u16> =
                (0..pairs).map(|_| (rng.next() % 16_385) as u16).collect();
            let drop = round as u32 % 13;
            assert_eq!(
                reference::band_run_fixed(&bins, &rise, drop),
                fast::band_run_fixed(&bins, &rise, drop),
                "bands, round {round}"
            );
        }
    }

    #[test]
    fn the_pooled_length_is_the_number_of_windows_that_start_inside() {
        for len in 0..40usize {
            for pool in 1..6usize {
                for stride in 1..5usize {
                    // Windows start at 0, stride, 2·stride, … while the window fits, at least one.
                    let fits = (0..len)
                        .step_by(stride)
                        .filter(|&s| s + pool <= len)
                        .count();
                    assert_eq!(
                        super::pooled_len(len, pool, stride),
                        fits.max(1),
                        "{len} {pool} {stride}"
                    );
                }
            }
        }
        assert_eq!(super::pooled_len(10, 2, 0), super::pooled_len(10, 2, 1));
        assert_eq!(super::pooled_len(usize::MAX, 1, 1), usize::MAX);
    }
}
