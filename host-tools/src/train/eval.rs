//! Evaluation figures: the paper's two (MSE in PCA space, MSE in shape space) and two lip figures,
//! from windowed predictions, whatever produced them (burn, the runtime, a test).
//!
//! Per video frame the `Kv` overlapping output windows that cover it are averaged (the paper's
//! temporal mean; only windows centred inside the same piece count), then the shape model gives
//! landmarks in the 150 px frame.

use serde::{Deserialize, Serialize};
use speechface::landmarks::{INNER_LIP_BOTTOM, INNER_LIP_TOP, LIPS};

use crate::data::prepare::{Part, Prepared};
use crate::data::shape::{DIM, landmark_mse};

/// Figures of one model on one split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Frames evaluated.
    pub frames: usize,
    /// Mean squared error of the PCA parameters (px², per parameter).
    pub pca_mse: f64,
    /// Mean squared landmark error in the 150 px frame (px², per landmark), against the true
    /// landmarks (so it includes what the shape model cannot represent).
    pub shape_mse: f64,
    /// The largest lip-landmark error of each frame (px), averaged over frames.
    pub lip_max_error: f64,
    /// Lip closure on bilabials.
    pub bilabial: Bilabial,
}

/// Inner-lip gap (px, dlib 66 − 62) at frames inside `p`, `b`, `m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bilabial {
    /// Frames inside bilabials.
    pub frames: usize,
    /// Mean predicted gap.
    pub predicted_gap: f64,
    /// Mean true gap.
    pub true_gap: f64,
    /// Mean absolute difference.
    pub gap_error: f64,
    /// Mean true gap at open vowels (aa, ae, ah, ao, aw, ay), for scale.
    pub open_vowel_true_gap: f64,
}

/// Averages overlapping windows: `windows[i]` is the `[Kv, k]` prediction made at
/// `samples[i]` (centred on it, or placed as the windows' future says); returns the per-frame `[k]` estimate for each sample.
pub fn temporal_mean(
    prepared: &Prepared,
    samples: &[(usize, usize)],
    windows: &[f32],
) -> Vec<Vec<f64>> {
    let k = prepared.pipeline.shape.k();
    let kv = prepared.pipeline.windows.output;
    // Frame v averages the predictions of centres v − fo ..= v + po, its offset in centre c's
    // window being v + po − c.
    let r = prepared.pipeline.mfsc.ratio as usize;
    let (po, fo) = (
        prepared.pipeline.windows.pasts(r).output,
        prepared.pipeline.windows.futures(r).output,
    );
    let index: std::collections::HashMap<(usize, usize), usize> =
        samples.iter().enumerate().map(|(i, &s)| (s, i)).collect();
    samples
        .iter()
        .map(|&(u, v)| {
            let utt = &prepared.data.utterances[u];
            let [a, b] = utt.piece_of(v);
            let mut acc = vec![0.0; k];
            let mut n = 0.0f64;
            for c in v.saturating_sub(fo).max(a)..=(v + po).min(b - 1) {
                let Some(&i) = index.get(&(u, c)) else {
                    continue;
                };
                let off = v + po - c;
                let w = &windows[i * kv * k + off * k..i * kv * k + (off + 1) * k];
                for (a, &x) in acc.iter_mut().zip(w) {
                    *a += f64::from(x);
                }
                n += 1.0;
            }
            acc.iter_mut().for_each(|a| *a /= n.max(1.0));
            acc
        })
        .collect()
}

/// The figures of per-frame PCA estimates `frames[i]` for `samples[i]`.
pub fn figures(prepared: &Prepared, samples: &[(usize, usize)], frames: &[Vec<f64>]) -> Figures {
    let shape = &prepared.pipeline.shape;
    let k = shape.k();
    let (mut pca, mut sh, mut lip) = (0.0, 0.0, 0.0);
    let (mut bil_n, mut bil_p, mut bil_t, mut bil_e) = (0usize, 0.0, 0.0, 0.0);
    let (mut open_n, mut open_t) = (0usize, 0.0);
    let bilabials: Vec<u8> = ["p", "b", "m"]
        .iter()
        .filter_map(|n| speechface::phones::Phone::parse(n))
        .map(|p| p.index() as u8)
        .collect();
    let open: Vec<u8> = ["aa", "ae", "ah", "ao", "aw", "ay"]
        .iter()
        .filter_map(|n| speechface::phones::Phone::parse(n))
        .map(|p| p.index() as u8)
        .collect();
    for (&(u, v), b) in samples.iter().zip(frames) {
        let utt = &prepared.data.utterances[u];
        let truth_b = &utt.targets[v * k..(v + 1) * k];
        pca += b
            .iter()
            .zip(truth_b)
            .map(|(x, &y)| (x - f64::from(y)).powi(2))
            .sum::<f64>()
            / k as f64;
        let x = shape.reconstruct(b);
        let truth: Vec<f64> = utt.shapes[v * DIM..(v + 1) * DIM]
            .iter()
            .map(|&t| f64::from(t))
            .collect();
        sh += landmark_mse(&x, &truth);
        lip += LIPS
            .map(|p| {
                ((x[2 * p] - truth[2 * p]).powi(2) + (x[2 * p + 1] - truth[2 * p + 1]).powi(2))
                    .sqrt()
            })
            .fold(0.0, f64::max);
        let gap = |s: &[f64]| s[2 * INNER_LIP_BOTTOM + 1] - s[2 * INNER_LIP_TOP + 1];
        let phone = utt.phones[v];
        if bilabials.contains(&phone) {
            bil_n += 1;
            bil_p += gap(&x);
            bil_t += gap(&truth);
            bil_e += (gap(&x) - gap(&truth)).abs();
        } else if open.contains(&phone) {
            open_n += 1;
            open_t += gap(&truth);
        }
    }
    let n = samples.len().max(1) as f64;
    let bn = bil_n.max(1) as f64;
    Figures {
        frames: samples.len(),
        pca_mse: pca / n,
        shape_mse: sh / n,
        lip_max_error: lip / n,
        bilabial: Bilabial {
            frames: bil_n,
            predicted_gap: bil_p / bn,
            true_gap: bil_t / bn,
            gap_error: bil_e / bn,
            open_vowel_true_gap: open_t / open_n.max(1) as f64,
        },
    }
}

/// Evaluates a predictor on `part`: `predict(samples)` returns the `[Kv, k]` windows centred on
/// each sample, row-major.
pub fn evaluate(
    prepared: &Prepared,
    part: Part,
    predict: impl FnOnce(&[(usize, usize)]) -> Vec<f32>,
) -> Figures {
    let samples = prepared.samples(part);
    let windows = predict(&samples);
    let frames = temporal_mean(prepared, &samples, &windows);
    figures(prepared, &samples, &frames)
}

/// The true target windows of `samples` (a perfect predictor).
pub fn truth_windows(prepared: &Prepared, samples: &[(usize, usize)]) -> Vec<f32> {
    let k = prepared.pipeline.shape.k();
    let kv = prepared.pipeline.windows.output;
    let mut out = vec![0f32; samples.len() * kv * k];
    for (i, &(u, v)) in samples.iter().enumerate() {
        prepared.target_window(u, v, &mut out[i * kv * k..(i + 1) * kv * k]);
    }
    out
}
