//! Reference kernels: the definitions, one output at a time, terms added in index order.

use super::{BandSums, f32_at};
use microfft::Complex32;

/// `out[o] = Σᵢ x[i] · w[o][i]`, with `w` `[out][x.len()]` int8.
pub fn dense_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    let n = x.len();
    for (o, acc) in out.iter_mut().enumerate() {
        let mut sum = 0i32;
        for (i, &xi) in x.iter().enumerate() {
            if let Some(&wi) = w.get(o * n + i) {
                sum = sum.wrapping_add(i32::from(xi) * i32::from(wi as i8));
            }
        }
        *acc = sum;
    }
}

/// `out[o] = Σ_h w[o][hot[h]]`: a dense layer on a one-hot (several-hot) input of width `n_in`
/// whose ones are at `hot`; additions only. Indices at or past `n_in` are ignored.
pub fn one_hot_i8(hot: &[u16], w: &[u8], n_in: usize, out: &mut [i32]) {
    for (o, acc) in out.iter_mut().enumerate() {
        let mut sum = 0i32;
        for &h in hot {
            let h = usize::from(h);
            if h < n_in
                && let Some(&wi) = w.get(o * n_in + h)
            {
                sum = sum.wrapping_add(i32::from(wi as i8));
            }
        }
        *acc = sum;
    }
}

/// Valid 1-D convolution, stride 1, position-major: `out[p][f] = Σ_j Σ_c w[f][j][c] · x[p + j][c]`
/// with `x` `[l][c]`, `w` `[filters][k][c]` int8, `out` `[l − k + 1][filters]`.
pub fn conv_i8(x: &[i8], c: usize, l: usize, w: &[u8], k: usize, out: &mut [i32]) {
    let lo = (l + 1).saturating_sub(k);
    let filters = out.len().checked_div(lo).unwrap_or(0);
    if lo == 0 || filters == 0 {
        return;
    }
    for (idx, acc) in out.iter_mut().enumerate() {
        let (p, f) = (idx / filters, idx % filters);
        let mut sum = 0i32;
        for j in 0..k {
            for ch in 0..c {
                if let (Some(&wi), Some(&xi)) =
                    (w.get((f * k + j) * c + ch), x.get((p + j) * c + ch))
                {
                    sum = sum.wrapping_add(i32::from(xi) * i32::from(wi as i8));
                }
            }
        }
        *acc = sum;
    }
}

/// Max-pooling along positions of a `[len][filters]` map into `[pooled][filters]`,
/// `pooled = (len − pool) / stride + 1` (one when `len < pool`): output `p` is the largest of
/// rows `p · stride ..` (`pool` of them, or as many as there are).
pub fn max_pool_i8(
    x: &[i8],
    len: usize,
    filters: usize,
    pool: usize,
    stride: usize,
    out: &mut [i8],
) {
    max_pool(x, [len, filters, pool, stride], out, i8::MIN, Ord::max);
}

/// [`max_pool_i8`] for any element: `lowest` where no row reaches, `max` to combine.
pub fn max_pool<T: Copy>(
    x: &[T],
    [len, filters, pool, stride]: [usize; 4],
    out: &mut [T],
    lowest: T,
    max: impl Fn(T, T) -> T,
) {
    let pooled = (len.saturating_sub(pool)) / stride.max(1) + 1;
    for (p, dst) in out
        .chunks_exact_mut(filters.max(1))
        .take(pooled)
        .enumerate()
    {
        let start = p * stride;
        dst.fill(lowest);
        for row in x.chunks_exact(filters.max(1)).skip(start).take(pool) {
            for (y, &v) in dst.iter_mut().zip(row) {
                *y = max(*y, v);
            }
        }
    }
}

/// `out[i] = x[i] · w[i]` over the shortest of the three (the MFSC window applied to a frame).
pub fn product_f32(out: &mut [f32], x: &[f32], w: &[f32]) {
    for ((o, &a), &b) in out.iter_mut().zip(x).zip(w) {
        *o = a * b;
    }
}

/// The MFSC filterbank over a run of bins: for each bin `k` (over the shortest of the three
/// slices), its power `|spectrum[k]|² = re² + im²` added to `sums` with segment `segment[k]` and
/// weights `weights[k]` = `(w, 1 − w)` ([`BandSums::add`]; completed bands go to `energies`).
pub fn filterbank_f32(
    sums: &mut BandSums,
    spectrum: &[Complex32],
    segment: &[u8],
    weights: &[[f32; 2]],
    energies: &mut [f32],
    bands: usize,
) {
    for ((c, &seg), &w) in spectrum.iter().zip(segment).zip(weights) {
        sums.add(energies, bands, seg, w, c.re * c.re + c.im * c.im);
    }
}

/// `[rows][cols]` → `[cols][rows]`: `out[c][r] = x[r][c]`.
pub fn transpose<T: Copy>(x: &[T], rows: usize, cols: usize, out: &mut [T]) {
    // Output row by output row: each is one column of `x`, read with a stride.
    for (c, dst) in out.chunks_exact_mut(rows.max(1)).take(cols).enumerate() {
        for (o, row) in dst.iter_mut().zip(x.chunks_exact(cols.max(1))) {
            if let Some(&v) = row.get(c) {
                *o = v;
            }
        }
    }
}

/// `out[o] = Σᵢ x[i] · w[o][i]` in `f32`, `w` little-endian `f32` bytes, terms added in order
/// `i = 0, 1, …` starting from `0.0`.
pub fn dense_f32(x: &[f32], w: &[u8], out: &mut [f32]) {
    let n = x.len();
    for (o, acc) in out.iter_mut().enumerate() {
        let mut sum = 0.0f32;
        for (i, &xi) in x.iter().enumerate() {
            sum += xi * f32_at(w, o * n + i);
        }
        *acc = sum;
    }
}

/// [`one_hot_i8`] in `f32`: `out[o] = Σ_h w[o][hot[h]]`, in the order of `hot`, from `0.0`.
pub fn one_hot_f32(hot: &[u16], w: &[u8], n_in: usize, out: &mut [f32]) {
    for (o, acc) in out.iter_mut().enumerate() {
        let mut sum = 0.0f32;
        for &h in hot {
            let h = usize::from(h);
            if h < n_in {
                sum += f32_at(w, o * n_in + h);
            }
        }
        *acc = sum;
    }
}

/// [`conv_i8`] in `f32`: terms added tap by tap, channel by channel (memory order), from `0.0`.
pub fn conv_f32(x: &[f32], c: usize, l: usize, w: &[u8], k: usize, out: &mut [f32]) {
    let lo = (l + 1).saturating_sub(k);
    let filters = out.len().checked_div(lo).unwrap_or(0);
    if lo == 0 || filters == 0 {
        return;
    }
    for (idx, acc) in out.iter_mut().enumerate() {
        let (p, f) = (idx / filters, idx % filters);
        let mut sum = 0.0f32;
        for j in 0..k {
            for ch in 0..c {
                let xi = x.get((p + j) * c + ch).copied().unwrap_or(0.0);
                sum += xi * f32_at(w, (f * k + j) * c + ch);
            }
        }
        *acc = sum;
    }
}
