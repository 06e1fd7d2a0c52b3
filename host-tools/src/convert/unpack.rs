//! Back from a model file to a [`FloatNet`]: the runtime's layouts undone and int8 weights
//! dequantised (`w = q · s_acc[o] / s_in`, `b = bias · s_acc[o]`, the scales the converter
//! stored). Used by `speechface animate --f32` on an int8 model: the runtime's float path on the
//! same weights, so what differs from the int8 path is activation quantisation alone.

use speechface::model::{Conv, Dense, Model, Params, le_f32s};

use super::{
    ConvertError, FConv, FDense, FloatNet, Meta, PipelineParts, Quant, convert, transposed_columns,
};

/// Scale of the activations between layers (`tanh` outputs, int8 models).
const ACT: f64 = 1.0 / 127.0;

fn i32s(bytes: &[u8]) -> impl Iterator<Item = i32> + '_ {
    bytes
        .chunks_exact(4)
        .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

/// Weights and bias of one layer in float, in the runtime's layout; `s_in`: the scale of its
/// int8 input.
fn unpack(params: &Params<'_>, fan_in: usize, s_in: f64) -> (Vec<f32>, Vec<f32>) {
    match params {
        Params::F32 { weights, bias } => (le_f32s(weights).collect(), le_f32s(bias).collect()),
        Params::Int8 {
            weights,
            bias,
            scale,
            ..
        } => {
            let scale: Vec<f64> = le_f32s(scale).map(f64::from).collect();
            let w = weights
                .iter()
                .enumerate()
                .map(|(i, &q)| {
                    let s = scale.get(i / fan_in.max(1)).copied().unwrap_or(0.0);
                    (f64::from(q as i8) * s / s_in) as f32
                })
                .collect();
            let b = i32s(bias)
                .zip(&scale)
                .map(|(q, &s)| (f64::from(q) * s) as f32)
                .collect();
            (w, b)
        }
    }
}

fn dense(l: &Dense<'_>, s_in: f64) -> FDense {
    let (inputs, outputs) = (l.inputs as usize, l.outputs as usize);
    let (w, b) = unpack(&l.params, inputs, s_in);
    FDense {
        inputs,
        outputs,
        w,
        b,
    }
}

fn conv(c: &Conv<'_>, s_in: f64) -> FConv {
    let (channels, kernel, filters) = (
        c.channels as usize,
        usize::from(c.kernel),
        c.filters as usize,
    );
    let (runtime_w, b) = unpack(&c.params, channels * kernel, s_in);
    // The runtime's [F][K][C] → the frameworks' [F][C][K].
    let mut w = vec![0f32; runtime_w.len()];
    for f in 0..filters {
        for ch in 0..channels {
            for j in 0..kernel {
                if let Some(&v) = runtime_w.get((f * kernel + j) * channels + ch) {
                    w[(f * channels + ch) * kernel + j] = v;
                }
            }
        }
    }
    FConv {
        channels,
        length: c.length as usize,
        filters,
        kernel,
        pool: usize::from(c.pool),
        stride: usize::from(c.stride),
        w,
        b,
    }
}

impl FloatNet {
    /// The network of a model file, in float and in the frameworks' layouts (dense `[out][in]`,
    /// conv `[F][C][K]`, flatten `[filter][position]`); int8 weights are dequantised.
    pub fn from_model(model: &Model<'_>) -> FloatNet {
        let n = model.network();
        let audio_scale = 1.0 / f64::from(n.audio_inv_scale);
        let text = n
            .text
            .iter()
            .enumerate()
            .map(|(i, l)| dense(l, if i == 0 { 1.0 } else { ACT }))
            .collect();
        let conv: Vec<FConv> = n
            .conv
            .iter()
            .enumerate()
            .map(|(i, c)| conv(c, if i == 0 { audio_scale } else { ACT }))
            .collect();
        let speech = n
            .speech
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let mut d = dense(l, ACT);
                if let (0, Some(c)) = (i, conv.last()) {
                    // The runtime's `[position][filter]` back to `[filter][position]`.
                    d = transposed_columns(&d, c.pooled_len(), c.filters);
                }
                d
            })
            .collect();
        FloatNet {
            arch: n.arch,
            preset: model.blob().preset.to_owned(),
            text,
            conv,
            speech,
            output: dense(&n.output, ACT),
        }
    }
}

/// The same model stored in `f32` (int8 weights dequantised; an `f32` model comes back as it
/// was): name, provenance, pipeline and shape model kept.
pub fn to_f32(model: &Model<'_>) -> Result<Vec<u8>, ConvertError> {
    let net = FloatNet::from_model(model);
    let blob = model.blob();
    let meta = Meta {
        name: blob.name.to_owned(),
        provenance: format!(
            "{}; weights as stored in the {} model, in f32",
            blob.provenance,
            match model.precision() {
                speechface::model::Precision::Int8 => "int8",
                speechface::model::Precision::F32 => "f32",
            }
        ),
    };
    Ok(convert(
        &net,
        &PipelineParts::from_blob(blob),
        Quant::F32,
        None,
        &meta,
    )?
    .bytes)
}

#[cfg(test)]
mod tests {
    use speechface::mfsc::MfscConfig;
    use speechface::model::{Arch, MfscParams, Windows};

    use super::*;
    use crate::convert::Calibration;

    /// Calibration windows: phone indices and audio.
    type Windows8 = Vec<(Vec<u8>, Vec<f32>)>;

    /// A small multimodal network with pseudo-random weights (framework layouts).
    fn random_net() -> (FloatNet, PipelineParts, Windows8) {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut r = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) as f32 * 0.3
        };
        let w = Windows::centred(12, 3, 3, 4);
        let mut dense = |inputs: usize, outputs: usize| FDense {
            inputs,
            outputs,
            w: (0..inputs * outputs).map(|_| r()).collect(),
            b: (0..outputs).map(|_| r()).collect(),
        };
        let text = vec![dense(41 * 3, 12), dense(12, 10)];
        let c1_w = (0..6 * 12 * 7).map(|_| 0.5 * r()).collect();
        let c1 = FConv {
            channels: 12,
            length: 40,
            filters: 6,
            kernel: 7,
            pool: 4,
            stride: 2,
            w: c1_w,
            b: vec![0.1; 6],
        };
        let c2 = FConv {
            channels: 6,
            length: c1.pooled_len(),
            filters: 5,
            kernel: 5,
            pool: 2,
            stride: 2,
            w: (0..5 * 6 * 5)
                .map(|i| ((i * 31 % 13) as f32 - 6.0) / 20.0)
                .collect(),
            b: vec![-0.1; 5],
        };
        let flat = c2.pooled_len() * 5;
        let dense2 = |inputs: usize, outputs: usize| FDense {
            inputs,
            outputs,
            w: (0..inputs * outputs)
                .map(|i| ((i * 7919 % 23) as f32 - 11.0) / 40.0)
                .collect(),
            b: vec![0.05; outputs],
        };
        let speech = vec![dense2(flat, 9)];
        let output = dense2(10 + 9, 4 * 3);
        let net = FloatNet {
            arch: Arch::Multimodal,
            preset: "test".into(),
            text,
            conv: vec![c1, c2],
            speech,
            output,
        };
        let parts = PipelineParts::placeholder(MfscParams::from(MfscConfig::grid(16_000)), w, 4);
        let windows = (0..20u8)
            .map(|i| {
                (
                    vec![i % 41, (i * 3) % 41, (i * 7) % 41],
                    (0..12 * 40)
                        .map(|j| ((j * 37 + usize::from(i) * 11) % 29) as f32 / 7.0 - 2.0)
                        .collect(),
                )
            })
            .collect();
        (net, parts, windows)
    }

    fn meta() -> Meta {
        Meta {
            name: "t".into(),
            provenance: "test".into(),
        }
    }

    #[test]
    fn an_f32_model_unpacks_to_the_network_it_was_made_from() {
        let (net, parts, _) = random_net();
        let f32 = convert(&net, &parts, Quant::F32, None, &meta()).unwrap();
        let m = Model::from_bytes(&f32.bytes).unwrap();
        assert_eq!(FloatNet::from_model(&m), net);
        let again = to_f32(&m).unwrap();
        assert_eq!(
            FloatNet::from_model(&Model::from_bytes(&again).unwrap()),
            net
        );
    }

    #[test]
    fn int8_weights_dequantise_to_within_half_a_step() {
        let (net, parts, windows) = random_net();
        let cal = Calibration::Windows(&windows);
        let q = convert(&net, &parts, Quant::Int8, Some(&cal), &meta()).unwrap();
        let m = Model::from_bytes(&q.bytes).unwrap();
        let back = FloatNet::from_model(&m);
        let pairs = |a: &FloatNet, b: &FloatNet| -> Vec<(Vec<f32>, Vec<f32>, usize)> {
            let mut v: Vec<_> = a
                .text
                .iter()
                .zip(&b.text)
                .chain(a.speech.iter().zip(&b.speech))
                .chain(std::iter::once((&a.output, &b.output)))
                .map(|(x, y)| (x.w.clone(), y.w.clone(), x.inputs))
                .collect();
            v.extend(
                a.conv
                    .iter()
                    .zip(&b.conv)
                    .map(|(x, y)| (x.w.clone(), y.w.clone(), x.channels * x.kernel)),
            );
            v
        };
        for (orig, deq, fan_in) in pairs(&net, &back) {
            assert_eq!(orig.len(), deq.len());
            for (row_o, row_d) in orig.chunks(fan_in).zip(deq.chunks(fan_in)) {
                let step = row_o.iter().fold(0f32, |m, v| m.max(v.abs())) / 127.0;
                for (a, b) in row_o.iter().zip(row_d) {
                    assert!((a - b).abs() <= 0.5 * step * 1.0001 + 1e-7, "{a} vs {b}");
                }
            }
        }
        // The float path of the dequantised model is close to the int8 path.
        let f = to_f32(&m).unwrap();
        let mf = Model::from_bytes(&f).unwrap();
        assert_eq!(mf.precision(), speechface::model::Precision::F32);
        for (phones, audio) in &windows {
            let a = back.forward(phones, audio);
            let b = net.forward(phones, audio);
            let worst = a
                .iter()
                .zip(&b)
                .fold(0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(worst < 0.1, "dequantised vs original forward: {worst}");
        }
    }
}
