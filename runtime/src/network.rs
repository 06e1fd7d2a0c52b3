//! The network's forward pass, int8 and `f32`, on one window (batch 1).
//!
//! Text branch: one-hot phone window `[Kp, 41]` → dense layers with `tanh`. Speech branch: the
//! z-scored MFSC window `[r·Ka, bands]` (audio frames as channels, bands as the length; turned
//! position-major, `[bands, r·Ka]`, for the kernels) → convolution, `tanh`, max-pool, twice →
//! flatten `[position, filter]` → dense layers with `tanh`.
//! The last hidden layers are concatenated (text first) and a linear layer gives the `[Kv, k]`
//! window of PCA parameters, in pixels.
//!
//! Both paths take a caller-provided scratch buffer of [`scratch_words`] words and allocate
//! nothing.

use crate::Error;
use crate::kernels::{f32_at, fast, i32_at, reference};
use crate::model::{Dense, Model, Params, Precision, requantizer, stored_requantizer};
use crate::phones::PHONE_COUNT;

/// Words (`u32`) of scratch [`forward_i8`] or [`forward_f32`] needs for `model`.
pub fn scratch_words(model: &Model<'_>) -> usize {
    let d = model.dims();
    let fused = d.text_width + d.speech_width;
    match model.precision() {
        Precision::Int8 => d.widest + 2 * d.widest.div_ceil(4) + fused.div_ceil(4),
        Precision::F32 => 3 * d.widest + fused,
    }
}

/// Multiply-accumulates of one forward pass: every dense and convolution weight times the
/// positions it is applied at. The text branch's first layer reads a one-hot window, so it adds
/// one weight column per window frame instead and counts as none.
pub fn macs(model: &Model<'_>) -> u64 {
    let n = model.network();
    let dense = |l: &crate::model::Dense<'_>| u64::from(l.inputs) * u64::from(l.outputs);
    let text: u64 = n.text.iter().skip(1).map(dense).sum();
    let speech: u64 = n.speech.iter().map(dense).sum();
    let conv: u64 = n
        .conv
        .iter()
        .map(|c| {
            let positions = (u64::from(c.length) + 1).saturating_sub(u64::from(c.kernel));
            positions * u64::from(c.filters) * u64::from(c.kernel) * u64::from(c.channels)
        })
        .sum();
    text + conv + speech + dense(&n.output)
}

fn too_small(needed: usize, actual: usize) -> Error {
    Error::BufferTooSmall {
        needed: needed as u32,
        actual: actual as u32,
    }
}

fn check_inputs(
    model: &Model<'_>,
    phones: &[u8],
    audio_len: usize,
    out: &[f32],
    scratch: &[u32],
) -> Result<(), Error> {
    let d = model.dims();
    let arch = model.arch();
    if arch.uses_phones() && phones.len() != d.phone_frames {
        return Err(Error::InputMismatch {
            what: "phone window length",
            expected: d.phone_frames as u32,
            actual: phones.len() as u32,
        });
    }
    if let Some(&p) = phones.iter().find(|&&p| usize::from(p) >= PHONE_COUNT) {
        return Err(Error::UnknownPhone { index: p });
    }
    if arch.uses_audio() && audio_len != d.audio_rows * d.bands {
        return Err(Error::InputMismatch {
            what: "audio window length (rows × bands)",
            expected: (d.audio_rows * d.bands) as u32,
            actual: audio_len as u32,
        });
    }
    let outputs = d.output_frames * d.components;
    if out.len() != outputs {
        return Err(Error::InputMismatch {
            what: "output length (Kv × k)",
            expected: outputs as u32,
            actual: out.len() as u32,
        });
    }
    let need = scratch_words(model);
    if scratch.len() < need {
        return Err(too_small(need, scratch.len()));
    }
    Ok(())
}

/// The one-hot positions of a phone window: frame `i`'s phone `p` is input `41·i + p`.
fn hot_positions(phones: &[u8], hot: &mut [u16; 64]) -> usize {
    let n = phones.len().min(hot.len());
    for (i, (h, &p)) in hot.iter_mut().zip(phones).enumerate() {
        *h = (i * PHONE_COUNT + usize::from(p)) as u16;
    }
    n
}

// ---------------------------------------------------------------------------------------------
// int8

struct I8Layer<'a> {
    weights: &'a [u8],
    bias: &'a [u8],
    scale: &'a [u8],
    requant: &'a [u8],
    table: &'a [u8],
}

fn i8_params<'a>(p: &Params<'a>) -> I8Layer<'a> {
    match *p {
        Params::Int8 {
            weights,
            bias,
            scale,
            requant,
            table,
        } => I8Layer {
            weights,
            bias,
            scale,
            requant,
            table,
        },
        Params::F32 { .. } => I8Layer {
            weights: &[],
            bias: &[],
            scale: &[],
            requant: &[],
            table: &[],
        },
    }
}

/// Adds the bias, requantises, looks up `tanh`: `acc[i]` → `out[i]`, channel `i mod channels`.
fn activate_i8(l: &I8Layer<'_>, acc: &[i32], channels: usize, out: &mut [i8]) {
    let channels = channels.max(1);
    let n = acc.len().min(out.len());
    let (acc, out) = (&acc[..n], &mut out[..n]);
    // The loader checks that the table has 256 entries; any other length gives zeros.
    let Ok(table) = <&[u8; 256]>::try_from(l.table) else {
        out.fill(0);
        return;
    };
    if channels >= n {
        // A dense layer: one output per channel, its parameters read in order.
        let params = l.requant.chunks_exact(5).zip(l.bias.chunks_exact(4));
        for ((y, &a), (req, bias)) in out.iter_mut().zip(acc).zip(params) {
            let (&[m0, m1, m2, m3, shift], &[b0, b1, b2, b3]) = (req, bias) else {
                continue;
            };
            let r = stored_requantizer([m0, m1, m2, m3, shift]);
            let pre = r.apply_once(a.wrapping_add(i32::from_le_bytes([b0, b1, b2, b3])));
            // `pre + 128` is in 1..=255: a `u8` index, no bounds check.
            *y = table[usize::from((pre as u8).wrapping_add(128))] as i8;
        }
        return;
    }
    // Outputs `[position][channel]`: channel by channel, each channel's bias and requantiser
    // read from flash once.
    for o in 0..channels {
        let (bias, r) = (i32_at(l.bias, o), requantizer(l.requant, o).prepared());
        let mut i = o;
        while let (Some(&a), Some(y)) = (acc.get(i), out.get_mut(i)) {
            let pre = r.apply(a.wrapping_add(bias));
            *y = table[usize::from((pre as u8).wrapping_add(128))] as i8;
            i += channels;
        }
    }
}

/// Dense int8 layer with `tanh`: `x` → `out` (`layer.outputs` values), `acc` as scratch.
fn dense_i8(layer: &Dense<'_>, x: &[i8], acc: &mut [i32], out: &mut [i8]) {
    let l = i8_params(&layer.params);
    let n = layer.outputs as usize;
    let n = n.min(acc.len()).min(out.len());
    let (acc, out) = (&mut acc[..n], &mut out[..n]);
    fast::dense_i8(x, l.weights, acc);
    activate_i8(&l, acc, n, out);
}

/// The int8 forward pass. `phones`: the phone index of each frame of the window (`Kp` values,
/// ignored by speech models); `audio`: the quantised MFSC window `[r·Ka, bands]` (see
/// [`quantize_audio`]; ignored by text models); `out`: the `[Kv, k]` PCA window.
pub fn forward_i8(
    model: &Model<'_>,
    phones: &[u8],
    audio: &[i8],
    scratch: &mut [u32],
    out: &mut [f32],
) -> Result<(), Error> {
    check_inputs(model, phones, audio.len(), out, scratch)?;
    if model.precision() != Precision::Int8 {
        return Err(Error::WrongPrecision);
    }
    let d = *model.dims();
    let net = model.network();
    let w = d.widest;
    let (acc, rest) = scratch.split_at_mut(w);
    let acc: &mut [i32] = bytemuck::cast_slice_mut(acc);
    let (a, rest) = rest.split_at_mut(w.div_ceil(4));
    let (b, fused) = rest.split_at_mut(w.div_ceil(4));
    let a: &mut [i8] = bytemuck::cast_slice_mut(a);
    let b: &mut [i8] = bytemuck::cast_slice_mut(b);
    let fused: &mut [i8] = bytemuck::cast_slice_mut(fused);
    let fused = &mut fused[..d.text_width + d.speech_width];

    if model.arch().uses_phones() {
        let mut hot = [0u16; 64];
        let n = hot_positions(phones, &mut hot);
        let mut layers = net.text.iter();
        if let Some(first) = layers.next() {
            let l = i8_params(&first.params);
            let outs = first.outputs as usize;
            fast::one_hot_i8(
                &hot[..n],
                l.weights,
                first.inputs as usize,
                &mut acc[..outs],
            );
            activate_i8(&l, &acc[..outs], outs, &mut a[..outs]);
            let mut width = outs;
            for layer in layers {
                dense_i8(layer, &a[..width], acc, b);
                width = layer.outputs as usize;
                a[..width].copy_from_slice(&b[..width]);
            }
            fused[..width].copy_from_slice(&a[..width]);
        }
    }
    if model.arch().uses_audio() {
        let mut channels = d.audio_rows;
        let mut len = d.bands;
        fast::transpose_i8(audio, channels, len, &mut a[..channels * len]);
        for (i, conv) in net.conv.iter().enumerate() {
            let l = i8_params(&conv.params);
            let conv_len = d.conv_lengths[2 * i];
            let filters = conv.filters as usize;
            let n = filters * conv_len;
            fast::conv_i8(
                &a[..channels * len],
                channels,
                len,
                l.weights,
                usize::from(conv.kernel),
                &mut acc[..n],
            );
            activate_i8(&l, &acc[..n], filters, &mut b[..n]);
            fast::max_pool_i8(
                &b[..n],
                conv_len,
                filters,
                usize::from(conv.pool),
                usize::from(conv.stride),
                a,
            );
            channels = filters;
            len = d.conv_lengths[2 * i + 1];
        }
        let mut width = channels * len;
        for layer in &net.speech {
            dense_i8(layer, &a[..width], acc, b);
            width = layer.outputs as usize;
            a[..width].copy_from_slice(&b[..width]);
        }
        fused[d.text_width..].copy_from_slice(&a[..width]);
    }
    let l = i8_params(&net.output.params);
    let acc = &mut acc[..out.len()];
    fast::dense_i8(fused, l.weights, acc);
    for (o, (y, &a)) in out.iter_mut().zip(acc.iter()).enumerate() {
        *y = a.wrapping_add(i32_at(l.bias, o)) as f32 * f32_at(l.scale, o);
    }
    Ok(())
}

/// Quantises a z-scored MFSC window for [`forward_i8`] (see [`crate::quant::quantize`]).
pub fn quantize_audio(model: &Model<'_>, audio: &[f32], out: &mut [i8]) {
    let inv = model.network().audio_inv_scale;
    for (q, &x) in out.iter_mut().zip(audio) {
        *q = crate::quant::quantize(x, inv);
    }
}

// ---------------------------------------------------------------------------------------------
// f32

fn f32_params<'a>(p: &Params<'a>) -> (&'a [u8], &'a [u8]) {
    match *p {
        Params::F32 { weights, bias } => (weights, bias),
        Params::Int8 { .. } => (&[], &[]),
    }
}

/// Adds the bias and applies `tanh` (`libm::tanhf`), channel `i mod channels`.
fn activate_f32(bias: &[u8], acc: &mut [f32], channels: usize) {
    for (i, y) in acc.iter_mut().enumerate() {
        *y = libm::tanhf(*y + f32_at(bias, i % channels.max(1)));
    }
}

fn dense_f32(layer: &Dense<'_>, x: &[f32], out: &mut [f32]) {
    let (weights, bias) = f32_params(&layer.params);
    let n = (layer.outputs as usize).min(out.len());
    fast::dense_f32(x, weights, &mut out[..n]);
    activate_f32(bias, &mut out[..n], n);
}

/// The `f32` forward pass (the reference path; the model must be an `f32` model). Arguments as
/// [`forward_i8`]'s, with the z-scored MFSC window in `f32`.
pub fn forward_f32(
    model: &Model<'_>,
    phones: &[u8],
    audio: &[f32],
    scratch: &mut [u32],
    out: &mut [f32],
) -> Result<(), Error> {
    check_inputs(model, phones, audio.len(), out, scratch)?;
    if model.precision() != Precision::F32 {
        return Err(Error::WrongPrecision);
    }
    let d = *model.dims();
    let net = model.network();
    let w = d.widest;
    let scratch: &mut [f32] = bytemuck::cast_slice_mut(scratch);
    let (a, rest) = scratch.split_at_mut(w);
    let (b, rest) = rest.split_at_mut(w);
    let (c, fused) = rest.split_at_mut(w);
    let fused = &mut fused[..d.text_width + d.speech_width];

    if model.arch().uses_phones() {
        let mut hot = [0u16; 64];
        let n = hot_positions(phones, &mut hot);
        let mut layers = net.text.iter();
        if let Some(first) = layers.next() {
            let (weights, bias) = f32_params(&first.params);
            let outs = first.outputs as usize;
            fast::one_hot_f32(&hot[..n], weights, first.inputs as usize, &mut a[..outs]);
            activate_f32(bias, &mut a[..outs], outs);
            let mut width = outs;
            for layer in layers {
                dense_f32(layer, &a[..width], b);
                width = layer.outputs as usize;
                a[..width].copy_from_slice(&b[..width]);
            }
            fused[..width].copy_from_slice(&a[..width]);
        }
    }
    if model.arch().uses_audio() {
        let mut channels = d.audio_rows;
        let mut len = d.bands;
        reference::transpose(audio, channels, len, &mut c[..channels * len]);
        for (i, conv) in net.conv.iter().enumerate() {
            let (weights, bias) = f32_params(&conv.params);
            let conv_len = d.conv_lengths[2 * i];
            let n = conv.filters as usize * conv_len;
            fast::conv_f32(
                &c[..channels * len],
                channels,
                len,
                weights,
                usize::from(conv.kernel),
                &mut b[..n],
            );
            activate_f32(bias, &mut b[..n], conv.filters as usize);
            let shape = [
                conv_len,
                conv.filters as usize,
                usize::from(conv.pool),
                usize::from(conv.stride),
            ];
            reference::max_pool(&b[..n], shape, c, f32::NEG_INFINITY, f32::max);
            channels = conv.filters as usize;
            len = d.conv_lengths[2 * i + 1];
        }
        let mut width = channels * len;
        a[..width].copy_from_slice(&c[..width]);
        for layer in &net.speech {
            dense_f32(layer, &a[..width], b);
            width = layer.outputs as usize;
            a[..width].copy_from_slice(&b[..width]);
        }
        fused[d.text_width..].copy_from_slice(&a[..width]);
    }
    let (weights, bias) = f32_params(&net.output.params);
    fast::dense_f32(fused, weights, out);
    for (o, y) in out.iter_mut().enumerate() {
        *y += f32_at(bias, o);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::testing::{Lcg, TestModel};
    use crate::model::{Arch, Conv};
    use std::vec::Vec;

    fn f32s(b: &[u8]) -> Vec<f64> {
        b.chunks_exact(4)
            .map(|c| f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]])))
            .collect()
    }

    fn dense64(l: &Dense<'_>, x: &[f64], tanh: bool) -> Vec<f64> {
        let Params::F32 { weights, bias } = l.params else {
            unreachable!()
        };
        let (w, b) = (f32s(weights), f32s(bias));
        (0..l.outputs as usize)
            .map(|o| {
                let s: f64 = x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| v * w[o * x.len() + i])
                    .sum();
                if tanh { (s + b[o]).tanh() } else { s + b[o] }
            })
            .collect()
    }

    fn conv64(c: &Conv<'_>, x: &[f64]) -> Vec<f64> {
        let Params::F32 { weights, bias } = c.params else {
            unreachable!()
        };
        let (w, b) = (f32s(weights), f32s(bias));
        let (ch, len, k) = (
            c.channels as usize,
            c.length as usize,
            usize::from(c.kernel),
        );
        let lc = len - k + 1;
        let (pool, stride) = (usize::from(c.pool), usize::from(c.stride));
        let lp = crate::kernels::pooled_len(lc, pool, stride);
        // Position-major: x [len][ch], w [f][k][ch], output [lp][filters].
        let nf = c.filters as usize;
        let y = |p: usize, f: usize| {
            let mut s = b[f];
            for j in 0..k {
                for i in 0..ch {
                    s += w[(f * k + j) * ch + i] * x[(p + j) * ch + i];
                }
            }
            s.tanh()
        };
        let mut out = Vec::new();
        for p in 0..lp {
            for f in 0..nf {
                out.push(
                    (0..pool)
                        .map(|q| y(p * stride + q, f))
                        .fold(f64::MIN, f64::max),
                );
            }
        }
        out
    }

    /// The network written out in f64, from the layer definitions.
    fn naive(m: &Model<'_>, phones: &[u8], audio: &[f32]) -> Vec<f64> {
        let net = m.network();
        let mut fused = Vec::new();
        if m.arch().uses_phones() {
            let mut x = vec![0.0; phones.len() * PHONE_COUNT];
            for (i, &p) in phones.iter().enumerate() {
                x[i * PHONE_COUNT + usize::from(p)] = 1.0;
            }
            for l in &net.text {
                x = dense64(l, &x, true);
            }
            fused.extend(x);
        }
        if m.arch().uses_audio() {
            // [rows][bands] → position-major [bands][rows].
            let (rows, bands) = (m.dims().audio_rows, m.dims().bands);
            let mut x: Vec<f64> = (0..bands * rows)
                .map(|i| f64::from(audio[(i % rows) * bands + i / rows]))
                .collect();
            for c in &net.conv {
                x = conv64(c, &x);
            }
            for l in &net.speech {
                x = dense64(l, &x, true);
            }
            fused.extend(x);
        }
        dense64(&net.output, &fused, false)
    }

    fn inputs(rng: &mut Lcg) -> (Vec<u8>, Vec<f32>) {
        let phones = (0..5).map(|_| (rng.next() % 41) as u8).collect();
        let audio = (0..12 * 40).map(|_| 2.0 * rng.unit()).collect();
        (phones, audio)
    }

    #[test]
    fn the_f32_path_computes_the_network_as_defined() {
        let mut rng = Lcg(17);
        for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
            let t = TestModel::new(arch, false, 8);
            let bytes = t.bytes();
            let m = Model::from_bytes(&bytes).unwrap();
            let mut scratch = vec![0u32; scratch_words(&m)];
            for _ in 0..10 {
                let (phones, audio) = inputs(&mut rng);
                let mut out = [0f32; 12];
                forward_f32(&m, &phones, &audio, &mut scratch, &mut out).unwrap();
                let want = naive(&m, &phones, &audio);
                for (a, b) in out.iter().zip(&want) {
                    assert!(
                        (f64::from(*a) - b).abs() < 1e-5 * (1.0 + b.abs()),
                        "{arch:?}: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_int8_path_is_deterministic_and_uses_its_inputs() {
        let mut rng = Lcg(5);
        for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
            let t = TestModel::new(arch, true, 8);
            let bytes = t.bytes();
            let m = Model::from_bytes(&bytes).unwrap();
            let mut scratch = vec![0u32; scratch_words(&m)];
            let (phones, audio) = inputs(&mut rng);
            let mut q = vec![0i8; audio.len()];
            quantize_audio(&m, &audio, &mut q);
            let mut a = [0f32; 12];
            forward_i8(&m, &phones, &q, &mut scratch, &mut a).unwrap();
            // Garbage in the scratch buffer does not matter.
            scratch.iter_mut().for_each(|w| *w = 0xDEAD_BEEF);
            let mut b = [0f32; 12];
            forward_i8(&m, &phones, &q, &mut scratch, &mut b).unwrap();
            assert_eq!(a, b);
            assert!(a.iter().any(|&v| v != 0.0));
            let (phones2, audio2) = inputs(&mut rng);
            quantize_audio(&m, &audio2, &mut q);
            forward_i8(&m, &phones2, &q, &mut scratch, &mut b).unwrap();
            assert_ne!(a, b, "{arch:?}: other inputs, other outputs");
        }
    }

    #[test]
    fn macs_of_the_shipped_tiny_model() {
        // Text 128→128 (the one-hot 451→128 layer adds); conv 34 positions × 16 filters × 7 × 28
        // rows, then 12 × 32 × 5 × 16; speech 192→128, 128→128; output 256→25 (5 PCA
        // parameters × 5 frames).
        let bytes = include_bytes!("../../models/tiny-multimodal.sfm");
        let m = Model::from_bytes(bytes).unwrap();
        let want =
            128 * 128 + 34 * 16 * 7 * 28 + 12 * 32 * 5 * 16 + 192 * 128 + 128 * 128 + 256 * 25;
        assert_eq!(macs(&m), want);
        assert_eq!(want, 201_088);
    }

    #[test]
    fn bad_calls_are_errors() {
        let t = TestModel::new(Arch::Multimodal, true, 8);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        let mut scratch = vec![0u32; scratch_words(&m)];
        let (mut out, q) = ([0f32; 12], [0i8; 480]);
        assert!(matches!(
            forward_i8(&m, &[0; 4], &q, &mut scratch, &mut out),
            Err(Error::InputMismatch { .. })
        ));
        assert_eq!(
            forward_i8(&m, &[0, 0, 41, 0, 0], &q, &mut scratch, &mut out),
            Err(Error::UnknownPhone { index: 41 })
        );
        assert!(matches!(
            forward_i8(&m, &[0; 5], &q[..479], &mut scratch, &mut out),
            Err(Error::InputMismatch { .. })
        ));
        assert!(matches!(
            forward_i8(&m, &[0; 5], &q, &mut scratch[1..], &mut out),
            Err(Error::BufferTooSmall { .. })
        ));
        assert!(matches!(
            forward_i8(&m, &[0; 5], &q, &mut scratch, &mut out[..11]),
            Err(Error::InputMismatch { .. })
        ));
        assert_eq!(
            forward_f32(&m, &[0; 5], &[0.0; 480], &mut scratch, &mut out),
            Err(Error::WrongPrecision)
        );
    }
}
