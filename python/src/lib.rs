//! # speechface for Python — the native module `speechface._speechface`
//!
//! The runtime (and, for `convert` and `parity`, the host tools with ONNX import) behind PyO3.
//! The Python package (`python/speechface/__init__.py`) wraps it with NumPy arrays; this module
//! deals in bytes only, so it needs no NumPy at build time:
//!
//! - frames come back as little-endian `f32`s, [`FRAME_FLOATS`] per frame: frame index, phone
//!   index, the 36 landmarks' x and y, the 16 ARKit blendshape weights, the 15 OVR viseme
//!   weights — the layout of the WebAssembly binding (`web/src/lib.rs`), computed by the same
//!   runtime calls, so the browser, Python, the CLI and a device give the same bits;
//! - an [`Animator`] owns its model and state on a thread of its own (the runtime's animator
//!   borrows its model and workspace; a thread owns both without `unsafe` and without leaking
//!   them), and each call waits for that thread's answer with the GIL released.
#![deny(missing_docs)]

use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use speechface::animator::{AnimFrame, Animator as RtAnimator, Viewport};
use speechface::blendshapes::{self, BlendshapeConfig};
use speechface::model::Model as RtModel;
use speechface::phones::Phone;
use speechface::visemes::{self, LipVisemes};

/// `f32`s per frame: index, phone, 2 × 36 landmark coordinates, the blendshapes, the visemes
/// ([`speechface::animator::record`]).
pub const FRAME_FLOATS: usize = speechface::animator::RECORD_FLOATS;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Appends a frame in the [`FRAME_FLOATS`] layout.
fn record(out: &mut Vec<f32>, lips: &mut LipVisemes, f: &AnimFrame<'_>) {
    out.extend(f.record(&BlendshapeConfig::DEFAULT, lips));
}

fn to_bytes(floats: &[f32]) -> Vec<u8> {
    floats.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A model file, checked: its bytes and what it says about itself.
#[pyclass(module = "speechface._speechface", frozen)]
struct Model {
    bytes: Vec<u8>,
    #[pyo3(get)]
    name: String,
    #[pyo3(get)]
    sample_rate: u32,
    #[pyo3(get)]
    fps: f64,
    /// Frames per second on the audio's clock, `R / (r·H)` (frame times use it).
    #[pyo3(get)]
    frame_rate: f64,
    #[pyo3(get)]
    lookahead_ms: f32,
    #[pyo3(get)]
    reads_phones: bool,
    #[pyo3(get)]
    precision: String,
    #[pyo3(get)]
    parameters: u64,
}

#[pymethods]
impl Model {
    /// Checks model bytes (`where_` names their origin in errors).
    #[new]
    fn new(bytes: Vec<u8>, where_: &str) -> PyResult<Model> {
        let mut model = {
            let m = RtModel::from_bytes(&bytes)
                .map_err(|e| value_error(format!("{where_}: the model file is refused: {e}")))?;
            let req = speechface_host::convert::runtime::requirements(&m)
                .map_err(|e| value_error(format!("{where_}: {e}")))?;
            let cfg = m.mfsc_config();
            Model {
                name: m.name().to_owned(),
                sample_rate: cfg.sample_rate,
                fps: f64::from(cfg.fps),
                frame_rate: m.clock().rate(),
                lookahead_ms: req.lookahead_ms,
                reads_phones: m.arch().uses_phones(),
                precision: format!("{:?}", m.precision()).to_lowercase(),
                parameters: m.dims().parameters as u64,
                bytes: Vec::new(),
            }
        };
        model.bytes = bytes;
        Ok(model)
    }
}

enum Cmd {
    I16(Vec<i16>),
    F32(Vec<f32>),
    Phone(Phone, f64),
    Viewport(Viewport),
    Finish,
}

/// The animator's thread: owns the model, the workspace and the animator. If it cannot start
/// one, every command is answered with the reason.
fn serve(bytes: Vec<u8>, fps: f64, rx: Receiver<Cmd>, tx: Sender<Result<Vec<f32>, String>>) {
    let refused = match RtModel::from_bytes(&bytes) {
        Ok(model) => speechface::with_fft_len!(model.geometry().fft_len, N => {
            let req = RtAnimator::<N>::requirements(&model);
            let mut ws = vec![0u32; req.workspace_words];
            match RtAnimator::<N>::new(&model, &mut ws) {
                Ok(anim) => {
                    let lips = LipVisemes::new(BlendshapeConfig::DEFAULT, fps);
                    animate_commands(anim, lips, &rx, &tx);
                    return;
                }
                Err(e) => e.to_string(),
            }
        })
        .unwrap_or_else(|| "the model's FFT length is not supported".into()),
        Err(e) => e.to_string(),
    };
    for _ in &rx {
        let _ = tx.send(Err(refused.clone()));
    }
}

/// Answers each command with the frames it made, until the caller goes.
fn animate_commands<const N: usize>(
    mut anim: RtAnimator<'_, '_, N>,
    mut lips: LipVisemes,
    rx: &Receiver<Cmd>,
    tx: &Sender<Result<Vec<f32>, String>>,
) {
    for cmd in rx {
        let mut out = Vec::new();
        let reply = match cmd {
            Cmd::I16(s) => {
                anim.push_i16(&s, |f| record(&mut out, &mut lips, f));
                Ok(out)
            }
            Cmd::F32(s) => {
                anim.push_f32(&s, |f| record(&mut out, &mut lips, f));
                Ok(out)
            }
            Cmd::Phone(p, t) => anim
                .push_phone(p, t)
                .map(|()| out)
                .map_err(|e| format!("phone event refused: {e}")),
            Cmd::Viewport(v) => {
                anim.set_viewport(v);
                Ok(out)
            }
            Cmd::Finish => {
                anim.finish(|f| record(&mut out, &mut lips, f));
                lips.reset();
                Ok(out)
            }
        };
        if tx.send(reply).is_err() {
            break;
        }
    }
}

struct Worker {
    tx: Option<Sender<Cmd>>,
    rx: Receiver<Result<Vec<f32>, String>>,
    thread: Option<JoinHandle<()>>,
}

impl Drop for Worker {
    fn drop(&mut self) {
        drop(self.tx.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The streaming animator of one model: samples and phone events in, frames out.
#[pyclass(module = "speechface._speechface", frozen)]
struct Animator {
    worker: Mutex<Worker>,
}

impl Animator {
    fn ask(&self, py: Python<'_>, cmd: Cmd) -> PyResult<Py<PyBytes>> {
        let floats = py.allow_threads(|| {
            let w = self.worker.lock().unwrap_or_else(|e| e.into_inner());
            let tx = w.tx.as_ref().ok_or("the animator is closed")?;
            tx.send(cmd)
                .map_err(|_| "the animator's thread has stopped")?;
            w.rx.recv()
                .map_err(|_| "the animator's thread has stopped".to_owned())?
                .map_err(|e| e.to_owned())
        });
        let floats = floats.map_err(|e: String| PyRuntimeError::new_err(e))?;
        Ok(PyBytes::new(py, &to_bytes(&floats)).unbind())
    }
}

#[pymethods]
impl Animator {
    /// A new animator for `model`.
    #[new]
    fn new(model: &Model) -> PyResult<Animator> {
        let (tx, cmd_rx) = channel();
        let (reply_tx, rx) = channel();
        let (bytes, fps) = (model.bytes.clone(), model.frame_rate);
        let thread = std::thread::Builder::new()
            .name("speechface-animator".into())
            .spawn(move || serve(bytes, fps, cmd_rx, reply_tx))
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start the animator: {e}")))?;
        Ok(Animator {
            worker: Mutex::new(Worker {
                tx: Some(tx),
                rx,
                thread: Some(thread),
            }),
        })
    }

    /// Pushes 16-bit little-endian PCM bytes: the frames they complete.
    fn push_i16(&self, py: Python<'_>, pcm: &[u8]) -> PyResult<Py<PyBytes>> {
        if !pcm.len().is_multiple_of(2) {
            return Err(value_error("16-bit samples come in pairs of bytes"));
        }
        let s = pcm
            .chunks_exact(2)
            .map(|b| i16::from_le_bytes([b[0], b[1]]))
            .collect();
        self.ask(py, Cmd::I16(s))
    }

    /// Pushes little-endian `f32` bytes (samples in `[-1, 1]`): the frames they complete.
    fn push_f32(&self, py: Python<'_>, pcm: &[u8]) -> PyResult<Py<PyBytes>> {
        if !pcm.len().is_multiple_of(4) {
            return Err(value_error("f32 samples come in fours of bytes"));
        }
        let s = pcm
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        self.ask(py, Cmd::F32(s))
    }

    /// Queues a phone (by name) starting at `start` seconds.
    fn push_phone(&self, py: Python<'_>, phone: &str, start: f64) -> PyResult<()> {
        let p = Phone::parse(phone).ok_or_else(|| {
            value_error(format!(
                "{phone:?} is not one of the 41 phones (speechface.PHONES)"
            ))
        })?;
        self.ask(py, Cmd::Phone(p, start)).map(drop)
    }

    /// Places the landmarks of the frames that follow: `scale` × the model's frame + (x, y).
    fn set_viewport(&self, py: Python<'_>, scale: f32, x: f32, y: f32) -> PyResult<()> {
        self.ask(py, Cmd::Viewport(Viewport { scale, x, y }))
            .map(drop)
    }

    /// Ends the signal: the frames still in the lookahead; then ready for a new signal.
    fn finish(&self, py: Python<'_>) -> PyResult<Py<PyBytes>> {
        self.ask(py, Cmd::Finish)
    }
}

/// A WAV file (and its phone alignment) through the runtime as `speechface animate` runs it:
/// the frames' bytes.
#[pyfunction]
#[pyo3(signature = (model, wav, phones=None))]
fn animate(
    py: Python<'_>,
    model: &Model,
    wav: PathBuf,
    phones: Option<PathBuf>,
) -> PyResult<Py<PyBytes>> {
    let floats = py.allow_threads(|| -> Result<Vec<f32>, String> {
        use speechface_host::convert::runtime;
        use speechface_host::io::{labels, wav as wavs};
        let m = RtModel::from_bytes(&model.bytes).map_err(|e| e.to_string())?;
        let audio = wavs::read(&wav).map_err(|e| e.to_string())?;
        let events = match &phones {
            Some(p) => runtime::events(&labels::read_any(p).map_err(|e| e.to_string())?),
            None if m.arch().uses_phones() => {
                return Err(format!(
                    "{}: the model reads phones: pass `phones=` (an alignment: .lab, .TextGrid, .tsv)",
                    wav.display()
                ));
            }
            None => Vec::new(),
        };
        let chunk = (model.sample_rate / 100).max(1) as usize;
        let frames = runtime::animate(&m, &audio, &events, Viewport::IDENTITY, chunk, |_| {})
            .map_err(|e| e.to_string())?;
        let mut out = Vec::with_capacity(frames.len() * FRAME_FLOATS);
        for f in &frames {
            out.extend(f.record());
        }
        Ok(out)
    });
    let floats = floats.map_err(value_error)?;
    Ok(PyBytes::new(py, &to_bytes(&floats)).unbind())
}

/// `speechface convert`: a run folder or ONNX file and its pipeline → (model bytes, report JSON).
#[pyfunction]
#[pyo3(signature = (input, pipeline, quant="int8", calibrate=None, calibration_frames=4000, name="speechface model", colour=false))]
#[allow(clippy::too_many_arguments)]
fn convert(
    py: Python<'_>,
    input: PathBuf,
    pipeline: PathBuf,
    quant: &str,
    calibrate: Option<PathBuf>,
    calibration_frames: usize,
    name: &str,
    colour: bool,
) -> PyResult<(Py<PyBytes>, String)> {
    use speechface_host::convert::{self, ConvertJob, Quant};
    let quant = match quant {
        "int8" => Quant::Int8,
        "f32" => Quant::F32,
        other => return Err(value_error(format!("quant {other:?}: \"int8\" or \"f32\""))),
    };
    let job = ConvertJob {
        input,
        pipeline,
        quant,
        calibrate,
        calibration_frames,
        name: name.to_owned(),
        colour,
    };
    let done = py.allow_threads(|| convert::run(&job).map_err(|e| e.to_string()));
    let c = done.map_err(value_error)?;
    let report = serde_json::to_string(&c.report).map_err(value_error)?;
    Ok((PyBytes::new(py, &c.bytes).unbind(), report))
}

/// `speechface parity`: a model file against its float reference (ONNX) on data → report JSON.
#[pyfunction]
fn parity(
    py: Python<'_>,
    model: PathBuf,
    reference: PathBuf,
    data: Vec<PathBuf>,
) -> PyResult<String> {
    let done = py.allow_threads(|| {
        speechface_host::parity::run(&model, &reference, &data).map_err(|e| e.to_string())
    });
    let r = done.map_err(value_error)?;
    serde_json::to_string(&r).map_err(value_error)
}

/// The native module.
#[pymodule]
fn _speechface(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Animator>()?;
    m.add_function(wrap_pyfunction!(animate, m)?)?;
    m.add_function(wrap_pyfunction!(convert, m)?)?;
    m.add_function(wrap_pyfunction!(parity, m)?)?;
    m.add("FRAME_FLOATS", FRAME_FLOATS)?;
    m.add("BLENDSHAPES", blendshapes::NAMES.to_vec())?;
    m.add("VISEMES", visemes::NAMES.to_vec())?;
    let phones: Vec<&str> = (0..speechface::phones::PHONE_COUNT)
        .filter_map(Phone::from_index)
        .map(|p| p.name())
        .collect();
    m.add("PHONES", phones)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
