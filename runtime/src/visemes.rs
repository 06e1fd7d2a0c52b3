//! The 15 OVR (Oculus/Meta Lipsync, MPEG-4-derived) visemes, frame by frame, from the lips.
//!
//! Avatar rigs that expect OVR visemes (`sil PP FF TH DD kk CH SS nn RR aa E ih oh ou`) get
//! weights that sum to 1 for each [`AnimFrame`](crate::animator::AnimFrame), computed as it
//! comes — on the device, in the browser and in Python alike — by [`LipVisemes`]:
//!
//! - two measures of the frame: the **openness** (the inner-lip gap over the `full` end of the
//!   [`BlendshapeConfig`]'s `open` ramp, the gap real speech reaches 95 % of the time, clamped to
//!   `[0, 1]`) and the **width** (the mouth's width minus twice the `stretch` ramp's zero, the
//!   median, over the 5–95 % range between the `narrow` and `stretch` ramps' full ends);
//! - a softmax over their squared distances to the [`LIP_TARGETS`] of the lip visemes
//!   `PP FF ih E aa oh ou`;
//! - a closure (`PP` strongest) that has lasted longer than [`BILABIAL_S`] is rest: its `PP`
//!   weight goes to `sil`, as does a closure from the start of the signal.
//!
//! The visemes that differ by tongue or teeth (`TH DD kk CH SS nn RR`) have no lip shape of their
//! own, so landmarks never give them: with phone labels, map the phones instead.
//!
//! The host's `speechface animate --visemes landmarks` reads the same targets over a whole clip
//! (its openness and width relative to the clip's own percentiles, and rests known from both
//! ends of a closure); this is the streaming form, relative to the calibrated ranges instead.
//!
//! ```
//! use speechface::blendshapes::BlendshapeConfig;
//! use speechface::visemes::{strongest, LipVisemes, NAMES};
//! let mut v = LipVisemes::new(BlendshapeConfig::DEFAULT, 25.0);
//! let mut face = [[75.0f32, 60.0]; 36];
//! face[16] = [42.2, 60.0]; // mouth corners 65.6 px apart: the median width
//! face[22] = [107.8, 60.0];
//! face[30] = [75.0, 52.0]; // inner lips 18 px apart: wide open
//! face[34] = [75.0, 70.0];
//! let w = v.push(&face, 1.0);
//! assert_eq!(NAMES[strongest(&w)], "aa");
//! ```

use crate::blendshapes::BlendshapeConfig;
use crate::landmarks::{
    INNER_LIP_BOTTOM, INNER_LIP_TOP, LANDMARK_COUNT, MOUTH_CORNER_LEFT, MOUTH_CORNER_RIGHT,
};

/// Number of visemes.
pub const COUNT: usize = 15;

/// The visemes, in the OVR order.
pub const NAMES: [&str; COUNT] = [
    "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou",
];

/// Index of `sil` in [`NAMES`].
pub const SIL: usize = 0;
/// Index of `PP` in [`NAMES`].
pub const PP: usize = 1;

/// The lip visemes and their targets in (openness, width), as the articulatory model of the
/// synthetic corpus draws them in running speech: its opening 1 is a real speaker's
/// 95th-percentile gap, so a viseme's openness is its opening target, with coarticulation's
/// measured lift for `PP` (0.03) and `FF` (0.2: the class medians of the GRID-like corpus's
/// training faces); its width ±1 is ±2.5 sd of the mouth width, about ±0.76 of the 5–95% range
/// (3.29 sd), so a viseme's width is 0.76 × its width target (`ih` from `ih iy`, `E` from `eh`,
/// `oh` from `ao ow oy`, `ou` from `uw`).
pub const LIP_TARGETS: [(&str, f64, f64); 7] = [
    ("PP", 0.03, 0.0),
    ("FF", 0.2, 0.0),
    ("ih", 0.3, 0.45),
    ("E", 0.55, 0.27),
    ("aa", 0.9, 0.0),
    ("oh", 0.6, -0.55),
    ("ou", 0.3, -0.72),
];

/// How far apart (in openness/width units) two targets must be to be told apart.
pub const SPREAD: f64 = 0.12;

/// A closure that lasts longer than this is rest (`sil`) in its middle, s (the whole-clip form).
pub const REST_AFTER_S: f64 = 0.300;

/// The ends of a long closure stay `PP` for this long (the bilabial that closes or opens it), s;
/// the streaming form keeps the first this long of a closure `PP`, then calls it rest.
pub const BILABIAL_S: f64 = 0.100;

/// Viseme weights of one frame, in [`NAMES`] order, summing to 1.
pub type Weights = [f32; COUNT];

/// The index in [`NAMES`] of each of the [`LIP_TARGETS`].
const TARGET_INDEX: [usize; 7] = [1, 2, 12, 11, 10, 13, 14];

/// The weights of the lip visemes at (`open`, `width`) before rests: a softmax over the squared
/// distances to the [`LIP_TARGETS`] (in `f32`, in a fixed order, so every target computes the
/// same bits).
pub fn of_measures(open: f32, width: f32) -> Weights {
    let spread = 2.0 * (SPREAD * SPREAD) as f32;
    let mut d2 = [0.0f32; 7];
    let mut best = f32::INFINITY;
    for (d, (_, o, w)) in d2.iter_mut().zip(LIP_TARGETS) {
        let (a, b) = (open - o as f32, width - w as f32);
        *d = (a * a + b * b) / spread;
        if *d < best {
            best = *d;
        }
    }
    let mut out = [0.0f32; COUNT];
    if !best.is_finite() {
        out[SIL] = 1.0;
        return out;
    }
    let mut sum = 0.0f32;
    for (&i, &d) in TARGET_INDEX.iter().zip(&d2) {
        // exp of a non-positive number: in (0, 1], 1 for the nearest target.
        out[i] = libm::expf(best - d);
        sum += out[i];
    }
    for w in &mut out {
        *w /= sum;
    }
    out
}

/// Frame-by-frame visemes from landmarks (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct LipVisemes {
    config: BlendshapeConfig,
    /// Frames of the current closure so far (`PP` strongest), or `u32::MAX` for rest from the
    /// start of the signal.
    closed: u32,
    /// Frames a closure stays `PP`.
    bilabial: u32,
}

impl LipVisemes {
    /// For frames at `fps` frames per second, measured against `config`'s ranges.
    pub fn new(config: BlendshapeConfig, fps: f64) -> LipVisemes {
        let frames = BILABIAL_S * fps + 0.5;
        let bilabial = if frames >= 1.0 && frames < u32::MAX as f64 {
            frames as u32
        } else {
            1
        };
        LipVisemes {
            config,
            closed: u32::MAX,
            bilabial,
        }
    }

    /// Starts a new signal: what follows a reset is rest until the lips open.
    pub fn reset(&mut self) {
        self.closed = u32::MAX;
    }

    /// The (openness, width) of `landmarks` placed by a viewport of scale `scale`.
    pub fn measures(&self, landmarks: &[[f32; 2]; LANDMARK_COUNT], scale: f32) -> (f32, f32) {
        let inv = 1.0 / scale;
        let c = &self.config;
        let gap = (landmarks[INNER_LIP_BOTTOM][1] - landmarks[INNER_LIP_TOP][1]) * inv;
        let open = gap / c.open.full;
        let open = if open.is_nan() {
            0.0
        } else {
            open.clamp(0.0, 1.0)
        };
        let (l, r) = (landmarks[MOUTH_CORNER_LEFT], landmarks[MOUTH_CORNER_RIGHT]);
        let (dx, dy) = (l[0] - r[0], l[1] - r[1]);
        let wide = libm::sqrtf(dx * dx + dy * dy) * inv;
        let width = (wide - 2.0 * c.stretch.zero) / (2.0 * (c.stretch.full - c.narrow.full));
        let width = if width.is_finite() { width } else { 0.0 };
        (open, width)
    }

    /// The weights of the next frame (summing to 1).
    pub fn push(&mut self, landmarks: &[[f32; 2]; LANDMARK_COUNT], scale: f32) -> Weights {
        let (open, width) = self.measures(landmarks, scale);
        let mut w = of_measures(open, width);
        if strongest(&w) == PP {
            self.closed = self.closed.saturating_add(1);
            if self.closed > self.bilabial {
                w[SIL] += w[PP];
                w[PP] = 0.0;
            }
        } else {
            self.closed = 0;
        }
        w
    }
}

/// The strongest viseme of a frame (the first of equals).
pub fn strongest(w: &Weights) -> usize {
    let mut best = 0;
    for (i, &x) in w.iter().enumerate() {
        if x > w[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A face whose inner lips are `gap` px apart and whose corners are `wide` px apart.
    fn face(gap: f32, wide: f32) -> [[f32; 2]; LANDMARK_COUNT] {
        let mut f = [[75.0f32, 60.0]; LANDMARK_COUNT];
        f[MOUTH_CORNER_RIGHT] = [75.0 - wide / 2.0, 60.0];
        f[MOUTH_CORNER_LEFT] = [75.0 + wide / 2.0, 60.0];
        f[INNER_LIP_TOP] = [75.0, 60.0 - gap / 2.0];
        f[INNER_LIP_BOTTOM] = [75.0, 60.0 + gap / 2.0];
        f
    }

    fn name(w: &Weights) -> &'static str {
        NAMES[strongest(w)]
    }

    #[test]
    fn targets_name_their_visemes() {
        for ((n, _, _), i) in LIP_TARGETS.iter().zip(TARGET_INDEX) {
            assert_eq!(*n, NAMES[i]);
        }
    }

    #[test]
    fn each_target_is_its_own_viseme_and_weights_sum_to_one() {
        for (n, o, w) in LIP_TARGETS {
            let v = of_measures(o as f32, w as f32);
            assert_eq!(NAMES[strongest(&v)], n);
            let sum: f32 = v.iter().sum();
            assert!((sum - 1.0).abs() < 1e-5, "{n}: {sum}");
        }
    }

    #[test]
    fn shapes_read_as_their_visemes() {
        let c = BlendshapeConfig::DEFAULT;
        let median = 2.0 * c.stretch.zero;
        let range = 2.0 * (c.stretch.full - c.narrow.full);
        let mut v = LipVisemes::new(c, 25.0);
        let mut at = |open: f32, width: f32| {
            let w = v.push(&face(open * c.open.full, median + width * range), 1.0);
            name(&w)
        };
        assert_eq!(at(0.9, 0.0), "aa");
        assert_eq!(at(0.3, -0.72), "ou");
        assert_eq!(at(0.6, -0.55), "oh");
        assert_eq!(at(0.3, 0.45), "ih");
        assert_eq!(at(0.55, 0.27), "E");
        assert_eq!(at(0.2, 0.0), "FF");
        assert_eq!(at(0.0, 0.0), "PP"); // a closure after an opening is a bilabial
    }

    #[test]
    fn a_closure_is_a_bilabial_then_rest_and_the_start_is_rest() {
        let c = BlendshapeConfig::DEFAULT;
        let mut v = LipVisemes::new(c, 25.0); // 100 ms = 3 frames (2.5 rounded)
        let shut = face(0.0, 65.6);
        let open = face(18.0, 65.6);
        assert_eq!(name(&v.push(&shut, 1.0)), "sil");
        assert_eq!(name(&v.push(&open, 1.0)), "aa");
        let run: [&str; 5] = core::array::from_fn(|_| name(&v.push(&shut, 1.0)));
        assert_eq!(run, ["PP", "PP", "PP", "sil", "sil"]);
        assert_eq!(name(&v.push(&open, 1.0)), "aa");
        assert_eq!(name(&v.push(&shut, 1.0)), "PP");
        v.reset();
        assert_eq!(name(&v.push(&shut, 1.0)), "sil");
    }

    #[test]
    fn the_viewport_scale_does_not_matter() {
        let c = BlendshapeConfig::DEFAULT;
        let (mut a, mut b) = (LipVisemes::new(c, 25.0), LipVisemes::new(c, 25.0));
        let f = face(7.0, 62.0);
        let mut scaled = f;
        for p in &mut scaled {
            *p = [p[0] * 4.0 + 10.0, p[1] * 4.0 - 3.0];
        }
        assert_eq!(a.push(&f, 1.0), b.push(&scaled, 4.0));
    }

    #[test]
    fn hostile_landmarks_give_weights_that_sum_to_one() {
        let mut v = LipVisemes::new(BlendshapeConfig::DEFAULT, 60.0);
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e30, 0.0] {
            let w = v.push(&[[x, x]; LANDMARK_COUNT], 1.0);
            let sum: f32 = w.iter().sum();
            assert!(w.iter().all(|p| (0.0..=1.0).contains(p)), "{x}: {w:?}");
            assert!((sum - 1.0).abs() < 1e-5, "{x}: {sum}");
            let w = v.push(&face(x, x), 0.0);
            assert!(w.iter().all(|p| p.is_finite()), "{x}: {w:?}");
        }
        // Hostile fps values still give a working classifier.
        for fps in [f64::NAN, -1.0, 0.0, 1e300] {
            let mut v = LipVisemes::new(BlendshapeConfig::DEFAULT, fps);
            assert_eq!(name(&v.push(&face(0.0, 65.6), 1.0)), "sil");
        }
    }
}
