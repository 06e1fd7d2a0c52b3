//! The crate's Arm instructions: every `asm!` block of the kernels, each the instructions of a
//! portable kernel it matches bit for bit ([`super::reference`]).
//!
//! int8 dot products with the DSP instructions (Cortex-M4, M7, M33 with DSP), as `Armv7em`, a
//! [`super::simd32::Simd32`]: the instructions under [`super::dsp`]'s kernels (their
//! structure, which the plain-Rust [`super::models`] run elsewhere) in this build. `SXTB16`
//! unpacks two of a word's four bytes into sign-extended halfwords, `SMLAD` multiplies two
//! halfword pairs and adds both products to an accumulator — two multiply-accumulates per
//! instruction.
//! - [`rows_i8`](super::dsp::rows_i8) (dense layers) computes three output rows per pass, so
//!   each input word is unpacked once for all three: per four inputs, 4 loads, 8 unpacks and 6
//!   `SMLAD`s (1.5 instructions per multiply-accumulate; 1.58 with the loop branch, taken once
//!   per two words). The last one or two rows of a layer go one or two at a time.
//! - [`conv_i8`](super::dsp::conv_i8) (convolutions) computes two positions by two filters per
//!   pass, since the windows of neighbouring positions are in the input too: per word of each, 4
//!   loads, 8 unpacks and 8 `SMLAD`s for 16 multiply-accumulates (1.31 with the loop), in one
//!   `asm!` block that runs all the filter pairs of a position pair and uses 14 registers.
//! - [`max_pool_i8`](super::dsp::max_pool_i8): `SSUB8` and `SEL` take the bytewise maximum of
//!   two words, four filters per instruction pair.
//!
//! On hard-float targets, two loops of the MFSC front-end in FPU instructions, each operation the
//! portable kernel's (IEEE single precision, no fused multiply-add), in its order:
//! `product_f32` (the window, [`super::reference::product_f32`]: `VLDMIA` of eight samples and
//! eight weights, eight `VMUL`, one `VSTMIA`) and `filterbank_f32` (power and the two band
//! sums of [`super::reference::filterbank_f32`], 11 instructions per bin).
//!
//! [`fixed`]: the integer front-end's loops, under the same rules.
//!
//! With `x86`'s calls of its AVX-compiled loops, this module is the crate's `unsafe`
//! code: all of it `asm!`, the instructions as single-instruction statements with no memory
//! access, and loops that read (and for the convolution, window and filterbank, write) only the
//! slices they are given. Each block has its `// SAFETY:` comment, and all of it is built only
//! for `target_arch = "arm"` with the `dsp` feature (the FPU loops also need
//! `target_abi = "eabihf"`): `Armv7em`, `product_f32` and `filterbank_f32` exist only in those
//! builds, and [`fixed`]'s functions decline elsewhere. Everywhere else the int8 kernels run on
//! [`super::models::Model`], so their structure is tested on any host against
//! [`super::reference`]; on the device the firmware example checks the instructions themselves
//! against the reference (the FPU loops too, by their bits), and its whole log against the
//! host's, bit for bit. `SMLAD`'s additions wrap (they only set the Q flag on overflow), like
//! the reference's `wrapping_add`: the results are identical.

pub mod fixed;

#[cfg(all(target_arch = "arm", feature = "dsp"))]
use super::simd32::{Simd32, rows_word};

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

/// One step of `block_rows`: the next word of each input (at `r0`, and `r1` bytes further;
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

/// The Armv7E-M DSP instructions (Cortex-M4, M7, M33 with DSP) and the `asm!` word loops
/// built of them: what [`Simd32`] asks for, as instructions.
#[cfg(all(target_arch = "arm", feature = "dsp"))]
pub enum Armv7em {}

#[cfg(all(target_arch = "arm", feature = "dsp"))]
impl Simd32 for Armv7em {
    /// `SXTB16 x`: bytes 0 and 2 of `x`, sign-extended to the low and high halfwords.
    #[inline(always)]
    #[allow(unsafe_code)]
    fn sxtb16(x: u32) -> u32 {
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
    #[inline(always)]
    #[allow(unsafe_code)]
    fn sxtb16_ror8(x: u32) -> u32 {
        let r: u32;
        // SAFETY: as for `sxtb16`: registers only.
        unsafe {
            core::arch::asm!("sxtb16 {r}, {x}, ror #8", r = lateout(reg) r, x = in(reg) x,
                options(pure, nomem, nostack, preserves_flags));
        }
        r
    }

    /// `SMLAD acc, x, y`: `acc + x.lo·y.lo + x.hi·y.hi` on signed halfwords, wrapping.
    #[inline(always)]
    #[allow(unsafe_code)]
    fn smlad(x: u32, y: u32, acc: i32) -> i32 {
        let r: i32;
        // SAFETY: SMLAD reads three registers and writes one; it may set the sticky Q flag on
        // overflow, which nothing in this crate reads (so `preserves_flags` is not claimed).
        unsafe {
            core::arch::asm!("smlad {r}, {x}, {y}, {a}", r = lateout(reg) r, x = in(reg) x,
                y = in(reg) y, a = in(reg) acc, options(pure, nomem, nostack));
        }
        r
    }

    /// `SSUB8` then `SEL`: the bytewise signed maximum of `a` and `b` (four `i8` lanes).
    #[inline(always)]
    #[allow(unsafe_code)]
    fn max_i8x4(a: u32, b: u32) -> u32 {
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

    /// The word loop of `dot2` in one `asm!` block: per input word, three post-incremented loads,
    /// six unpacks and four `SMLAD`s, then the loop branch (15 instructions per 8
    /// multiply-accumulates).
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

    /// The word loop of `dot3`: pairs of input words in one `asm!` block (per word, four
    /// post-incremented loads, eight unpacks and six `SMLAD`s; the loop branch once per pair: 38
    /// instructions per 24 multiply-accumulates), then an odd last word with the same instructions
    /// one at a time.
    #[inline(always)]
    #[allow(unsafe_code)]
    fn dot3_words(x: &[u8], w: [&[u8]; 3], s: &mut [i32; 3]) {
        let words = x.len().min(w[0].len()).min(w[1].len()).min(w[2].len()) / 4;
        let pairs = words / 2;
        if pairs > 0 {
            // SAFETY: as in `dot2_words`: `2 · pairs ≤ words` whole words are read from `x` and
            // from each row, all at least `4 · words` bytes long; registers and flags only
            // otherwise.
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
            rows_word::<Self, 3>(x, &w, 4 * (words - 1), s);
        }
    }

    /// Two convolution positions by every pair of filters. With `x0 = x[.. span]` and
    /// `x1 = x[c .. c + span]` (the two positions' windows) and `w` `[filters][span]`:
    /// `out[f] = x0 · w[f]` and `out[filters + f] = x1 · w[f]` for `f < 2 · pairs`, over the whole
    /// words of the windows (`words`, at least one; the caller adds any last bytes). Only whole
    /// pairs that `x`, `w` and `out` hold are computed, and `2 · pairs ≤ filters`.
    ///
    /// One `asm!` block for all the filter pairs: per pair, the accumulators are cleared, the word
    /// loop runs two steps per pass (`block_step!`, 20 instructions for 16 multiply-accumulates; an
    /// odd first word on its own), the four sums are stored, and the filter pointer moves on to the
    /// next pair. The block needs 14 registers, more than the 12 an `asm!` operand may be given a
    /// free choice of, so every operand has an explicit register, and the block saves `r6`, `r7`
    /// and `r9` (which Rust keeps from operands: LLVM's base pointer, frame pointer and, on some
    /// targets, static base) with the loop state it keeps on the stack, and restores them at the
    /// end.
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
        // from `r0 + r1 = x + c`, where `c + 4 · words ≤ x.len()`, and of filters `2m` and
        // `2m + 1` of `w` (at `r2 = w + 2m · span` and `r2 + r3`), where `4 · words ≤ span` and
        // `2 · pairs · span ≤ w.len()` (all computed above). Unaligned word loads are
        // architectural on Armv7-M (`LDR`). Writes: `out[2m]`, `out[2m + 1]` (at `[sp]`, advanced
        // by 8 per pair) and `out[filters + 2m]`, `out[filters + 2m + 1]` (`[sp, #24]` =
        // `4 · filters` bytes further), where `filters + 2 · pairs ≤ out.len()`; and the 32 bytes
        // the block pushes below `sp` and pops before it ends. No operand is in `r6`, `r7` or `r9`
        // (all operands name their registers); those three are pushed first and popped last, so
        // the block returns with them and `sp` as it found them. Only the declared registers and
        // the flags change besides.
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
