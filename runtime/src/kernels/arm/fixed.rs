//! The integer front-end's loops on Armv7E-M, as `asm!` blocks: the FFT's radix-2² passes
//! ([`crate::kernels::fast::fft_fixed`], for the 512-point transform of the 16 kHz setting), the
//! window ([`window_fixed`]), the real split ([`split_fixed`]) and the filterbank's segment sums
//! ([`band_run_fixed`]). Each is the instructions of [`crate::kernels::reference`]'s arithmetic —
//! `SMULWB`/`SMULWT` are [`mulw`](crate::kernels::reference::mulw) (`⌊x·c / 2¹⁶⌋`, the halfword `c`
//! signed), `SMLAWB` adds one more such product, the halving butterfly's `(a >> 1) ± t` is one
//! `ADD`/`RSB` with the shifted operand, `SMULL`/`SMLAL`/`UMLAL`/`MLA` the filterbank's exact sums.
//! The same integers in the same order: the results are the reference's bits (the firmware example
//! checks these loops against the reference at start-up, and the front-end's output against the
//! host's, bit for bit, on the Cortex-M4F and M33).
//!
//! A pass of span `m` holds groups of `4m` complex values; its column `p` of a group is `x0 …
//! x3` at `p, p + m, p + 2m, p + 3m`: the butterflies `(x0, x1)` and `(x2, x3)` with
//! `W_{2m}^p`, then `(x0, x2)` with `W_{4m}^p` and `(x1, x3)` with `W_{4m}^{p+m}`. Column 0's
//! first three twiddles are 1 (the trivial butterfly, `t = b >> 1`), its fourth `W_N^{N/4}`.
//! Per general column: 4 `LDRD`, 3 twiddle loads, 4 × 5 multiplies, 16 additions, 4 `STRD` and
//! the loop, 52 instructions for 4 butterflies; column 0 takes 38.
//!
//! Built only for `target_arch = "arm"` with the `dsp` feature; elsewhere each function
//! declines and the portable loop runs.

/// Runs the radix-2² pass of span `m` over `buf` (`N = buf.len()` i32s, `N/2` complex values)
/// when there is a column loop for it (`N = 512`; `m` = 1, 4, 16 or 64) and `twiddles` (`W_N^k`
/// for `k < N/2`, interleaved Q15) is word-aligned; returns whether it did.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
pub fn fft_fixed_pass(buf: &mut [i32], twiddles: &[i16], m: usize) -> bool {
    const N: usize = 512;
    if buf.len() != N || twiddles.len() != N || !(twiddles.as_ptr() as usize).is_multiple_of(4) {
        return false;
    }
    // W_N^{N/4}, the fourth twiddle of every column 0, as the word the loop reads.
    let w3 = match twiddles.get(N / 2..N / 2 + 2) {
        Some(&[re, im]) => u32::from(re as u16) | (u32::from(im as u16) << 16),
        _ => return false,
    };
    match m {
        1 => columns0::<1>(buf, w3),
        4 => {
            columns0::<4>(buf, w3);
            columns_4(buf, twiddles);
        }
        16 => {
            columns0::<16>(buf, w3);
            columns_16(buf, twiddles);
        }
        64 => {
            columns0::<64>(buf, w3);
            columns_64(buf, twiddles);
        }
        _ => return false,
    }
    true
}

/// Never: the portable loop runs (no `asm!` here).
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
pub fn fft_fixed_pass(_buf: &mut [i32], _twiddles: &[i16], _m: usize) -> bool {
    false
}

/// The trivial butterfly of the values in `a` (`re`, `im`) and `b`, in place, with `t` in
/// `r11`, `r12`: `a, b ← (a >> 1) ± (b >> 1)`.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
macro_rules! trivial {
    ($ar:literal, $ai:literal, $br:literal, $bi:literal) => {
        concat!(
            "asr r11, ",
            $br,
            ", #1\n",
            "asr r12, ",
            $bi,
            ", #1\n",
            "rsb ",
            $br,
            ", r11, ",
            $ar,
            ", asr #1\n",
            "add ",
            $ar,
            ", r11, ",
            $ar,
            ", asr #1\n",
            "rsb ",
            $bi,
            ", r12, ",
            $ai,
            ", asr #1\n",
            "add ",
            $ai,
            ", r12, ",
            $ai,
            ", asr #1\n",
        )
    };
}

/// The butterfly of `a` and `b` with the twiddle word `w` (`re` low, `im` high halfword):
/// `t = (mulw(b_re, w_re) − mulw(b_im, w_im), mulw(b_re, w_im) + mulw(b_im, w_re))` in `r11`,
/// `r12`, then `a, b ← (a >> 1) ± t`.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
macro_rules! twiddled {
    ($ar:literal, $ai:literal, $br:literal, $bi:literal, $w:literal) => {
        concat!(
            "smulwb r11, ",
            $br,
            ", ",
            $w,
            "\n",
            "smulwt r12, ",
            $bi,
            ", ",
            $w,
            "\n",
            "sub r11, r11, r12\n",
            "smulwt r12, ",
            $br,
            ", ",
            $w,
            "\n",
            "smlawb r12, ",
            $bi,
            ", ",
            $w,
            ", r12\n",
            "rsb ",
            $br,
            ", r11, ",
            $ar,
            ", asr #1\n",
            "add ",
            $ar,
            ", r11, ",
            $ar,
            ", asr #1\n",
            "rsb ",
            $bi,
            ", r12, ",
            $ai,
            ", asr #1\n",
            "add ",
            $ai,
            ", r12, ",
            $ai,
            ", asr #1\n",
        )
    };
}

/// Column 0 of every group of the pass of span `M` (`buf`: 512 i32s).
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
fn columns0<const M: usize>(buf: &mut [i32], w3: u32) {
    if buf.len() != 512 || M == 0 || M > 64 {
        return;
    }
    // Column 0 of group g: x_j at byte 32M·g + 8M·j; the loop's pointer sits in the middle of
    // the four (`12M` bytes on), so that every offset fits an `LDRD`'s ±1020.
    let start = buf.as_mut_ptr().wrapping_byte_add(12 * M);
    let end = start.wrapping_byte_add(2048);
    // SAFETY: reads and writes the words at `r0 − 12M … r0 + 12M + 4` for `r0 = start + 32M·g`,
    // `g < 2048 / 32M` (the groups: `512 / 8M` of them, `M` a power of four up to 64 as the
    // caller's match gives): `32M·g + 8M·j + 4 < 2048` bytes, inside `buf` (512 i32s, checked
    // above); `LDRD`/`STRD` of `i32` pairs at multiples of 8 bytes from `buf`'s 4-aligned start
    // (word-aligned, as both need). No operand is in `r6`, `r7` or `r9`; those are pushed first
    // and popped last, so the block returns with them and `sp` as it found them. Only the
    // declared registers and the flags change besides.
    unsafe {
        core::arch::asm!(
            "push {{r6, r7, r9}}",
            "2:",
            "ldrd r3, r4, [r0, #-{o12}]",
            "ldrd r5, r6, [r0, #-{o4}]",
            "ldrd r7, r8, [r0, #{o4}]",
            "ldrd r9, r10, [r0, #{o12}]",
            trivial!("r3", "r4", "r5", "r6"),
            trivial!("r7", "r8", "r9", "r10"),
            trivial!("r3", "r4", "r7", "r8"),
            twiddled!("r5", "r6", "r9", "r10", "r1"),
            "strd r3, r4, [r0, #-{o12}]",
            "strd r5, r6, [r0, #-{o4}]",
            "strd r7, r8, [r0, #{o4}]",
            "strd r9, r10, [r0, #{o12}]",
            "add r0, r0, #{o32}",
            "cmp r0, r2",
            "bne 2b",
            "pop {{r6, r7, r9}}",
            o12 = const 12 * M,
            o4 = const 4 * M,
            o32 = const 32 * M,
            inout("r0") start => _,
            in("r1") w3,
            in("r2") end,
            out("r3") _,
            out("r4") _,
            out("r5") _,
            out("r8") _,
            out("r10") _,
            out("r11") _,
            out("r12") _,
        );
    }
}

/// Columns `1 … M − 1` of every group of the pass of span `M` (`buf` and `twiddles`: 512
/// each), for `M` = 4, 16, 64 (the twiddle steps and offsets are the instructions'
/// immediates: `S2 = 512 / M` bytes per column for `W_{4M}^p`, twice that for `W_{2M}^p`,
/// `W_{4M}^{p+M}` 512 bytes after `W_{4M}^p`).
#[cfg(all(target_arch = "arm", feature = "dsp"))]
macro_rules! columns {
    ($name:ident, $m:literal) => {
        #[cfg(all(target_arch = "arm", feature = "dsp"))]
        #[inline(always)]
        #[allow(unsafe_code)]
        fn $name(buf: &mut [i32], twiddles: &[i16]) {
            const M: usize = $m;
            if buf.len() != 512 || twiddles.len() != 512 {
                return;
            }
            let tw = twiddles.as_ptr();
            // The group count hidden from the optimiser: one copy of the loop, not one per group.
            for g in 0..core::hint::black_box(512 / (8 * M)) {
                // Column 1 of group g: x0 at byte 32M·g + 8, the pointer 12M further.
                let start = buf.as_mut_ptr().wrapping_byte_add(32 * M * g + 8 + 12 * M);
                // SAFETY: reads and writes, for columns p = 1 … M − 1 (the loop runs while
                // `r2 = p·S2` is below 512 = M·S2), the words at `r0 − 12M … r0 + 12M + 4` for
                // `r0 = start + 8(p − 1)`: bytes `32M·g + 8p + 8M·j … + 4` (j < 4), below
                // `32M·(g + 1) ≤ 2048`, inside `buf`; 8-byte steps from its 4-aligned start
                // (word-aligned `LDRD`/`STRD`). Reads the twiddle words at bytes `2·p·S2`,
                // `p·S2` and `p·S2 + 512` of `twiddles` (1024 bytes): below `2·512 − 2·S2`
                // and `1024 − S2`, word-aligned (checked by the caller). No operand is in `r6`,
                // `r7` or `r9`; those are pushed first and popped last, so the block returns
                // with them and `sp` as it found them. Only the declared registers and the
                // flags change besides.
                unsafe {
                    core::arch::asm!(
                        "push {{r6, r7, r9}}",
                        "2:",
                        "ldrd r3, r4, [r0, #-{o12}]",
                        "ldrd r5, r6, [r0, #-{o4}]",
                        "ldrd r7, r8, [r0, #{o4}]",
                        "ldrd r9, r10, [r0, #{o12}]",
                        "ldr lr, [r1, r2, lsl #1]",
                        twiddled!("r3", "r4", "r5", "r6", "lr"),
                        twiddled!("r7", "r8", "r9", "r10", "lr"),
                        "ldr lr, [r1, r2]",
                        twiddled!("r3", "r4", "r7", "r8", "lr"),
                        "add lr, r1, r2",
                        "ldr lr, [lr, #512]",
                        twiddled!("r5", "r6", "r9", "r10", "lr"),
                        "strd r3, r4, [r0, #-{o12}]",
                        "strd r5, r6, [r0, #-{o4}]",
                        "strd r7, r8, [r0, #{o4}]",
                        "strd r9, r10, [r0, #{o12}]",
                        "add r0, r0, #8",
                        "add r2, r2, #{s2}",
                        "cmp r2, #512",
                        "blo 2b",
                        "pop {{r6, r7, r9}}",
                        o12 = const 12 * M,
                        o4 = const 4 * M,
                        s2 = const 512 / M,
                        inout("r0") start => _,
                        in("r1") tw,
                        inout("r2") 512 / M => _,
                        out("r3") _,
                        out("r4") _,
                        out("r5") _,
                        out("r8") _,
                        out("r10") _,
                        out("r11") _,
                        out("r12") _,
                        out("lr") _,
                    );
                }
            }
        }
    };
}

#[cfg(all(target_arch = "arm", feature = "dsp"))]
columns!(columns_4, 4);
#[cfg(all(target_arch = "arm", feature = "dsp"))]
columns!(columns_16, 16);
#[cfg(all(target_arch = "arm", feature = "dsp"))]
columns!(columns_64, 64);

/// [`crate::kernels::reference::window_fixed`] in one loop of 13 instructions per pair (`LDRD` of
/// the samples, the shift, one `LDR` of the two window halfwords, `SMULWB`/`SMULWT`, `RBIT` and a
/// shift for the bit-reversed place, one `STRD`), when `w` is word-aligned, `out` holds every place
/// (`2^(bits+1)` values), `bits ≥ 1` and one of the shifts is 0; returns whether it ran.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[allow(unsafe_code)]
pub fn window_fixed(
    y: &[i32],
    w: &[u16],
    (left, right): (u32, u32),
    out: &mut [i32],
    from: usize,
    bits: u32,
) -> bool {
    let pairs = (y.len() / 2).min(w.len() / 2);
    if !(1..=16).contains(&bits)
        || out.len() < 2usize << bits
        || !(w.as_ptr() as usize).is_multiple_of(4)
        || (left != 0 && right != 0)
        || left > 31
        || right > 31
        || from.checked_add(pairs).is_none_or(|end| end > 1 << bits)
    {
        return false;
    }
    if pairs == 0 {
        return true;
    }
    macro_rules! window_loop {
        ($shift:literal, $amount:expr) => {
            // SAFETY: reads `pairs` pairs of `y` (from `r0`, 8 bytes a step) and `pairs` words
            // of `w` (from `r1`, word-aligned, checked above), both within their lengths
            // (`pairs` is the shorter's); writes the pair at byte `8·r` of `out` for
            // `r = reverse(i) >> (32 − bits) < 2^bits` (`i` from `from` to `from + pairs ≤
            // 2^bits`), inside `out` (at least `2^(bits+1)` i32s, checked above), 8-byte
            // steps from its 4-aligned start (word-aligned `STRD`). No stack; only the
            // declared registers and the flags change.
            unsafe {
                core::arch::asm!(
                    "2:",
                    "ldrd r10, r11, [r0], #8",
                    concat!($shift, " r10, r10, r5"),
                    concat!($shift, " r11, r11, r5"),
                    "ldr r12, [r1], #4",
                    "smulwb r10, r10, r12",
                    "smulwt r11, r11, r12",
                    "rbit lr, r3",
                    "lsr lr, lr, r8",
                    "add lr, r2, lr, lsl #3",
                    "strd r10, r11, [lr]",
                    "add r3, r3, #1",
                    "cmp r3, r4",
                    "bne 2b",
                    inout("r0") y.as_ptr() => _,
                    inout("r1") w.as_ptr() => _,
                    in("r2") out.as_mut_ptr(),
                    inout("r3") from => _,
                    in("r4") from + pairs,
                    in("r5") $amount,
                    in("r8") 32 - bits,
                    out("r10") _,
                    out("r11") _,
                    out("r12") _,
                    out("lr") _,
                    options(nostack),
                );
            }
        };
    }
    if right == 0 {
        window_loop!("lsl", left);
    } else {
        window_loop!("asr", right);
    }
    true
}

/// Never: the portable loop runs.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
pub fn window_fixed(
    _y: &[i32],
    _w: &[u16],
    _shift: (u32, u32),
    _out: &mut [i32],
    _from: usize,
    _bits: u32,
) -> bool {
    false
}

/// [`crate::kernels::reference::band_run_fixed`] in one loop of 13 instructions per bin (`LDRD`
/// of the bin, two shifts, `SMULL` and `SMLAL` for the power, `LDRH` of the weight, `RSB` for its
/// complement, `UMLAL` and `MLA` per band, the loop), for at least one bin and `drop < 32`.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[allow(unsafe_code)]
pub fn band_run_fixed(bins: &[i32], rise: &[u16], drop: u32) -> Option<[(u64, u32); 2]> {
    let n = (bins.len() / 2).min(rise.len());
    if n == 0 || drop > 31 {
        return None;
    }
    let (up_lo, up_hi, up_top, down_lo, down_hi, down_top): (u32, u32, u32, u32, u32, u32);
    // SAFETY: reads `n` pairs of `bins` (from `r0`, 8 bytes a step, until `r2`, the end of the
    // `n`-th pair) and `n` halfwords of `rise` (from `r1`): `n` is the shorter's length, and
    // `n ≥ 1`, so the loop (which tests at its end) stops at `r2`. No operand is in `r6`, `r7`
    // or `r9`; those are pushed first and popped last (their sums moved to `r1` and `r3`
    // before), so the block returns with them and `sp` as it found them. Only the declared
    // registers and the flags change besides.
    unsafe {
        core::arch::asm!(
            "push {{r6, r7, r9}}",
            "mov r4, #0",
            "mov r5, #0",
            "mov r6, #0",
            "mov r8, #0",
            "mov r9, #0",
            "mov r10, #0",
            "2:",
            "ldrd r11, r12, [r0], #8",
            "asr r11, r11, r3",
            "asr r12, r12, r3",
            "smull lr, r7, r11, r11",
            "smlal lr, r7, r12, r12",
            "ldrh r11, [r1], #2",
            "rsb r12, r11, #16384",
            "umlal r4, r5, lr, r11",
            "mla r6, r7, r11, r6",
            "umlal r8, r9, lr, r12",
            "mla r10, r7, r12, r10",
            "cmp r0, r2",
            "bne 2b",
            "mov r1, r6",
            "mov r3, r9",
            "pop {{r6, r7, r9}}",
            inout("r0") bins.as_ptr() => _,
            inout("r1") rise.as_ptr() => up_top,
            in("r2") bins.as_ptr().wrapping_add(2 * n),
            inout("r3") drop => down_hi,
            out("r4") up_lo,
            out("r5") up_hi,
            out("r8") down_lo,
            out("r10") down_top,
            out("r11") _,
            out("r12") _,
            out("lr") _,
        );
    }
    let wide = |lo: u32, hi: u32| u64::from(lo) | (u64::from(hi) << 32);
    Some([
        (wide(up_lo, up_hi), up_top),
        (wide(down_lo, down_hi), down_top),
    ])
}

/// Never: the portable loop runs.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
pub fn band_run_fixed(_bins: &[i32], _rise: &[u16], _drop: u32) -> Option<[(u64, u32); 2]> {
    None
}

/// [`crate::kernels::reference::split_fixed`] for the 512-point transform (`low` and `high` 256
/// i32s each, `twiddles` word-aligned and at least 256 long): one loop over `k = 1 … 127` of two
/// `LDRD`s, the twiddle word, four additions for `E` and `O`, the five multiplies of `cmulw`,
/// six instructions for the outputs (the halving of `E` in their shifted operands), two
/// `STRD`s, eight for the bound (`EOR` with the sign, `ORR`) and the loop: 29 per pair.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[allow(unsafe_code)]
pub fn split_fixed(low: &mut [i32], high: &mut [i32], twiddles: &[i16]) -> Option<u32> {
    if low.len() != 256 || high.len() != 256 || twiddles.len() < 256 {
        return None;
    }
    if !(twiddles.as_ptr() as usize).is_multiple_of(4) {
        return None;
    }
    let top: u32;
    // SAFETY: for k = 1 … 127: reads and writes the pair at byte `8k` of `low` (`r0`, from 8,
    // 8 bytes a step: below 1024 = `low`'s 256 i32s) and the pair at byte `8(128 − k)` of
    // `high` (`r1` from its end, 1024, down 8 a step before each access: at least 8), and
    // reads the twiddle word at byte `4k` of `twiddles` (`r2` from 4: below 512 ≤ its 256
    // i16s, word-aligned, checked above); `LDRD`/`STRD` at multiples of 8 from the slices'
    // 4-aligned starts (word-aligned). No operand is in `r6`, `r7` or `r9`; those are pushed
    // first and popped last (the bound moved to `r2` before), so the block returns with them and
    // `sp` as it found them. Only the declared registers and the flags change besides.
    unsafe {
        core::arch::asm!(
            "push {{r6, r7, r9}}",
            "mov r7, #127",
            "mov r9, #0",
            "2:",
            "ldrd r3, r4, [r0]",
            "ldrd r5, r6, [r1, #-8]",
            "ldr r12, [r2], #4",
            "add r8, r3, r5",
            "sub r10, r4, r6",
            "sub r3, r3, r5",
            "add r4, r4, r6",
            "smulwb r11, r3, r12",
            "smulwt lr, r4, r12",
            "sub r11, r11, lr",
            "smulwt lr, r3, r12",
            "smlawb lr, r4, r12, lr",
            "add r3, lr, r8, asr #1",
            "rsb r4, r11, r10, asr #1",
            "rsb r5, lr, r8, asr #1",
            "add r6, r11, r10, asr #1",
            "rsb r6, r6, #0",
            "strd r3, r4, [r0], #8",
            "strd r5, r6, [r1, #-8]!",
            "eor r3, r3, r3, asr #31",
            "eor r4, r4, r4, asr #31",
            "eor r5, r5, r5, asr #31",
            "eor r6, r6, r6, asr #31",
            "orr r9, r9, r3",
            "orr r4, r4, r5",
            "orr r9, r9, r6",
            "orr r9, r9, r4",
            "subs r7, r7, #1",
            "bne 2b",
            "mov r2, r9",
            "pop {{r6, r7, r9}}",
            inout("r0") low.as_mut_ptr().wrapping_add(2) => _,
            inout("r1") high.as_mut_ptr().wrapping_add(256) => _,
            inout("r2") twiddles.as_ptr().wrapping_add(2) => top,
            out("r3") _,
            out("r4") _,
            out("r5") _,
            out("r8") _,
            out("r10") _,
            out("r11") _,
            out("r12") _,
            out("lr") _,
        );
    }
    Some(top)
}

/// Never: the portable loop runs.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
pub fn split_fixed(_low: &mut [i32], _high: &mut [i32], _twiddles: &[i16]) -> Option<u32> {
    None
}
