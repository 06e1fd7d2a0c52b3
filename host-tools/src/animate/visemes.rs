//! The 15 OVR (Oculus/Meta Lipsync, MPEG-4-derived) visemes per video frame, for avatar rigs
//! that expect them: `sil PP FF TH DD kk CH SS nn RR aa E ih oh ou`.
//!
//! Two sources, both giving weights that sum to 1 per frame:
//! - **phones** (when labels are known): each phone belongs to one viseme ([`of_phone`]); the
//!   weights blend neighbouring phones with the Cohen–Massaro dominance functions of the
//!   synthetic corpus's articulatory model ([`crate::data::synth::face`]), so bilabials dominate and
//!   `hh` takes the shape of its neighbours.
//! - **landmarks** (any model, audio-only included): what the lips show, read from the clip's
//!   own frames ([`from_landmarks`]): the openness (inner-lip gap over its 95th percentile over
//!   the clip) and the mouth width (corner to corner, its median subtracted, over its 5–95%
//!   range), matched to the lip visemes `PP FF ih E aa oh ou` (the middle of a closure longer
//!   than 300 ms, beyond 100 ms from its ends, is rest: `sil`). The visemes that differ by tongue or teeth (`TH DD kk CH SS nn RR`) have
//!   no lip shape of their own, so landmarks never give them: prefer phones when you have them.
//! - **stream**: the runtime's frame-by-frame form of the landmark reading
//!   ([`speechface::visemes`]), which needs no whole clip: what the browser page, the Python
//!   package and a device compute, and what every frame of `landmarks.json` carries.

use std::path::Path;

use speechface::phones::Phone;

use crate::Error;
use crate::data::synth::face::dominance;
use crate::io::labels::PhoneSegment;
use crate::io::landmarks::Shape;
use speechface::landmarks::{
    INNER_LIP_BOTTOM, INNER_LIP_TOP, MOUTH_CORNER_LEFT, MOUTH_CORNER_RIGHT,
};

/// Number of visemes.
pub const VISEME_COUNT: usize = speechface::visemes::COUNT;

/// The visemes, in the OVR order (the runtime's [`speechface::visemes::NAMES`]).
pub use speechface::visemes::NAMES;

/// Where viseme weights come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Source {
    /// From the phone labels.
    Phones,
    /// From the predicted landmarks, read over the whole clip (relative to its own range).
    Landmarks,
    /// From the predicted landmarks frame by frame, as the browser, Python and devices compute
    /// them ([`speechface::visemes::LipVisemes`]; relative to the calibrated blendshape ranges).
    Stream,
}

/// Weights of the 15 visemes at one frame (the runtime's [`speechface::visemes::Weights`]).
pub use speechface::visemes::Weights;

/// The viseme of a phone (`None` for `hh`, which takes its neighbours' shape).
pub fn of_phone(p: Phone) -> Option<usize> {
    let v = match p.name() {
        "sil" | "sp" => 0,
        "p" | "b" | "m" => 1,
        "f" | "v" => 2,
        "th" | "dh" => 3,
        "t" | "d" => 4,
        "k" | "g" | "ng" => 5,
        "ch" | "jh" | "sh" | "zh" => 6,
        "s" | "z" => 7,
        "n" | "l" => 8,
        "r" | "er" => 9,
        "aa" | "ae" | "ah" | "aw" | "ay" => 10,
        "eh" | "ey" => 11,
        "ih" | "iy" | "y" => 12,
        "ao" | "ow" | "oy" => 13,
        "uw" | "uh" | "w" => 14,
        _ => return None,
    };
    Some(v)
}

/// Viseme weights at each of `times` (s) from phone segments.
pub fn from_phones(segments: &[PhoneSegment], times: &[f64]) -> Vec<Weights> {
    times
        .iter()
        .map(|&t| {
            let mut w = [0f64; VISEME_COUNT];
            for seg in segments {
                if let Some(v) = of_phone(seg.phone) {
                    w[v] += dominance(seg, t);
                }
            }
            normalised(w)
        })
        .collect()
}

fn normalised(w: [f64; VISEME_COUNT]) -> Weights {
    let sum: f64 = w.iter().sum();
    let mut out = [0f32; VISEME_COUNT];
    if sum > 1e-12 && sum.is_finite() {
        for (o, x) in out.iter_mut().zip(w) {
            *o = (x / sum) as f32;
        }
    } else {
        out[0] = 1.0;
    }
    out
}

// The lip visemes' targets and the rest rule: one definition, in the runtime, whose streaming
// form (`speechface::visemes::LipVisemes`) reads them frame by frame.
pub use speechface::visemes::{BILABIAL_S, LIP_TARGETS, REST_AFTER_S, SPREAD};

/// The `q` quantile of `v` (nearest rank), 0 when empty.
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return 0.0;
    }
    s[((q * (s.len() - 1) as f64).round() as usize).min(s.len() - 1)]
}

/// Openness and width of each shape over the clip: the signed inner-lip gap over its 95th
/// percentile, clipped to `[0, 1]`, and the corner-to-corner width minus its median over its
/// 5–95% range.
pub fn articulation(shapes: &[Shape]) -> Vec<(f64, f64)> {
    articulation_of(&shapes.iter().map(measures).collect::<Vec<_>>())
}

/// A frame's raw lip measures in its own units: the signed inner-lip gap (negative when the
/// lips overlap) and the mouth width. What [`articulation`] and [`from_landmarks`] read of each
/// frame, so a stream of frames needs to keep only these two numbers.
pub fn measures(s: &Shape) -> (f64, f64) {
    let dist = |a: usize, b: usize| (s[b][0] - s[a][0]).hypot(s[b][1] - s[a][1]);
    let d = dist(INNER_LIP_TOP, INNER_LIP_BOTTOM);
    let gap = if s[INNER_LIP_BOTTOM][1] >= s[INNER_LIP_TOP][1] {
        d
    } else {
        -d
    };
    (gap, dist(MOUTH_CORNER_RIGHT, MOUTH_CORNER_LEFT))
}

/// [`articulation`] from each frame's [`measures`].
pub fn articulation_of(raw: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let gaps: Vec<f64> = raw.iter().map(|m| m.0).collect();
    let widths: Vec<f64> = raw.iter().map(|m| m.1).collect();
    let p95 = quantile(&gaps.iter().map(|g| g.max(0.0)).collect::<Vec<_>>(), 0.95);
    let open_scale = if p95 > 1e-9 { p95 } else { 1.0 };
    let median = quantile(&widths, 0.5);
    let range = quantile(&widths, 0.95) - quantile(&widths, 0.05);
    let width_scale = if range > 1e-9 { range } else { 1.0 };
    gaps.iter()
        .zip(&widths)
        .map(|(g, w)| {
            (
                (g.max(0.0) / open_scale).min(1.0),
                (w - median) / width_scale,
            )
        })
        .collect()
}

/// Viseme weights of each frame of a clip from its landmarks (any frame and scale: both measures
/// are relative to the clip): a softmax over the squared distances to the [`LIP_TARGETS`], with
/// `PP` read as `sil` in closures longer than [`REST_AFTER_S`] at `fps`, except their first and
/// last [`BILABIAL_S`].
pub fn from_landmarks(shapes: &[Shape], fps: f64) -> Vec<Weights> {
    from_measures(&shapes.iter().map(measures).collect::<Vec<_>>(), fps)
}

/// [`from_landmarks`] from each frame's [`measures`].
pub fn from_measures(raw: &[(f64, f64)], fps: f64) -> Vec<Weights> {
    let index = |name: &str| NAMES.iter().position(|n| *n == name).unwrap_or(0);
    let mut weights: Vec<Weights> = articulation_of(raw)
        .into_iter()
        .map(|(open, width)| {
            let d2: Vec<f64> = LIP_TARGETS
                .iter()
                .map(|(_, o, w)| {
                    ((open - o).powi(2) + (width - w).powi(2)) / (2.0 * SPREAD * SPREAD)
                })
                .collect();
            let best = d2.iter().copied().fold(f64::INFINITY, f64::min);
            let mut w = [0f64; VISEME_COUNT];
            for ((name, _, _), d) in LIP_TARGETS.iter().zip(&d2) {
                w[index(name)] = (best - d).exp();
            }
            normalised(w)
        })
        .collect();
    // Long closures are rest: their PP weight goes to sil, but for the bilabials at their ends.
    let (pp, sil) = (index("PP"), index("sil"));
    let longest = (REST_AFTER_S * fps).floor() as usize;
    let edge = (BILABIAL_S * fps).round() as usize;
    let mut i = 0;
    while i < weights.len() {
        let mut j = i;
        while j < weights.len() && strongest(&weights[j]) == pp {
            j += 1;
        }
        if j - i > longest {
            // The clip's own start and end are no bilabial.
            let lo = if i == 0 { 0 } else { i + edge };
            let hi = if j == weights.len() { j } else { j - edge };
            for w in &mut weights[lo..hi.max(lo)] {
                w[sil] += w[pp];
                w[pp] = 0.0;
            }
        }
        i = j.max(i + 1);
    }
    weights
}

/// The strongest viseme of a frame (the runtime's [`speechface::visemes::strongest`]).
pub use speechface::visemes::strongest;

/// Writes `frame,time,viseme,sil,PP,…,ou`: the strongest viseme's name, then every weight.
pub fn write_csv(path: &Path, times: &[f64], weights: &[Weights]) -> Result<(), Error> {
    use std::fmt::Write as _;
    let mut text = String::from("frame,time,viseme");
    for n in NAMES {
        text.push(',');
        text.push_str(n);
    }
    text.push('\n');
    for (i, (t, w)) in times.iter().zip(weights).enumerate() {
        let _ = write!(text, "{i},{t:.6},{}", NAMES[strongest(w)]);
        for x in w {
            let _ = write!(text, ",{x:.4}");
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(name: &str, start: f64, end: f64) -> PhoneSegment {
        PhoneSegment {
            phone: Phone::parse(name).unwrap(),
            start,
            end,
        }
    }

    #[test]
    fn every_phone_but_hh_has_a_viseme_and_every_viseme_a_phone() {
        let mut used = [false; VISEME_COUNT];
        for i in 0..speechface::phones::PHONE_COUNT {
            let p = Phone::from_index(i).unwrap();
            match of_phone(p) {
                Some(v) => used[v] = true,
                None => assert_eq!(p.name(), "hh"),
            }
        }
        assert!(used.iter().all(|&u| u));
    }

    #[test]
    fn phone_weights_follow_the_labels_and_bilabials_dominate() {
        let segs = [
            seg("sil", 0.0, 0.2),
            seg("hh", 0.2, 0.26),
            seg("aa", 0.26, 0.4),
            seg("m", 0.4, 0.46),
            seg("aa", 0.46, 0.6),
        ];
        let w = from_phones(&segs, &[0.1, 0.23, 0.33, 0.43]);
        for x in &w {
            assert!((x.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        }
        assert_eq!(NAMES[strongest(&w[0])], "sil");
        // hh takes its neighbours.
        assert!(matches!(NAMES[strongest(&w[1])], "sil" | "aa"));
        assert_eq!(NAMES[strongest(&w[2])], "aa");
        assert_eq!(NAMES[strongest(&w[3])], "PP");
        assert!(w[3][1] > 0.9, "{:?}", w[3]);
    }

    #[test]
    fn landmark_visemes_read_the_articulatory_faces() {
        // A synthetic sentence's faces, drawn by the articulatory model: each phone's midpoint
        // frame reads as a viseme of its lip class.
        use crate::data::synth::face::{Anchor, Expression, Identity, articulate, face};
        let anchor = Anchor::carphone();
        let id = Identity::average(200.0, [180.0, 180.0]);
        let expr = Expression {
            open_gain: 1.0,
            ..Expression::default()
        };
        let phones = [
            "sil", "b", "ih", "n", "b", "l", "uw", "ae", "t", "eh", "f", "t", "uw", "n", "aw", "m",
            "aa", "p", "ow", "v", "ae", "sil",
        ];
        let segs: Vec<PhoneSegment> = phones
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let (start, len) = match i {
                    0 => (0.0, 0.3),
                    _ if i == phones.len() - 1 => (0.2 + 0.1 * i as f64, 0.8),
                    _ => (0.2 + 0.1 * i as f64, 0.1),
                };
                seg(p, start, start + len)
            })
            .collect();
        let fps = 100.0;
        let end = segs.last().unwrap().end;
        let frames = (end * fps) as usize;
        let shapes: Vec<Shape> = (0..frames)
            .map(|f| {
                let (o, w) = articulate(&segs, (f as f64 + 0.5) / fps);
                let v = face(&anchor, &id, o, w, &expr);
                std::array::from_fn(|i| [v[2 * i] * 300.0, v[2 * i + 1] * 300.0])
            })
            .collect();
        let weights = from_landmarks(&shapes, fps);
        for x in &weights {
            assert!((x.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        }
        use crate::animate::speech_eval::Class;
        let (mut hits, mut counted) = (0, 0);
        for s in &segs {
            let Some(want) = Class::of_phone(s.phone) else {
                continue;
            };
            let f = ((0.5 * (s.start + s.end)) * fps) as usize;
            let got = NAMES[strongest(&weights[f])];
            counted += 1;
            hits += usize::from(Class::of_viseme(got) == Some(want));
        }
        assert!(hits * 10 >= counted * 8, "{hits} of {counted}");
        // The long silences at both ends are rest, not a bilabial; the b that ends the first is.
        assert_eq!(NAMES[strongest(&weights[5])], "sil");
        assert_eq!(NAMES[strongest(&weights[frames - 5])], "sil");
        assert_eq!(NAMES[strongest(&weights[35])], "PP");
        // Any frame and scale: doubling and moving the shapes changes nothing.
        let moved: Vec<Shape> = shapes
            .iter()
            .map(|s| s.map(|[x, y]| [2.0 * x + 40.0, 2.0 * y - 7.0]))
            .collect();
        assert_eq!(from_landmarks(&moved, fps), weights);
    }
}
