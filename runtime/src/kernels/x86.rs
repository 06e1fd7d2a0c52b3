//! x86-64: the portable int8 row loop ([`super::portable::rows_portable`]) compiled twice more,
//! with AVX2 and with AVX-512 (BW) enabled, and the widest the processor runs chosen at run time.
//! The compiler turns the loop's 32 independent lanes into sign extensions and multiply-adds
//! (`PMADDWD`) of 128 bits in the baseline (SSE2) build, 256 bits with AVX2, 512 bits with
//! AVX-512: 8, 16 or 32 multiply-accumulates per instruction. The same Rust source with integer
//! arithmetic: the same bits as [`super::reference`] whichever runs. Calling the AVX2- and
//! AVX-512-compiled loops after run-time detection is this module's `unsafe` (one block per
//! tier, its `// SAFETY:` naming that check).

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
    super::portable::rows_portable(x, w, out);
}

#[target_feature(enable = "avx512bw")]
fn rows_avx512(x: &[i8], w: &[u8], out: &mut [i32]) {
    super::portable::rows_portable(x, w, out);
}

/// `out[r] = x · w[r]` for each row, with `tier`'s instructions; `false` (and nothing
/// computed) when the processor lacks them.
#[allow(unsafe_code)]
pub fn rows_i8_with(tier: Tier, x: &[i8], w: &[u8], out: &mut [i32]) -> bool {
    match tier {
        Tier::Baseline => super::portable::rows_portable(x, w, out),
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

#[cfg(test)]
mod tests {
    use super::{Tier, rows_i8_with};
    use crate::kernels::reference;
    use crate::model::testing::Lcg;

    #[test]
    fn every_tier_matches_the_reference_bit_for_bit() {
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
            let mut a = vec![0i32; rows];
            reference::dense_i8(&x, &w, &mut a);
            // Each x86-64 tier this processor runs (the tiers run are printed).
            for tier in Tier::ALL {
                let mut c = vec![7i32; rows];
                if rows_i8_with(tier, &x, &w, &mut c) {
                    assert_eq!(a, c, "{n}×{rows} {tier:?}");
                    // −128 appears in activations' bytes here too: products up to 2¹⁴.
                    let ext = (vec![-128i8; n], vec![0x80u8; n * rows]);
                    rows_i8_with(tier, &ext.0, &ext.1, &mut c);
                    assert!(c.iter().all(|&v| v == 16_384 * n as i32), "{tier:?}");
                }
            }
        }
        std::eprintln!(
            "x86-64 tiers checked: {:?}",
            Tier::ALL.map(|t| (t, t.available()))
        );
        // Short weights: rows that are missing are left alone, never read out of bounds.
        for tier in Tier::ALL {
            let mut out = [9i32; 3];
            if rows_i8_with(tier, &[1, 2], &[1, 1, 1, 1], &mut out) {
                assert_eq!(out, [3, 3, 9], "{tier:?}");
            }
        }
    }
}
