//! The int8 row loops in plain Rust that [`super::fast`] runs where there are no instructions of
//! its own ([`rows_scalar`] on 32-bit cores, [`rows_portable`] elsewhere) and that
//! `super::x86` compiles for its wider tiers: every output one contiguous dot product
//! ([`dot_i8`]).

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

/// [`rows_portable`] for 32-bit scalar cores: four rows per pass, their four sums in registers,
/// each input byte loaded once for the four (a load and a multiply-accumulate per MAC instead of
/// the lanes' loads and stores). The same sums: integer additions in any order.
#[inline(always)]
#[cfg_attr(
    not(all(
        target_pointer_width = "32",
        not(any(all(target_arch = "arm", feature = "dsp"), target_arch = "x86_64"))
    )),
    allow(dead_code)
)]
pub fn rows_scalar(x: &[i8], w: &[u8], out: &mut [i32]) {
    let n = x.len().max(1);
    let mut quads = out.chunks_exact_mut(4);
    let mut rows = w.chunks_exact(4 * n);
    for (quad, rows4) in (&mut quads).zip(&mut rows) {
        let (r0, rest) = rows4.split_at(n);
        let (r1, rest) = rest.split_at(n);
        let (r2, r3) = rest.split_at(n);
        let (mut s0, mut s1, mut s2, mut s3) = (0i32, 0i32, 0i32, 0i32);
        for ((((&xi, &a), &b), &c), &d) in x.iter().zip(r0).zip(r1).zip(r2).zip(r3) {
            let xi = i32::from(xi);
            s0 = s0.wrapping_add(xi * i32::from(a as i8));
            s1 = s1.wrapping_add(xi * i32::from(b as i8));
            s2 = s2.wrapping_add(xi * i32::from(c as i8));
            s3 = s3.wrapping_add(xi * i32::from(d as i8));
        }
        quad.copy_from_slice(&[s0, s1, s2, s3]);
    }
    let rest = rows.remainder().chunks_exact(n);
    for (acc, row) in quads.into_remainder().iter_mut().zip(rest) {
        *acc = x.iter().zip(row).fold(0i32, |s, (&xi, &wi)| {
            s.wrapping_add(i32::from(xi) * i32::from(wi as i8))
        });
    }
}

/// One [`dot_i8`] per row: the portable row loop.
#[inline(always)]
pub fn rows_portable(x: &[i8], w: &[u8], out: &mut [i32]) {
    for (acc, row) in out.iter_mut().zip(w.chunks_exact(x.len().max(1))) {
        *acc = dot_i8(x, row);
    }
}
