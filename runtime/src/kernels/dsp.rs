//! The int8 kernels written for the Armv7E-M DSP instructions ([`Simd32`]): their structure —
//! which rows, positions and filters go together, the bytes past the last whole word, the odd
//! last row, filter or position — written once, over [`Isa`], the instructions of this build:
//! `arm::Armv7em` on Arm with the `dsp` feature (where [`super::fast`] runs these kernels), the
//! plain-Rust [`super::models::Model`] elsewhere, so the structure is tested on any host against
//! [`super::reference`] (the tests below) and on the device with the instructions themselves (the
//! firmware example's start-up check).
//!
//! - [`rows_i8`] (dense layers) computes three output rows per pass, so each input word is
//!   unpacked once for all three; the last one or two rows of a layer go one or two at a time.
//! - [`conv_i8`] (convolutions) computes two positions by two filters per pass
//!   ([`Simd32::block_rows`]), since the windows of neighbouring positions are in the input too.
//! - [`max_pool_i8`]: the bytewise maximum of two words ([`Simd32::max_i8x4`]), four filters at
//!   a time.

use super::simd32::{Simd32, word};

/// The instructions of this build: `arm::Armv7em` (`SXTB16`, `SMLAD`, `SSUB8` with `SEL`, and
/// the `asm!` word loops) on Arm with the `dsp` feature.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
pub type Isa = super::arm::Armv7em;

/// The instructions of this build: their plain-Rust models ([`super::models::Model`]), on every
/// target but Arm with the `dsp` feature.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
pub type Isa = super::models::Model;

/// Three dot products of `x` with rows `w` (all of `x`'s length).
#[inline(always)]
fn dot3(x: &[u8], w: [&[u8]; 3]) -> [i32; 3] {
    let mut s = [0i32; 3];
    Isa::dot3_words(x, w, &mut s);
    let tail = x.len() / 4 * 4;
    for (i, &a) in x.iter().enumerate().skip(tail) {
        let a = i32::from(a as i8);
        for (acc, row) in s.iter_mut().zip(w) {
            let b = row.get(i).map_or(0, |&b| i32::from(b as i8));
            *acc = acc.wrapping_add(a * b);
        }
    }
    s
}

/// Two dot products of `x` with rows `w0` and `w1` (all of `x`'s length).
#[inline(always)]
fn dot2(x: &[u8], w0: &[u8], w1: &[u8]) -> (i32, i32) {
    let (mut s0, mut s1) = (0i32, 0i32);
    Isa::dot2_words(x, w0, w1, &mut s0, &mut s1);
    let tail = x.len() / 4 * 4;
    let (xr, r0, r1) = (
        x.get(tail..).unwrap_or(&[]),
        w0.get(tail..).unwrap_or(&[]),
        w1.get(tail..).unwrap_or(&[]),
    );
    for ((&a, &b0), &b1) in xr.iter().zip(r0).zip(r1) {
        let a = i32::from(a as i8);
        s0 = s0.wrapping_add(a * i32::from(b0 as i8));
        s1 = s1.wrapping_add(a * i32::from(b1 as i8));
    }
    (s0, s1)
}

/// One dot product (the odd row out).
#[inline(always)]
fn dot1(x: &[u8], w: &[u8]) -> i32 {
    let mut s = 0i32;
    let (xc, c) = (x.chunks_exact(4), w.chunks_exact(4));
    let (xr, r) = (xc.remainder(), c.remainder());
    for (xq, q) in xc.zip(c) {
        let (xv, v) = (word(xq), word(q));
        s = Isa::smlad(Isa::sxtb16(xv), Isa::sxtb16(v), s);
        s = Isa::smlad(Isa::sxtb16_ror8(xv), Isa::sxtb16_ror8(v), s);
    }
    for (&a, &b) in xr.iter().zip(r) {
        s = s.wrapping_add(i32::from(a as i8) * i32::from(b as i8));
    }
    s
}

/// `out[r] = Σᵢ x[i]·w[r·n + i]` for each row `r` (`n = x.len()`, `w` int8 bytes, at least
/// `out.len()` rows of `n`): what [`super::reference::dense_i8`] computes, three rows per pass.
pub fn rows_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
    let x: &[u8] = bytemuck::cast_slice(x);
    let n = x.len();
    if n == 0 {
        out.iter_mut().for_each(|o| *o = 0);
        return;
    }
    // Only rows that are all there are computed; outputs beyond them are left alone.
    let rows = (w.len() / n).min(out.len());
    let (out, mut w) = (&mut out[..rows], w.chunks_exact(n));
    let mut triples = out.chunks_exact_mut(3);
    for triple in &mut triples {
        if let (Some(w0), Some(w1), Some(w2)) = (w.next(), w.next(), w.next()) {
            triple.copy_from_slice(&dot3(x, [w0, w1, w2]));
        }
    }
    match (triples.into_remainder(), w.next(), w.next()) {
        ([a, b], Some(w0), Some(w1)) => (*a, *b) = dot2(x, w0, w1),
        ([a], Some(w0), _) => *a = dot1(x, w0),
        _ => {}
    }
}

/// What [`super::reference::conv_i8`] computes (valid, stride 1, position-major; `x` `[l][c]`,
/// `w` `[filters][k][c]`, `out` `[l − k + 1][filters]`), two positions by two filters per pass
/// ([`Simd32::block_rows`]): the windows of positions `p` and `p + 1` are `c` bytes apart in
/// `x`, and each input word and each filter word is unpacked once for two products. An odd last
/// filter goes through `dot2` with the two windows as its rows, an odd last position through
/// [`rows_i8`]. Lengths as the caller ([`super::fast::conv_i8`]) checks them: `x` is `c · l`
/// bytes, `w` holds `out.len() / (l − k + 1)` filters; other lengths compute over what is there.
pub fn conv_i8(x: &[i8], c: usize, l: usize, w: &[u8], k: usize, out: &mut [i32]) {
    let lo = (l + 1).saturating_sub(k);
    let span = k * c;
    let filters = out.len().checked_div(lo).unwrap_or(0);
    if filters == 0 || span == 0 {
        return;
    }
    let xb: &[u8] = bytemuck::cast_slice(x);
    let window = |p: usize| xb.get(p * c..p * c + span).unwrap_or(&[]);
    let whole = span / 4 * 4;
    let even = filters / 2 * 2;
    let mut pairs = out[..lo * filters].chunks_exact_mut(2 * filters);
    for (q, rows) in (&mut pairs).enumerate() {
        // Both positions' windows: `x0` and `x1`, `c` bytes apart.
        let both = xb.get(2 * q * c..(2 * q + 1) * c + span).unwrap_or(&[]);
        let (x0, x1) = (window(2 * q), window(2 * q + 1));
        if whole == 0 {
            rows.fill(0);
        } else {
            Isa::block_rows(both, c, w, span, rows, filters);
        }
        let (o0, o1) = rows.split_at_mut(filters);
        let (o0, last0) = o0.split_at_mut(even);
        let (o1, last1) = o1.split_at_mut(even);
        // The last bytes of windows that are not whole words.
        if whole < span {
            for ((a, b), f) in o0.iter_mut().zip(o1.iter_mut()).zip(w.chunks_exact(span)) {
                for ((&u, &v), &g) in x0.iter().zip(x1).zip(f).skip(whole) {
                    let g = i32::from(g as i8);
                    *a = a.wrapping_add(i32::from(u as i8) * g);
                    *b = b.wrapping_add(i32::from(v as i8) * g);
                }
            }
        }
        let wl = w.get(even * span..(even + 1) * span);
        if let ([a], [b], Some(wl)) = (last0, last1, wl) {
            (*a, *b) = dot2(wl, x0, x1);
        }
    }
    if let Some(row) = pairs.into_remainder().get_mut(..filters) {
        rows_i8(bytemuck::cast_slice(window(lo - 1)), w, row);
    }
}

/// What [`super::reference::max_pool_i8`] computes, four filters at a time with
/// [`Simd32::max_i8x4`] (filter counts that are multiples of four; others go to the reference):
/// each output word is the maximum of its `pool` input words, kept in a register.
pub fn max_pool_i8(
    x: &[i8],
    len: usize,
    filters: usize,
    pool: usize,
    stride: usize,
    out: &mut [i8],
) {
    if filters == 0 || !filters.is_multiple_of(4) {
        return super::reference::max_pool_i8(x, len, filters, pool, stride, out);
    }
    let pooled = super::pooled_len(len, pool, stride);
    let x: &[u8] = bytemuck::cast_slice(x);
    let out: &mut [u8] = bytemuck::cast_slice_mut(out);
    for (p, dst) in out.chunks_exact_mut(filters).take(pooled).enumerate() {
        let rows = x.get(p * stride * filters..).unwrap_or(&[]);
        let rows = rows.get(..pool * filters).unwrap_or(rows);
        for (j, d) in dst.chunks_exact_mut(4).enumerate() {
            let mut m = 0x8080_8080; // i8::MIN in each lane
            for row in rows.chunks_exact(filters) {
                m = Isa::max_i8x4(m, word(row.get(4 * j..).unwrap_or(&[0x80; 4])));
            }
            d.copy_from_slice(&m.to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::testing::Lcg;

    #[test]
    fn convolutions_match_the_reference_bit_for_bit() {
        let mut rng = Lcg(0x9E37_79B9);
        let mut next = || rng.next();
        // (channels, length, kernel, filters): the tiny preset's two layers, odd position and
        // filter counts, spans that are not whole words, a single position.
        for (c, l, k, f) in [
            (28, 40, 7, 16),
            (16, 16, 5, 32),
            (28, 40, 7, 4),
            (16, 17, 5, 3),
            (3, 9, 2, 5),
            (5, 6, 6, 3),
            (4, 4, 1, 1),
            (1, 7, 7, 2),
        ] {
            let lo = l + 1 - k;
            let x: std::vec::Vec<i8> = (0..c * l).map(|_| next() as i8).collect();
            let w: std::vec::Vec<u8> = (0..f * k * c).map(|_| next() as u8).collect();
            let (mut a, mut b) = (vec![0i32; lo * f], vec![7i32; lo * f]);
            super::super::reference::conv_i8(&x, c, l, &w, k, &mut a);
            conv_i8(&x, c, l, &w, k, &mut b);
            assert_eq!(a, b, "{c}×{l} * {f}×{k}");
            // −128 everywhere: the largest products.
            let x = vec![-128i8; c * l];
            let w = vec![0x80u8; f * k * c];
            conv_i8(&x, c, l, &w, k, &mut b);
            assert!(b.iter().all(|&v| v == 16_384 * (k * c) as i32));
        }
        // Short weights or output: nothing read or written out of bounds.
        let mut out = [9i32; 4];
        conv_i8(&[1; 6], 2, 3, &[1; 5], 2, &mut out);
        conv_i8(&[1; 6], 2, 3, &[1; 8], 2, &mut out[..3]);
    }

    #[test]
    fn max_pools_match_the_reference() {
        assert_eq!(Isa::max_i8x4(0x80_7F_01_FF, 0x7F_80_FF_00), 0x7F_7F_01_00);
        let mut rng = Lcg(0x2545_F491);
        // (length, filters, pool, stride): the tiny preset's layers, a length shorter than the
        // pool, uneven ends, a filter count the word path does not take.
        for (len, f, pool, stride) in [
            (34usize, 16, 4, 2),
            (12, 32, 2, 2),
            (3, 8, 4, 2),
            (9, 4, 3, 3),
            (7, 6, 2, 1),
        ] {
            let x: std::vec::Vec<i8> = (0..len * f).map(|_| rng.next() as i8).collect();
            let pooled = crate::kernels::pooled_len(len, pool, stride);
            let (mut a, mut b) = (vec![1i8; pooled * f + 3], vec![2i8; pooled * f + 3]);
            super::super::reference::max_pool_i8(&x, len, f, pool, stride, &mut a);
            max_pool_i8(&x, len, f, pool, stride, &mut b);
            assert_eq!(
                a[..pooled * f],
                b[..pooled * f],
                "{len} {f} {pool} {stride}"
            );
            assert_eq!(
                b[pooled * f..],
                [2, 2, 2],
                "nothing written past the pooled rows"
            );
        }
    }

    #[test]
    fn rows_match_the_reference_bit_for_bit() {
        let mut rng = Lcg(0x1234_5678);
        let mut next = || rng.next();
        for (n, rows) in [
            (1, 1),
            (3, 2),
            (4, 3),
            (7, 5),
            (41, 7),
            (196, 16),
            (256, 60),
            (1024, 3),
        ] {
            let x: std::vec::Vec<i8> = (0..n).map(|_| next() as i8).collect();
            let w: std::vec::Vec<u8> = (0..n * rows).map(|_| next() as u8).collect();
            let (mut a, mut b) = (vec![0i32; rows], vec![7i32; rows]);
            super::super::reference::dense_i8(&x, &w, &mut a);
            rows_i8(&x, &w, &mut b);
            assert_eq!(a, b, "{n}×{rows}");
            // −128 appears in activations' bytes here too: products up to 2¹⁴.
            let x = vec![-128i8; n];
            let w = vec![0x80u8; n * rows];
            rows_i8(&x, &w, &mut b);
            assert!(b.iter().all(|&v| v == 16_384 * n as i32));
        }
        // Short weights: rows that are missing are left alone, never read out of bounds.
        let mut out = [9i32; 3];
        rows_i8(&[1, 2], &[1, 1, 1, 1], &mut out);
        assert_eq!(out, [3, 3, 9]);
    }
}
