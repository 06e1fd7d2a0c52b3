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
/// `pooled = (len − pool) / stride + 1` ([`super::pooled_len`]: one when `len < pool`): output `p` is the largest of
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
    let pooled = super::pooled_len(len, pool, stride);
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

/// `⌊x·c / 2¹⁶⌋` for a 32-bit `x` and a Q15 `c` (`|c| ≤ 32 767`): half the product `x·c` in
/// Q15, the one multiplication of the integer front-end's FFT ([`crate::mfsc::MfscFixed`];
/// Armv7E-M's `SMULWB`; a high-word multiply of `x` and `c·2¹⁶`, `SMULL` or RISC-V's `MULH`,
/// on cores without it).
#[inline(always)]
#[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
pub fn mulw(x: i32, c: i32) -> i32 {
    ((i64::from(x) * i64::from(c << 16)) >> 32) as i32
}

/// [`mulw`] on Armv6-M, which multiplies 32 × 32 → 32 bits only (of the Arm targets, only
/// Armv6-M lacks 32-bit atomics, hence the `cfg`): [`mulw_halves`]. The same values (tested).
#[inline(always)]
#[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
pub fn mulw(x: i32, c: i32) -> i32 {
    mulw_halves(x, c)
}

/// [`mulw`] in 32-bit products: with `x = h·2¹⁶ + l`, `0 ≤ l < 2¹⁶`, `x·c / 2¹⁶ = h·c +
/// l·c / 2¹⁶`, whose first part is an integer, so the floor is `h·c + ⌊l·c / 2¹⁶⌋`; neither
/// product passes 2³¹ in magnitude.
#[inline(always)]
pub fn mulw_halves(x: i32, c: i32) -> i32 {
    (x >> 16) * c + (((x & 0xFFFF) * c) >> 16)
}

/// Half of the complex product `x·w`, `x = (xr, xi)` a value, `w = (wr, wi)` a Q15 twiddle:
/// `(mulw(xr, wr) − mulw(xi, wi), mulw(xr, wi) + mulw(xi, wr))`.
#[inline(always)]
pub fn cmulw(xr: i32, xi: i32, wr: i32, wi: i32) -> (i32, i32) {
    (mulw(xr, wr) - mulw(xi, wi), mulw(xr, wi) + mulw(xi, wr))
}

/// The integer FFT's twiddles for an `N`-point real FFT (`N = table.len()`): `W_N^k = (cos,
/// −sin)(2πk/N)` for `k < N/2`, interleaved, each `round(·32768)` clamped to ±32 767 (`k = 0`,
/// the trivial butterfly's, is never read).
pub fn twiddles_fixed(table: &mut [i16]) {
    let n = table.len();
    let q15 = |v: f64| libm::round(v * 32768.0).clamp(-32767.0, 32767.0) as i16;
    for (k, pair) in table.chunks_exact_mut(2).enumerate() {
        let phase = 2.0 * core::f64::consts::PI * k as f64 / n as f64;
        pair.copy_from_slice(&[q15(libm::cos(phase)), q15(-libm::sin(phase))]);
    }
}

/// The halving butterfly of the integer FFT, given `t` (half of `b·w`): `a ← (a >> 1) + t`,
/// `b ← (a >> 1) − t`, per component. `a` and `b` are `[re, im]`.
#[inline(always)]
pub fn butterfly_fixed(a: &mut [i32], b: &mut [i32], (tr, ti): (i32, i32)) {
    if let ([ar, ai], [br, bi]) = (a, b) {
        let (hr, hi) = (*ar >> 1, *ai >> 1);
        (*ar, *ai, *br, *bi) = (hr + tr, hi + ti, hr - tr, hi - ti);
    }
}

/// `t` for the butterfly of `b = [re, im]` with the twiddle `W_N^k` (`twiddles`: `W_N^k =
/// (cos, −sin)(2πk/N)` for `k < N/2`, interleaved, in Q15): `(b_re >> 1, b_im >> 1)` for
/// `k = 0` (the twiddle 1, which Q15 cannot hold), else [`cmulw`] with the table's value.
#[inline(always)]
pub fn twiddled(b: &[i32], twiddles: &[i16], k: usize) -> (i32, i32) {
    let (br, bi) = (
        b.first().copied().unwrap_or(0),
        b.get(1).copied().unwrap_or(0),
    );
    if k == 0 {
        return (br >> 1, bi >> 1);
    }
    let w = |i: usize| i32::from(twiddles.get(2 * k + i).copied().unwrap_or(0));
    cmulw(br, bi, w(0), w(1))
}

/// One radix-2 stage of span `m` of the integer FFT over `buf` (`n = buf.len() / 2` complex
/// values as `[re, im]` pairs; `N = 2n` the real FFT's length, `twiddles` as for
/// [`twiddled`]): in every group of `2m` values, the butterfly of positions `p` and `p + m`
/// with `W_{2m}^p = W_N^{p·N/(2m)}`.
pub fn fft_fixed_stage(buf: &mut [i32], twiddles: &[i16], m: usize) {
    let step = buf.len() / (2 * m).max(1);
    for group in buf.chunks_exact_mut(4 * m) {
        let (top, bottom) = group.split_at_mut(2 * m);
        for (p, (a, b)) in top
            .chunks_exact_mut(2)
            .zip(bottom.chunks_exact_mut(2))
            .enumerate()
        {
            let t = twiddled(b, twiddles, p * step);
            butterfly_fixed(a, b, t);
        }
    }
}

/// The integer front-end's complex FFT of `buf` (`N/2` values as `[re, im]` pairs, **already
/// in bit-reversed order**), in place, radix 2, decimation in time, each stage halving
/// ([`fft_fixed_stage`] for `m = 1, 2, 4, …, N/4`): returns the number of stages
/// (`log₂(N/2)`), so the output is the DFT divided by `2^that`.
pub fn fft_fixed<const N: usize>(buf: &mut [i32; N], twiddles: &[i16; N]) -> i32 {
    let n = N / 2;
    let (mut m, mut stages) = (1, 0);
    while m < n {
        fft_fixed_stage(buf, twiddles, m);
        m *= 2;
        stages += 1;
    }
    stages
}

/// The bit reversal of `i` over `bits` bits (`i < 2^bits`).
#[inline(always)]
pub fn reversed(i: usize, bits: u32) -> usize {
    if bits == 0 {
        0
    } else {
        i.reverse_bits() >> (usize::BITS - bits)
    }
}

/// The integer front-end's window over a run of sample pairs: pair `i` of `y` (pre-emphasised
/// samples) and of `w` (the Q15 window, each at most 32 767) becomes the complex FFT input
/// `(mulw((y₀ << left) >> right, w₀), mulw((y₁ << left) >> right, w₁))` at the bit-reversed
/// place (over `bits` bits) of `from + i` in `out` (`[re, im]` pairs), over the shortest of
/// `y` and `w`; places past `out`'s end are skipped.
pub fn window_fixed(
    y: &[i32],
    w: &[u16],
    (left, right): (u32, u32),
    out: &mut [i32],
    from: usize,
    bits: u32,
) {
    for (i, (y, w)) in y.chunks_exact(2).zip(w.chunks_exact(2)).enumerate() {
        let r = reversed(from + i, bits);
        let v = |j: usize| mulw((y[j] << left) >> right, i32::from(w[j]));
        if let Some(slot) = out.get_mut(2 * r..2 * r + 2) {
            slot.copy_from_slice(&[v(0), v(1)]);
        }
    }
}

/// The sums of one filterbank segment (the integer front-end's): over the bins of `bins`
/// (`[re, im]` pairs) and their Q14 weights `rise` (shortest of the two), with `p = (re >>
/// drop)² + (im >> drop)²` (below 2⁶⁴, split into 32-bit halves `p = hi·2³² + lo`): `(Σ lo·w,
/// Σ hi·w)` towards the upper band and the same with `2¹⁴ − w` towards the lower one, each
/// exact (wrapping, which the front-end's bounds never reach).
pub fn band_run_fixed(bins: &[i32], rise: &[u16], drop: u32) -> [(u64, u32); 2] {
    let (mut up, mut down) = ((0u64, 0u32), (0u64, 0u32));
    let drop = drop.min(31);
    for (pair, &w) in bins.chunks_exact(2).zip(rise) {
        let p = square(pair[0] >> drop).wrapping_add(square(pair[1] >> drop));
        let (lo, hi) = (p as u32, (p >> 32) as u32);
        let (w, v) = (u32::from(w), 16_384u32.wrapping_sub(u32::from(w)));
        up = (
            up.0.wrapping_add(mul_u32(lo, w)),
            up.1.wrapping_add(hi.wrapping_mul(w)),
        );
        down = (
            down.0.wrapping_add(mul_u32(lo, v)),
            down.1.wrapping_add(hi.wrapping_mul(v)),
        );
    }
    [up, down]
}

/// `x²` for any `x`, exactly, in 64 bits.
#[inline(always)]
pub fn square(x: i32) -> u64 {
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        let m = u64::from(x.unsigned_abs());
        m * m
    }
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        square_halves(x)
    }
}

/// [`square`] on Armv6-M (no 32 × 32 → 64-bit multiply; see [`mulw`]): three 32-bit products
/// of the 16-bit halves of `|x|`.
#[inline(always)]
pub fn square_halves(x: i32) -> u64 {
    let m = x.unsigned_abs();
    let (h, l) = (m >> 16, m & 0xFFFF);
    (u64::from(h * h) << 32)
        .wrapping_add(u64::from(h * l) << 17)
        .wrapping_add(u64::from(l * l))
}

/// `a·b` exactly in 64 bits, for `b ≤ 2¹⁶`.
#[inline(always)]
pub fn mul_u32(a: u32, b: u32) -> u64 {
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        u64::from(a) * u64::from(b)
    }
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_u32_halves(a, b)
    }
}

/// [`mul_u32`] on Armv6-M: two 32-bit products of the 16-bit halves of `a` (`b ≤ 2¹⁶`).
#[inline(always)]
pub fn mul_u32_halves(a: u32, b: u32) -> u64 {
    (u64::from((a >> 16).wrapping_mul(b)) << 16).wrapping_add(u64::from((a & 0xFFFF) * b))
}

/// `|v|`, less one when `v` is negative (`v ^ (v >> 31)`, one instruction on Arm): its bit
/// count bounds `v` as `|v|`'s would, `−2^b ≤ v < 2^b`.
#[inline(always)]
pub fn ones_abs(v: i32) -> u32 {
    (v ^ (v >> 31)) as u32
}

/// The integer front-end's real split, its pairs of bins (see `MfscFixed`): `low` holds the
/// complex FFT's values `Z[0] … Z[n/2 − 1]` and `high` `Z[n/2] … Z[n − 1]` (`[re, im]` pairs,
/// `n` values in all), `twiddles` `W_{2n}^k`; for `k = 1 … n/2 − 1` (as far as the three go)
/// and `j = n − k`, with `E = Z[k] + conj Z[j]`, `O = Z[k] − conj Z[j]` and
/// `(tr, ti) = cmulw(O, W^k)`: `X[k] = ((E_re >> 1) + ti, (E_im >> 1) − tr)` and `X[j] =
/// ((E_re >> 1) − ti, −((E_im >> 1) + tr))`, in place. Returns the [`ones_abs`] of every
/// component written, or-ed.
pub fn split_fixed(low: &mut [i32], high: &mut [i32], twiddles: &[i16]) -> u32 {
    let mut top = 0;
    let lows = low.chunks_exact_mut(2).skip(1);
    let highs = high.chunks_exact_mut(2).rev();
    let ws = twiddles.chunks_exact(2).skip(1);
    for ((xk, xj), w) in lows.zip(highs).zip(ws) {
        if let ([zkr, zki], [zjr, zji], [wr, wi]) = (xk, xj, w) {
            let (er, ei) = ((*zkr + *zjr) >> 1, (*zki - *zji) >> 1);
            let (or, oi) = (*zkr - *zjr, *zki + *zji);
            let (tr, ti) = cmulw(or, oi, i32::from(*wr), i32::from(*wi));
            (*zkr, *zki, *zjr, *zji) = (er + ti, ei - tr, er - ti, -(ei + tr));
            top |= ones_abs(*zkr) | ones_abs(*zki) | ones_abs(*zjr) | ones_abs(*zji);
        }
    }
    top
}
