//! Importing ONNX networks (feature `onnx`): PyTorch's `torch.onnx.export` and Keras's (through
//! tf2onnx) exports of the paper's architecture, read as a protobuf graph through `tract-onnx`,
//! their layers recognised by pattern; and tract itself as the float reference for `parity` and
//! the benchmarks.
//!
//! # What maps
//! Inputs `phonemes` `[N, 41·Kp]` and `mfsc`, either `[N, r·Ka, bands]` (channels first, as
//! PyTorch's `Conv1d` takes them) or `[N, bands, r·Ka]` (channels last, as Keras's `Conv1D` takes
//! them: the frames are the channels, the convolution slides along the bands); output
//! `[N, k·Kv]`. Along each input: `Gemm` (or `MatMul`, then `Add` of a bias unless the bias is
//! zero) → `Tanh`, repeated; for `mfsc` first `Conv` (stride 1, no padding, no dilation, one
//! group; 1-D, or 2-D with a kernel of height 1) → optional `Add` of a bias → `Tanh` →
//! `MaxPool` (no padding), twice, then `Flatten` or `Reshape`, channel-major (PyTorch) or
//! position-major (Keras's `Flatten` of a channels-last tensor, after a `Transpose`). Both
//! branches meet at a `Concat` (either order) and a final `Gemm`/`MatMul`(+`Add`) without
//! activation gives the output.
//!
//! Before the flatten, the importer follows what each axis of the speech tensor holds through
//! `Transpose`, `Unsqueeze` and `Squeeze` (tf2onnx writes each `Conv1D` as Unsqueeze → Transpose
//! → 2-D Conv → Squeeze), so any arrangement that computes the paper's layers maps; which input
//! axis holds the channels is decided by the first convolution. `Dropout` and `Identity` are
//! skipped, and `Shape`/`Gather`/`Unsqueeze`/`Concat` nodes that only compute a `Reshape`'s target
//! shape are ignored. Anything else is reported by node name and operator.

use std::collections::HashMap;
use std::path::Path;

use tract_onnx::pb::{GraphProto, NodeProto, TensorProto};
use tract_onnx::prelude::*;

use super::{ConvertError, FConv, FDense, FloatNet};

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

/// A tensor's `i64` values (INT64 or INT32).
fn ints(t: &TensorProto) -> Option<Vec<i64>> {
    match t.data_type {
        7 if !t.raw_data.is_empty() => Some(
            t.raw_data
                .chunks_exact(8)
                .map(|b| i64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
                .collect(),
        ),
        7 => Some(t.int64_data.clone()),
        6 if !t.raw_data.is_empty() => Some(
            t.raw_data
                .chunks_exact(4)
                .map(|b| i64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])))
                .collect(),
        ),
        6 => Some(t.int32_data.iter().map(|&v| i64::from(v)).collect()),
        _ => None,
    }
}

/// What an axis of the speech branch's tensor holds, followed from the `mfsc` input to the
/// flatten through the nodes that only rearrange axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Axis {
    Batch,
    /// Axis 1 or 2 of the `mfsc` input: which is the channels is decided by the first `Conv`.
    Input(u8),
    Channels,
    Length,
    /// A singleton axis (an `Unsqueeze`, or the height of a 2-D convolution over a 1-D signal).
    One,
}

/// What the walk along one input found.
#[derive(Default)]
struct Branch {
    dense: Vec<(FDense, bool)>,
    conv: Vec<FConv>,
    flattened: bool,
    /// The speech tensor's axes until the flatten (empty elsewhere: nothing to follow).
    axes: Vec<Axis>,
    /// `Some(true)` when `mfsc` is `[N, bands, r·Ka]` (channels last).
    channels_last: Option<bool>,
    /// The flatten was position-major (`[length][channels]`, Keras).
    position_major: bool,
    /// The last node was a `Conv` (an `Add` after it is its bias).
    conv_open: bool,
}

/// `axes` (negative counting from the end of `rank`) as positions, or `None` when out of range.
fn positions(axes: &[i64], rank: usize) -> Option<Vec<usize>> {
    let r = rank as i64;
    let mut v: Vec<usize> = axes
        .iter()
        .map(|&a| if a < 0 { a + r } else { a })
        .map(|a| (0..r).contains(&a).then_some(a as usize))
        .collect::<Option<_>>()?;
    v.sort_unstable();
    v.dedup();
    (v.len() == axes.len()).then_some(v)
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
        // MatMul [in, out], then Add of a bias (tf2onnx leaves out an Add of zeros).
        let (inputs, outputs) = (a, b);
        let w = transpose(&w, inputs, outputs);
        let mm_out = n.output.first().cloned().unwrap_or_default();
        let next = self.consumers(&mm_out);
        let add = match next[..] {
            [add] if add.op_type == "Add" => add,
            _ => {
                let b = vec![0.0; outputs];
                return Ok((
                    FDense {
                        inputs,
                        outputs,
                        w,
                        b,
                    },
                    mm_out,
                ));
            }
        };
        let other = usize::from(add.input.first() == Some(&mm_out));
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
                w,
                b: bias,
            },
            add.output.first().cloned().unwrap_or_default(),
        ))
    }

    /// An integer list given as attribute `attr` (older opsets) or as constant input `input`.
    fn int_list(
        &self,
        n: &NodeProto,
        attr: &str,
        input: usize,
    ) -> Result<Option<Vec<i64>>, ConvertError> {
        if let Some(v) = attr_ints(n, attr) {
            return Ok(Some(v));
        }
        match n.input.get(input).map(String::as_str) {
            None | Some("") => Ok(None),
            Some(name) => self
                .consts
                .get(name)
                .and_then(|t| ints(t))
                .map(Some)
                .ok_or_else(|| {
                    err(
                        self.path,
                        format!(
                            "node {}: its {attr} ('{name}') is not a constant integer tensor",
                            Self::name(n)
                        ),
                    )
                }),
        }
    }

    /// The declared size of each axis of graph input `name` (`None` where symbolic).
    fn input_dims(&self, name: &str) -> Option<Vec<Option<usize>>> {
        let i = self.g.input.iter().find(|i| i.name == name)?;
        let tract_onnx::pb::type_proto::Value::TensorType(t) = i.r#type.as_ref()?.value.as_ref()?;
        let shape = t.shape.as_ref()?;
        Some(
            shape
                .dim
                .iter()
                .map(|d| match d.value {
                    Some(tract_onnx::pb::tensor_shape_proto::dimension::Value::DimValue(v))
                        if v > 0 =>
                    {
                        Some(v as usize)
                    }
                    _ => None,
                })
                .collect(),
        )
    }

    /// The axes of the speech tensor at node `n`, which must be followed (before the flatten).
    fn followed<'b>(
        &self,
        n: &NodeProto,
        b: &'b mut Branch,
    ) -> Result<&'b mut Vec<Axis>, ConvertError> {
        if b.axes.is_empty() {
            return Err(err(
                self.path,
                format!(
                    "node {}: {} maps only in the speech branch before its flatten",
                    Self::name(n),
                    n.op_type
                ),
            ));
        }
        Ok(&mut b.axes)
    }

    /// Where the one non-singleton spatial axis of `axes` is (after batch and channels).
    fn length_axis(&self, n: &NodeProto, axes: &[Axis]) -> Result<usize, ConvertError> {
        let spatial: Vec<usize> = (2..axes.len()).filter(|&i| axes[i] != Axis::One).collect();
        match (axes.first(), &spatial[..]) {
            (Some(Axis::Batch), [i]) => Ok(*i),
            _ => Err(err(
                self.path,
                format!(
                    "node {}: expected a batch axis, the channels, then one signal axis (besides \
                     singletons); found {axes:?}",
                    Self::name(n)
                ),
            )),
        }
    }

    /// A `Conv` node of the speech branch.
    fn conv(
        &self,
        n: &NodeProto,
        b: &mut Branch,
        length: usize,
        bands: usize,
    ) -> Result<FConv, ConvertError> {
        if b.flattened || !b.dense.is_empty() || b.conv.len() == 2 {
            return Err(err(
                self.path,
                format!(
                    "node {}: a convolution out of place (the speech branch has two, first)",
                    Self::name(n)
                ),
            ));
        }
        let axes = self.followed(n, b)?.clone();
        let at = self.length_axis(n, &axes)?;
        let (dims, w) = self.weight(n, 1)?;
        let fits = dims.len() == axes.len() && (2..axes.len()).all(|i| i == at || dims[i] == 1);
        if !fits {
            return Err(err(
                self.path,
                format!(
                    "node {}: weight {dims:?} is not a 1-D convolution over the input's axes {axes:?}",
                    Self::name(n)
                ),
            ));
        }
        let (filters, channels, kernel) = (dims[0], dims[1], dims[at]);
        let ones = |v: Option<Vec<i64>>| v.is_none_or(|v| v.iter().all(|&x| x == 1));
        let zeros = |v: Option<Vec<i64>>| v.is_none_or(|v| v.iter().all(|&x| x == 0));
        let auto_pad = n
            .attribute
            .iter()
            .find(|a| a.name == "auto_pad")
            .map(|a| String::from_utf8_lossy(&a.s).into_owned());
        if !ones(attr_ints(n, "strides"))
            || !ones(attr_ints(n, "dilations"))
            || !zeros(attr_ints(n, "pads"))
            || auto_pad.is_some_and(|p| p != "NOTSET" && p != "VALID")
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
        match (b.conv.is_empty(), axes[1], axes[at]) {
            (true, Axis::Input(c), Axis::Input(l)) if c != l => {
                let channels_last = c == 2;
                if let Some(d) = self.input_dims("mfsc") {
                    let size = |a: u8| d.get(usize::from(a)).copied().flatten();
                    if size(l).is_some_and(|v| v != bands) || size(c).is_some_and(|v| v != channels)
                    {
                        let shown: Vec<String> = d
                            .iter()
                            .map(|v| v.map_or("N".into(), |v| v.to_string()))
                            .collect();
                        return Err(err(
                            self.path,
                            format!(
                                "input mfsc is [{}]: node {} slides along axis {l} with {channels} \
                                 channels (axis {c}), but the pipeline has {bands} bands and the \
                                 model's first weights want {channels} frames; convert with the \
                                 pipeline the network was trained on",
                                shown.join(", "),
                                Self::name(n)
                            ),
                        ));
                    }
                }
                b.channels_last = Some(channels_last);
            }
            (false, Axis::Channels, Axis::Length) => {}
            _ => {
                return Err(err(
                    self.path,
                    format!(
                        "node {}: its input's axes are {axes:?}; expected the channels, then the \
                         signal",
                        Self::name(n)
                    ),
                ));
            }
        }
        let bias = if n.input.len() > 2 && !n.input[2].is_empty() {
            self.weight(n, 2)?.1
        } else {
            vec![0.0; filters]
        };
        if bias.len() != filters {
            return Err(err(
                self.path,
                format!("node {}: bias length", Self::name(n)),
            ));
        }
        let out: Vec<Axis> = axes
            .iter()
            .enumerate()
            .map(|(i, &a)| match i {
                0 => Axis::Batch,
                1 => Axis::Channels,
                _ if i == at => Axis::Length,
                _ => a,
            })
            .collect();
        b.axes = out;
        b.conv_open = true;
        Ok(FConv {
            channels,
            length,
            filters,
            kernel,
            pool: 1,
            stride: 1,
            w,
            b: bias,
        })
    }

    /// An `Add` right after a `Conv`: its bias, one value per filter along the channel axis.
    fn conv_bias(&self, n: &NodeProto, b: &mut Branch, cur: &str) -> Result<(), ConvertError> {
        let other = usize::from(n.input.first().map(String::as_str) == Some(cur));
        let (dims, v) = self.weight(n, other)?;
        let axes = b.axes.clone();
        let Some(c) = b.conv.last_mut().filter(|_| b.conv_open) else {
            return Err(err(
                self.path,
                format!("node {}: an Add that is no layer's bias", Self::name(n)),
            ));
        };
        // Broadcasting aligns the constant's axes with the tensor's last ones.
        let lead = axes.len().checked_sub(dims.len());
        let along_channels = lead.is_some_and(|lead| {
            dims.iter()
                .enumerate()
                .all(|(i, &d)| d == 1 || (axes[lead + i] == Axis::Channels && d == c.filters))
        });
        if !along_channels || (v.len() != c.filters && v.len() != 1) {
            return Err(err(
                self.path,
                format!(
                    "node {}: {dims:?} is not a bias of {} filters over axes {axes:?}",
                    Self::name(n),
                    c.filters
                ),
            ));
        }
        for (i, bias) in c.b.iter_mut().enumerate() {
            *bias += v[i % v.len()];
        }
        Ok(())
    }

    /// A `MaxPool` of the speech branch: 1-D over the signal axis.
    fn max_pool(&self, n: &NodeProto, b: &mut Branch) -> Result<(), ConvertError> {
        let axes = self.followed(n, b)?.clone();
        let at = self.length_axis(n, &axes)?;
        let Some(c) = b.conv.last_mut() else {
            return Err(err(
                self.path,
                format!("node {}: pooling before any convolution", Self::name(n)),
            ));
        };
        let spatial = axes.len() - 2;
        let k = attr_ints(n, "kernel_shape").unwrap_or_default();
        let s = attr_ints(n, "strides").unwrap_or_else(|| vec![1; spatial]);
        let zeros = attr_ints(n, "pads").is_none_or(|v| v.iter().all(|&x| x == 0));
        let ones = attr_ints(n, "dilations").is_none_or(|v| v.iter().all(|&x| x == 1));
        let singletons_kept = (0..spatial).all(|i| i + 2 == at || k.get(i) == Some(&1));
        if axes[1] != Axis::Channels
            || k.len() != spatial
            || s.len() != spatial
            || !singletons_kept
            || !zeros
            || !ones
            || attr_int(n, "ceil_mode").unwrap_or(0) != 0
        {
            return Err(err(
                self.path,
                format!(
                    "node {}: only 1-D max-pooling without padding, over the signal axis, maps",
                    Self::name(n)
                ),
            ));
        }
        c.pool = k[at - 2].max(1) as usize;
        c.stride = s[at - 2].max(1) as usize;
        b.conv_open = false;
        Ok(())
    }

    /// Walks from tensor `start` until a `Concat` of the data or the graph's output.
    fn walk(
        &self,
        start: &str,
        bands: usize,
    ) -> Result<(Branch, Option<&'a NodeProto>, String), ConvertError> {
        let mut b = Branch::default();
        if start == "mfsc" {
            b.axes = vec![Axis::Batch, Axis::Input(1), Axis::Input(2)];
        }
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
                    if !b.axes.is_empty() && !b.conv.is_empty() {
                        return Err(err(
                            self.path,
                            format!("node {}: a dense layer before the flatten", Self::name(n)),
                        ));
                    }
                    let (mut d, o) = self.dense(n, &cur)?;
                    if let Some(c) = b.conv.last().filter(|_| b.dense.is_empty()) {
                        if d.inputs != c.filters * length {
                            return Err(err(
                                self.path,
                                format!(
                                    "node {}: takes {} inputs, but the convolutions give {} \
                                     filters × {length}",
                                    Self::name(n),
                                    d.inputs,
                                    c.filters
                                ),
                            ));
                        }
                        if b.position_major && d.inputs > 0 {
                            // Keras flattened [length][filters]; the network reads [filters][length].
                            d = super::transposed_columns(&d, length, c.filters);
                        }
                    }
                    b.dense.push((d, false));
                    cur = o;
                    b.conv_open = false;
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
                    b.conv_open = false;
                }
                "Conv" => {
                    let c = self.conv(n, &mut b, length, bands)?;
                    length = c.conv_len();
                    b.conv.push(c);
                }
                "Add" => self.conv_bias(n, &mut b, &cur)?,
                "MaxPool" => {
                    self.max_pool(n, &mut b)?;
                    length = b.conv.last().map_or(length, FConv::pooled_len);
                }
                "Unsqueeze" | "Squeeze" => {
                    let list = self.int_list(n, "axes", 1)?;
                    let axes = self.followed(n, &mut b)?;
                    let unsqueeze = n.op_type == "Unsqueeze";
                    let rank = axes.len()
                        + if unsqueeze {
                            list.as_ref().map_or(0, Vec::len)
                        } else {
                            0
                        };
                    let at = match &list {
                        Some(l) => positions(l, rank),
                        None if !unsqueeze => {
                            Some((0..axes.len()).filter(|&i| axes[i] == Axis::One).collect())
                        }
                        None => None,
                    };
                    let ok = match at {
                        Some(at) if unsqueeze && !at.contains(&0) => {
                            at.iter().for_each(|&i| axes.insert(i, Axis::One));
                            true
                        }
                        Some(at) if !unsqueeze && at.iter().all(|&i| axes[i] == Axis::One) => {
                            at.iter().rev().for_each(|&i| {
                                axes.remove(i);
                            });
                            true
                        }
                        _ => false,
                    };
                    if !ok {
                        return Err(err(
                            self.path,
                            format!(
                                "node {}: axes {list:?} of {axes:?} are not singletons beside the batch",
                                Self::name(n)
                            ),
                        ));
                    }
                }
                "Transpose" => {
                    let perm = attr_ints(n, "perm");
                    let axes = self.followed(n, &mut b)?;
                    // A permutation of 0..rank that keeps the batch first.
                    let moved = perm.as_ref().and_then(|p| {
                        let at = positions(p, axes.len())?;
                        let valid = at.len() == axes.len()
                            && p.first() == Some(&0)
                            && p.iter().all(|&i| i >= 0);
                        valid.then(|| p.iter().map(|&i| axes[i as usize]).collect::<Vec<_>>())
                    });
                    let Some(moved) = moved else {
                        return Err(err(
                            self.path,
                            format!(
                                "node {}: permutation {perm:?} of {axes:?} must keep the batch first",
                                Self::name(n)
                            ),
                        ));
                    };
                    *axes = moved;
                }
                "Flatten" | "Reshape" => {
                    if !b.axes.is_empty() && !b.conv.is_empty() {
                        let order: Vec<Axis> = b.axes[1..]
                            .iter()
                            .copied()
                            .filter(|&a| a != Axis::One)
                            .collect();
                        b.position_major = match order[..] {
                            [Axis::Channels, Axis::Length] => false,
                            [Axis::Length, Axis::Channels] => true,
                            _ => {
                                return Err(err(
                                    self.path,
                                    format!(
                                        "node {}: flattens axes {:?}; expected the filters and the \
                                         signal",
                                        Self::name(n),
                                        b.axes
                                    ),
                                ));
                            }
                        };
                    }
                    b.axes.clear();
                    b.flattened = true;
                    b.conv_open = false;
                }
                "Dropout" | "Identity" => {}
                "Concat" => {
                    if b.position_major && b.dense.is_empty() {
                        return Err(err(
                            self.path,
                            format!(
                                "node {}: a position-major flatten must feed a dense layer",
                                Self::name(n)
                            ),
                        ));
                    }
                    return Ok((b, Some(n), cur));
                }
                other => {
                    return Err(err(
                        self.path,
                        format!(
                            "node {}: operator {other} cannot be mapped (supported: Gemm, MatMul+Add, Conv, \
                             MaxPool, Tanh, Concat, Flatten/Reshape, Transpose/Unsqueeze/Squeeze before \
                             the flatten, Dropout, Identity)",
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
    import_layout(path, bands).map(|(net, _)| net)
}

/// [`import`], and whether the file's `mfsc` input is channels last (`[N, bands, r·Ka]`).
fn import_layout(path: &Path, bands: usize) -> Result<(FloatNet, bool), ConvertError> {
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
    let channels_last = speech
        .as_ref()
        .and_then(|(s, _, _)| s.channels_last)
        .unwrap_or(false);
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
    Ok((net, channels_last))
}

/// An ONNX model run by tract at batch 1: the float reference of `parity` and the benchmarks.
pub struct TractModel {
    plan: TypedRunnableModel<TypedModel>,
    phones_in: Option<usize>,
    /// `(channels, length)` of the `mfsc` input: `(r·Ka, bands)`.
    audio: Option<(usize, usize)>,
    /// The `mfsc` input is `[N, bands, r·Ka]` (Keras): windows are transposed on the way in.
    channels_last: bool,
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
        let (net, channels_last) = import_layout(path, bands)?;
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
                ("mfsc", _, Some((c, l))) if channels_last => f32::fact([1, l, c]).into(),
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
            channels_last,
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
        match self.audio {
            Some((c, l)) if self.channels_last => {
                if audio.len() != c * l {
                    return Err(err(
                        &self.path,
                        format!(
                            "an MFSC window of {} values; the model takes {c} × {l}",
                            audio.len()
                        ),
                    ));
                }
                // [rows][bands] → [bands][rows]
                let t = transpose(audio, c, l);
                inputs.push(Tensor::from_shape(&[1, l, c], &t).map_err(tr)?.into());
            }
            Some((c, l)) => inputs.push(Tensor::from_shape(&[1, c, l], audio).map_err(tr)?.into()),
            None => {}
        }
        let out = self.plan.run(inputs).map_err(tr)?;
        let v = out[0].to_array_view::<f32>().map_err(tr)?;
        Ok(v.iter().copied().collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_lists_count_from_either_end_and_refuse_strays() {
        assert_eq!(positions(&[1, -1], 4), Some(vec![1, 3]));
        assert_eq!(positions(&[-4], 4), Some(vec![0]));
        assert_eq!(positions(&[4], 4), None);
        assert_eq!(positions(&[-5], 4), None);
        assert_eq!(positions(&[2, -2], 4), None, "the same axis twice");
    }

    #[test]
    fn position_major_weights_reorder_to_channel_major() {
        // 2 outputs over length 3 × 2 filters: input index p·2 + f holds 100·o + 10·f + p.
        let w: Vec<f32> = (0..2)
            .flat_map(|o| {
                (0..3).flat_map(move |p| (0..2).map(move |f| (100 * o + 10 * f + p) as f32))
            })
            .collect();
        let d = FDense {
            inputs: 6,
            outputs: 2,
            w,
            b: vec![0.0; 2],
        };
        let t = super::super::transposed_columns(&d, 3, 2).w;
        let want: Vec<f32> = (0..2)
            .flat_map(|o| {
                (0..2).flat_map(move |f| (0..3).map(move |p| (100 * o + 10 * f + p) as f32))
            })
            .collect();
        assert_eq!(t, want);
    }
}
