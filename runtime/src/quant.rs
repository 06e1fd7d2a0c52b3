//! Fixed-point arithmetic of the int8 network.
//!
//! # Scheme
//! - Weights: int8, symmetric, one scale per output channel: `w ≈ s_w[o] · q`, `q ∈ [−127, 127]`.
//! - Activations: int8, symmetric (zero point 0). Every hidden activation is a `tanh` output at the
//!   fixed scale `1/127`, so the two branches concatenate without rescaling. The MFSC input has
//!   its own scale, from calibration.
//! - Accumulation: `i32`, bias included (`bias_q = round(b / (s_in · s_w[o]))`).
//! - Requantisation ([`Requantizer`]): `acc · M` with `M = s_in · s_w[o] / s_pre` as a multiplier
//!   `m` and a right shift `s` (`M ≈ m · 2^−s`), rounded [`RoundHalfUp`](Requantizer::apply),
//!   saturated to `[−127, 127]`.
//! - `tanh`: a 256-entry table from the int8 pre-activation (index `q + 128`) to the int8
//!   activation, `round(127 · tanh(s_pre · q))`, computed by the converter and stored in the
//!   model.
//! - The output layer is not requantised: its `i32` accumulator times a per-channel `f32` scale
//!   gives the PCA parameters.
//!
//! Every step is integer arithmetic or a single correctly rounded IEEE-754 operation, so the
//! results are the same bits on every machine.

/// The largest magnitude of an int8 value in this scheme (`−128` is never produced).
pub const Q_MAX: i32 = 127;

/// A real multiplier `M ≈ multiplier · 2^−shift` applied to `i32` accumulators.
///
/// # Rounding: round half up
/// [`apply`](Self::apply) computes `⌊(acc · m + 2^(s−1)) / 2^s⌋` exactly in 64 bits: the nearest
/// integer, ties toward +∞ (so `2.5 → 3` and `−2.5 → −2`), then saturates to `[−127, 127]`.
/// On a Cortex-M4 this is `SMULL`, an add with carry and a shift.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Requantizer {
    /// `m`, in `[0, 2^31)`.
    pub multiplier: i32,
    /// `s`, in `1..=62`.
    pub shift: u8,
}

impl Requantizer {
    /// Smallest shift accepted.
    pub const MIN_SHIFT: u8 = 1;
    /// Largest shift accepted.
    pub const MAX_SHIFT: u8 = 62;

    /// The multiplier for a real factor `m > 0` (finite, below `2^30`), with the most precision
    /// the format allows: `m = round(M · 2^s)` with the largest `s ≤ 62` keeping `m < 2^31`.
    pub fn from_real(m: f64) -> Option<Requantizer> {
        if !(m.is_finite() && m > 0.0 && m < (1u64 << 30) as f64) {
            return None;
        }
        let mut shift = Self::MAX_SHIFT;
        loop {
            // Exact power of two, no libm needed.
            let scaled = m * (1u64 << shift) as f64;
            let rounded = scaled + 0.5;
            if rounded < 2_147_483_648.0 {
                let multiplier = rounded as i64 as i32; // `as` truncates: floor of a positive value
                return (multiplier > 0).then_some(Requantizer { multiplier, shift });
            }
            if shift == Self::MIN_SHIFT {
                return None;
            }
            shift -= 1;
        }
    }

    /// Whether the fields are in range.
    pub fn is_valid(&self) -> bool {
        self.multiplier >= 0 && (Self::MIN_SHIFT..=Self::MAX_SHIFT).contains(&self.shift)
    }

    /// The real factor this represents.
    pub fn real(&self) -> f64 {
        f64::from(self.multiplier) / (1u64 << self.shift.min(Self::MAX_SHIFT)) as f64
    }

    /// `acc · M`, rounded half up, saturated to `[−127, 127]`.
    #[inline]
    pub fn apply(&self, acc: i32) -> i8 {
        let s = u32::from(self.shift.clamp(Self::MIN_SHIFT, Self::MAX_SHIFT));
        let p = i64::from(acc) * i64::from(self.multiplier) + (1i64 << (s - 1));
        (p >> s).clamp(-i64::from(Q_MAX), i64::from(Q_MAX)) as i8
    }
}

impl Requantizer {
    /// [`apply`](Self::apply), bit for bit, computed the way [`PreparedRequantizer::apply`]
    /// does (the high word of the product for shifts above 32): for a requantiser applied once,
    /// as a dense layer's are, with nothing to prepare. (Written out rather than as
    /// `self.prepared().apply(acc)`, which branches on the shift twice per output: 7 000 more
    /// instructions per frame on the Cortex-M4F firmware.)
    #[inline(always)]
    pub fn apply_once(&self, acc: i32) -> i8 {
        let s = u32::from(self.shift.clamp(Self::MIN_SHIFT, Self::MAX_SHIFT));
        let p = i64::from(acc) * i64::from(self.multiplier);
        if s > 32 {
            let hi = (p >> 32) as i32;
            (hi.wrapping_add(1 << (s - 33)) >> (s - 32)).clamp(-Q_MAX, Q_MAX) as i8
        } else {
            ((p + (1i64 << (s - 1))) >> s).clamp(-i64::from(Q_MAX), i64::from(Q_MAX)) as i8
        }
    }

    /// This requantiser with its rounding constant and shift worked out once, for applying to
    /// many accumulators; same results as [`apply`](Self::apply).
    #[inline(always)]
    pub fn prepared(&self) -> PreparedRequantizer {
        let shift = u32::from(self.shift.clamp(Self::MIN_SHIFT, Self::MAX_SHIFT));
        PreparedRequantizer {
            multiplier: self.multiplier,
            // Above 32: 2^(s−1) as 2^(s−33) added to the high word; else 2^(s−1).
            round: if shift > 32 {
                1i64 << (shift - 33)
            } else {
                1i64 << (shift - 1)
            },
            shift,
        }
    }
}

/// A [`Requantizer`] ready to apply: the same arithmetic, `⌊(acc · m + 2^(s−1)) / 2^s⌋`
/// saturated to `[−127, 127]`, with `2^(s−1)` precomputed. For shifts above 32 (factors below
/// about 1/4: the usual case, since a layer's input and weight scales are small next to its
/// pre-activation scale) the division is split into taking the high word `h` of the 64-bit
/// product and `⌊(h + 2^(s−33)) / 2^(s−32)⌋` in `i32`, exact since
/// `⌊v / 2^s⌋ = ⌊⌊v / 2^32⌋ / 2^(s−32)⌋` and `2^(s−1)` is a whole multiple of `2^32`, and without
/// overflow since `|h| ≤ 2^30` and `2^(s−33) ≤ 2^29`: on a Cortex-M4, one `SMULL`, an add, an
/// `ASR` and the saturation. Smaller shifts take the 64-bit path of [`Requantizer::apply`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PreparedRequantizer {
    multiplier: i32,
    round: i64,
    shift: u32,
}

impl PreparedRequantizer {
    /// [`Requantizer::apply`], bit for bit.
    #[inline(always)]
    pub fn apply(&self, acc: i32) -> i8 {
        let p = i64::from(acc) * i64::from(self.multiplier);
        if self.shift > 32 {
            let hi = (p >> 32) as i32;
            (hi.wrapping_add(self.round as i32) >> (self.shift - 32)).clamp(-Q_MAX, Q_MAX) as i8
        } else {
            ((p + self.round) >> self.shift).clamp(-i64::from(Q_MAX), i64::from(Q_MAX)) as i8
        }
    }
}

/// Quantises `x` at `1 / inv_scale`: `⌊x · inv_scale + ½⌋` (round half up, as
/// [`Requantizer::apply`]), saturated to `[−127, 127]`; NaN gives 0.
#[inline]
pub fn quantize(x: f32, inv_scale: f32) -> i8 {
    let v = libm::floorf(x * inv_scale + 0.5);
    if v.is_nan() {
        0
    } else {
        v.clamp(-(Q_MAX as f32), Q_MAX as f32) as i8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepared_requantizers_equal_apply_bit_for_bit() {
        let mut x = 0x9E37_79B9u32;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x
        };
        let accs = [
            0,
            1,
            -1,
            i32::MAX,
            i32::MIN,
            i32::MIN + 1,
            1 << 30,
            -(1 << 30),
        ];
        for shift in 0..=64u8 {
            for m in [0, 1, 2, 3, 0x4000_0000, i32::MAX, 12_345_678] {
                let r = Requantizer {
                    multiplier: m,
                    shift,
                };
                let p = r.prepared();
                for &a in &accs {
                    assert_eq!(p.apply(a), r.apply(a), "{m} >> {shift} on {a}");
                    assert_eq!(r.apply_once(a), r.apply(a), "{m} >> {shift} on {a}");
                }
                for _ in 0..200 {
                    let a = next() as i32 >> (next() % 31);
                    assert_eq!(p.apply(a), r.apply(a), "{m} >> {shift} on {a}");
                    assert_eq!(r.apply_once(a), r.apply(a), "{m} >> {shift} on {a}");
                }
            }
        }
    }

    #[test]
    fn rounding_is_half_up_and_saturates() {
        // M = 0.5 exactly.
        let half = Requantizer {
            multiplier: 1 << 30,
            shift: 31,
        };
        assert_eq!(half.real(), 0.5);
        let cases = [
            (0, 0),
            (1, 1),   // 0.5 → 1
            (-1, 0),  // −0.5 → 0 (ties toward +∞)
            (3, 2),   // 1.5 → 2
            (-3, -1), // −1.5 → −1
            (5, 3),   // 2.5 → 3
            (-5, -2), // −2.5 → −2
            (-6, -3),
            (254, 127),
            (255, 127), // 127.5 → 128 → saturates
            (-254, -127),
            (-255, -127), // −127.5 → −127
            (-256, -127), // −128 → saturates: −128 is never produced
            (i32::MAX, 127),
            (i32::MIN, -127),
        ];
        for (acc, want) in cases {
            assert_eq!(half.apply(acc), want, "acc {acc}");
        }
    }

    #[test]
    fn multipliers_are_as_precise_as_the_format_allows() {
        for m in [1e-9, 3.7e-5, 0.0123, 0.5, 0.999_999_9, 1.0, 1.5, 300.0, 1e6] {
            let r = Requantizer::from_real(m).unwrap();
            assert!(r.is_valid());
            assert!(
                (r.real() - m).abs() <= m * 2f64.powi(-29),
                "{m}: {r:?} = {}",
                r.real()
            );
            // Against the rounding of the exact product, over a sweep of accumulators.
            for acc in (-100_000..100_000).step_by(997) {
                let exact = acc as f64 * r.real();
                let want = (exact + 0.5).floor().clamp(-127.0, 127.0) as i8;
                assert_eq!(r.apply(acc), want, "{m} × {acc}");
            }
        }
        assert!(Requantizer::from_real(0.0).is_none());
        assert!(Requantizer::from_real(-1.0).is_none());
        assert!(Requantizer::from_real(f64::NAN).is_none());
        assert!(Requantizer::from_real(2e9).is_none());
        assert!(
            !Requantizer {
                multiplier: 1,
                shift: 0
            }
            .is_valid()
        );
        assert!(
            !Requantizer {
                multiplier: -1,
                shift: 3
            }
            .is_valid()
        );
    }

    #[test]
    fn input_quantisation_rounds_half_up_and_saturates() {
        assert_eq!(quantize(0.25, 2.0), 1); // 0.5 → 1
        assert_eq!(quantize(-0.25, 2.0), 0); // −0.5 → 0
        assert_eq!(quantize(-0.75, 2.0), -1); // −1.5 → −1
        assert_eq!(quantize(1e9, 1.0), 127);
        assert_eq!(quantize(-1e9, 1.0), -127);
        assert_eq!(quantize(f32::INFINITY, 1.0), 127);
        assert_eq!(quantize(f32::NAN, 1.0), 0);
    }
}
