//! The kernels written with Armv7E-M instructions, each beside the portable kernel it matches
//! bit for bit ([`super::reference`]).
//!
//! int8 dot products with the DSP instructions (Cortex-M4, M7, M33 with DSP): `SXTB16` unpacks
//! two of a word's four bytes into sign-extended halfwords, `SMLAD` multiplies two halfword
//! pairs and adds both products to an accumulator — two multiply-accumulates per instruction.
//! - [`rows_i8`] (dense layers) computes three output rows per pass, so each input word is
//!   unpacked once for all three: per four inputs, 4 loads, 8 unpacks and 6 `SMLAD`s (1.5
//!   instructions per multiply-accumulate; 1.58 with the loop branch, taken once per two words).
//!   The last one or two rows of a layer go one or two at a time.
//! - [`conv_i8`] (convolutions) computes two positions by two filters per pass, since the
//!   windows of neighbouring positions are in the input too: per word of each, 4 loads, 8
//!   unpacks and 8 `SMLAD`s for 16 multiply-accumulates (1.31 with the loop), in one `asm!`
//!   block that runs all the filter pairs of a position pair and uses 14 registers.
//! - [`max_pool_i8`]: `SSUB8` and `SEL` take the bytewise maximum of two words, four filters
//!   per instruction pair.
//!
//! On hard-float targets, two loops of the MFSC front-end in FPU instructions, each operation the
//! portable kernel's (IEEE single precision, no fused multiply-add), in its order:
//! `product_f32` (the window, [`super::reference::product_f32`]: `VLDMIA` of eight samples and
//! eight weights, eight `VMUL`, one `VSTMIA`) and `filterbank_f32` (power and the two band
//! sums of [`super::reference::filterbank_f32`], 11 instructions per bin). Both exist only in
//! Arm builds.
//!
//! On x86-64, [`x86`] runs the portable row loop compiled for AVX2 or AVX-512 when the processor
//! has them.
//!
//! This and [`super::arm_fixed`] (the integer front-end's loops, under the same rules) are
//! the modules of the crate with `unsafe` code: on Arm all of it `asm!`, the
//! instructions as single-instruction statements with no memory access, and loops that read
//! (and for the convolution, window and filterbank, write) only the slices they are given. Each
//! block has its `// SAFETY:` comment, and all of it is built only for `target_arch = "arm"`
//! with the `dsp` feature (the FPU loops also need `target_abi = "eabihf"`); on x86-64, the
//! calls of the AVX2- and AVX-512-compiled loops after run-time detection. Elsewhere the int8
//! functions are written out in plain Rust ([`sxtb16`], [`smlad`], [`max_i8x4`]), so the
//! kernels' structure is tested on any host against [`super::reference`]; on the device the
//! firmware example checks the instructions themselves against the reference (the FPU loops too,
//! by their bits), and its whole log against the host's, bit for bit. `SMLAD`'s additions wrap
//! (they only set the Q flag on overflow), like the reference's `wrapping_add`: the results are
//! identical.

/// `SXTB16 x`: bytes 0 and 2 of `x`, sign-extended to the low and high halfwords.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn sxtb16(x: u32) -> u32 {
    let r: u32;
    // SAFETY: SXTB16 only reads `x` and writes `r`: no memory, no flags, no stack (Armv7E-M
    // DSP extension, present on every target this cfg selects).
    unsafe {
        core::arch::asm!("sxtb16 {r}, {x}", r = lateout(reg) r, x = in(reg) x,
            options(pure, nomem, nostack, preserves_flags));
    }
    r
}

/// `SXTB16 x, ROR #8`: bytes 1 and 3 of `x`, sign-extended to the low and high halfwords.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn sxtb16_ror8(x: u32) -> u32 {
    let r: u32;
    // SAFETY: as for `sxtb16`: registers only.
    unsafe {
        core::arch::asm!("sxtb16 {r}, {x}, ror #8", r = lateout(reg) r, x = in(reg) x,
            options(pure, nomem, nostack, preserves_flags));
    }
    r
}

/// `SMLAD acc, x, y`: `acc + x.lo·y.lo + x.hi·y.hi` on signed halfwords, wrapping.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn smlad(x: u32, y: u32, acc: i32) -> i32 {
    let r: i32;
    // SAFETY: SMLAD reads three registers and writes one; it may set the sticky Q flag on
    // overflow, which nothing in this crate reads (so `preserves_flags` is not claimed).
    unsafe {
        core::arch::asm!("smlad {r}, {x}, {y}, {a}", r = lateout(reg) r, x = in(reg) x,
            y = in(reg) y, a = in(reg) acc, options(pure, nomem, nostack));
    }
    r
}

/// `SXTB16 x` in plain Rust (hosts, and Arm builds without the `dsp` feature).
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
pub fn sxtb16(x: u32) -> u32 {
    let half = |b: u32| u32::from(b as u8 as i8 as i16 as u16);
    half(x) | (half(x >> 16) << 16)
}

/// `SXTB16 x, ROR #8` in plain Rust.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
pub fn sxtb16_ror8(x: u32) -> u32 {
    sxtb16(x.rotate_right(8))
}

/// `SMLAD` in plain Rust.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
pub fn smlad(x: u32, y: u32, acc: i32) -> i32 {
    let lo = i32::from(x as u16 as i16) * i32::from(y as u16 as i16);
    let hi = i32::from((x >> 16) as u16 as i16) * i32::from((y >> 16) as u16 as i16);
    acc.wrapping_add(lo).wrapping_add(hi)
}

/// `SSUB8` then `SEL`: the bytewise signed maximum of `a` and `b` (four `i8` lanes).
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn max_i8x4(a: u32, b: u32) -> u32 {
    let r: u32;
    // SAFETY: SSUB8 writes `r` and the APSR.GE flags (`a − b ≥ 0` per signed byte), SEL reads
    // them and writes `r`: registers and flags only, no memory, no stack. `r` is a plain `out`
    // operand, so it is not `a` or `b`, which SEL reads after SSUB8 has written it.
    unsafe {
        core::arch::asm!("ssub8 {r}, {a}, {b}", "sel {r}, {a}, {b}", r = out(reg) r,
            a = in(reg) a, b = in(reg) b, options(pure, nomem, nostack));
    }
    r
}

/// The bytewise signed maximum in plain Rust (hosts, and Arm builds without `dsp`).
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
pub fn max_i8x4(a: u32, b: u32) -> u32 {
    let (a, b) = (a.to_le_bytes(), b.to_le_bytes());
    u32::from_le_bytes(core::array::from_fn(|i| (a[i] as i8).max(b[i] as i8) as u8))
}

#[inline(always)]
fn word(b: &[u8]) -> u32 {
    match b {
        &[a, b, c, d, ..] => u32::from_le_bytes([a, b, c, d]),
        _ => 0,
    }
}

/// Loads the next input word (`{xp}`, post-incremented) and unpacks it into `{xe}` (bytes 0, 2)
/// and `{xo}` (bytes 1, 3); `{v}` is scratch.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
macro_rules! x_word {
    () => {
        concat!(
            "ldr {v}, [{xp}], #4\n",
            "sxtb16 {xe}, {v}\n",
            "sxtb16 {xo}, {v}, ror #8\n",
        )
    };
}

/// Loads the next word of the row at `{$p}` (post-incremented), unpacks it and adds its two
/// halfword pairs times `{xe}` and `{xo}` to `{$s}`; `{v}` and `{t}` are scratch.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
macro_rules! row_word {
    ($p:literal, $s:literal) => {
        concat!(
            "ldr {v}, [{",
            $p,
            "}], #4\n",
            "sxtb16 {t}, {v}\n",
            "smlad {",
            $s,
            "}, {xe}, {t}, {",
            $s,
            "}\n",
            "sxtb16 {t}, {v}, ror #8\n",
            "smlad {",
            $s,
            "}, {xo}, {t}, {",
            $s,
            "}\n",
        )
    };
}

/// The word loop of [`dot2`] in one `asm!` block: per input word, three post-incremented loads,
/// six unpacks and four `SMLAD`s, then the loop branch (15 instructions per 8 multiply-accumulates).
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
fn dot2_words(x: &[u8], w0: &[u8], w1: &[u8], s0: &mut i32, s1: &mut i32) {
    let words = x.len().min(w0.len()).min(w1.len()) / 4;
    if words == 0 {
        return;
    }
    // SAFETY: the loop reads `words` whole words from each of `x`, `w0` and `w1`, which hold at
    // least `4 · words` bytes (computed just above); unaligned word loads are architectural on
    // Armv7-M (`LDR`, not `LDRD`/`LDM`). Only the named registers and the flags change.
    unsafe {
        core::arch::asm!(
            "2:",
            x_word!(),
            row_word!("p0", "s0"),
            row_word!("p1", "s1"),
            "subs {n}, {n}, #1",
            "bne 2b",
            xp = inout(reg) x.as_ptr() => _,
            p0 = inout(reg) w0.as_ptr() => _,
            p1 = inout(reg) w1.as_ptr() => _,
            n = inout(reg) words => _,
            s0 = inout(reg) *s0,
            s1 = inout(reg) *s1,
            xe = out(reg) _,
            xo = out(reg) _,
            v = out(reg) _,
            t = out(reg) _,
            options(nostack, readonly),
        );
    }
}

/// The word loop of [`dot3`]: pairs of input words in one `asm!` block (per word, four
/// post-incremented loads, eight unpacks and six `SMLAD`s; the loop branch once per pair: 38
/// instructions per 24 multiply-accumulates), then an odd last word with the same instructions
/// one at a time.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
fn dot3_words(x: &[u8], w: [&[u8]; 3], s: &mut [i32; 3]) {
    let words = x.len().min(w[0].len()).min(w[1].len()).min(w[2].len()) / 4;
    let pairs = words / 2;
    if pairs > 0 {
        // SAFETY: as in `dot2_words`: `2 · pairs ≤ words` whole words are read from `x` and
        // from each row, all at least `4 · words` bytes long; registers and flags only otherwise.
        unsafe {
            core::arch::asm!(
                "2:",
                x_word!(),
                row_word!("p0", "s0"),
                row_word!("p1", "s1"),
                row_word!("p2", "s2"),
                x_word!(),
                row_word!("p0", "s0"),
                row_word!("p1", "s1"),
                row_word!("p2", "s2"),
                "subs {n}, {n}, #1",
                "bne 2b",
                xp = inout(reg) x.as_ptr() => _,
                p0 = inout(reg) w[0].as_ptr() => _,
                p1 = inout(reg) w[1].as_ptr() => _,
                p2 = inout(reg) w[2].as_ptr() => _,
                n = inout(reg) pairs => _,
                s0 = inout(reg) s[0],
                s1 = inout(reg) s[1],
                s2 = inout(reg) s[2],
                xe = out(reg) _,
                xo = out(reg) _,
                v = out(reg) _,
                t = out(reg) _,
                options(nostack, readonly),
            );
        }
    }
    if words % 2 == 1 {
        rows_word(x, &w, 4 * (words - 1), s);
    }
}

/// The word loop of [`dot3`] in plain Rust.
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
fn dot3_words(x: &[u8], w: [&[u8]; 3], s: &mut [i32; 3]) {
    let words = x.len().min(w[0].len()).min(w[1].len()).min(w[2].len()) / 4;
    for i in 0..words {
        rows_word(x, &w, 4 * i, s);
    }
}

/// Three dot products of `x` with rows `w` (all of `x`'s length).
#[inline(always)]
fn dot3(x: &[u8], w: [&[u8]; 3]) -> [i32; 3] {
    let mut s = [0i32; 3];
    dot3_words(x, w, &mut s);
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

/// The word loop of [`dot2`] in plain Rust (hosts, and Arm builds without `dsp`).
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
fn dot2_words(x: &[u8], w0: &[u8], w1: &[u8], s0: &mut i32, s1: &mut i32) {
    let words = x.len().min(w0.len()).min(w1.len()) / 4;
    let mut s = [*s0, *s1];
    for i in 0..words {
        rows_word(x, &[w0, w1], 4 * i, &mut s);
    }
    [*s0, *s1] = s;
}

/// One input word (bytes `at .. at + 4` of `x`) against the same word of each row, with the
/// instructions one at a time: the word loops' plain-Rust form, and the odd last word of
/// [`dot3_words`]. `at + 4` must not pass the end of `x` or of any row.
#[inline(always)]
fn rows_word<const R: usize>(x: &[u8], w: &[&[u8]; R], at: usize, s: &mut [i32; R]) {
    let xv = word(x.get(at..).unwrap_or(&[]));
    let (xe, xo) = (sxtb16(xv), sxtb16_ror8(xv));
    for (acc, row) in s.iter_mut().zip(w) {
        let v = word(row.get(at..).unwrap_or(&[]));
        *acc = smlad(xe, sxtb16(v), *acc);
        *acc = smlad(xo, sxtb16_ror8(v), *acc);
    }
}

/// Two dot products of `x` with rows `w0` and `w1` (all of `x`'s length).
#[inline(always)]
fn dot2(x: &[u8], w0: &[u8], w1: &[u8]) -> (i32, i32) {
    let (mut s0, mut s1) = (0i32, 0i32);
    dot2_words(x, w0, w1, &mut s0, &mut s1);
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
        s = smlad(sxtb16(xv), sxtb16(v), s);
        s = smlad(sxtb16_ror8(xv), sxtb16_ror8(v), s);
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

/// One step of [`block_words`]: the next word of each input (at `r0`, and `r1` bytes further;
/// `r0` post-incremented), unpacked in place into halfword pairs (`r4`/`r5`, `r8`/`r9`), then
/// the next word of each filter (at `r2` and `r3` bytes further; `r2` post-incremented), each
/// unpacked through `r6` and `r7` and multiplied with both inputs into the accumulators `r10`,
/// `r11` (input 0) and `r12`, `lr` (input 1): 4 loads, 8 unpacks and 8 `SMLAD`s for 16
/// multiply-accumulates.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
macro_rules! block_step {
    () => {
        concat!(
            "ldr r9, [r0, r1]\n",
            "ldr r5, [r0], #4\n",
            "sxtb16 r4, r5\n",
            "sxtb16 r5, r5, ror #8\n",
            "sxtb16 r8, r9\n",
            "sxtb16 r9, r9, ror #8\n",
            "ldr r6, [r2, r3]\n",
            "sxtb16 r7, r6\n",
            "smlad r11, r4, r7, r11\n",
            "smlad lr, r8, r7, lr\n",
            "sxtb16 r6, r6, ror #8\n",
            "smlad r11, r5, r6, r11\n",
            "smlad lr, r9, r6, lr\n",
            "ldr r6, [r2], #4\n",
            "sxtb16 r7, r6\n",
            "smlad r10, r4, r7, r10\n",
            "smlad r12, r8, r7, r12\n",
            "sxtb16 r6, r6, ror #8\n",
            "smlad r10, r5, r6, r10\n",
            "smlad r12, r9, r6, r12\n",
        )
    };
}

/// Two convolution positions by every pair of filters. With `x0 = x[.. span]` and
/// `x1 = x[c .. c + span]` (the two positions' windows) and `w` `[filters][span]`:
/// `out[f] = x0 · w[f]` and `out[filters + f] = x1 · w[f]` for `f < 2 · pairs`, over the whole
/// words of the windows (`words`, at least one; the caller adds any last bytes). Only whole
/// pairs that `x`, `w` and `out` hold are computed, and `2 · pairs ≤ filters`.
///
/// One `asm!` block for all the filter pairs: per pair, the accumulators are cleared, the word
/// loop runs two steps per pass ([`block_step!`], 20 instructions for 16 multiply-accumulates;
/// an odd first word on its own), the four sums are stored, and the filter pointer moves on to
/// the next pair. The block needs 14 registers, more than the 12 an `asm!` operand may be given a
/// free choice of, so every operand has an explicit register, and the block saves `r6`, `r7` and
/// `r9` (which Rust keeps from operands: LLVM's base pointer, frame pointer and, on some targets,
/// static base) with the loop state it keeps on the stack, and restores them at the end.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
#[inline(always)]
#[allow(unsafe_code)]
fn block_rows(x: &[u8], c: usize, w: &[u8], span: usize, out: &mut [i32], filters: usize) {
    let words = x.len().saturating_sub(c).min(span) / 4;
    let pairs = (filters / 2)
        .min(out.len().saturating_sub(filters) / 2)
        .min(w.len().checked_div(2 * span).unwrap_or(0));
    if words == 0 || pairs == 0 {
        return;
    }
    let xp = x.as_ptr();
    let wp = w.as_ptr();
    let end = wp.wrapping_add(4 * words);
    let op = out.as_mut_ptr();
    let os = 4 * filters;
    // SAFETY: reads: for each pair `m < pairs`, `words` whole words of `x` from `r0 = x` and
    // from `r0 + r1 = x + c`, where `c + 4 · words ≤ x.len()`, and of filters `2m` and `2m + 1` of
    // `w` (at `r2 = w + 2m · span` and `r2 + r3`), where `4 · words ≤ span` and
    // `2 · pairs · span ≤ w.len()` (all computed above). Unaligned word loads are architectural
    // on Armv7-M (`LDR`). Writes: `out[2m]`, `out[2m + 1]` (at `[sp]`, advanced by 8 per pair)
    // and `out[filters + 2m]`, `out[filters + 2m + 1]` (`[sp, #24]` = `4 · filters` bytes
    // further), where `filters + 2 · pairs ≤ out.len()`; and the 32 bytes the block pushes below
    // `sp` and pops before it ends. No operand is in `r6`, `r7` or `r9` (all operands name their
    // registers); those three are pushed first and popped last, so the block returns with them
    // and `sp` as it found them. Only the declared registers and the flags change besides.
    unsafe {
        core::arch::asm!(
            // [sp]: where the pair's first sum goes, [sp, #4]: pairs left, [sp, #16]: end of
            // the current filter `2m`'s first `4 · words` bytes, [sp, #24]: `4 · filters` (the
            // second position's sums are that far on), [sp, #28]: `4 · words`.
            "push {{r4, r5, r6, r7, r8, r9, r10, r11}}",
            "1:",
            "mov r10, #0",
            "mov r11, #0",
            "mov r12, #0",
            "mov lr, #0",
            "ldr r7, [sp, #28]",
            "tst r7, #4",
            "beq 2f",
            block_step!(),
            "ldr r7, [sp, #16]",
            "cmp r2, r7",
            "beq 3f",
            "2:",
            block_step!(),
            block_step!(),
            "ldr r7, [sp, #16]",
            "cmp r2, r7",
            "bne 2b",
            "3:",
            // The pair's four sums.
            "ldr r6, [sp]",
            "ldr r7, [sp, #24]",
            "str r10, [r6]",
            "str r11, [r6, #4]",
            "add r7, r6",
            "str r12, [r7]",
            "str lr, [r7, #4]",
            "add r6, #8",
            "str r6, [sp]",
            // The next pair: its filter 2m + 2 and its end are `2 · span` bytes on; the inputs
            // start again.
            "ldr r7, [sp, #16]",
            "add r7, r7, r3, lsl #1",
            "str r7, [sp, #16]",
            "ldr r6, [sp, #28]",
            "sub r2, r7, r6",
            "sub r0, r0, r6",
            "ldr r7, [sp, #4]",
            "subs r7, #1",
            "str r7, [sp, #4]",
            "bne 1b",
            "pop {{r4, r5, r6, r7, r8, r9, r10, r11}}",
            inout("r0") xp => _,
            in("r1") c,
            inout("r2") wp => _,
            in("r3") span,
            inout("r4") op => _,
            inout("r5") pairs => _,
            inout("r8") end => _,
            inout("r10") os => _,
            inout("r11") 4 * words => _,
            out("r12") _,
            out("lr") _,
        );
    }
}

/// [`block_rows`] in plain Rust (hosts, and Arm builds without `dsp`).
#[cfg(not(all(target_arch = "arm", feature = "dsp")))]
#[inline(always)]
fn block_rows(x: &[u8], c: usize, w: &[u8], span: usize, out: &mut [i32], filters: usize) {
    let words = x.len().saturating_sub(c).min(span) / 4;
    let (x0, x1) = (x, x.get(c..).unwrap_or(&[]));
    if words == 0 || filters > out.len() {
        return;
    }
    let (o0, o1) = out.split_at_mut(filters);
    let outs = o0.chunks_exact_mut(2).zip(o1.chunks_exact_mut(2));
    for (f, (a, b)) in w.chunks_exact(2 * span).zip(outs) {
        let (w0, w1) = f.split_at(span);
        let (mut s0, mut s1) = ([0i32; 2], [0i32; 2]);
        for at in (0..words).map(|i| 4 * i) {
            rows_word(x0, &[w0, w1], at, &mut s0);
            rows_word(x1, &[w0, w1], at, &mut s1);
        }
        a.copy_from_slice(&s0);
        b.copy_from_slice(&s1);
    }
}

/// What [`super::reference::conv_i8`] computes (valid, stride 1, position-major; `x` `[l][c]`,
/// `w` `[filters][k][c]`, `out` `[l − k + 1][filters]`), two positions by two filters per pass
/// (`block_rows`): the windows of positions `p` and `p + 1` are `c` bytes apart in `x`, and each
/// input word and each filter word is unpacked once for two products. An odd last filter goes
/// through `dot2` with the two windows as its rows, an odd last position through [`rows_i8`].
/// Lengths as the caller ([`super::fast::conv_i8`]) checks them: `x` is `c · l` bytes, `w` holds
/// `out.len() / (l − k + 1)` filters; other lengths compute over what is there.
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
            block_rows(both, c, w, span, rows, filters);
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

/// What [`super::reference::product_f32`] computes, eight products per pass: `VLDMIA` loads
/// eight inputs and eight weights, eight `VMUL.F32` (the same correctly rounded IEEE products as
/// Rust's `*`), one `VSTMIA` stores them (13 instructions for eight; the compiler's loop takes
/// four per product). The last `n mod 8` go through the reference.
#[cfg(all(target_arch = "arm", feature = "dsp", target_abi = "eabihf"))]
#[allow(unsafe_code)]
pub fn product_f32(out: &mut [f32], x: &[f32], w: &[f32]) {
    let n = out.len().min(x.len()).min(w.len());
    let blocks = n / 8;
    if blocks > 0 {
        // SAFETY: the loop reads `8 · blocks ≤ n` values from each of `x` and `w` and writes as
        // many to `out`, all at least `n` long (computed above). `VLDM`/`VSTM` need word-aligned
        // addresses, which `f32` slices have. Only `s0`–`s15` (declared), the pointers and the
        // counter (scratch operands) and the flags change; no stack.
        unsafe {
            core::arch::asm!(
                "2:",
                "vldmia {x}!, {{s0-s7}}",
                "vldmia {w}!, {{s8-s15}}",
                "vmul.f32 s0, s0, s8",
                "vmul.f32 s1, s1, s9",
                "vmul.f32 s2, s2, s10",
                "vmul.f32 s3, s3, s11",
                "vmul.f32 s4, s4, s12",
                "vmul.f32 s5, s5, s13",
                "vmul.f32 s6, s6, s14",
                "vmul.f32 s7, s7, s15",
                "vstmia {o}!, {{s0-s7}}",
                "subs {n}, {n}, #1",
                "bne 2b",
                x = inout(reg) x.as_ptr() => _,
                w = inout(reg) w.as_ptr() => _,
                o = inout(reg) out.as_mut_ptr() => _,
                n = inout(reg) blocks => _,
                out("s0") _, out("s1") _, out("s2") _, out("s3") _,
                out("s4") _, out("s5") _, out("s6") _, out("s7") _,
                out("s8") _, out("s9") _, out("s10") _, out("s11") _,
                out("s12") _, out("s13") _, out("s14") _, out("s15") _,
                options(nostack),
            );
        }
    }
    let done = 8 * blocks;
    super::reference::product_f32(
        out.get_mut(done..).unwrap_or(&mut []),
        x.get(done..).unwrap_or(&[]),
        w.get(done..).unwrap_or(&[]),
    );
}

/// What [`super::reference::filterbank_f32`] computes, bin by bin in one `asm!` loop: per bin,
/// a `LDRB` of its segment, one `VLDMIA` for the complex bin and one for its two weights
/// (`w`, `1 − w`), the power (`VMUL`, `VMLA`) and the two sums (`VMLA`, `VMLA`), and the loop
/// (11 instructions; the compiler's loop took about 15). A change of segment branches to
/// [`super::BandSums::close`] written out in instructions. `VMLA.F32` on this FPU rounds the
/// product before adding (it is not fused), like Rust's `a + b * c`: each operation is the
/// reference's, in its order, so the bits are the same.
#[cfg(all(target_arch = "arm", feature = "dsp", target_abi = "eabihf"))]
#[allow(unsafe_code)]
pub fn filterbank_f32(
    sums: &mut super::BandSums,
    spectrum: &[microfft::Complex32],
    segment: &[u8],
    weights: &[[f32; 2]],
    energies: &mut [f32],
    bands: usize,
) {
    let n = spectrum.len().min(segment.len()).min(weights.len());
    if n == 0 {
        return;
    }
    let (mut cur, mut up, mut down) = (sums.cur, sums.up, sums.down);
    let (lim1, lim2) = (energies.len(), bands.min(energies.len()));
    // SAFETY: the loop reads `n` segments from `segment` (bytes), `n` complex bins from
    // `spectrum` (`Complex32` is `#[repr(C)] { re, im }`: two `f32`) and `n` pairs from `weights`,
    // all at least `n` long (computed above), with `VLDM` on the word-aligned `f32` data. It
    // writes `energies[cur − 1]` only when `cur − 1 < energies.len()` and `energies[cur]` only
    // when `cur < min(bands, energies.len())`, as the reference. Only the declared registers
    // (`s0`–`s8` among them) and the flags change; no stack.
    unsafe {
        core::arch::asm!(
            // `up` and `down` arrive in `t` and `a`; `s8` = +0.
            "vmov s5, {t}",
            "vmov s6, {a}",
            "vmov.f32 s7, #1.0",
            "vsub.f32 s8, s7, s7",
            "2:",
            "ldrb {t}, [{gp}], #1",
            "vldmia {sp}!, {{s0, s1}}",
            "vldmia {wp}!, {{s2, s3}}",
            "cmp {t}, {cur}",
            "bne 5f",
            "3:",
            "vmul.f32 s4, s0, s0",
            "vmla.f32 s4, s1, s1",
            "vmla.f32 s5, s2, s4",
            "vmla.f32 s6, s3, s4",
            "subs {n}, {n}, #1",
            "bne 2b",
            "b 9f",
            // A new segment `t`: `BandSums::close(energies, bands, t)`.
            "5:",
            "subs {a}, {cur}, #1",
            "bcc 6f",
            "cmp {a}, {lim1}",
            "bhs 6f",
            "add {a}, {ep}, {a}, lsl #2",
            "vstr s6, [{a}]",
            "6:",
            "add {a}, {cur}, #1",
            "cmp {a}, {t}",
            "bne 7f",
            "vmov.f32 s6, s5",
            "b 8f",
            "7:",
            "cmp {cur}, {lim2}",
            "bhs 4f",
            "add {a}, {ep}, {cur}, lsl #2",
            "vstr s5, [{a}]",
            "4:",
            "vmov.f32 s6, s8",
            "8:",
            "vmov.f32 s5, s8",
            "mov {cur}, {t}",
            "b 3b",
            "9:",
            "vmov {t}, s5",
            "vmov {a}, s6",
            gp = inout(reg) segment.as_ptr() => _,
            sp = inout(reg) spectrum.as_ptr() => _,
            wp = inout(reg) weights.as_ptr() => _,
            n = inout(reg) n => _,
            cur = inout(reg) cur,
            ep = in(reg) energies.as_mut_ptr(),
            lim1 = in(reg) lim1,
            lim2 = in(reg) lim2,
            t = inout(reg) up,
            a = inout(reg) down,
            out("s0") _, out("s1") _, out("s2") _, out("s3") _, out("s4") _,
            out("s5") _, out("s6") _, out("s7") _, out("s8") _,
            options(nostack),
        );
    }
    *sums = super::BandSums { cur, up, down };
}

/// What [`super::reference::max_pool_i8`] computes, four filters at a time with [`max_i8x4`]
/// (filter counts that are multiples of four; others go to the reference): each output word is
/// the maximum of its `pool` input words, kept in a register.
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
    let pooled = (len.saturating_sub(pool)) / stride.max(1) + 1;
    let x: &[u8] = bytemuck::cast_slice(x);
    let out: &mut [u8] = bytemuck::cast_slice_mut(out);
    for (p, dst) in out.chunks_exact_mut(filters).take(pooled).enumerate() {
        let rows = x.get(p * stride * filters..).unwrap_or(&[]);
        let rows = rows.get(..pool * filters).unwrap_or(rows);
        for (j, d) in dst.chunks_exact_mut(4).enumerate() {
            let mut m = 0x8080_8080; // i8::MIN in each lane
            for row in rows.chunks_exact(filters) {
                m = max_i8x4(m, word(row.get(4 * j..).unwrap_or(&[0x80; 4])));
            }
            d.copy_from_slice(&m.to_le_bytes());
        }
    }
}

/// x86-64: [`super::fast`]'s plain-Rust row loop compiled twice more, with AVX2 and with AVX-512
/// (BW) enabled, and the widest the processor runs chosen at run time. The compiler turns the
/// loop's 32 independent lanes into sign extensions and multiply-adds (`PMADDWD`) of 128 bits in
/// the baseline (SSE2) build, 256 bits with AVX2, 512 bits with AVX-512: 8, 16 or 32
/// multiply-accumulates per instruction. The same Rust source with integer arithmetic: the same
/// bits as [`super::reference`] whichever runs.
#[cfg(target_arch = "x86_64")]
pub mod x86 {
    cpufeatures::new!(avx2_cpuid, "avx2");
    cpufeatures::new!(avx512_cpuid, "avx512bw");

    /// An instruction set the x86-64 int8 kernels can be run with.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Tier {
        /// SSE2, which every x86-64 processor has (the build's own code).
        Baseline,
        /// AVX2 (256-bit integer vectors).
        Avx2,
        /// AVX-512 with byte and word instructions (512-bit integer vectors).
        Avx512,
    }

    impl Tier {
        /// Every tier, narrowest first.
        pub const ALL: [Tier; 3] = [Tier::Baseline, Tier::Avx2, Tier::Avx512];

        /// Whether this processor and its operating system run the tier's instructions
        /// (`CPUID`, and the vector state the OS saves, from `XGETBV`; read once).
        pub fn available(self) -> bool {
            match self {
                Tier::Baseline => true,
                Tier::Avx2 => avx2_cpuid::get(),
                Tier::Avx512 => avx512_cpuid::get(),
            }
        }

        /// The widest tier available: what [`rows_i8`] uses.
        pub fn best() -> Tier {
            if Tier::Avx512.available() {
                Tier::Avx512
            } else if Tier::Avx2.available() {
                Tier::Avx2
            } else {
                Tier::Baseline
            }
        }
    }

    #[target_feature(enable = "avx2")]
    fn rows_avx2(x: &[i8], w: &[u8], out: &mut [i32]) {
        super::super::fast::rows_portable(x, w, out);
    }

    #[target_feature(enable = "avx512bw")]
    fn rows_avx512(x: &[i8], w: &[u8], out: &mut [i32]) {
        super::super::fast::rows_portable(x, w, out);
    }

    /// `out[r] = x · w[r]` for each row, with `tier`'s instructions; `false` (and nothing
    /// computed) when the processor lacks them.
    #[allow(unsafe_code)]
    pub fn rows_i8_with(tier: Tier, x: &[i8], w: &[u8], out: &mut [i32]) -> bool {
        match tier {
            Tier::Baseline => super::super::fast::rows_portable(x, w, out),
            // SAFETY: `rows_avx2` is safe Rust whose one requirement is a processor that runs
            // AVX2, which `available` has just confirmed.
            Tier::Avx2 if tier.available() => unsafe { rows_avx2(x, w, out) },
            // SAFETY: as above, for AVX-512 BW.
            Tier::Avx512 if tier.available() => unsafe { rows_avx512(x, w, out) },
            _ => return false,
        }
        true
    }

    /// `out[r] = x · w[r]` for each row, with the widest instructions the processor runs.
    #[inline]
    pub fn rows_i8(x: &[i8], w: &[u8], out: &mut [i32]) {
        rows_i8_with(Tier::best(), x, w, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::testing::Lcg;

    #[test]
    fn the_instruction_models_follow_the_arm_definitions() {
        // SXTB16: bytes 0 and 2, sign-extended; with ROR #8, bytes 1 and 3.
        assert_eq!(sxtb16(0x80_7F_01_FF), 0x007F_FFFF);
        assert_eq!(sxtb16_ror8(0x80_7F_01_FF), 0xFF80_0001);
        // SMLAD: both halfword products added to the accumulator, wrapping.
        let (x, y) = (0x0003_FFFE, 0x0005_0007); // (3, −2) · (5, 7)
        assert_eq!(smlad(x, y, 100), 100 + 15 - 14);
        let big = 0x8000_8000; // (−32768, −32768)
        assert_eq!(smlad(big, big, i32::MAX), i32::MAX.wrapping_add(1 << 31));
    }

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
        assert_eq!(max_i8x4(0x80_7F_01_FF, 0x7F_80_FF_00), 0x7F_7F_01_00);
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
            let pooled = len.saturating_sub(pool) / stride + 1;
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
            // Each x86-64 tier this processor runs (the tiers run are printed).
            #[cfg(target_arch = "x86_64")]
            for tier in x86::Tier::ALL {
                let mut c = vec![7i32; rows];
                if x86::rows_i8_with(tier, &x, &w, &mut c) {
                    assert_eq!(a, c, "{n}×{rows} {tier:?}");
                    let ext = (vec![-128i8; n], vec![0x80u8; n * rows]);
                    x86::rows_i8_with(tier, &ext.0, &ext.1, &mut c);
                    assert!(c.iter().all(|&v| v == 16_384 * n as i32), "{tier:?}");
                }
            }
            // −128 appears in activations' bytes here too: products up to 2¹⁴.
            let x = vec![-128i8; n];
            let w = vec![0x80u8; n * rows];
            rows_i8(&x, &w, &mut b);
            assert!(b.iter().all(|&v| v == 16_384 * n as i32));
        }
        #[cfg(target_arch = "x86_64")]
        std::eprintln!(
            "x86-64 tiers checked: {:?}",
            x86::Tier::ALL.map(|t| (t, t.available()))
        );
        // Short weights: rows that are missing are left alone, never read out of bounds.
        #[cfg(target_arch = "x86_64")]
        for tier in x86::Tier::ALL {
            let mut out = [9i32; 3];
            if x86::rows_i8_with(tier, &[1, 2], &[1, 1, 1, 1], &mut out) {
                assert_eq!(out, [3, 3, 9], "{tier:?}");
            }
        }
        let mut out = [9i32; 3];
        rows_i8(&[1, 2], &[1, 1, 1, 1], &mut out);
        assert_eq!(out, [3, 3, 9]);
    }
}
