//! The kernels the network runs. Same results as [`super::reference`], bit for bit.
//!
//! int8: every output is one contiguous dot product ([`dot_i8`]: 32 independent lanes, which
//! compilers vectorise into multiply-add instructions; on Armv7E-M with the `dsp` feature,
//! [`super::dsp::rows_i8`], three rows per pass with `SMLAD`), dense rows and convolution windows
//! alike (the position-major convolution layout makes each window contiguous). Integer sums wrap like
//! the reference's (they cannot overflow for the layer sizes the loader accepts), so lane order
//! does not matter. `f32`: four dense rows per pass over the input, each row's terms still added
//! in order, so the results are the reference's bits.

use super::f32_at;

/// `Σᵢ a[i]·b[i]` over int8 values, 32 lanes at a time (what compilers turn into
/// multiply-add vector instructions); integer sums, so any order gives the same result.
#[inline(always)]
pub fn dot_i8(a: &[i8], b: &[u8]) -> i32 {
    const L: usize = 32;
    let mut lanes = [0i32; L];
    let (ca, cb) = (a.chunks_exact(L), b.chunks_exact(L));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, w) in ca.zip(cb) {
        for ((s, &xi), &wi) in lanes.iter_mut().zip(x).zip(w) {
            *s = s.wrapping_add(i32::from(xi) * i32::from(wi as i8));
        }
    }
    let mut sum = lanes.iter().fold(0i32, |s, &v| s.wrapping_add(v));
    for (&xi, &wi) in ra.iter().zip(rb) {
        sum = sum.wrapping_add(i32::from(xi) * i32::from(wi as i8));
    }
    sum
}

/// See [`super::reference::dense_i8`]: one contiguous dot product per output row.
pub fn dense_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    let n = x.len();
    if n == 0 || w.len() < n * out.len() {
        return super::reference::dense_i8(x, w, out);
    }
    rows_i8(x, w, out);
}

/// `out[r] = x · w[r]` for each row: three rows per pass with the DSP instructions on Armv7E-M
/// (feature `dsp`), [`rows_portable`] compiled for AVX2 on x86-64 processors that have it
/// ([`super::dsp::x86`]), [`rows_portable`] elsewhere.
#[inline(always)]
fn rows_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    #[cfg(all(target_arch = "arm", feature = "dsp"))]
    super::dsp::rows_i8(x, w, out);
    #[cfg(target_arch = "x86_64")]
    super::dsp::x86::rows_i8(x, w, out);
    #[cfg(not(any(all(target_arch = "arm", feature = "dsp"), target_arch = "x86_64")))]
    rows_portable(x, w, out);
}

/// One [`dot_i8`] per row: the portable row loop.
#[inline(always)]
pub fn rows_portable(x: &[i8], w: &[u8], out: &mut [i32]) {
    for (acc, row) in out.iter_mut().zip(w.chunks_exact(x.len().max(1))) {
        *acc = dot_i8(x, row);
    }
}

/// See [`super::reference::one_hot_i8`].
pub fn one_hot_i8(hot: &[u16], w: &[u8], n_in: usize, out: &mut [i32]) {
    if n_in == 0 || w.len() < n_in * out.len() {
        return super::reference::one_hot_i8(hot, w, n_in, out);
    }
    for (acc, row) in out.iter_mut().zip(w.chunks_exact(n_in)) {
        let mut sum = 0i32;
        for &h in hot {
            if let Some(&wi) = row.get(usize::from(h)) {
                sum = sum.wrapping_add(i32::from(wi as i8));
            }
        }
        *acc = sum;
    }
}

/// See [`super::reference::conv_i8`]: each output is one contiguous dot product of the input
/// rows `p .. p + k` (`k · c` values) with the filter.
pub fn conv_i8(x: &[i8], c: usize, l: usize, w: &[u8], k: usize, out: &mut [i32]) {
    let lo = (l + 1).saturating_sub(k);
    let span = k * c;
    if lo == 0
        || span == 0
        || x.len() != c * l
        || out.len() % lo != 0
        || w.len() != out.len() / lo * span
    {
        return super::reference::conv_i8(x, c, l, w, k, out);
    }
    let filters = out.len() / lo;
    for (p, row) in out.chunks_exact_mut(filters).enumerate() {
        rows_i8(&x[p * c..p * c + span], w, row);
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
        || out.len() % lo != 0
        || w.len() != 4 * (out.len() / lo * span)
    {
        return super::reference::conv_f32(x, c, l, w, k, out);
    }
    let filters = out.len() / lo;
    for (p, row) in out.chunks_exact_mut(filters).enumerate() {
        dense_f32(&x[p * c..p * c + span], w, row);
    }
}
