//! The Armv7E-M instructions the int8 kernels of [`super::dsp`] are written with, as a trait
//! ([`Simd32`], after the Arm C Language Extensions' name for the DSP extension's packed
//! instructions), with the word loops built of them that are `asm!` blocks on Arm:
//! `arm::Armv7em` implements it with the instructions ([`super::arm`]; Arm builds with the `dsp`
//! feature), [`super::models::Model`] in plain Rust. `rows_word`, one word against each row
//! with the instructions one at a time, is shared by both.

/// The Armv7E-M instructions the int8 kernels are written with, and the word loops that are
/// `asm!` blocks on Arm (their plain-Rust forms: [`super::models::Model`]); [`super::dsp`] runs
/// them as [`super::dsp::Isa`].
pub trait Simd32 {
    /// `SXTB16 x`: bytes 0 and 2 of `x`, sign-extended to the low and high halfwords.
    fn sxtb16(x: u32) -> u32;

    /// `SXTB16 x, ROR #8`: bytes 1 and 3 of `x`, sign-extended to the low and high halfwords.
    fn sxtb16_ror8(x: u32) -> u32;

    /// `SMLAD acc, x, y`: `acc + x.lo·y.lo + x.hi·y.hi` on signed halfwords, wrapping.
    fn smlad(x: u32, y: u32, acc: i32) -> i32;

    /// `SSUB8` then `SEL`: the bytewise signed maximum of `a` and `b` (four `i8` lanes).
    fn max_i8x4(a: u32, b: u32) -> u32;

    /// The word loop of two dot products: adds `x · w0` and `x · w1` over the whole words all
    /// three hold to `s0` and `s1`.
    fn dot2_words(x: &[u8], w0: &[u8], w1: &[u8], s0: &mut i32, s1: &mut i32);

    /// The word loop of three dot products: adds `x · w[r]` over the whole words `x` and all
    /// three rows hold to `s[r]`.
    fn dot3_words(x: &[u8], w: [&[u8]; 3], s: &mut [i32; 3]);

    /// Two convolution positions by every pair of filters. With `x0 = x[.. span]` and
    /// `x1 = x[c .. c + span]` (the two positions' windows) and `w` `[filters][span]`:
    /// `out[f] = x0 · w[f]` and `out[filters + f] = x1 · w[f]` for `f < 2 · pairs`, over the
    /// whole words of the windows (`words`, at least one; the caller adds any last bytes). Only
    /// whole pairs that `x`, `w` and `out` hold are computed, and `2 · pairs ≤ filters`.
    fn block_rows(x: &[u8], c: usize, w: &[u8], span: usize, out: &mut [i32], filters: usize);
}

/// The little-endian word at the start of `b` (0 if `b` is shorter).
#[inline(always)]
pub(super) fn word(b: &[u8]) -> u32 {
    match b {
        &[a, b, c, d, ..] => u32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

/// One input word (bytes `at .. at + 4` of `x`) against the same word of each row, with the
/// instructions one at a time: the word loops' plain-Rust form ([`super::models`]), and the odd
/// last word of `dot3_words` on Arm. `at + 4` must not pass the end of `x` or of any row.
#[inline(always)]
pub(super) fn rows_word<I: Simd32, const R: usize>(
    x: &[u8],
    w: &[&[u8]; R],
    at: usize,
    s: &mut [i32; R],
) {
    let xv = word(x.get(at..).unwrap_or(&[]));
    let (xe, xo) = (I::sxtb16(xv), I::sxtb16_ror8(xv));
    for (acc, row) in s.iter_mut().zip(w) {
        let v = word(row.get(at..).unwrap_or(&[]));
        *acc = I::smlad(xe, I::sxtb16(v), *acc);
        *acc = I::smlad(xo, I::sxtb16_ror8(v), *acc);
    }
}
