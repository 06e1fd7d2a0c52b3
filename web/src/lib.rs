//! # speechface-web — the runtime in the browser
//!
//! The no_std runtime built for `wasm32-unknown-unknown`, behind a small C-ABI binding: no
//! wasm-bindgen, no generated glue, so the `.wasm` is built with cargo alone and any JavaScript
//! (or any WebAssembly host) can drive it through `speechface.js` in this folder or by hand.
//! It computes exactly what the device and the host compute: the same MFSC, network and
//! animator code, the same bits (checked by `web/test/node_check.mjs` against `speechface
//! animate`).
//!
//! # The calls
//! One animator per instance. Data goes in and out through two buffers in the module's memory:
//! the *input* (bytes the caller writes after [`sf_input`] sized it) and the *output* (the
//! frames made so far, [`FRAME_FLOATS`] `f32`s each: frame index, phone index, the 36 landmarks'
//! x and y, the 16 ARKit blendshape weights of [`speechface::blendshapes`], then the 15 OVR
//! viseme weights of [`speechface::visemes`]: [`speechface::animator::record`]'s layout).
//!
//! | call | does |
//! |---|---|
//! | `sf_input(len) -> ptr` | sizes the input buffer to `len` bytes and returns where it is |
//! | `sf_load() -> status` | loads the model file in the input buffer (it is copied) and starts an animator |
//! | `sf_push_i16() -> frames` | animates the input buffer's 16-bit little-endian samples; the frames made are appended to the output |
//! | `sf_push_f32() -> frames` | the same for `f32` samples in `[−1, 1]` |
//! | `sf_push_phone(phone, start) -> status` | queues a phone event (models that read phones) |
//! | `sf_finish() -> frames` | ends the signal: the frames still in the lookahead (and resets the animator) |
//! | `sf_output() -> ptr`, `sf_output_frames()`, `sf_clear_output()` | the frames so far |
//! | `sf_set_viewport(scale, x, y)` | places the landmarks (default: the model's 150 px frame) |
//! | `sf_sample_rate()`, `sf_fps()`, `sf_frame_rate()`, `sf_lookahead_ms()`, `sf_reads_phones()` | the loaded model (`sf_fps` its nominal video frame rate, `sf_frame_rate` the frames' rate on the audio's clock: frame `i`'s centre is `(i + ½) / sf_frame_rate()` s) |
//! | `sf_error() -> ptr`, `sf_error_len()` | the last error's message (UTF-8) |
//!
//! A status is 0 for success and negative for an error; counts are never negative. Every call
//! is safe in any order: without a model, pushes return −1 and say why in `sf_error`.
//!
//! Only models whose FFT has 512 points (16 kHz, as all shipped models) are supported: resample
//! the browser's 44.1 or 48 kHz audio to the model's rate first (`Speechface.resample` in
//! `speechface.js`).
#![deny(missing_docs)]

use std::sync::Mutex;

use speechface::animator::{AnimFrame, Animator, Viewport};
use speechface::blendshapes::BlendshapeConfig;
use speechface::model::Model;
use speechface::phones::Phone;
use speechface::visemes::LipVisemes;

/// `f32`s per output frame: index, phone, 2 × 36 landmark coordinates, the blendshapes, the
/// visemes ([`speechface::animator::record`]).
pub const FRAME_FLOATS: usize = speechface::animator::RECORD_FLOATS;

/// The FFT length this binding is built for.
const FFT: usize = 512;

/// A loaded model and its animator. The model's bytes, the model and the workspace are leaked
/// (each load keeps its few hundred KB until the page closes), so that the animator can
/// borrow them for the life of the module without any `unsafe`.
struct Loaded {
    animator: Animator<'static, 'static, FFT>,
    visemes: LipVisemes,
    sample_rate: u32,
    fps: f64,
    /// Frames per second on the audio's clock ([`speechface::mfsc::VideoClock::rate`]).
    frame_rate: f64,
    lookahead_ms: f32,
    reads_phones: bool,
}

struct State {
    input: Vec<u8>,
    output: Vec<f32>,
    error: String,
    loaded: Option<Loaded>,
    config: BlendshapeConfig,
}

static STATE: Mutex<State> = Mutex::new(State {
    input: Vec::new(),
    output: Vec::new(),
    error: String::new(),
    loaded: None,
    config: BlendshapeConfig::DEFAULT,
});

fn state() -> std::sync::MutexGuard<'static, State> {
    // A panic cannot happen while it is held (nothing here panics), but never poison the page.
    STATE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Appends a frame to `out` in the [`FRAME_FLOATS`] layout.
fn record(
    out: &mut Vec<f32>,
    config: &BlendshapeConfig,
    visemes: &mut LipVisemes,
    f: &AnimFrame<'_>,
) {
    out.extend(f.record(config, visemes));
}

/// Sizes the input buffer to `len` bytes (zeroed) and returns its address.
#[unsafe(no_mangle)]
pub extern "C" fn sf_input(len: usize) -> *mut u8 {
    let mut s = state();
    s.input.clear();
    s.input.resize(len, 0);
    s.input.as_mut_ptr()
}

/// Loads the model file in the input buffer: 0, or −1 with the reason in [`sf_error`].
#[unsafe(no_mangle)]
pub extern "C" fn sf_load() -> i32 {
    let mut s = state();
    s.loaded = None;
    let bytes: &'static [u8] = Box::leak(s.input.clone().into_boxed_slice());
    let model = match Model::from_bytes(bytes) {
        Ok(m) => &*Box::leak(Box::new(m)),
        Err(e) => {
            s.error = format!("the model file is refused: {e}");
            return -1;
        }
    };
    let req = Animator::<FFT>::requirements(model);
    let workspace: &'static mut [u32] =
        Box::leak(vec![0u32; req.workspace_words].into_boxed_slice());
    match Animator::<FFT>::new(model, workspace) {
        Ok(animator) => {
            let cfg = model.mfsc_config();
            s.loaded = Some(Loaded {
                animator,
                visemes: LipVisemes::new(s.config, model.clock().rate()),
                sample_rate: cfg.sample_rate,
                fps: f64::from(cfg.fps),
                frame_rate: model.clock().rate(),
                lookahead_ms: req.lookahead_ms,
                reads_phones: model.arch().uses_phones(),
            });
            s.output.clear();
            s.error.clear();
            0
        }
        Err(e) => {
            s.error = format!(
                "the model cannot run here ({e}); this build runs models with a {FFT}-point FFT \
                 (16 kHz, as the shipped models)"
            );
            -1
        }
    }
}

fn no_model(s: &mut State) -> i32 {
    s.error = "no model: call sf_load first".into();
    -1
}

/// `f` on the loaded animator, the input buffer and the output (−1 without a model).
fn with_animator(
    f: impl FnOnce(&mut Animator<'static, 'static, FFT>, &[u8], &mut dyn FnMut(&AnimFrame<'_>)) -> usize,
) -> i32 {
    let mut guard = state();
    let s = &mut *guard;
    let Some(l) = s.loaded.as_mut() else {
        return no_model(s);
    };
    let (out, config, visemes) = (&mut s.output, &s.config, &mut l.visemes);
    let n = f(&mut l.animator, &s.input, &mut |frame| {
        record(out, config, visemes, frame)
    });
    i32::try_from(n).unwrap_or(i32::MAX)
}

/// Animates the input buffer as 16-bit little-endian PCM: the number of frames appended to the
/// output (−1 without a model).
#[unsafe(no_mangle)]
pub extern "C" fn sf_push_i16() -> i32 {
    with_animator(|a, input, on_frame| {
        let samples: Vec<i16> = input
            .chunks_exact(2)
            .map(|b| i16::from_le_bytes([b[0], b[1]]))
            .collect();
        a.push_i16(&samples, on_frame)
    })
}

/// Animates the input buffer as little-endian `f32` samples: as [`sf_push_i16`].
#[unsafe(no_mangle)]
pub extern "C" fn sf_push_f32() -> i32 {
    with_animator(|a, input, on_frame| {
        let samples: Vec<f32> = input
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        a.push_f32(&samples, on_frame)
    })
}

/// Queues phone `phone` (an index of `speechface::phones`) starting at `start` seconds: 0, or
/// −1 with the reason in [`sf_error`].
#[unsafe(no_mangle)]
pub extern "C" fn sf_push_phone(phone: u32, start: f64) -> i32 {
    let mut guard = state();
    let s = &mut *guard;
    let Some(l) = s.loaded.as_mut() else {
        return no_model(s);
    };
    let Some(p) = Phone::from_index(phone as usize) else {
        s.error = format!("phone index {phone} is not in the 41-phone inventory");
        return -1;
    };
    match l.animator.push_phone(p, start) {
        Ok(()) => 0,
        Err(e) => {
            s.error = format!("phone event refused: {e}");
            -1
        }
    }
}

/// Ends the signal: the number of frames appended (−1 without a model). The animator is then
/// ready for a new signal.
#[unsafe(no_mangle)]
pub extern "C" fn sf_finish() -> i32 {
    let n = with_animator(|a, _, on_frame| a.finish(on_frame));
    if let Some(l) = state().loaded.as_mut() {
        l.visemes.reset();
    }
    n
}

/// Where the output frames are (valid until the next call that makes frames).
#[unsafe(no_mangle)]
pub extern "C" fn sf_output() -> *const f32 {
    state().output.as_ptr()
}

/// Frames in the output.
#[unsafe(no_mangle)]
pub extern "C" fn sf_output_frames() -> usize {
    state().output.len() / FRAME_FLOATS
}

/// `f32`s per output frame ([`FRAME_FLOATS`]).
#[unsafe(no_mangle)]
pub extern "C" fn sf_frame_floats() -> usize {
    FRAME_FLOATS
}

/// Empties the output.
#[unsafe(no_mangle)]
pub extern "C" fn sf_clear_output() {
    state().output.clear();
}

/// Places the landmarks of the frames that follow: `scale` times the model's frame, then
/// offset by (`x`, `y`) px. The blendshapes do not depend on it.
#[unsafe(no_mangle)]
pub extern "C" fn sf_set_viewport(scale: f32, x: f32, y: f32) {
    if let Some(l) = state().loaded.as_mut() {
        l.animator.set_viewport(Viewport { scale, x, y });
    }
}

/// The loaded model's sample rate (0 without one).
#[unsafe(no_mangle)]
pub extern "C" fn sf_sample_rate() -> u32 {
    state().loaded.as_ref().map_or(0, |l| l.sample_rate)
}

/// The loaded model's nominal video frame rate (0 without one).
#[unsafe(no_mangle)]
pub extern "C" fn sf_fps() -> f64 {
    state().loaded.as_ref().map_or(0.0, |l| l.fps)
}

/// The loaded model's frames per second on the audio's clock, `R / (r·H)` (0 without one):
/// `sf_fps()` where `r·H` divides the sample rate (25 at 16 kHz and 25 fps), else close to it
/// (60.150… at 16 kHz for 60 fps). Frame `i`'s centre is `(i + ½) / sf_frame_rate()` seconds.
#[unsafe(no_mangle)]
pub extern "C" fn sf_frame_rate() -> f64 {
    state().loaded.as_ref().map_or(0.0, |l| l.frame_rate)
}

/// The loaded model's lookahead in ms: how long after its audio a frame comes out.
#[unsafe(no_mangle)]
pub extern "C" fn sf_lookahead_ms() -> f32 {
    state().loaded.as_ref().map_or(0.0, |l| l.lookahead_ms)
}

/// 1 when the loaded model reads phone events, else 0.
#[unsafe(no_mangle)]
pub extern "C" fn sf_reads_phones() -> u32 {
    state()
        .loaded
        .as_ref()
        .map_or(0, |l| u32::from(l.reads_phones))
}

/// The last error's message, UTF-8 ([`sf_error_len`] bytes).
#[unsafe(no_mangle)]
pub extern "C" fn sf_error() -> *const u8 {
    state().error.as_ptr()
}

/// The length of [`sf_error`]'s message in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn sf_error_len() -> usize {
    state().error.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use speechface::visemes;

    /// Writes `bytes` into the input buffer as a caller does.
    fn put(bytes: &[u8]) {
        let mut s = state();
        s.input.clear();
        s.input.extend_from_slice(bytes);
    }

    fn error() -> String {
        state().error.clone()
    }

    /// One test, as the module has one state.
    #[test]
    fn the_binding_animates_as_the_runtime_does_and_names_its_errors() {
        assert_eq!(sf_push_i16(), -1);
        assert!(error().contains("sf_load"), "{}", error());
        put(b"not a model");
        assert_eq!(sf_load(), -1);
        assert!(error().contains("refused"), "{}", error());

        let model_bytes = include_bytes!("../../models/tiny-audio-live.sfm");
        put(model_bytes);
        assert_eq!(sf_load(), 0);
        assert_eq!(sf_sample_rate(), 16_000);
        // 640 samples a frame: the audio's clock is the nominal 25 fps exactly.
        assert_eq!((sf_fps(), sf_frame_rate()), (25.0, 25.0));
        assert_eq!(sf_lookahead_ms(), 57.5);
        assert_eq!(sf_reads_phones(), 0);
        // A tone in uneven pushes, then the end.
        let tone: Vec<i16> = (0..8000)
            .map(|n| (6000.0 * ((n as f32) * 0.05).sin() * ((n as f32) * 0.001).sin()) as i16)
            .collect();
        let mut frames = 0;
        for chunk in tone.chunks(777) {
            let b: Vec<u8> = chunk.iter().flat_map(|v| v.to_le_bytes()).collect();
            put(&b);
            let n = sf_push_i16();
            assert!(n >= 0);
            frames += n as usize;
        }
        frames += sf_finish() as usize;
        assert_eq!(frames, 13, "⌈8000 / 640⌉ frames at 25 fps");
        assert_eq!(sf_output_frames(), 13);
        // The same as the runtime directly.
        let model = Model::from_bytes(model_bytes).unwrap();
        let req = Animator::<FFT>::requirements(&model);
        let mut ws = vec![0u32; req.workspace_words];
        let mut a = Animator::<FFT>::new(&model, &mut ws).unwrap();
        let mut want = Vec::new();
        let config = BlendshapeConfig::default();
        let mut v = LipVisemes::new(config, 25.0);
        a.push_i16(&tone, |f| record(&mut want, &config, &mut v, f));
        a.finish(|f| record(&mut want, &config, &mut v, f));
        let got = state().output.clone();
        assert_eq!(got.len(), 13 * FRAME_FLOATS);
        assert!(
            got.iter()
                .zip(&want)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        // The visemes are there: weights summing to 1, the start rest.
        let vis = |frame: usize| {
            &got[(frame + 1) * FRAME_FLOATS - visemes::COUNT..(frame + 1) * FRAME_FLOATS]
        };
        assert!((vis(5).iter().sum::<f32>() - 1.0).abs() < 1e-5);
        let start = vis(0);
        assert!(
            start[0] > 0.5 && start[1] == 0.0,
            "rest (sil), not PP, before the lips open: {start:?}"
        );
        // After `sf_finish` a new signal starts afresh (animator and visemes): the same frames.
        sf_clear_output();
        let b: Vec<u8> = tone.iter().flat_map(|v| v.to_le_bytes()).collect();
        put(&b);
        assert_eq!(sf_push_i16() + sf_finish(), 13);
        let again: Vec<f32> = state().output.clone();
        assert!(
            again
                .iter()
                .zip(&got)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        sf_clear_output();
        assert_eq!(sf_output_frames(), 0);
        assert_eq!(sf_push_phone(99, 0.0), -1);
        assert!(error().contains("99"));

        // A model that reads phones: events pushed before the audio that reaches them.
        let mm_bytes = include_bytes!("../../models/tiny-multimodal.sfm");
        put(mm_bytes);
        assert_eq!(sf_load(), 0);
        assert_eq!(sf_reads_phones(), 1);
        let events = [(39u32, 0.0), (15, 0.1), (17, 0.18), (26, 0.3), (0, 0.4)];
        for &(p, t) in &events {
            assert_eq!(sf_push_phone(p, t), 0);
        }
        assert_eq!(sf_push_phone(0, 0.2), -1, "out of order");
        assert!(error().contains("refused"), "{}", error());
        let b: Vec<u8> = tone.iter().flat_map(|v| v.to_le_bytes()).collect();
        put(&b);
        let n = sf_push_i16() + sf_finish();
        assert_eq!(n, 13);
        let model = Model::from_bytes(mm_bytes).unwrap();
        let req = Animator::<FFT>::requirements(&model);
        let mut ws = vec![0u32; req.workspace_words];
        let mut a = Animator::<FFT>::new(&model, &mut ws).unwrap();
        for &(p, t) in &events {
            a.push_phone(Phone::from_index(p as usize).unwrap(), t)
                .unwrap();
        }
        let mut want = Vec::new();
        let mut v = LipVisemes::new(config, 25.0);
        a.push_i16(&tone, |f| record(&mut want, &config, &mut v, f));
        a.finish(|f| record(&mut want, &config, &mut v, f));
        let got = state().output.clone();
        assert_eq!(got.len(), want.len());
        assert!(
            got.iter()
                .zip(&want)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        // The phones reach the frames: the one at 0.3 s is p (index 26).
        assert_eq!(got[7 * FRAME_FLOATS + 1], 26.0);
    }
}
