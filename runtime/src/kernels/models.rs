//! Plain-Rust models of the Armv7E-M instructions and `asm!` word loops of [`super::arm`]:
//! [`Model`], a [`Simd32`], which [`super::dsp`]'s kernels run on every target but Arm with the
//! `dsp` feature, so their structure (pairing, tails, short rows, odd filters and positions) is
//! tested on any host against [`super::reference`]. On the device the firmware example checks the
//! instructions themselves against the reference, and its whole log against the host's, bit for
//! bit. `SMLAD`'s additions wrap (they only set the Q flag on overflow), like the reference's
//! `wrapping_add`: the results are identical.

use super::simd32::{Simd32, rows_word};

/// The instructions and word loops of `arm::Armv7em` in plain Rust, each computing what the
/// instructions compute (hosts, and Arm builds without the `dsp` feature).
pub enum Model {}

impl Simd32 for Model {
    #[inline(always)]
    fn sxtb16(x: u32) -> u32 {
        let half = |b: u32| u32::from(b as u8 as i8 as i16 as u16);
        half(x) | (half(x >> 16) << 16)
    }

    #[inline(always)]
    fn sxtb16_ror8(x: u32) -> u32 {
        Self::sxtb16(x.rotate_right(8))
    }

    #[inline(always)]
    fn smlad(x: u32, y: u32, acc: i32) -> i32 {
        let lo = i32::from(x as u16 as i16) * i32::from(y as u16 as i16);
        let hi = i32::from((x >> 16) as u16 as i16) * i32::from((y >> 16) as u16 as i16);
        acc.wrapping_add(lo).wrapping_add(hi)
    }

    #[inline(always)]
    fn max_i8x4(a: u32, b: u32) -> u32 {
        let (a, b) = (a.to_le_bytes(), b.to_le_bytes());
        u32::from_le_bytes(core::array::from_fn(|i| (a[i] as i8).max(b[i] as i8) as u8))
    }

    #[inline(always)]
    fn dot2_words(x: &[u8], w0: &[u8], w1: &[u8], s0: &mut i32, s1: &mut i32) {
        let words = x.len().min(w0.len()).min(w1.len()) / 4;
        let mut s = [*s0, *s1];
        for i in 0..words {
            rows_word::<Self, 2>(x, &[w0, w1], 4 * i, &mut s);
        }
        [*s0, *s1] = s;
    }

    #[inline(always)]
    fn dot3_words(x: &[u8], w: [&[u8]; 3], s: &mut [i32; 3]) {
        let words = x.len().min(w[0].len()).min(w[1].len()).min(w[2].len()) / 4;
        for i in 0..words {
            rows_word::<Self, 3>(x, &w, 4 * i, s);
        }
    }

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
                rows_word::<Self, 2>(x0, &[w0, w1], at, &mut s0);
                rows_word::<Self, 2>(x1, &[w0, w1], at, &mut s1);
            }
            a.copy_from_slice(&s0);
            b.copy_from_slice(&s1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Model, Simd32};

    #[test]
    fn the_instruction_models_follow_the_arm_definitions() {
        // SXTB16: bytes 0 and 2, sign-extended; with ROR #8, bytes 1 and 3.
        assert_eq!(Model::sxtb16(0x80_7F_01_FF), 0x007F_FFFF);
        assert_eq!(Model::sxtb16_ror8(0x80_7F_01_FF), 0xFF80_0001);
        // SMLAD: both halfword products added to the accumulator, wrapping.
        let (x, y) = (0x0003_FFFE, 0x0005_0007); // (3, −2) · (5, 7)
        assert_eq!(Model::smlad(x, y, 100), 100 + 15 - 14);
        let big = 0x8000_8000; // (−32768, −32768)
        assert_eq!(
            Model::smlad(big, big, i32::MAX),
            i32::MAX.wrapping_add(1 << 31)
        );
    }
}
