//! The kernels the network and the MFSC front-end run. Same results as [`super::reference`], bit
//! for bit.
//!
//! This module picks, per kernel and target, which form runs: the instruction-level ones
//! (Armv7E-M with the `dsp` feature: [`super::dsp`]'s int8 kernels and [`super::arm`]'s FPU and
//! integer front-end loops; x86-64: `super::x86`, after run-time detection), or the plain-Rust
//! ones of [`super::portable`] and of this module.
//!
//! int8: every output is one contiguous dot product ([`super::portable::dot_i8`]: 32 independent
//! lanes, which compilers vectorise into multiply-add instructions), dense rows and convolution
//! windows alike (the position-major convolution layout makes each window contiguous). On
//! Armv7E-M with the `dsp` feature: dense layers three rows per pass with `SMLAD`, convolutions
//! two positions by two filters. Integer sums wrap like the reference's (they cannot overflow for
//! the layer sizes the loader accepts), so lane order does not matter. `f32`: four dense rows per
//! pass over the input, each row's terms still added in order, so the results are the
//! reference's bits.

use super::{BandSums, f32_at};
use microfft::Complex32;

/// See [`super::reference::dense_i8`]: one contiguous dot product per output row.
pub fn dense_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    let n = x.len();
    if n == 0 || w.len() < n * out.len() {
        return super::reference::dense_i8(x, w, out);
    }
    rows_i8(x, w, out);
}

/// `out[r] = x · w[r]` for each row: three rows per pass with the DSP instructions on Armv7E-M
/// (feature `dsp`), [`rows_portable`](super::portable::rows_portable) compiled for AVX2 on
/// x86-64 processors that have it (`super::x86`), [`super::portable::rows_scalar`] on the other
/// 32-bit targets, [`super::portable::rows_portable`] elsewhere.
#[inline(always)]
fn rows_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    #[cfg(all(target_arch = "arm", feature = "dsp"))]
    super::dsp::rows_i8(x, w, out);
    #[cfg(target_arch = "x86_64")]
    super::x86::rows_i8(x, w, out);
    // 32-bit cores without SIMD (Cortex-M0+, M3, RISC-V; also wasm32 and i686): four rows at a
    // time, each input byte loaded once for the four.
    #[cfg(all(
        target_pointer_width = "32",
        not(any(all(target_arch = "arm", feature = "dsp"), target_arch = "x86_64"))
    ))]
    super::portable::rows_scalar(x, w, out);
    #[cfg(not(any(
        all(target_arch = "arm", feature = "dsp"),
        target_arch = "x86_64",
        target_pointer_width = "32"
    )))]
    super::portable::rows_portable(x, w, out);
}

/// See [`super::reference::one_hot_i8`]: four rows per pass over the hot positions, each
/// position read once for the four (the one-hot window's weights are far apart, one column per
/// frame, so there is nothing to gain from contiguous reads).
pub fn one_hot_i8(hot: &[u16], w: &[u8], n_in: usize, out: &mut [i32]) {
    if n_in == 0 || w.len() < n_in * out.len() {
        return super::reference::one_hot_i8(hot, w, n_in, out);
    }
    let v = |row: &[u8], h: usize| row.get(h).map_or(0, |&b| i32::from(b as i8));
    let mut quads = out.chunks_exact_mut(4);
    let mut rows = w.chunks_exact(4 * n_in);
    for (quad, rows4) in (&mut quads).zip(&mut rows) {
        let (r0, rest) = rows4.split_at(n_in);
        let (r1, rest) = rest.split_at(n_in);
        let (r2, r3) = rest.split_at(n_in);
        let mut s = [0i32; 4];
        for &h in hot {
            let h = usize::from(h);
            s[0] = s[0].wrapping_add(v(r0, h));
            s[1] = s[1].wrapping_add(v(r1, h));
            s[2] = s[2].wrapping_add(v(r2, h));
            s[3] = s[3].wrapping_add(v(r3, h));
        }
        quad.copy_from_slice(&s);
    }
    let rest = rows.remainder().chunks_exact(n_in);
    for (acc, row) in quads.into_remainder().iter_mut().zip(rest) {
        *acc = hot
            .iter()
            .fold(0i32, |s, &h| s.wrapping_add(v(row, usize::from(h))));
    }
}

/// See [`super::reference::conv_i8`]: each output is one contiguous dot product of the input
/// rows `p .. p + k` (`k · c` values) with the filter; on Armv7E-M with `dsp`,
/// [`super::dsp::conv_i8`] computes two positions by two filters per pass.
pub fn conv_i8(x: &[i8], c: usize, l: usize, w: &[u8], k: usize, out: &mut [i32]) {
    let lo = (l + 1).saturating_sub(k);
    let span = k * c;
    if lo == 0
        || span == 0
        || x.len() != c * l
        || !out.len().is_multiple_of(lo)
        || w.len() != out.len() / lo * span
    {
        return super::reference::conv_i8(x, c, l, w, k, out);
    }
    #[cfg(all(target_arch = "arm", feature = "dsp"))]
    super::dsp::conv_i8(x, c, l, w, k, out);
    #[cfg(not(all(target_arch = "arm", feature = "dsp")))]
    for (p, row) in out.chunks_exact_mut(out.len() / lo).enumerate() {
        rows_i8(&x[p * c..p * c + span], w, row);
    }
}

/// See [`super::reference::max_pool_i8`]; on Armv7E-M with `dsp`,
/// [`super::dsp::max_pool_i8`] takes four filters per instruction pair.
pub fn max_pool_i8(
    x: &[i8],
    len: usize,
    filters: usize,
    pool: usize,
    stride: usize,
    out: &mut [i8],
) {
    #[cfg(all(target_arch = "arm", feature = "dsp"))]
    super::dsp::max_pool_i8(x, len, filters, pool, stride, out);
    #[cfg(not(all(target_arch = "arm", feature = "dsp")))]
    super::reference::max_pool_i8(x, len, filters, pool, stride, out);
}

/// See [`super::reference::product_f32`]; on Arm with the `dsp` feature and a hard-float FPU,
/// `arm::product_f32` (Arm builds only) multiplies eight at a time (the same IEEE products).
#[inline]
pub fn product_f32(out: &mut [f32], x: &[f32], w: &[f32]) {
    #[cfg(all(target_arch = "arm", feature = "dsp", target_abi = "eabihf"))]
    super::arm::product_f32(out, x, w);
    #[cfg(not(all(target_arch = "arm", feature = "dsp", target_abi = "eabihf")))]
    super::reference::product_f32(out, x, w);
}

/// See [`super::reference::filterbank_f32`]; on Arm with the `dsp` feature and a hard-float
/// FPU, `arm::filterbank_f32` (Arm builds only: the same operations, in one loop of
/// instructions).
#[inline]
pub fn filterbank_f32(
    sums: &mut BandSums,
    spectrum: &[Complex32],
    segment: &[u8],
    weights: &[[f32; 2]],
    energies: &mut [f32],
    bands: usize,
) {
    #[cfg(all(target_arch = "arm", feature = "dsp", target_abi = "eabihf"))]
    super::arm::filterbank_f32(sums, spectrum, segment, weights, energies, bands);
    #[cfg(not(all(target_arch = "arm", feature = "dsp", target_abi = "eabihf")))]
    super::reference::filterbank_f32(sums, spectrum, segment, weights, energies, bands);
}

/// See [`super::reference::transpose`]: blocks of 4 × 4 bytes, read as four words and written
/// as four, transposed with shifts and masks (row and column counts that are multiples of four;
/// others go to the reference).
pub fn transpose_i8(x: &[i8], rows: usize, cols: usize, out: &mut [i8]) {
    if !rows.is_multiple_of(4)
        || !cols.is_multiple_of(4)
        || x.len() < rows * cols
        || out.len() < rows * cols
    {
        return super::reference::transpose(x, rows, cols, out);
    }
    let x: &[u8] = bytemuck::cast_slice(x);
    let out: &mut [u8] = bytemuck::cast_slice_mut(out);
    let word = |b: &[u8]| match *b {
        [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
        _ => 0,
    };
    const LO: u32 = 0x00FF_00FF;
    // Input rows four at a time; in them, columns four at a time, which are four output rows.
    for (rb, quad) in x.chunks_exact(4 * cols).enumerate() {
        let (r0, rest) = quad.split_at(cols);
        let (r1, rest) = rest.split_at(cols);
        let (r2, r3) = rest.split_at(cols);
        let words = r0.chunks_exact(4).zip(r1.chunks_exact(4));
        let words = words.zip(r2.chunks_exact(4)).zip(r3.chunks_exact(4));
        for ((((a, b), c), d), dst) in words.zip(out.chunks_exact_mut(4 * rows)) {
            let (a, b, c, d) = (word(a), word(b), word(c), word(d));
            // Pairs of rows interleaved: [a0 b0 a2 b2], [a1 b1 a3 b3], the same for c and d.
            let ab02 = (a & LO) | ((b & LO) << 8);
            let ab13 = ((a >> 8) & LO) | (b & !LO);
            let cd02 = (c & LO) | ((d & LO) << 8);
            let cd13 = ((c >> 8) & LO) | (d & !LO);
            let columns = [
                (ab02 & 0xFFFF) | (cd02 << 16),
                (ab13 & 0xFFFF) | (cd13 << 16),
                (ab02 >> 16) | (cd02 & 0xFFFF_0000),
                (ab13 >> 16) | (cd13 & 0xFFFF_0000),
            ];
            for (v, row) in columns.iter().zip(dst.chunks_exact_mut(rows)) {
                if let Some(o) = row.get_mut(4 * rb..4 * rb + 4) {
                    o.copy_from_slice(&v.to_le_bytes());
                }
            }
        }
    }
}

/// See [`super::reference::dense_f32`].
pub fn dense_f32(x: &[f32], w: &[u8], out: &mut [f32]) {
    let n = x.len();
    if n == 0 || w.len() < 4 * n * out.len() {
        return super::reference::dense_f32(x, w, out);
    }
    let mut rows = w.chunks_exact(4 * n);
    let mut outs = out.chunks_exact_mut(4);
    for quad in &mut outs {
        let (Some(r0), Some(r1), Some(r2), Some(r3)) =
            (rows.next(), rows.next(), rows.next(), rows.next())
        else {
            return;
        };
        let (mut s0, mut s1, mut s2, mut s3) = (0f32, 0f32, 0f32, 0f32);
        for (i, &xi) in x.iter().enumerate() {
            s0 += xi * f32_at(r0, i);
            s1 += xi * f32_at(r1, i);
            s2 += xi * f32_at(r2, i);
            s3 += xi * f32_at(r3, i);
        }
        quad.copy_from_slice(&[s0, s1, s2, s3]);
    }
    for (acc, row) in outs.into_remainder().iter_mut().zip(rows) {
        let mut sum = 0f32;
        for (i, &xi) in x.iter().enumerate() {
            sum += xi * f32_at(row, i);
        }
        *acc = sum;
    }
}

/// See [`super::reference::one_hot_f32`].
pub fn one_hot_f32(hot: &[u16], w: &[u8], n_in: usize, out: &mut [f32]) {
    super::reference::one_hot_f32(hot, w, n_in, out)
}

/// See [`super::reference::conv_f32`]: at each position, the window of `k · c` contiguous
/// inputs times the filters is a dense layer, so [`dense_f32`] computes it (same sums, same order).
pub fn conv_f32(x: &[f32], c: usize, l: usize, w: &[u8], k: usize, out: &mut [f32]) {
    let lo = (l + 1).saturating_sub(k);
    let span = k * c;
    if lo == 0
        || span == 0
        || x.len() != c * l
        || !out.len().is_multiple_of(lo)
        || w.len() != 4 * (out.len() / lo * span)
    {
        return super::reference::conv_f32(x, c, l, w, k, out);
    }
    let filters = out.len() / lo;
    for (p, row) in out.chunks_exact_mut(filters).enumerate() {
        dense_f32(&x[p * c..p * c + span], w, row);
    }
}

/// See [`super::reference::fft_fixed`]: the same butterflies, two stages per pass over the data
/// (radix 2²): per column `p` of a group of `4m` values, `x0 … x3` at `p, p + m, p + 2m,
/// p + 3m`, the span-`m` butterflies `(x0, x1)` and `(x2, x3)` with `W_{2m}^p`, then the
/// span-`2m` ones `(x0, x2)` with `W_{4m}^p` and `(x1, x3)` with `W_{4m}^{p+m}`; a last radix-2
/// stage when `log₂(N/2)` is odd. Every butterfly is the reference's, on the same inputs, so
/// the bits are (tested). On Armv7E-M with the `dsp` feature and `N = 512`, the passes are
/// [`super::arm::fixed`]'s column loops.
pub fn fft_fixed<const N: usize>(buf: &mut [i32; N], twiddles: &[i16; N]) -> i32 {
    let n = N / 2;
    let (mut m, mut stages) = (1, 0);
    while 4 * m <= n {
        if !super::arm::fixed::fft_fixed_pass(buf, twiddles, m) {
            fft_fixed_pass(buf, twiddles, m);
        }
        m *= 4;
        stages += 2;
    }
    if m < n {
        super::reference::fft_fixed_stage(buf, twiddles, m);
        stages += 1;
    }
    stages
}

/// One radix-2² pass of span `m` of [`fft_fixed`] in plain Rust (`buf`: `N = buf.len()` i32s,
/// `twiddles` `W_N^k` for `k < N/2`).
pub fn fft_fixed_pass(buf: &mut [i32], twiddles: &[i16], m: usize) {
    use super::reference::{butterfly_fixed as bf, twiddled as t};
    let len = buf.len();
    // W_{2m}^p = W_N^{p·s1}, W_{4m}^p = W_N^{p·s2}, W_{4m}^{p+m} = W_N^{p·s2 + N/4}.
    let (s1, s2) = (len / (2 * m).max(1), len / (4 * m).max(1));
    for group in buf.chunks_exact_mut(8 * m) {
        let (h0, h1) = group.split_at_mut(4 * m);
        let (q0, q1) = h0.split_at_mut(2 * m);
        let (q2, q3) = h1.split_at_mut(2 * m);
        let columns = q0
            .chunks_exact_mut(2)
            .zip(q1.chunks_exact_mut(2))
            .zip(q2.chunks_exact_mut(2).zip(q3.chunks_exact_mut(2)));
        for (p, ((x0, x1), (x2, x3))) in columns.enumerate() {
            let w = p * s1;
            bf(x0, x1, t(x1, twiddles, w));
            bf(x2, x3, t(x3, twiddles, w));
            bf(x0, x2, t(x2, twiddles, p * s2));
            bf(x1, x3, t(x3, twiddles, p * s2 + len / 4));
        }
    }
}

/// See [`super::reference::window_fixed`]; on Armv7E-M with the `dsp` feature, one loop of
/// instructions ([`super::arm::fixed`]), for pair runs whose window is word-aligned.
#[inline]
pub fn window_fixed(
    y: &[i32],
    w: &[u16],
    shift: (u32, u32),
    out: &mut [i32],
    from: usize,
    bits: u32,
) {
    if !super::arm::fixed::window_fixed(y, w, shift, out, from, bits) {
        super::reference::window_fixed(y, w, shift, out, from, bits);
    }
}

/// See [`super::reference::band_run_fixed`]; on Armv7E-M with the `dsp` feature, one loop of
/// 13 instructions per bin ([`super::arm::fixed`]).
#[inline]
pub fn band_run_fixed(bins: &[i32], rise: &[u16], drop: u32) -> [(u64, u32); 2] {
    super::arm::fixed::band_run_fixed(bins, rise, drop)
        .unwrap_or_else(|| super::reference::band_run_fixed(bins, rise, drop))
}

/// See [`super::reference::split_fixed`]; on Armv7E-M with the `dsp` feature and the 512-point
/// transform's shape, one loop of 29 instructions per pair of bins ([`super::arm::fixed`]).
#[inline]
pub fn split_fixed(low: &mut [i32], high: &mut [i32], twiddles: &[i16]) -> u32 {
    super::arm::fixed::split_fixed(low, high, twiddles)
        .unwrap_or_else(|| super::reference::split_fixed(low, high, twiddles))
}
