//! ARKit-named mouth and jaw blendshape weights from the 36 landmarks, for avatars.
//!
//! Avatar apps (VTuber apps over the VMC protocol, three.js and Unity rigs, Ready Player Me
//! models) drive a face with Apple ARKit's blendshape names, each a weight in `[0, 1]`. This
//! module defines the [`COUNT`] mouth and jaw shapes of that set that lower-face landmarks can
//! show, in one place, so that the device, the browser and the host compute the same weights
//! from the same frame, bit for bit (plain `f32` subtraction, multiplication, division and
//! comparison, in a fixed order).
//!
//! # Measures
//! Each weight comes from distances between landmarks, in pixels of the model's frame (the
//! landmarks of any [`Viewport`](crate::animator::Viewport): differences do not see its offset,
//! and they are divided by its scale). With *y* pointing down, and "side" meaning each mouth
//! corner's half of the lips (the subject's left is the image's right, as ARKit names it):
//!
//! | measure | landmarks (dlib/iBUG numbers) |
//! |---|---|
//! | jaw | chin below the nose base (8 − 33) |
//! | lip gap | inner lips, bottom − top (66 − 62) |
//! | half width (side) | mouth corner from the nose base's centre, horizontally (48 or 54 vs 33) |
//! | corner lift (side) | the outer lips' vertical middle ((51 + 57)/2) above the corner |
//! | upper lip thickness (side) | inner upper lip below the outer upper lip (61 − 50, 63 − 52) |
//! | lower lip thickness (side) | outer lower lip below the inner lower lip (58 − 67, 56 − 65) |
//! | upper lip height (side) | outer upper lip below the nose base (50 or 52 − 33) |
//! | lower lip to chin (side) | chin below the outer lower lip (8 − 58, 8 − 56) |
//!
//! A [`Ramp`] maps a measure onto `[0, 1]` (`zero` → 0, `full` → 1, clamped; `full` below
//! `zero` for measures that shrink); then, with `open = ramp(lip gap)`:
//!
//! | weight | from |
//! |---|---|
//! | `jawOpen` | jaw |
//! | `mouthClose` | `jawOpen − open`, at least 0 (lips held together while the jaw opens) |
//! | `mouthFunnel`, `mouthPucker` | narrowing (both half widths' mean) × `ramp(lip gap, funnel)`, and × (1 − that) |
//! | `mouthSmile*` | corner lift |
//! | `mouthStretch*` | half width |
//! | `mouthRollUpper`, `mouthRollLower` | upper and lower lip thickness (both sides' mean), thinning |
//! | `mouthPress*` | (1 − `open`) × thinning of both lips on that side |
//! | `mouthLowerDown*` | lower lip to chin, shrinking |
//! | `mouthUpperUp*` | upper lip height, shrinking |
//!
//! [`BlendshapeConfig::DEFAULT`] holds ranges measured on what the shipped models produce on
//! real speech; calibrate them for another face model. A non-finite landmark gives weight 0.
//!
//! ```
//! use speechface::blendshapes::{weights, BlendshapeConfig, Shape, NAMES};
//! let mut face = [[75.0f32, 75.0]; 36];
//! face[13] = [75.0, 32.0]; // nose base
//! face[5] = [75.0, 127.0]; // chin 95 px below it: jaw open
//! face[30] = [75.0, 54.0]; // inner lip top
//! face[34] = [75.0, 72.0]; // inner lip bottom: lips apart
//! let w = weights(&BlendshapeConfig::default(), &face, 1.0);
//! assert_eq!(NAMES[Shape::JawOpen as usize], "jawOpen");
//! assert_eq!(w[Shape::JawOpen as usize], 1.0);
//! assert!(w.iter().all(|v| (0.0..=1.0).contains(v)));
//! ```

use crate::landmarks::{CHIN, INNER_LIP_BOTTOM, INNER_LIP_TOP, LANDMARK_COUNT};

/// Number of blendshapes.
pub const COUNT: usize = 16;

/// The blendshapes, in [`NAMES`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[allow(missing_docs)] // The ARKit names say it.
pub enum Shape {
    JawOpen,
    MouthClose,
    MouthFunnel,
    MouthPucker,
    MouthSmileLeft,
    MouthSmileRight,
    MouthStretchLeft,
    MouthStretchRight,
    MouthRollLower,
    MouthRollUpper,
    MouthPressLeft,
    MouthPressRight,
    MouthLowerDownLeft,
    MouthLowerDownRight,
    MouthUpperUpLeft,
    MouthUpperUpRight,
}

/// The ARKit names, as avatar apps and the VMC protocol spell them.
pub const NAMES: [&str; COUNT] = [
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
];

/// A measure's mapping onto `[0, 1]`: `(m − zero) / (full − zero)`, clamped.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Ramp {
    /// The measure (px) at weight 0.
    pub zero: f32,
    /// The measure (px) at weight 1 (below `zero` for a measure that shrinks).
    pub full: f32,
}

impl Ramp {
    /// The weight of measure `m`: 0 for a non-finite result or a degenerate ramp.
    pub fn at(&self, m: f32) -> f32 {
        let t = (m - self.zero) / (self.full - self.zero);
        if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// The ramps, in pixels of the model's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BlendshapeConfig {
    /// Jaw (chin below nose base) → `jawOpen`.
    pub jaw: Ramp,
    /// Lip gap → how far the lips are apart (`mouthClose`, `mouthPress*`).
    pub open: Ramp,
    /// Lip gap → funnel rather than pucker.
    pub funnel: Ramp,
    /// Half width, shrinking → narrowing (`mouthFunnel`, `mouthPucker`).
    pub narrow: Ramp,
    /// Half width, growing → `mouthStretch*`.
    pub stretch: Ramp,
    /// Corner lift → `mouthSmile*`.
    pub smile: Ramp,
    /// Upper lip thickness, shrinking → `mouthRollUpper`.
    pub roll_upper: Ramp,
    /// Lower lip thickness, shrinking → `mouthRollLower`.
    pub roll_lower: Ramp,
    /// Both lips' thickness on a side, shrinking → pressed (`mouthPress*`).
    pub press: Ramp,
    /// Lower lip to chin, shrinking → `mouthLowerDown*`.
    pub lower_down: Ramp,
    /// Upper lip height, shrinking → `mouthUpperUp*`.
    pub upper_up: Ramp,
}

impl BlendshapeConfig {
    /// Ranges measured on what the shipped models produce in their 150 px frame on the 16
    /// bundled real-speech clips (`tiny-audio.sfm` as shipped before its `--gap-weight 4`
    /// retraining, and `tiny-multimodal.sfm` given the clips' phones; 3 712 frames,
    /// 2026-12-18): zero at the median measure (the 5th percentile for the
    /// jaw and the lip gap, smallest with the mouth shut), full weight at the 95th percentile
    /// (the 5th for measures that shrink) but at least 1 px from zero, rounded to 0.1 px. Jaw
    /// 86.3 → 94.1 px, lip gap 0.7 → 19.9, half width 32.8 (narrow at 31.1, stretched at 34.1),
    /// corner lift −1.2 → 1.6, upper lip 9.5 → 8.5, lower lip 11.5 → 10.5, both lips (the sum
    /// of those zeros) 21.0 → 20.0, lower lip to chin 48.8 → 40.0, upper lip height 11.5 → 10.5;
    /// the funnel/pucker split is a choice, not a measure: 1 → 8 px of lip gap.
    pub const DEFAULT: BlendshapeConfig = {
        const fn r(zero: f32, full: f32) -> Ramp {
            Ramp { zero, full }
        }
        BlendshapeConfig {
            jaw: r(86.3, 94.1),
            open: r(0.7, 19.9),
            funnel: r(1.0, 8.0),
            narrow: r(32.8, 31.1),
            stretch: r(32.8, 34.1),
            smile: r(-1.2, 1.6),
            roll_upper: r(9.5, 8.5),
            roll_lower: r(11.5, 10.5),
            press: r(21.0, 20.0),
            lower_down: r(48.8, 40.0),
            upper_up: r(11.5, 10.5),
        }
    };
}

impl Default for BlendshapeConfig {
    /// [`BlendshapeConfig::DEFAULT`].
    fn default() -> BlendshapeConfig {
        BlendshapeConfig::DEFAULT
    }
}

/// Nose base centre (dlib 33).
const NOSE_BASE: usize = 13;
/// Outer upper lip, middle (dlib 51).
const UPPER_LIP_TOP: usize = 19;
/// Outer lower lip, middle (dlib 57).
const LOWER_LIP_BOTTOM: usize = 25;

/// One side's landmarks: corner, outer upper, inner upper, outer lower, inner lower.
struct Side {
    corner: usize,
    outer_upper: usize,
    inner_upper: usize,
    outer_lower: usize,
    inner_lower: usize,
}

/// The subject's left: the image's right (dlib 54, 52, 63, 56, 65).
const LEFT: Side = Side {
    corner: 22,
    outer_upper: 20,
    inner_upper: 31,
    outer_lower: 24,
    inner_lower: 33,
};
/// The subject's right: the image's left (dlib 48, 50, 61, 58, 67).
const RIGHT: Side = Side {
    corner: 16,
    outer_upper: 18,
    inner_upper: 29,
    outer_lower: 26,
    inner_lower: 35,
};

/// One side's measures (px of the model's frame).
struct SideMeasures {
    half_width: f32,
    corner_lift: f32,
    upper: f32,
    lower: f32,
    upper_height: f32,
    lower_to_chin: f32,
}

fn side(l: &[[f32; 2]; LANDMARK_COUNT], s: &Side, inv: f32) -> SideMeasures {
    let (x, y) = (|i: usize| l[i][0], |i: usize| l[i][1]);
    let middle = (y(UPPER_LIP_TOP) + y(LOWER_LIP_BOTTOM)) * 0.5;
    let half = x(s.corner) - x(NOSE_BASE);
    SideMeasures {
        half_width: (if half < 0.0 { -half } else { half }) * inv,
        corner_lift: (middle - y(s.corner)) * inv,
        upper: (y(s.inner_upper) - y(s.outer_upper)) * inv,
        lower: (y(s.outer_lower) - y(s.inner_lower)) * inv,
        upper_height: (y(s.outer_upper) - y(NOSE_BASE)) * inv,
        lower_to_chin: (y(CHIN) - y(s.outer_lower)) * inv,
    }
}

/// The [`COUNT`] weights, in [`NAMES`] order, each in `[0, 1]`, of `landmarks` placed by a
/// viewport of scale `scale` (1 for the model's own frame).
pub fn weights(
    config: &BlendshapeConfig,
    landmarks: &[[f32; 2]; LANDMARK_COUNT],
    scale: f32,
) -> [f32; COUNT] {
    let inv = 1.0 / scale;
    let y = |i: usize| landmarks[i][1];
    let jaw = config.jaw.at((y(CHIN) - y(NOSE_BASE)) * inv);
    let gap = (y(INNER_LIP_BOTTOM) - y(INNER_LIP_TOP)) * inv;
    let open = config.open.at(gap);
    let funnel = config.funnel.at(gap);
    let (l, r) = (side(landmarks, &LEFT, inv), side(landmarks, &RIGHT, inv));
    let narrow = config.narrow.at((l.half_width + r.half_width) * 0.5);
    let closed = 1.0 - open;
    let press = |s: &SideMeasures| closed * config.press.at(s.upper + s.lower);
    let close = jaw - open;
    let mut w = [0.0f32; COUNT];
    w[Shape::JawOpen as usize] = jaw;
    w[Shape::MouthClose as usize] = if close > 0.0 { close } else { 0.0 };
    w[Shape::MouthFunnel as usize] = narrow * funnel;
    w[Shape::MouthPucker as usize] = narrow * (1.0 - funnel);
    w[Shape::MouthSmileLeft as usize] = config.smile.at(l.corner_lift);
    w[Shape::MouthSmileRight as usize] = config.smile.at(r.corner_lift);
    w[Shape::MouthStretchLeft as usize] = config.stretch.at(l.half_width);
    w[Shape::MouthStretchRight as usize] = config.stretch.at(r.half_width);
    w[Shape::MouthRollLower as usize] = config.roll_lower.at((l.lower + r.lower) * 0.5);
    w[Shape::MouthRollUpper as usize] = config.roll_upper.at((l.upper + r.upper) * 0.5);
    w[Shape::MouthPressLeft as usize] = press(&l);
    w[Shape::MouthPressRight as usize] = press(&r);
    w[Shape::MouthLowerDownLeft as usize] = config.lower_down.at(l.lower_to_chin);
    w[Shape::MouthLowerDownRight as usize] = config.lower_down.at(r.lower_to_chin);
    w[Shape::MouthUpperUpLeft as usize] = config.upper_up.at(l.upper_height);
    w[Shape::MouthUpperUpRight as usize] = config.upper_up.at(r.upper_height);
    // Each weight is a ramp's output or a product or difference of them, so in [0, 1] already
    // (NaN measures gave 0); this keeps the promise for any future formula too.
    for v in &mut w {
        *v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A face at the defaults' zero points, built from their measures.
    fn neutral() -> [[f32; 2]; LANDMARK_COUNT] {
        let mut f = [[75.0f32, 60.0]; LANDMARK_COUNT];
        f[NOSE_BASE] = [75.0, 32.0];
        f[CHIN] = [75.0, 32.0 + 86.3];
        f[UPPER_LIP_TOP] = [75.0, 44.0];
        f[LOWER_LIP_BOTTOM] = [75.0, 75.0];
        f[INNER_LIP_TOP] = [75.0, 54.0];
        f[INNER_LIP_BOTTOM] = [75.0, 54.7];
        for (s, sign) in [(&LEFT, 1.0f32), (&RIGHT, -1.0)] {
            // 32.75 (exact in binary, so that the mirror test compares like with like).
            f[s.corner] = [75.0 + sign * 32.75, 59.5 + 1.2];
            f[s.outer_upper] = [75.0 + sign * 12.0, 32.0 + 11.5];
            f[s.inner_upper] = [75.0 + sign * 12.0, 32.0 + 11.5 + 9.5];
            f[s.outer_lower] = [75.0 + sign * 12.0, 32.0 + 86.3 - 48.8];
            f[s.inner_lower] = [75.0 + sign * 12.0, 32.0 + 86.3 - 48.8 - 11.5];
        }
        f
    }

    fn w(f: &[[f32; 2]; LANDMARK_COUNT]) -> [f32; COUNT] {
        weights(&BlendshapeConfig::default(), f, 1.0)
    }

    #[test]
    fn names_and_shapes_agree() {
        assert_eq!(
            NAMES[Shape::MouthUpperUpRight as usize],
            "mouthUpperUpRight"
        );
        assert_eq!(NAMES[Shape::MouthClose as usize], "mouthClose");
        let mut sorted = NAMES;
        sorted.sort_unstable();
        assert!(sorted.windows(2).all(|p| p[0] != p[1]));
    }

    #[test]
    fn a_neutral_face_is_near_zero_and_an_open_jaw_opens() {
        let n = w(&neutral());
        assert!(n.iter().all(|&v| v < 0.1), "{n:?}");
        let mut open = neutral();
        open[CHIN][1] += 9.0;
        open[INNER_LIP_BOTTOM][1] += 20.0;
        let o = w(&open);
        assert_eq!(o[Shape::JawOpen as usize], 1.0);
        assert_eq!(o[Shape::MouthClose as usize], 0.0, "lips apart");
        // The jaw open but the lips together: mouthClose holds them.
        let mut held = neutral();
        held[CHIN][1] += 9.0;
        let h = w(&held);
        assert_eq!(h[Shape::JawOpen as usize], 1.0);
        assert!(h[Shape::MouthClose as usize] > 0.9, "{h:?}");
        assert!(h[Shape::MouthPressLeft as usize] < 0.1);
    }

    #[test]
    fn each_side_moves_its_own_weights_and_the_mirror_swaps_them() {
        let mut f = neutral();
        f[LEFT.corner][1] -= 3.0; // the subject's left corner up: a one-sided smile
        f[LEFT.corner][0] += 2.5; // and out
        let a = w(&f);
        assert_eq!(a[Shape::MouthSmileLeft as usize], 1.0);
        assert!(a[Shape::MouthSmileRight as usize] < 0.1);
        assert_eq!(a[Shape::MouthStretchLeft as usize], 1.0);
        assert_eq!(a[Shape::MouthStretchRight as usize], 0.0);
        let mirrored: [[f32; 2]; LANDMARK_COUNT] =
            core::array::from_fn(|i| [150.0 - f[i][0], f[i][1]]);
        // Mirroring the image exchanges the roles of the landmark indices: map them back.
        let mut m = mirrored;
        for (a, b) in [
            (LEFT.corner, RIGHT.corner),
            (LEFT.outer_upper, RIGHT.outer_upper),
            (LEFT.inner_upper, RIGHT.inner_upper),
            (LEFT.outer_lower, RIGHT.outer_lower),
            (LEFT.inner_lower, RIGHT.inner_lower),
        ] {
            m.swap(a, b);
        }
        let b = w(&m);
        for (l, r) in [
            (Shape::MouthSmileLeft, Shape::MouthSmileRight),
            (Shape::MouthStretchLeft, Shape::MouthStretchRight),
            (Shape::MouthPressLeft, Shape::MouthPressRight),
            (Shape::MouthLowerDownLeft, Shape::MouthLowerDownRight),
            (Shape::MouthUpperUpLeft, Shape::MouthUpperUpRight),
        ] {
            assert_eq!(a[l as usize].to_bits(), b[r as usize].to_bits());
            assert_eq!(a[r as usize].to_bits(), b[l as usize].to_bits());
        }
    }

    #[test]
    fn rounded_lips_pucker_when_closed_and_funnel_when_open() {
        let mut f = neutral();
        for (s, sign) in [(&LEFT, 1.0f32), (&RIGHT, -1.0)] {
            f[s.corner][0] = 75.0 + sign * 31.0;
        }
        let p = w(&f);
        assert!(p[Shape::MouthPucker as usize] > 0.9, "{p:?}");
        assert!(p[Shape::MouthFunnel as usize] < 0.1);
        f[INNER_LIP_BOTTOM][1] += 9.0;
        let q = w(&f);
        assert!(q[Shape::MouthFunnel as usize] > 0.9, "{q:?}");
        assert!(q[Shape::MouthPucker as usize] < 0.1);
    }

    #[test]
    fn the_viewport_does_not_change_the_weights() {
        let mut f = neutral();
        f[CHIN][1] += 4.0;
        f[INNER_LIP_BOTTOM][1] += 6.0;
        let a = w(&f);
        // Scale 2 (a power of two: exact) and an offset.
        let g: [[f32; 2]; LANDMARK_COUNT] =
            core::array::from_fn(|i| [f[i][0] * 2.0 + 10.0, f[i][1] * 2.0 + 6.0]);
        let b = weights(&BlendshapeConfig::default(), &g, 2.0);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-5, "{a:?} {b:?}");
        }
    }

    #[test]
    fn any_landmarks_give_weights_in_the_unit_interval() {
        let mut seed = 0x1234_5678u32;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed
        };
        let specials = [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MAX,
            -f32::MAX,
            0.0,
        ];
        for round in 0..2000 {
            let f: [[f32; 2]; LANDMARK_COUNT] = core::array::from_fn(|_| {
                core::array::from_fn(|_| {
                    let r = next();
                    if round % 3 == 0 && r % 7 == 0 {
                        specials[(r >> 8) as usize % specials.len()]
                    } else {
                        (r >> 8) as f32 / (1 << 24) as f32 * 300.0 - 75.0
                    }
                })
            });
            let scale = [1.0, 0.0, -1.0, f32::NAN, 1e-30][round % 5];
            for v in weights(&BlendshapeConfig::default(), &f, scale) {
                assert!((0.0..=1.0).contains(&v), "{v}");
            }
        }
    }
}
