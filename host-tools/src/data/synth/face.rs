//! The articulatory face model of the synthetic corpus.
//!
//! # Anchored on real data
//! The neutral face and the two main deformation directions come from the real carphone dlib
//! tracks (`host-tools/assets/carphone_dlib68.csv`, a man talking to camera): the tracks are aligned by
//! Procrustes, and each aligned frame's deviation from the mean is regressed on two measures of
//! the mouth, the inner-lip gap (dlib 66 − 62) and the mouth width (dlib 54 − 48). The two
//! regression vectors are the real *opening* and *width* directions (they move jaw, chin and
//! lips together as that face does); the neutral face is the mean moved along the opening
//! direction to a gap of exactly 0 (lips together). Both directions and the neutral face are
//! made left-right symmetric (the real speaker also turns his head a little). An opening of 1 is
//! the 95th-percentile gap of the real track, a width of ±1 is ±2.5 standard deviations of its
//! mouth width.
//!
//! # Articulation
//! Each phone has a viseme target (opening, width) and a dominance; the trajectory is the
//! Cohen–Massaro blend `z(t) = Σ Dᵢ(t)·Tᵢ / Σ Dᵢ(t)` with `Dᵢ(t) = αᵢ·exp(−θᵢ·|t − cᵢ|)` over the
//! phones' centres `cᵢ`, so neighbours coarticulate and bilabials (high α) still close the lips.
//! Inner lips never cross: where the lower one would pass the upper, both meet.
//!
//! # Beyond the phones
//! Geometric fields add what the real track cannot anchor: mouth-corner raise (smile, frown) and
//! upper-lip raise, driven by emotion; speaker identity (face width, jaw length, mouth width,
//! lip thickness, articulation gain); head pose drift and tracker noise. See `docs/corpus.md`.

// Shapes are flat coordinate arrays: explicit indices read best.
#![allow(clippy::needless_range_loop)]

use speechface::landmarks::{
    INNER_LIP_BOTTOM, INNER_LIP_TOP, LANDMARK_COUNT, MOUTH_CORNER_LEFT, MOUTH_CORNER_RIGHT,
};
use speechface::phones::Phone;

use crate::data::shape::{DIM, procrustes};
use crate::io::labels::PhoneSegment;
use crate::io::landmarks::Shape;

use super::rng::Rng;

/// The real track the model is anchored on.
const CARPHONE: &str = include_str!("../../../assets/carphone_dlib68.csv");

/// Inner-lip pairs (upper, lower) that meet when the lips close: dlib 61/67, 62/66, 63/65.
const INNER_PAIRS: [(usize, usize); 3] = [(29, 35), (30, 34), (31, 33)];

/// The anchor: neutral face and deformation directions, in aligned (unit-size) coordinates.
#[derive(Debug, Clone)]
pub struct Anchor {
    /// Neutral face (lips together, relaxed).
    pub neutral: [f64; DIM],
    /// Deviation per unit of opening (0 = closed, 1 = the real track's 95th-percentile gap).
    pub open: [f64; DIM],
    /// Deviation per unit of width (±1 = ±2.5 standard deviations of the real mouth width).
    pub width: [f64; DIM],
    /// Mouth width of the neutral face (aligned units).
    pub mouth_width: f64,
    /// Frames of the real track used.
    pub frames: usize,
}

fn gap(v: &[f64]) -> f64 {
    v[2 * INNER_LIP_BOTTOM + 1] - v[2 * INNER_LIP_TOP + 1]
}

fn mouth_width(v: &[f64]) -> f64 {
    v[2 * MOUTH_CORNER_LEFT] - v[2 * MOUTH_CORNER_RIGHT]
}

impl Anchor {
    /// Builds the anchor from the bundled real track.
    pub fn carphone() -> Anchor {
        let track =
            crate::io::landmarks::parse_csv(CARPHONE, std::path::Path::new("carphone_dlib68.csv"));
        let shapes: Vec<Shape> = track
            .map(|t| t.frames)
            .unwrap_or_default()
            .into_iter()
            .flatten()
            .collect();
        Anchor::from_shapes(&shapes)
    }

    /// Builds the anchor from real shapes (at least a few dozen talking frames).
    pub fn from_shapes(shapes: &[Shape]) -> Anchor {
        let (_, aligned) = procrustes(shapes);
        let n = aligned.len().max(1) as f64;
        // The arithmetic mean of the aligned frames: the centre of the regression below.
        let mut mean = [0.0; DIM];
        for v in &aligned {
            for (m, x) in mean.iter_mut().zip(v) {
                *m += x / n;
            }
        }
        let gaps: Vec<f64> = aligned.iter().map(|v| gap(v)).collect();
        let widths: Vec<f64> = aligned.iter().map(|v| mouth_width(v)).collect();
        let (mg, mw) = (gaps.iter().sum::<f64>() / n, widths.iter().sum::<f64>() / n);
        // Least squares of each coordinate's deviation on (gap − ḡ, width − w̄).
        let (mut sgg, mut sgw, mut sww) = (0.0, 0.0, 0.0);
        for (g, w) in gaps.iter().zip(&widths) {
            sgg += (g - mg) * (g - mg);
            sgw += (g - mg) * (w - mw);
            sww += (w - mw) * (w - mw);
        }
        let det = (sgg * sww - sgw * sgw).max(1e-30);
        let mut per_gap = [0.0; DIM];
        let mut per_width = [0.0; DIM];
        for c in 0..DIM {
            let (mut sdg, mut sdw) = (0.0, 0.0);
            for ((v, g), w) in aligned.iter().zip(&gaps).zip(&widths) {
                let d = v[c] - mean[c];
                sdg += d * (g - mg);
                sdw += d * (w - mw);
            }
            per_gap[c] = (sww * sdg - sgw * sdw) / det;
            per_width[c] = (sgg * sdw - sgw * sdg) / det;
        }
        let mut sorted = gaps.clone();
        sorted.sort_by(f64::total_cmp);
        let g_min = 0.0; // lips together (a tracker rarely reports exactly 0, the model does)
        let g_95 = sorted.get(sorted.len() * 95 / 100).copied().unwrap_or(1.0);
        let w_std = (sww / n).sqrt();
        let mut neutral = [0.0; DIM];
        let mut open = [0.0; DIM];
        let mut width = [0.0; DIM];
        for c in 0..DIM {
            neutral[c] = mean[c] + per_gap[c] * (g_min - mg);
            open[c] = per_gap[c] * (g_95 - g_min);
            width[c] = per_width[c] * 2.5 * w_std;
        }
        // Speech moves the face symmetrically; the real track also turns its head now and then.
        // Keep the symmetric part (the mean is upright: its mouth corners are level).
        let cx = neutral.iter().step_by(2).sum::<f64>() / LANDMARK_COUNT as f64;
        symmetrise(&mut neutral, cx);
        symmetrise(&mut open, 0.0);
        symmetrise(&mut width, 0.0);
        Anchor {
            mouth_width: mouth_width(&neutral),
            neutral,
            open,
            width,
            frames: aligned.len(),
        }
    }
}

/// The left-right mirror of each landmark.
const MIRROR: [usize; LANDMARK_COUNT] = [
    10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0, // jaw
    15, 14, 13, 12, 11, // nose
    22, 21, 20, 19, 18, 17, 16, 27, 26, 25, 24, 23, // outer lips
    32, 31, 30, 29, 28, 35, 34, 33, // inner lips
];

/// Averages `v` with its mirror image about the vertical line `x = axis` (use 0 for a
/// displacement field).
fn symmetrise(v: &mut [f64; DIM], axis: f64) {
    let orig = *v;
    for p in 0..LANDMARK_COUNT {
        let m = MIRROR[p];
        v[2 * p] = 0.5 * (orig[2 * p] + (2.0 * axis - orig[2 * m]));
        v[2 * p + 1] = 0.5 * (orig[2 * p + 1] + orig[2 * m + 1]);
    }
}

/// A phone's viseme: target opening and width, and dominance over its neighbours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viseme {
    /// Target opening (0 closed … ~1 wide open).
    pub open: f64,
    /// Target width (−1 rounded … +1 spread).
    pub width: f64,
    /// Dominance α.
    pub dominance: f64,
    /// Sharpness θ (1/s).
    pub sharpness: f64,
}

/// The viseme target of each phone class.
pub fn viseme(p: Phone) -> Viseme {
    let v = |open, width, dominance, sharpness| Viseme {
        open,
        width,
        dominance,
        sharpness,
    };
    match p.name() {
        // Lips closed: bilabials dominate their neighbours.
        "p" | "b" | "m" => v(0.0, 0.0, 60.0, 60.0),
        // Lower lip against the upper teeth.
        "f" | "v" => v(0.08, 0.05, 30.0, 45.0),
        // Rounded.
        "w" => v(0.12, -1.0, 8.0, 20.0),
        "uw" => v(0.2, -0.95, 4.0, 14.0),
        "uh" => v(0.3, -0.6, 2.0, 14.0),
        "ow" => v(0.45, -0.8, 3.0, 14.0),
        "oy" => v(0.45, -0.6, 2.5, 14.0),
        "ao" => v(0.7, -0.5, 2.0, 14.0),
        "sh" | "zh" | "ch" | "jh" => v(0.2, -0.55, 5.0, 20.0),
        "r" | "er" => v(0.28, -0.45, 2.5, 16.0),
        // Open vowels: open jaw.
        "aa" => v(1.0, 0.0, 2.0, 12.0),
        "ae" => v(0.85, 0.3, 2.0, 12.0),
        "aw" => v(0.85, -0.2, 2.0, 12.0),
        "ay" => v(0.85, 0.15, 2.0, 12.0),
        "ah" => v(0.6, 0.0, 1.5, 12.0),
        "eh" => v(0.55, 0.35, 1.5, 12.0),
        "ey" => v(0.45, 0.45, 1.5, 12.0),
        // Spread.
        "ih" => v(0.3, 0.6, 1.5, 14.0),
        "iy" => v(0.18, 0.75, 2.0, 14.0),
        "y" => v(0.15, 0.55, 2.0, 16.0),
        // Teeth close.
        "s" | "z" => v(0.1, 0.3, 4.0, 22.0),
        "th" | "dh" => v(0.25, 0.1, 2.5, 20.0),
        "l" => v(0.4, 0.1, 1.0, 16.0),
        "t" | "d" | "n" => v(0.3, 0.1, 1.0, 18.0),
        "k" | "g" | "ng" => v(0.35, 0.0, 0.8, 18.0),
        "hh" => v(0.45, 0.0, 0.3, 18.0),
        // Rest (relaxed; see [`Rest`]).
        "sp" => v(0.05, 0.0, 1.0, 10.0),
        _ => v(0.02, 0.0, 1.0, 8.0), // sil
    }
}

/// How the lips rest in pauses (`sil`, `sp`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rest {
    /// The rest position pulls weakly ([`viseme`]'s `sil`: dominance 1): in a pause shorter
    /// than about half a second the lips stay apart, held by the phones around it. What every
    /// corpus before 2026-12-18 was made with, and the study's still are.
    #[default]
    Relaxed,
    /// The lips come together in a pause and stay (dominance 30, `sp` 6), as the real-speech
    /// benchmark expects of a pause of 150 ms or more; the pull is sharp (50/s), so only the
    /// first and last tens of ms of the phones beside a pause move from and towards it.
    Closed,
}

impl Rest {
    /// A phone's viseme under this rest ([`viseme`] for everything but the pauses).
    pub fn viseme(self, p: Phone) -> Viseme {
        match (self, p.name()) {
            (Rest::Closed, "sp") => Viseme {
                open: 0.02,
                width: 0.0,
                dominance: 6.0,
                sharpness: 50.0,
            },
            (Rest::Closed, "sil") => Viseme {
                open: 0.0,
                width: 0.0,
                dominance: 30.0,
                sharpness: 50.0,
            },
            _ => viseme(p),
        }
    }
}

/// A speaker's face: proportions, articulation gain, placement in the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Identity {
    /// Face width scale.
    pub face_width: f64,
    /// Jaw length scale (jaw and chin below the nose).
    pub jaw_length: f64,
    /// Mouth width scale.
    pub mouth_width: f64,
    /// Lip thickness scale (outer contour away from the inner one).
    pub lip_thickness: f64,
    /// Articulation gain (hypo- to hyper-articulation).
    pub articulation: f64,
    /// Face size in pixels (centroid size of the 36 points).
    pub size_px: f64,
    /// Face position in the image.
    pub centre: [f64; 2],
}

impl Identity {
    /// The average speaker (every proportion 1), `size_px` large, centred at `centre`.
    pub fn average(size_px: f64, centre: [f64; 2]) -> Identity {
        Identity {
            face_width: 1.0,
            jaw_length: 1.0,
            mouth_width: 1.0,
            lip_thickness: 1.0,
            articulation: 1.0,
            size_px,
            centre,
        }
    }

    /// A random identity.
    pub fn random(rng: &mut Rng) -> Identity {
        Identity {
            face_width: rng.uniform(0.92, 1.08),
            jaw_length: rng.uniform(0.9, 1.1),
            mouth_width: rng.uniform(0.9, 1.1),
            lip_thickness: rng.uniform(0.8, 1.2),
            articulation: rng.uniform(0.8, 1.2),
            size_px: rng.uniform(200.0, 240.0),
            centre: [rng.uniform(170.0, 190.0), rng.uniform(170.0, 190.0)],
        }
    }
}

/// What drives the face beyond the phones at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Expression {
    /// Mouth-corner raise (smile +, frown −), in units of 8% of the mouth width.
    pub corners: f64,
    /// Added to the width parameter.
    pub width: f64,
    /// Added to the opening parameter.
    pub open: f64,
    /// Multiplies the opening parameter (effort, emotion): 1 = as articulated.
    pub open_gain: f64,
    /// Upper-lip raise, in units of 5% of the mouth width.
    pub upper_lip: f64,
}

/// A phone segment's dominance at time `t`: full (`α`) within the segment, decaying as
/// `α·exp(−θ·d)` with the distance `d` from its nearer edge.
pub fn dominance(seg: &PhoneSegment, t: f64) -> f64 {
    dominance_of(viseme(seg.phone), seg, t)
}

fn dominance_of(v: Viseme, seg: &PhoneSegment, t: f64) -> f64 {
    let c = 0.5 * (seg.start + seg.end);
    let dist = ((t - c).abs() - 0.5 * (seg.end - seg.start)).max(0.0);
    v.dominance * (-v.sharpness * dist).exp()
}

/// The articulatory trajectory (opening, width) at time `t` from the phones.
pub fn articulate(phones: &[PhoneSegment], t: f64) -> (f64, f64) {
    articulate_with(phones, t, Rest::Relaxed)
}

/// [`articulate`] with the pauses' [`Rest`].
pub fn articulate_with(phones: &[PhoneSegment], t: f64, rest: Rest) -> (f64, f64) {
    let (mut so, mut sw, mut sd) = (0.0, 0.0, 0.0);
    for seg in phones {
        let v = rest.viseme(seg.phone);
        let d = dominance_of(v, seg, t);
        so += d * v.open;
        sw += d * v.width;
        sd += d;
    }
    if sd <= 0.0 {
        (0.02, 0.0)
    } else {
        (so / sd, sw / sd)
    }
}

/// The face for articulation `(open, width)` with `expr`, in aligned coordinates.
pub fn face(
    anchor: &Anchor,
    id: &Identity,
    open: f64,
    width: f64,
    expr: &Expression,
) -> [f64; DIM] {
    let open = (open * id.articulation * expr.open_gain.max(0.0) + expr.open).max(0.0);
    let width = (width + expr.width).clamp(-1.5, 1.5);
    let mut v = [0.0; DIM];
    for c in 0..DIM {
        v[c] = anchor.neutral[c] + open * anchor.open[c] + width * anchor.width[c];
    }
    let mw = anchor.mouth_width;
    // Corner raise: corners, and half as much on their neighbours (y grows downwards).
    for (p, w) in [
        (16, 1.0),
        (22, 1.0),
        (17, 0.5),
        (27, 0.5),
        (21, 0.5),
        (23, 0.5),
        (28, 0.7),
        (32, 0.7),
    ] {
        v[2 * p + 1] -= w * expr.corners * 0.08 * mw;
    }
    for (p, w) in [
        (18, 0.7),
        (19, 1.0),
        (20, 0.7),
        (29, 0.5),
        (30, 0.7),
        (31, 0.5),
    ] {
        v[2 * p + 1] -= w * expr.upper_lip * 0.05 * mw;
    }
    // Inner lips meet instead of crossing.
    for (up, low) in INNER_PAIRS {
        if v[2 * low + 1] < v[2 * up + 1] {
            let m = 0.5 * (v[2 * low + 1] + v[2 * up + 1]);
            v[2 * low + 1] = m;
            v[2 * up + 1] = m;
        }
    }
    apply_identity(&mut v, id);
    v
}

fn apply_identity(v: &mut [f64; DIM], id: &Identity) {
    let lips = 16..36;
    let n = LANDMARK_COUNT as f64;
    let cx = v.iter().step_by(2).sum::<f64>() / n;
    let nose_y = (11..16).map(|p| v[2 * p + 1]).sum::<f64>() / 5.0;
    let mouth_cx = lips.clone().map(|p| v[2 * p]).sum::<f64>() / 20.0;
    let inner: Vec<[f64; 2]> = (28..36).map(|p| [v[2 * p], v[2 * p + 1]]).collect();
    let inner_c = [
        inner.iter().map(|p| p[0]).sum::<f64>() / 8.0,
        inner.iter().map(|p| p[1]).sum::<f64>() / 8.0,
    ];
    for p in 16..28 {
        // Outer lips away from the inner contour's centre.
        let (dx, dy) = (v[2 * p] - inner_c[0], v[2 * p + 1] - inner_c[1]);
        v[2 * p] = inner_c[0] + dx * (1.0 + 0.3 * (id.lip_thickness - 1.0));
        v[2 * p + 1] = inner_c[1] + dy * id.lip_thickness;
    }
    for p in lips {
        v[2 * p] = mouth_cx + (v[2 * p] - mouth_cx) * id.mouth_width;
    }
    for p in 0..LANDMARK_COUNT {
        v[2 * p] = cx + (v[2 * p] - cx) * id.face_width;
        if !speechface::landmarks::NOSE.contains(&p) {
            v[2 * p + 1] = nose_y + (v[2 * p + 1] - nose_y) * id.jaw_length;
        }
    }
}

/// Places an aligned face in the image: identity size and position, head pose, tracker noise.
pub fn to_pixels(
    v: &[f64; DIM],
    id: &Identity,
    pose: [f64; 4],
    noise_px: f64,
    rng: &mut Rng,
) -> Shape {
    let [angle, scale, tx, ty] = pose;
    let (s, c) = angle.sin_cos();
    let k = id.size_px * scale;
    let mut out = [[0.0; 2]; LANDMARK_COUNT];
    for (p, o) in out.iter_mut().enumerate() {
        let (x, y) = (v[2 * p], v[2 * p + 1]);
        o[0] = id.centre[0] + tx + k * (c * x - s * y) + noise_px * rng.normal();
        o[1] = id.centre[1] + ty + k * (s * x + c * y) + noise_px * rng.normal();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_rest_closes_the_lips_in_a_pause_and_leaves_the_vowels() {
        let seg = |start, end, p| PhoneSegment {
            start,
            end,
            phone: Phone::parse(p).unwrap(),
        };
        // "ah", a 200 ms pause, "ae": the pause's middle and the vowels' middles.
        let phones = [
            seg(0.0, 0.2, "ah"),
            seg(0.2, 0.4, "sil"),
            seg(0.4, 0.6, "ae"),
        ];
        let open = |t, rest| articulate_with(&phones, t, rest).0;
        assert!(
            open(0.3, Rest::Relaxed) > 0.25,
            "{}",
            open(0.3, Rest::Relaxed)
        );
        assert!(
            open(0.3, Rest::Closed) < 0.04,
            "{}",
            open(0.3, Rest::Closed)
        );
        // The vowels keep (a little more of: the sharp pull leaks less) their opening, below
        // their targets (ah 0.6, ae 0.85).
        for (t, target) in [(0.1, 0.6), (0.5, 0.85)] {
            let (r, c) = (open(t, Rest::Relaxed), open(t, Rest::Closed));
            assert!(
                c >= r && c < target,
                "vowel at {t}: {r} relaxed, {c} closed"
            );
        }
        assert_eq!(
            articulate(&phones, 0.3),
            articulate_with(&phones, 0.3, Rest::Relaxed)
        );
    }

    #[test]
    fn anchor_from_the_real_track_opens_downwards_and_widens_sideways() {
        let a = Anchor::carphone();
        assert!(a.frames >= 100, "{} frames", a.frames);
        assert!(gap(&a.open) > 0.0, "opening moves the lower inner lip down");
        assert!(
            a.open[2 * speechface::landmarks::CHIN + 1] > 0.0,
            "and the chin with it"
        );
        assert!(mouth_width(&a.width) > 0.0, "width moves the corners apart");
        for p in 0..LANDMARK_COUNT {
            let m = MIRROR[p];
            assert_eq!(MIRROR[m], p);
            assert!(
                (a.open[2 * p] + a.open[2 * m]).abs() < 1e-12
                    && (a.open[2 * p + 1] - a.open[2 * m + 1]).abs() < 1e-12
            );
        }
        assert!(
            gap(&a.neutral).abs() < 1e-9,
            "the neutral face is closed: {}",
            gap(&a.neutral)
        );
    }

    #[test]
    fn bilabials_close_the_lips_between_open_vowels() {
        let a = Anchor::carphone();
        let id = Identity::average(160.0, [90.0, 100.0]);
        let seg = |s: f64, e: f64, n: &str| PhoneSegment {
            start: s,
            end: e,
            phone: Phone::parse(n).unwrap(),
        };
        let phones = [
            seg(0.0, 0.15, "aa"),
            seg(0.15, 0.23, "b"),
            seg(0.23, 0.4, "aa"),
        ];
        let expr = Expression {
            open_gain: 1.0,
            ..Default::default()
        };
        let at = |t: f64| {
            let (o, w) = articulate(&phones, t);
            gap(&face(&a, &id, o, w, &expr))
        };
        assert!(
            at(0.19) < 0.1 * at(0.07),
            "closed in /b/: {} vs {}",
            at(0.19),
            at(0.07)
        );
        assert!(at(0.19) >= 0.0, "inner lips never cross");
        assert!(at(0.32) > 0.0);
        // Rounding narrows the mouth; spreading widens it.
        let round = face(&a, &id, 0.2, -1.0, &expr);
        let spread = face(&a, &id, 0.2, 1.0, &expr);
        assert!(mouth_width(&round) < mouth_width(&spread));
        // A smile raises the corners.
        let smile = face(
            &a,
            &id,
            0.2,
            0.0,
            &Expression {
                corners: 1.0,
                open_gain: 1.0,
                ..Default::default()
            },
        );
        let plain = face(&a, &id, 0.2, 0.0, &expr);
        assert!(smile[2 * 16 + 1] < plain[2 * 16 + 1]);
    }
}
