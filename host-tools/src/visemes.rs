//! The 15 OVR (Oculus/Meta Lipsync, MPEG-4-derived) visemes per video frame, for avatar rigs
//! that expect them: `sil PP FF TH DD kk CH SS nn RR aa E ih oh ou`.
//!
//! Two sources, both giving weights that sum to 1 per frame:
//! - **phones** (when labels are known): each phone belongs to one viseme ([`of_phone`]); the
//!   weights blend neighbouring phones with the Cohen–Massaro dominance functions of the
//!   synthetic corpus's articulatory model ([`crate::synth::face`]), so bilabials dominate and
//!   `hh` takes the shape of its neighbours.
//! - **landmarks** (any model, audio-only included): each frame is aligned onto the articulatory
//!   model's neutral face (anchored on a real video) and projected onto its opening and width
//!   directions; the weights are a softmax over the squared distances to each viseme's target
//!   (opening, width). Landmarks see only the lips, so visemes that differ by tongue or teeth
//!   (`DD nn kk TH SS`) are told apart from their lip-shape neighbours only by their targets:
//!   prefer phones when you have them.

use std::path::Path;

use speechface::phones::Phone;

use crate::Error;
use crate::labels::PhoneSegment;
use crate::landmarks::Shape;
use crate::shape::align_onto;
use crate::synth::face::{Anchor, dominance, viseme};

/// Number of visemes.
pub const VISEME_COUNT: usize = 15;

/// The visemes, in the OVR order.
pub const NAMES: [&str; VISEME_COUNT] = [
    "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou",
];

/// Where viseme weights come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Source {
    /// From the phone labels.
    Phones,
    /// From the predicted landmarks.
    Landmarks,
}

/// Weights of the 15 visemes at one frame.
pub type Weights = [f32; VISEME_COUNT];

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

/// Each viseme's (opening, width) target: the mean of its phones' targets.
fn targets() -> [(f64, f64); VISEME_COUNT] {
    let mut sum = [(0.0, 0.0, 0.0); VISEME_COUNT];
    for i in 0..speechface::phones::PHONE_COUNT {
        let Some(p) = Phone::from_index(i) else {
            continue;
        };
        if let Some(v) = of_phone(p) {
            let t = viseme(p);
            sum[v].0 += t.open;
            sum[v].1 += t.width;
            sum[v].2 += 1.0;
        }
    }
    sum.map(|(o, w, n): (f64, f64, f64)| (o / n.max(1.0), w / n.max(1.0)))
}

/// How far apart (in opening/width units) two targets must be to be told apart.
const SPREAD: f64 = 0.12;

/// The articulatory model's time-averaged `(opening, width)` over a real sentence (CMU ARCTIC
/// a0009 with its phone labels, silences included): what a model's mean shape stands for.
fn speech_average() -> (f64, f64) {
    const LABELS: &str = include_str!("../../tests/data/arctic_a0009_phone.lab");
    let segs = crate::labels::parse_htk_lab(LABELS, Path::new("arctic_a0009_phone.lab"))
        .unwrap_or_default();
    let end = segs.last().map_or(0.0, |s| s.end);
    let n = (end * 100.0) as usize;
    if n == 0 {
        return (0.3, 0.0);
    }
    let (mut o, mut w) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = crate::synth::face::articulate(&segs, (i as f64 + 0.5) / 100.0);
        o += a;
        w += b;
    }
    (o / n as f64, w / n as f64)
}

/// Raw articulation: aligned onto the anchor's neutral face, projected (least squares) onto its
/// opening and width directions.
fn project(anchor: &Anchor, s: &Shape) -> Option<(f64, f64)> {
    let (o, w) = (&anchor.open, &anchor.width);
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let (oo, ow, ww) = (dot(o, o), dot(o, w), dot(w, w));
    let det = oo * ww - ow * ow;
    let v = align_onto(s, &anchor.neutral)?;
    let d: Vec<f64> = v.iter().zip(&anchor.neutral).map(|(a, b)| a - b).collect();
    let (bo, bw) = (dot(&d, o), dot(&d, w));
    (det.abs() > 1e-30).then(|| ((ww * bo - ow * bw) / det, (oo * bw - ow * bo) / det))
}

/// Articulation `(opening, width)` of each shape, in the articulatory model's units: each frame
/// aligned onto the anchor's neutral face and projected onto its opening and width directions,
/// relative to the model's `mean` shape, which is taken to stand for the average articulation
/// of running speech (the articulatory model averaged over a real sentence): so a model trained
/// on other faces reads the same.
pub fn articulation(shapes: &[Shape], mean: &Shape) -> Vec<(f64, f64)> {
    let anchor = Anchor::carphone();
    let base = project(&anchor, mean).unwrap_or((0.0, 0.0));
    let avg = speech_average();
    shapes
        .iter()
        .map(|s| project(&anchor, s).map_or(avg, |(o, w)| (o - base.0 + avg.0, w - base.1 + avg.1)))
        .collect()
}

/// Viseme weights of each shape, from its articulation (`mean`: the model's mean shape).
pub fn from_landmarks(shapes: &[Shape], mean: &Shape) -> Vec<Weights> {
    let targets = targets();
    articulation(shapes, mean)
        .into_iter()
        .map(|(open, width)| {
            let d2: Vec<f64> = targets
                .iter()
                .map(|(o, w)| ((open - o).powi(2) + (width - w).powi(2)) / (2.0 * SPREAD * SPREAD))
                .collect();
            let best = d2.iter().copied().fold(f64::INFINITY, f64::min);
            let mut w = [0f64; VISEME_COUNT];
            for (x, d) in w.iter_mut().zip(&d2) {
                *x = (best - d).exp();
            }
            normalised(w)
        })
        .collect()
}

/// The strongest viseme of a frame.
pub fn strongest(w: &Weights) -> usize {
    let mut best = 0;
    for (i, &x) in w.iter().enumerate() {
        if x > w[best] {
            best = i;
        }
    }
    best
}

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
    use crate::synth::face::{Expression, Identity, face};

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
    fn landmark_visemes_recover_the_articulatory_targets() {
        // Faces drawn by the articulatory model at a viseme's target come back as that viseme
        // (or one with nearly the same lip shape).
        let anchor = Anchor::carphone();
        let id = Identity::average(200.0, [180.0, 180.0]);
        let expr = Expression {
            open_gain: 1.0,
            ..Expression::default()
        };
        let t = targets();
        let shape = |open, width| -> Shape {
            let v = face(&anchor, &id, open, width, &expr);
            std::array::from_fn(|i| [v[2 * i] * 300.0, v[2 * i + 1] * 300.0])
        };
        // A model trained on these faces has, as its mean, about the average articulation.
        let avg = speech_average();
        assert!(avg.0 > 0.1 && avg.0 < 0.6 && avg.1.abs() < 0.4, "{avg:?}");
        let mean = shape(avg.0, avg.1);
        for (name, (open, width)) in [("aa", t[10]), ("PP", t[1]), ("ou", t[14]), ("ih", t[12])] {
            let s = shape(open, width);
            let (o, w) = articulation(&[s], &mean)[0];
            assert!(
                (o - open).abs() < 0.05 && (w - width).abs() < 0.1,
                "{name}: ({o:.3}, {w:.3}) vs ({open:.3}, {width:.3})"
            );
            let weights = from_landmarks(&[s], &mean)[0];
            let got = NAMES[strongest(&weights)];
            let near = t[strongest(&weights)];
            assert!(
                got == name || ((near.0 - open).powi(2) + (near.1 - width).powi(2)).sqrt() < 0.1,
                "{name} read as {got}"
            );
        }
    }
}
