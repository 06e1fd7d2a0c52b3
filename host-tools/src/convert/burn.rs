//! Importing a `speechface train` run (burn checkpoint).

use std::path::Path;

use burn::module::Param;
use burn::nn::Linear;
use burn::nn::conv::Conv1d;
use burn::prelude::*;

use super::{ConvertError, FConv, FDense, FloatNet};
use crate::train::inference::Run;
use crate::train::model::Arch as TrainArch;
use crate::train::training::DeviceChoice;

fn values<const D: usize>(t: &Param<Tensor<D>>) -> Vec<f32> {
    t.val()
        .into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .unwrap_or_default()
}

/// burn `Linear` (weight `[in, out]`) → `[out][in]`, everything times `scale`.
fn dense(l: &Linear, scale: f32) -> FDense {
    let [inputs, outputs] = l.weight.val().dims();
    let w = values(&l.weight);
    let mut t = vec![0f32; inputs * outputs];
    for i in 0..inputs {
        for o in 0..outputs {
            t[o * inputs + i] = w[i * outputs + o] * scale;
        }
    }
    let b = l
        .bias
        .as_ref()
        .map(|b| values(b).into_iter().map(|x| x * scale).collect())
        .unwrap_or_else(|| vec![0.0; outputs]);
    FDense {
        inputs,
        outputs,
        w: t,
        b,
    }
}

/// burn `Conv1d` (weight `[out, in, kernel]`, already the runtime's layout).
fn conv(c: &Conv1d, length: usize, pool: usize, stride: usize) -> FConv {
    let [filters, channels, kernel] = c.weight.val().dims();
    FConv {
        channels,
        length,
        filters,
        kernel,
        pool,
        stride,
        w: values(&c.weight),
        b: c.bias
            .as_ref()
            .map(values)
            .unwrap_or_else(|| vec![0.0; filters]),
    }
}

/// The best epoch of the run in `dir` (`run.json`, `best.bpk`), with its target scale folded into
/// the output layer.
pub fn import(dir: &Path) -> Result<(FloatNet, Run), ConvertError> {
    let run = Run::load(dir, DeviceChoice::Flex).map_err(|e| ConvertError::File {
        path: dir.to_owned(),
        message: e.to_string(),
    })?;
    let config = run.config().clone();
    let net = &run.net;
    let arch = match config.arch {
        TrainArch::Text => speechface::model::Arch::Text,
        TrainArch::Speech => speechface::model::Arch::Speech,
        TrainArch::Multimodal => speechface::model::Arch::Multimodal,
    };
    let text = net
        .text
        .as_ref()
        .map(|t| t.layers.iter().map(|l| dense(l, 1.0)).collect())
        .unwrap_or_default();
    let (conv_layers, speech) = match &net.speech {
        Some(s) => {
            let [c1, c2] = config.sizes.conv;
            let lengths = config.conv_lengths().map_err(ConvertError::Mismatch)?;
            (
                vec![
                    conv(&s.conv1, config.bands, c1.pool, c1.stride),
                    conv(&s.conv2, lengths[1], c2.pool, c2.stride),
                ],
                s.layers.iter().map(|l| dense(l, 1.0)).collect(),
            )
        }
        None => (Vec::new(), Vec::new()),
    };
    let float = FloatNet {
        arch,
        preset: config.sizes.name.clone(),
        text,
        conv: conv_layers,
        speech,
        output: dense(&net.output, config.target_scale),
    };
    Ok((float, run))
}
