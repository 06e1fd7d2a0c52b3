//! int8 dot products with the Armv7E-M DSP instructions (Cortex-M4, M7, M33 with DSP): `SXTB16`
//! unpacks two of a word's four bytes into sign-extended halfwords, `SMLAD` multiplies two
//! halfword pairs and adds both products to an accumulator — two multiply-accumulates per
//! instruction. [`rows_i8`] computes three output rows per pass, so each input word is unpacked
//! once for all three: per four inputs, 4 loads, 8 unpacks and 6 `SMLAD`s (1.5 instructions per
//! multiply-accumulate; 1.58 with the loop branch, taken once per two words). The last one or
//! two rows of a layer go one or two at a time.
//!
//! On x86-64, [`x86`] runs the portable row loop compiled for AVX2 or AVX-512 when the processor
//! has them.
//!
//! This is the one module of the crate with `unsafe` code: on Arm all of it `asm!`, the three
//! instructions as single-instruction statements with no memory access, and the inner word loops
//! of the two- and three-row dot products, which read only the slices they are given. Each block
//! has its `// SAFETY:` comment, and all of it is built only for `target_arch = "arm"` with the
//! `dsp` feature; on x86-64, the calls of the AVX2- and AVX-512-compiled loops after run-time
//! detection. Elsewhere the same functions are written out in plain Rust ([`sxtb16`],
//! [`smlad`]), so the kernel's structure is tested on any host against [`super::reference`]; on
//! the device the firmware example checks the instructions themselves against the reference, and
//! its whole log against the host's, bit for bit. `SMLAD`'s additions wrap (they only set the Q
//! flag on overflow), like the reference's `wrapping_add`: the results are identical.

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
    fn rows_match_the_reference_bit_for_bit() {
        let mut s = 0x1234_5678u32;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            s
        };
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
