//! Importing ONNX networks (feature `onnx`): PyTorch's `torch.onnx.export` of the paper's
//! architecture, read as a protobuf graph through `tract-onnx`, its layers recognised by pattern;
//! and tract itself as the float reference for `parity` and the benchmarks.
//!
//! # What maps
//! Inputs `phonemes` `[N, 41·Kp]` and `mfsc` `[N, r·Ka, bands]` (channels first, as PyTorch's
//! `Conv1d` takes them); output `[N, k·Kv]`. Along each input: `Gemm` (or `MatMul` then `Add`)
//! → `Tanh`, repeated; for `mfsc` first `Conv` (stride 1, no padding, no dilation, one group) →
//! `Tanh` → `MaxPool` (no padding), twice, then `Flatten` or `Reshape`. Both branches meet at a
//! `Concat` (either order) and a final `Gemm`/`MatMul`+`Add` without activation gives the output.
//! `Dropout` and `Identity` are skipped, and `Shape`/`Gather`/`Unsqueeze`/`Concat` nodes that only
//! compute a `Reshape`'s target shape are ignored. Anything else is reported by node name and
//! operator. Keras models exported channels-last (a `Transpose` before the convolution) are not
//! mapped yet.

use std::collections::HashMap;
use std::path::Path;

use tract_onnx::pb::{GraphProto, NodeProto, TensorProto};
use tract_onnx::prelude::*;

use super::{ConvertError, FConv, FDense, FloatNet};
use crate::prepare::Prepared;

fn err(path: &Path, message: impl Into<String>) -> ConvertError {
    ConvertError::File {
        path: path.to_owned(),
        message: message.into(),
    }
}

struct Graph<'a> {
    path: &'a Path,
    g: &'a GraphProto,
    consts: HashMap<&'a str, &'a TensorProto>,
}

/// A tensor's `f32` values and dims.
fn floats(t: &TensorProto) -> Option<(Vec<usize>, Vec<f32>)> {
    let dims: Vec<usize> = t.dims.iter().map(|&d| d.max(0) as usize).collect();
    if t.data_type != 1 {
        return None;
    }
    let v: Vec<f32> = if !t.raw_data.is_empty() {
        speechface::model::le_f32s(&t.raw_data).collect()
    } else {
        t.float_data.clone()
    };
    (v.len() == dims.iter().product::<usize>()).then_some((dims, v))
}

fn attr_int(n: &NodeProto, name: &str) -> Option<i64> {
    n.attribute.iter().find(|a| a.name == name).map(|a| a.i)
}

fn attr_ints(n: &NodeProto, name: &str) -> Option<Vec<i64>> {
    n.attribute
        .iter()
        .find(|a| a.name == name)
        .map(|a| a.ints.clone())
}

fn attr_float(n: &NodeProto, name: &str) -> Option<f32> {
    n.attribute.iter().find(|a| a.name == name).map(|a| a.f)
}

/// What the walk along one input found.
#[derive(Default)]
struct Branch {
    dense: Vec<(FDense, bool)>,
    conv: Vec<FConv>,
    flattened: bool,
}

impl<'a> Graph<'a> {
    fn new(path: &'a Path, g: &'a GraphProto) -> Graph<'a> {
        let mut consts: HashMap<&str, &TensorProto> =
            g.initializer.iter().map(|t| (t.name.as_str(), t)).collect();
        for n in &g.node {
            if n.op_type == "Constant"
                && let (Some(out), Some(t)) = (
                    n.output.first(),
                    n.attribute
                        .iter()
                        .find(|a| a.name == "value")
                        .and_then(|a| a.t.as_ref()),
                )
            {
                consts.insert(out.as_str(), t);
            }
        }
        Graph { path, g, consts }
    }

    fn name(n: &NodeProto) -> String {
        if n.name.is_empty() {
            format!("{} → {}", n.op_type, n.output.join(", "))
        } else {
            format!("'{}' ({})", n.name, n.op_type)
        }
    }

    fn weight(&self, n: &NodeProto, i: usize) -> Result<(Vec<usize>, Vec<f32>), ConvertError> {
        let name = n.input.get(i).map(String::as_str).unwrap_or("");
        self.consts.get(name).and_then(|t| floats(t)).ok_or_else(|| {
            err(
                self.path,
                format!(
                    "node {}: input {i} ('{name}') is not a constant float tensor; only trained \
                     weights stored in the file can be mapped",
                    Self::name(n)
                ),
            )
        })
    }

    /// The data-flow consumers of `tensor` (nodes that only read shapes are not).
    fn consumers(&self, tensor: &str) -> Vec<&'a NodeProto> {
        self.g
            .node
            .iter()
            .filter(|n| n.op_type != "Shape" && n.input.iter().any(|i| i == tensor))
            .collect()
    }

    fn dense(&self, n: &NodeProto, cur: &str) -> Result<(FDense, String), ConvertError> {
        if n.input.first().map(String::as_str) != Some(cur) {
            return Err(err(
                self.path,
                format!("node {}: the data must be its first input", Self::name(n)),
            ));
        }
        let (dims, w) = self.weight(n, 1)?;
        let [a, b] = dims[..] else {
            return Err(err(
                self.path,
                format!("node {}: weight is not 2-D", Self::name(n)),
            ));
        };
        if n.op_type == "Gemm" {
            let trans_a = attr_int(n, "transA").unwrap_or(0);
            let trans_b = attr_int(n, "transB").unwrap_or(0);
            let alpha = attr_float(n, "alpha").unwrap_or(1.0);
            let beta = attr_float(n, "beta").unwrap_or(1.0);
            if trans_a != 0 || alpha != 1.0 || beta != 1.0 {
                return Err(err(
                    self.path,
                    format!(
                        "node {}: only transA = 0, alpha = beta = 1 map",
                        Self::name(n)
                    ),
                ));
            }
            let (inputs, outputs, w) = if trans_b != 0 {
                (b, a, w)
            } else {
                (a, b, transpose(&w, a, b))
            };
            let bias = if n.input.len() > 2 && !n.input[2].is_empty() {
                self.weight(n, 2)?.1
            } else {
                vec![0.0; outputs]
            };
            if bias.len() != outputs {
                return Err(err(
                    self.path,
                    format!("node {}: bias length", Self::name(n)),
                ));
            }
            let out = n.output.first().cloned().unwrap_or_default();
            return Ok((
                FDense {
                    inputs,
                    outputs,
                    w,
                    b: bias,
                },
                out,
            ));
        }
        // MatMul [in, out], then Add of a bias.
        let (inputs, outputs) = (a, b);
        let mm_out = n.output.first().cloned().unwrap_or_default();
        let next = self.consumers(&mm_out);
        let [add] = next[..] else {
            return Err(err(
                self.path,
                format!(
                    "node {}: expected one Add of a bias after it",
                    Self::name(n)
                ),
            ));
        };
        if add.op_type != "Add" {
            return Err(err(
                self.path,
                format!(
                    "node {}: expected Add after MatMul, found {}",
                    Self::name(add),
                    add.op_type
                ),
            ));
        }
        let other = if add.input.first() == Some(&mm_out) {
            1
        } else {
            0
        };
        let (bd, bias) = self.weight(add, other)?;
        if bias.len() != outputs || bd.len() != 1 {
            return Err(err(
                self.path,
                format!("node {}: bias shape", Self::name(add)),
            ));
        }
        Ok((
            FDense {
                inputs,
                outputs,
                w: transpose(&w, inputs, outputs),
                b: bias,
            },
            add.output.first().cloned().unwrap_or_default(),
        ))
    }

    /// Walks from tensor `start` until a `Concat` of the data or the graph's output.
    fn walk(
        &self,
        start: &str,
        bands: usize,
    ) -> Result<(Branch, Option<&'a NodeProto>, String), ConvertError> {
        let mut b = Branch::default();
        let mut cur = start.to_owned();
        let mut length = bands;
        loop {
            let next = self.consumers(&cur);
            let n = match next[..] {
                [] => return Ok((b, None, cur)),
                [n] => n,
                _ => {
                    return Err(err(
                        self.path,
                        format!(
                            "tensor '{cur}' feeds {} nodes; the paper's network is a chain per branch",
                            next.len()
                        ),
                    ));
                }
            };
            let out = n.output.first().cloned().unwrap_or_default();
            match n.op_type.as_str() {
                "Gemm" | "MatMul" => {
                    let (d, o) = self.dense(n, &cur)?;
                    b.dense.push((d, false));
                    cur = o;
                    continue;
                }
                "Tanh" => {
                    if let Some(d) = b.dense.last_mut() {
                        d.1 = true;
                    } else if b.conv.is_empty() {
                        return Err(err(
                            self.path,
                            format!("node {}: tanh before any layer", Self::name(n)),
                        ));
                    }
                }
                "Conv" => {
                    if b.flattened || !b.dense.is_empty() || b.conv.len() == 2 {
                        return Err(err(
                            self.path,
                            format!(
                                "node {}: a convolution out of place (the speech branch has two, first)",
                                Self::name(n)
                            ),
                        ));
                    }
                    let (dims, w) = self.weight(n, 1)?;
                    let [filters, channels, kernel] = dims[..] else {
                        return Err(err(
                            self.path,
                            format!("node {}: only 1-D convolutions map", Self::name(n)),
                        ));
                    };
                    let ones = |v: Option<Vec<i64>>| v.is_none_or(|v| v.iter().all(|&x| x == 1));
                    let zeros = |v: Option<Vec<i64>>| v.is_none_or(|v| v.iter().all(|&x| x == 0));
                    if !ones(attr_ints(n, "strides"))
                        || !ones(attr_ints(n, "dilations"))
                        || !zeros(attr_ints(n, "pads"))
                        || attr_int(n, "group").unwrap_or(1) != 1
                    {
                        return Err(err(
                            self.path,
                            format!(
                                "node {}: only stride 1, no padding, no dilation, one group map",
                                Self::name(n)
                            ),
                        ));
                    }
                    let bias = if n.input.len() > 2 {
                        self.weight(n, 2)?.1
                    } else {
                        vec![0.0; filters]
                    };
                    b.conv.push(FConv {
                        channels,
                        length,
                        filters,
                        kernel,
                        pool: 1,
                        stride: 1,
                        w,
                        b: bias,
                    });
                }
                "MaxPool" => {
                    let Some(c) = b.conv.last_mut() else {
                        return Err(err(
                            self.path,
                            format!("node {}: pooling before any convolution", Self::name(n)),
                        ));
                    };
                    let k = attr_ints(n, "kernel_shape").unwrap_or_default();
                    let s = attr_ints(n, "strides").unwrap_or_else(|| vec![1]);
                    let zeros = attr_ints(n, "pads").is_none_or(|v| v.iter().all(|&x| x == 0));
                    if k.len() != 1
                        || s.len() != 1
                        || !zeros
                        || attr_int(n, "ceil_mode").unwrap_or(0) != 0
                    {
                        return Err(err(
                            self.path,
                            format!(
                                "node {}: only 1-D max-pooling without padding maps",
                                Self::name(n)
                            ),
                        ));
                    }
                    c.pool = k[0].max(1) as usize;
                    c.stride = s[0].max(1) as usize;
                    length = c.pooled_len();
                }
                "Flatten" | "Reshape" => b.flattened = true,
                "Dropout" | "Identity" => {}
                "Concat" => return Ok((b, Some(n), cur)),
                "Transpose" => {
                    return Err(err(
                        self.path,
                        format!(
                            "node {}: a Transpose (channels-last input, as Keras/tf2onnx export) is not mapped yet; \
                             export channels-first ([N, r·Ka, bands]) as PyTorch does",
                            Self::name(n)
                        ),
                    ));
                }
                other => {
                    return Err(err(
                        self.path,
                        format!(
                            "node {}: operator {other} cannot be mapped (supported: Gemm, MatMul+Add, Conv, \
                             MaxPool, Tanh, Concat, Flatten/Reshape, Dropout, Identity)",
                            Self::name(n)
                        ),
                    ));
                }
            }
            cur = out;
        }
    }
}

fn transpose(w: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    let mut t = vec![0f32; w.len()];
    for r in 0..rows {
        for c in 0..cols {
            t[c * rows + r] = w[r * cols + c];
        }
    }
    t
}

/// Reads an ONNX file of the paper's architecture; `bands`: MFSC bands of the pipeline.
pub fn import(path: &Path, bands: usize) -> Result<FloatNet, ConvertError> {
    let proto = onnx()
        .proto_model_for_path(path)
        .map_err(|e| err(path, format!("not a readable ONNX file ({e})")))?;
    let g = proto
        .graph
        .as_ref()
        .ok_or_else(|| err(path, "the ONNX file has no graph"))?;
    let graph = Graph::new(path, g);
    let inputs: Vec<&str> = g
        .input
        .iter()
        .map(|i| i.name.as_str())
        .filter(|n| !graph.consts.contains_key(n))
        .collect();
    let has = |n: &str| inputs.contains(&n);
    if inputs.iter().any(|n| *n != "phonemes" && *n != "mfsc") || inputs.is_empty() {
        return Err(err(
            path,
            format!("inputs are {inputs:?}; name them `phonemes` and/or `mfsc` when exporting"),
        ));
    }
    let mut text = None;
    let mut speech = None;
    if has("phonemes") {
        text = Some(graph.walk("phonemes", bands)?);
    }
    if has("mfsc") {
        speech = Some(graph.walk("mfsc", bands)?);
    }
    let hidden = |b: Branch, what: &str| -> Result<(Vec<FDense>, Vec<FConv>), ConvertError> {
        if b.dense.iter().any(|(_, tanh)| !tanh) {
            return Err(err(
                path,
                format!("the {what} branch has a dense layer without tanh before the fusion"),
            ));
        }
        Ok((b.dense.into_iter().map(|(d, _)| d).collect(), b.conv))
    };
    let (arch, text_layers, conv, speech_layers, output) = match (text, speech) {
        (Some((t, Some(ct), tt)), Some((s, Some(cs), ts))) => {
            if !std::ptr::eq(ct, cs) {
                return Err(err(path, "the two branches do not meet at one Concat"));
            }
            let text_first =
                ct.input.iter().position(|i| *i == tt) < ct.input.iter().position(|i| *i == ts);
            let (tl, _) = hidden(t, "text")?;
            let (sl, conv) = hidden(s, "speech")?;
            let (rest, end, _) = graph.walk(&ct.output[0], bands)?;
            if end.is_some() || rest.dense.len() != 1 || rest.dense[0].1 {
                return Err(err(
                    path,
                    "after the Concat, expected one linear output layer",
                ));
            }
            let Some((mut out, _)) = rest.dense.into_iter().next() else {
                return Err(err(
                    path,
                    "after the Concat, expected one linear output layer",
                ));
            };
            if !text_first {
                // The runtime concatenates text first: move the columns.
                let ht = tl.last().map_or(0, |l| l.outputs);
                let hs = sl.last().map_or(0, |l| l.outputs);
                let mut w = vec![0f32; out.w.len()];
                for o in 0..out.outputs {
                    let row = &out.w[o * out.inputs..(o + 1) * out.inputs];
                    let dst = &mut w[o * out.inputs..(o + 1) * out.inputs];
                    dst[..ht].copy_from_slice(&row[hs..hs + ht]);
                    dst[ht..].copy_from_slice(&row[..hs]);
                }
                out.w = w;
            }
            (speechface::model::Arch::Multimodal, tl, conv, sl, out)
        }
        (Some((t, None, _)), None) => {
            let mut d: Vec<(FDense, bool)> = t.dense;
            let out = d
                .pop()
                .filter(|(_, tanh)| !tanh)
                .ok_or_else(|| err(path, "the last layer must be linear"))?
                .0;
            let tl = hidden(
                Branch {
                    dense: d,
                    ..Branch::default()
                },
                "text",
            )?
            .0;
            (speechface::model::Arch::Text, tl, vec![], vec![], out)
        }
        (None, Some((s, None, _))) => {
            let conv = s.conv;
            let mut d = s.dense;
            let out = d
                .pop()
                .filter(|(_, tanh)| !tanh)
                .ok_or_else(|| err(path, "the last layer must be linear"))?
                .0;
            let sl = hidden(
                Branch {
                    dense: d,
                    ..Branch::default()
                },
                "speech",
            )?
            .0;
            (speechface::model::Arch::Speech, vec![], conv, sl, out)
        }
        _ => {
            return Err(err(
                path,
                "the inputs' branches do not end in one output layer",
            ));
        }
    };
    let net = FloatNet {
        arch,
        preset: "onnx".into(),
        text: text_layers,
        conv,
        speech: speech_layers,
        output,
    };
    if net.arch.uses_audio() && net.conv.len() != 2 {
        return Err(err(
            path,
            format!(
                "the speech branch has {} convolutions; the paper's has two",
                net.conv.len()
            ),
        ));
    }
    Ok(net)
}

/// An ONNX model run by tract at batch 1: the float reference of `parity` and the benchmarks.
pub struct TractModel {
    plan: TypedRunnableModel<TypedModel>,
    phones_in: Option<usize>,
    audio: Option<(usize, usize)>,
    /// Output width.
    pub outputs: usize,
    /// The imported weights.
    pub net: FloatNet,
    /// The file.
    pub path: std::path::PathBuf,
}

impl TractModel {
    /// Loads and optimises `path` for batch 1.
    pub fn load(path: &Path, bands: usize) -> Result<TractModel, ConvertError> {
        let net = import(path, bands)?;
        let tr = |e: TractError| err(path, format!("tract: {e}"));
        let mut model = onnx().model_for_path(path).map_err(tr)?;
        let names: Vec<String> = model
            .input_outlets()
            .map_err(tr)?
            .iter()
            .map(|o| model.node(o.node).name.clone())
            .collect();
        let phones_in = net.text.first().map(|l| l.inputs);
        let audio = net.conv.first().map(|c| (c.channels, c.length));
        for (i, name) in names.iter().enumerate() {
            let fact = match (name.as_str(), phones_in, audio) {
                ("phonemes", Some(p), _) => f32::fact([1, p]).into(),
                ("mfsc", _, Some((c, l))) => f32::fact([1, c, l]).into(),
                _ => return Err(err(path, format!("unexpected input '{name}'"))),
            };
            model = model.with_input_fact(i, fact).map_err(tr)?;
        }
        let plan = model
            .into_optimized()
            .map_err(tr)?
            .into_runnable()
            .map_err(tr)?;
        let outputs = net.output.outputs;
        let _ = names;
        Ok(TractModel {
            plan,
            phones_in,
            audio,
            outputs,
            net,
            path: path.to_owned(),
        })
    }

    /// Runs one window: the one-hot phone window and the `[rows, bands]` MFSC window (either
    /// ignored when the model lacks that input).
    pub fn run(&self, onehot: &[f32], audio: &[f32]) -> Result<Vec<f32>, ConvertError> {
        let tr = |e: TractError| err(&self.path, format!("tract: {e}"));
        let mut inputs: TVec<TValue> = tvec![];
        if let Some(p) = self.phones_in {
            inputs.push(Tensor::from_shape(&[1, p], onehot).map_err(tr)?.into());
        }
        if let Some((c, l)) = self.audio {
            inputs.push(Tensor::from_shape(&[1, c, l], audio).map_err(tr)?.into());
        }
        let out = self.plan.run(inputs).map_err(tr)?;
        let v = out[0].to_array_view::<f32>().map_err(tr)?;
        Ok(v.iter().copied().collect())
    }
}

impl crate::parity::Reference for TractModel {
    fn describe(&self) -> String {
        format!("ONNX {} run by tract", self.path.display())
    }
    fn float_net(&self) -> &FloatNet {
        &self.net
    }
    fn predict(&self, prepared: &Prepared, samples: &[(usize, usize)]) -> Vec<f32> {
        let w = prepared.pipeline.windows;
        let bands = usize::from(prepared.pipeline.mfsc.bands);
        let mut onehot = vec![0f32; w.phones * speechface::phones::PHONE_COUNT];
        let mut audio = vec![0f32; w.audio * bands];
        let mut out = Vec::with_capacity(samples.len() * self.outputs);
        for &(u, v) in samples {
            prepared.phone_window(u, v, &mut onehot);
            prepared.audio_window(u, v, &mut audio);
            match self.run(&onehot, &audio) {
                Ok(y) => out.extend(y),
                Err(_) => out.extend(std::iter::repeat_n(f32::NAN, self.outputs)),
            }
        }
        out
    }
}
