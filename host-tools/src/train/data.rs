//! Mini-batches from prepared data.

use burn::prelude::*;
use speechface::phones::PHONE_COUNT;

use super::model::{Arch, ModelConfig};
use crate::prepare::Prepared;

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

/// Builds a batch of `samples` on `device`.
pub fn batch(
    prepared: &Prepared,
    config: &ModelConfig,
    samples: &[(usize, usize)],
    device: &Device,
) -> Batch {
    let n = samples.len();
    let (phones, audio) = host_inputs(prepared, config.arch, samples);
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
