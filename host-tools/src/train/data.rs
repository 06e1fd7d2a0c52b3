//! Mini-batches from prepared data.

use burn::prelude::*;
use speechface::phones::PHONE_COUNT;

use serde::{Deserialize, Serialize};

use super::model::{Arch, ModelConfig};
use crate::data::prepare::Prepared;
use crate::data::synth::rng::Rng;

/// Widest frequency mask, in mel bands.
pub const MASK_BANDS: usize = 8;
/// Longest time mask, in audio frames.
pub const MASK_ROWS: usize = 4;

/// Spectral augmentation of training windows, drawn afresh for every sample of every epoch
/// (validation and test windows are never changed). It works on the z-scored MFSC window, so
/// it needs no audio and costs nothing at run time:
/// - `warp`: the mel axis stretched by a factor drawn from `1 ± warp` about the lowest band —
///   vocal tracts of other lengths, as vocal-tract-length perturbation does in recognition;
/// - `freq_masks`: that many bands ranges of 0 to [`MASK_BANDS`] bands set to the training mean;
/// - `time_masks`: that many spans of 0 to [`MASK_ROWS`] audio frames set to the training mean
///   (SpecAugment's masks).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SpecAugment {
    /// Largest relative stretch of the mel axis (0: none; 0.1 is ±10 %).
    pub warp: f64,
    /// Frequency masks per window.
    pub freq_masks: usize,
    /// Time masks per window.
    pub time_masks: usize,
}

impl SpecAugment {
    /// Whether it changes anything.
    pub fn is_active(&self) -> bool {
        self.warp > 0.0 || self.freq_masks > 0 || self.time_masks > 0
    }

    /// Augments one `[rows][bands]` window in place.
    pub fn apply(&self, window: &mut [f32], rows: usize, bands: usize, rng: &mut Rng) {
        if bands == 0 || window.len() != rows * bands {
            return;
        }
        if self.warp > 0.0 {
            let alpha = rng.uniform(1.0 - self.warp, 1.0 + self.warp);
            let mut row = vec![0f32; bands];
            for r in window.chunks_exact_mut(bands) {
                row.copy_from_slice(r);
                for (b, y) in r.iter_mut().enumerate() {
                    // Band b of the warped window reads the original at b / alpha.
                    let x = (b as f64 / alpha).min((bands - 1) as f64);
                    let i = x.floor() as usize;
                    let f = (x - i as f64) as f32;
                    let j = (i + 1).min(bands - 1);
                    *y = row[i] * (1.0 - f) + row[j] * f;
                }
            }
        }
        for _ in 0..self.freq_masks {
            let width = rng.below(MASK_BANDS + 1).min(bands);
            let start = rng.below(bands - width + 1);
            for r in window.chunks_exact_mut(bands) {
                r[start..start + width].fill(0.0);
            }
        }
        for _ in 0..self.time_masks {
            let width = rng.below(MASK_ROWS + 1).min(rows);
            let start = rng.below(rows - width + 1);
            window[start * bands..(start + width) * bands].fill(0.0);
        }
    }
}

/// One mini-batch.
#[derive(Debug, Clone)]
pub struct Batch {
    /// `[batch, 41·Kp]` one-hot phone windows (text and multimodal).
    pub phones: Option<Tensor<2>>,
    /// `[batch, r·Ka, bands]` MFSC windows (speech and multimodal).
    pub audio: Option<Tensor<3>>,
    /// `[batch, k·Kv]` target windows divided by the target scale.
    pub targets: Tensor<2>,
}

/// Input widths of a prepared folder: `(41·Kp, r·Ka, bands, k·Kv)`.
pub fn dims(prepared: &Prepared) -> (usize, usize, usize, usize) {
    let w = prepared.pipeline.windows;
    (
        PHONE_COUNT * w.phones,
        w.audio,
        usize::from(prepared.pipeline.mfsc.bands),
        prepared.pipeline.shape.k() * w.output,
    )
}

/// Host-side inputs of `samples` (row-major, as the tensors hold them).
pub fn host_inputs(
    prepared: &Prepared,
    arch: Arch,
    samples: &[(usize, usize)],
) -> (Vec<f32>, Vec<f32>) {
    let (p_in, channels, bands, _) = dims(prepared);
    let mut phones = Vec::new();
    let mut audio = Vec::new();
    if arch.uses_text() {
        phones = vec![0f32; samples.len() * p_in];
        for (i, &(u, v)) in samples.iter().enumerate() {
            prepared.phone_window(u, v, &mut phones[i * p_in..(i + 1) * p_in]);
        }
    }
    if arch.uses_speech() {
        let a = channels * bands;
        audio = vec![0f32; samples.len() * a];
        for (i, &(u, v)) in samples.iter().enumerate() {
            prepared.audio_window(u, v, &mut audio[i * a..(i + 1) * a]);
        }
    }
    (phones, audio)
}

/// Builds a batch of `samples` on `device`; training batches pass their augmentation and its
/// random stream.
pub fn batch(
    prepared: &Prepared,
    config: &ModelConfig,
    samples: &[(usize, usize)],
    device: &Device,
    augment: Option<(&SpecAugment, &mut Rng)>,
) -> Batch {
    let n = samples.len();
    let (phones, mut audio) = host_inputs(prepared, config.arch, samples);
    if let Some((aug, rng)) = augment
        && aug.is_active()
        && !audio.is_empty()
    {
        let (rows, bands) = (config.audio_channels, config.bands);
        for w in audio.chunks_exact_mut(rows * bands) {
            aug.apply(w, rows, bands, rng);
        }
    }
    let out = config.output;
    let mut targets = vec![0f32; n * out];
    for (i, &(u, v)) in samples.iter().enumerate() {
        prepared.target_window(u, v, &mut targets[i * out..(i + 1) * out]);
    }
    let inv = 1.0 / config.target_scale;
    targets.iter_mut().for_each(|t| *t *= inv);
    Batch {
        phones: config
            .arch
            .uses_text()
            .then(|| Tensor::from_data(TensorData::new(phones, [n, config.phones_in]), device)),
        audio: config.arch.uses_speech().then(|| {
            Tensor::from_data(
                TensorData::new(audio, [n, config.audio_channels, config.bands]),
                device,
            )
        }),
        targets: Tensor::from_data(TensorData::new(targets, [n, out]), device),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_augment_warps_and_masks_as_documented() {
        let (rows, bands) = (6, 40);
        let ramp: Vec<f32> = (0..rows * bands).map(|i| (i % bands) as f32).collect();
        let mut rng = Rng::new(5);
        // Off: unchanged.
        let mut w = ramp.clone();
        SpecAugment::default().apply(&mut w, rows, bands, &mut rng);
        assert_eq!(w, ramp);
        // A warp of a ramp is a ramp of slope 1/alpha, alpha within 1 ± 0.1, the same per row.
        let warp = SpecAugment {
            warp: 0.1,
            ..SpecAugment::default()
        };
        let mut slopes = Vec::new();
        for _ in 0..20 {
            let mut w = ramp.clone();
            warp.apply(&mut w, rows, bands, &mut rng);
            let slope = w[10] - w[9];
            assert!(
                (1.0 / 1.1 - 1e-4..=1.0 / 0.9 + 1e-4).contains(&slope),
                "{slope}"
            );
            assert_eq!(w[0], 0.0);
            for r in w.chunks_exact(bands) {
                assert_eq!(r, &w[..bands]);
                assert!(r.iter().all(|&x| x <= 39.0));
            }
            slopes.push(slope);
        }
        assert!(slopes.iter().any(|&s| s < 0.97) && slopes.iter().any(|&s| s > 1.03));
        // Masks: whole band ranges (every row) and whole rows, at most their widths.
        let masks = SpecAugment {
            freq_masks: 1,
            time_masks: 1,
            ..SpecAugment::default()
        };
        let ones = vec![1f32; rows * bands];
        let mut seen_freq = false;
        for _ in 0..50 {
            let mut w = ones.clone();
            masks.apply(&mut w, rows, bands, &mut rng);
            let zero_rows = w
                .chunks_exact(bands)
                .filter(|r| r.iter().all(|&x| x == 0.0))
                .count();
            assert!(zero_rows <= MASK_ROWS);
            let live: Vec<&[f32]> = w
                .chunks_exact(bands)
                .filter(|r| r.iter().any(|&x| x != 0.0))
                .collect();
            let zero_bands = (0..bands)
                .filter(|&b| live.iter().all(|r| r[b] == 0.0))
                .count();
            assert!(live.is_empty() || zero_bands <= MASK_BANDS);
            seen_freq |= zero_bands > 0 && !live.is_empty();
        }
        assert!(seen_freq);
    }
}
