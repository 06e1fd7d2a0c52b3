//! `speechface animate`: a WAV file (and its phones) through the device runtime, to landmark
//! files, an animation and a plot.
//!
//! The audio goes through [`speechface::animator::Animator`] in chunks of 10 ms, phone events
//! pushed before the audio that reaches them, exactly as on a device; the model runs int8 (or,
//! with `f32`, the runtime's float path on the same weights, see [`crate::convert::to_f32`]).
//!
//! Outputs in the output folder:
//! - `landmarks.csv`: `frame,time,x0,y0,…,x35,y35`, time in seconds at the frame's centre;
//! - `landmarks.json`: the same with the phone, PCA parameters, blendshape weights and
//!   frame-by-frame viseme weights ([`speechface::visemes`], with the strongest as `viseme`) of
//!   each frame, and the model, input and timing;
//! - `blendshapes.csv`: `frame,time,jawOpen,…,mouthUpperUpRight`, the ARKit mouth and jaw
//!   weights in `[0, 1]` ([`speechface::blendshapes`], computed by the runtime);
//! - `animation.gif` (and `animation.mp4` with the audio, where `ffmpeg` is installed): the
//!   lower face as outlines, with the time, phone and viseme;
//! - `pca.png`: the PCA parameters and the inner-lip gap over time, phones marked;
//! - `visemes.csv` when asked for (`--visemes phones|landmarks|stream`, [`crate::animate::visemes`]).
//!
//! # This stage
//! Stage 6 of the host tools, animation output: this command, with its pictures ([`render`]),
//! plots ([`plot`]) and visemes ([`visemes`]); the bundled demo ([`demo`]); live output to
//! avatar apps ([`live`]); measurements on real speech ([`speech_eval`]) and against lookahead
//! ([`lookahead`]); and model cards ([`card`]).

pub mod card;
pub mod demo;
pub mod live;
pub mod lookahead;
pub mod plot;
pub mod render;
pub mod speech_eval;
pub mod visemes;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use speechface::animator::Viewport;
use speechface::landmarks::{INNER_LIP_BOTTOM, INNER_LIP_TOP, LANDMARK_COUNT};
use speechface::mfsc::VideoClock;
use speechface::model::{Model, Precision};
use speechface::phones::Phone;

use crate::Error;
use crate::convert::runtime::{self, AnimatedFrame};
use crate::io::labels::{self, PhoneSegment};
use crate::io::wav;
use render::{Canvas, Picture};
use visemes::Source;

/// The shipped audio-only model, suggested when phones are missing.
pub const AUDIO_ONLY_MODEL: &str = "models/tiny-audio.sfm";

/// What to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// Phone alignment (TextGrid, .lab, .tsv, .segs).
    pub phones: Option<PathBuf>,
    /// Run the runtime's float path (int8 models are dequantised).
    pub f32: bool,
    /// The MFSC front-end: `f32`, or the integer one of cores without an FPU.
    pub front_end: runtime::FrontEnd,
    /// Write `visemes.csv` from this source.
    pub visemes: Option<Source>,
    /// Size of the landmarks' frame, px (the model's is 150 × 150).
    pub frame: (f32, f32),
    /// Samples per push (default 10 ms).
    pub chunk: Option<usize>,
    /// Skip the GIF and MP4.
    pub no_video: bool,
    /// `ffmpeg` to use (default: the one on `PATH`, if any).
    pub ffmpeg: Option<PathBuf>,
    /// Width of the animation, px.
    pub video_width: u32,
    /// Progress bars.
    pub progress: bool,
    /// Return every frame in [`Outputs::frames`] (the library's default). Without it, [`run`]
    /// streams: the CSV and JSON are written as frames come and only what the plot needs is
    /// kept — unless the video or `--visemes landmarks`, which read every frame's landmarks,
    /// are asked for.
    pub keep_frames: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            phones: None,
            f32: false,
            front_end: runtime::FrontEnd::F32,
            visemes: None,
            frame: (150.0, 150.0),
            chunk: None,
            no_video: false,
            ffmpeg: None,
            video_width: 320,
            progress: false,
            keep_frames: true,
        }
    }
}

/// What was made.
#[derive(Debug, Clone)]
pub struct Outputs {
    /// The frames.
    pub frames: Vec<AnimatedFrame>,
    /// Video frames per second on the audio's clock, `R / (r·H)`: the model's nominal rate
    /// where `r·H` divides the sample rate `R`, else close to it (60.150… for 60 fps at 16 kHz).
    pub fps: f64,
    /// Audio length, s.
    pub audio_seconds: f64,
    /// Time the runtime took over the whole file, s.
    pub runtime_seconds: f64,
    /// Precision that ran.
    pub precision: &'static str,
    /// Lookahead of the animator, ms.
    pub lookahead_ms: f32,
    /// `landmarks.csv`.
    pub csv: PathBuf,
    /// `landmarks.json`.
    pub json: PathBuf,
    /// `blendshapes.csv`.
    pub blendshapes: PathBuf,
    /// `pca.png`.
    pub plot: PathBuf,
    /// `animation.gif`, unless `no_video`.
    pub gif: Option<PathBuf>,
    /// `animation.mp4`, where `ffmpeg` ran.
    pub mp4: Option<PathBuf>,
    /// Why there is no MP4.
    pub mp4_note: Option<String>,
    /// `visemes.csv`, when asked for.
    pub visemes: Option<PathBuf>,
    /// Things the user should know (phones given to an audio-only model, …).
    pub notes: Vec<String>,
    /// Frames made (all of them, also when [`Outputs::frames`] is not kept).
    pub frame_count: usize,
}

#[derive(Serialize)]
struct JsonFrame<'a> {
    frame: u64,
    time: f64,
    phone: &'a str,
    pca: &'a [f32],
    landmarks: &'a [[f32; 2]],
    blendshapes: Named<'a, { speechface::blendshapes::COUNT }>,
    /// The runtime's frame-by-frame visemes (as the browser and devices compute them).
    visemes: Named<'a, { speechface::visemes::COUNT }>,
    viseme: &'a str,
}

/// Weights as a JSON object keyed by their names (blendshapes' ARKit names, visemes' OVR
/// names), in their order.
struct Named<'a, const N: usize>(&'static [&'static str; N], &'a [f32; N]);

impl<const N: usize> Serialize for Named<'_, N> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap as _;
        let mut m = s.serialize_map(Some(N))?;
        for (name, v) in self.0.iter().zip(self.1) {
            m.serialize_entry(name, v)?;
        }
        m.end()
    }
}

#[derive(Serialize)]
struct JsonOut<'a> {
    format: &'static str,
    model: &'a str,
    model_file: String,
    precision: &'static str,
    audio: String,
    sample_rate: u32,
    phones: Option<String>,
    fps: f64,
    frame_px: [f32; 2],
    lookahead_ms: f32,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_owned(),
        source,
    }
}

/// What the runtime made of a clip, before anything is written.
#[derive(Debug, Clone)]
pub struct Computed {
    /// The frames (empty when streamed without keeping them: see [`Options::keep_frames`]).
    pub frames: Vec<AnimatedFrame>,
    /// Each frame's centre time, s.
    pub times: Vec<f64>,
    /// Each frame's inner-lip gap in the model's frame, px.
    pub gap: Vec<f64>,
    /// Each frame's PCA parameters, one after the other (`pca.len() / times.len()` each).
    pub pca: Vec<f32>,
    /// The phone shown with each frame: the model's own for models that read phones, the
    /// labels' otherwise.
    pub shown: Vec<Phone>,
    /// The phone labels, when given.
    pub segments: Option<Vec<PhoneSegment>>,
    /// Viseme weights per frame, when asked for.
    pub visemes: Option<Vec<visemes::Weights>>,
    /// The model's name.
    pub model: String,
    /// Precision that ran.
    pub precision: &'static str,
    /// Lookahead of the animator, ms.
    pub lookahead_ms: f32,
    /// Video frames per second on the audio's clock (as [`Outputs::fps`]).
    pub fps: f64,
    /// The video frames' clock.
    pub clock: VideoClock,
    /// Audio sample rate, Hz.
    pub sample_rate: u32,
    /// Audio length, s.
    pub audio_seconds: f64,
    /// Time the runtime took over the whole file, s.
    pub runtime_seconds: f64,
    /// Where the model's frame sits in the output frame.
    pub viewport: Viewport,
    /// Things the user should know.
    pub notes: Vec<String>,
}

/// Runs `model` (the bytes of `model_path`) over `input`, as [`run`] does, without writing.
pub fn compute(
    model_bytes: &[u8],
    model_path: &Path,
    input: &Path,
    opts: &Options,
) -> Result<Computed, Error> {
    compute_with(model_bytes, model_path, input, opts, |_, _, _, _| Ok(()))
}

/// What the JSON says before its frames.
#[derive(Debug, Clone)]
struct Head {
    model: String,
    precision: &'static str,
    sample_rate: u32,
    fps: f64,
    clock: VideoClock,
    lookahead_ms: f32,
}

/// [`compute`], handing each frame (with the phone shown) to `sink` as it comes.
fn compute_with(
    model_bytes: &[u8],
    model_path: &Path,
    input: &Path,
    opts: &Options,
    mut sink: impl FnMut(&Head, &AnimatedFrame, Phone, Option<&visemes::Weights>) -> Result<(), Error>,
) -> Result<Computed, Error> {
    let stored = runtime::open(model_path, model_bytes)?;
    let f32_bytes;
    let model: Model<'_> = if opts.f32 && stored.precision() == Precision::Int8 {
        f32_bytes = crate::convert::to_f32(&stored).map_err(|source| Error::Convert {
            path: model_path.to_owned(),
            source,
        })?;
        runtime::open(model_path, &f32_bytes)?
    } else {
        stored
    };
    let precision = match model.precision() {
        Precision::Int8 => "int8",
        Precision::F32 => "f32",
    };
    let mut notes = Vec::new();
    if !opts.f32 && model.precision() == Precision::F32 {
        notes.push("the model is stored in f32: the float path ran".to_owned());
    }
    let arch = model.arch();
    let segments: Option<Vec<PhoneSegment>> = match &opts.phones {
        Some(p) => Some(labels::read_any(p)?),
        None if arch.uses_phones() => {
            return Err(Error::NeedsPhones {
                path: model_path.to_owned(),
                arch: arch.name(),
                audio_only: AUDIO_ONLY_MODEL.to_owned(),
            });
        }
        None => None,
    };
    if segments.is_some() && !arch.uses_phones() {
        notes.push(format!(
            "the {} model does not read phones: they are shown, not used",
            arch.name()
        ));
    }
    // Streamed: only the frames are kept, never the whole recording.
    let reader = wav::Reader::open(input)?;
    let sample_rate = reader.sample_rate();
    let samples = reader.declared();
    let audio_seconds = samples as f64 / f64::from(sample_rate);
    // (A recording at another rate is refused as such by the runtime, first.)
    let same_rate = sample_rate == model.mfsc_config().sample_rate;
    if let (Some(segs), Some(path), true) = (&segments, &opts.phones, same_rate) {
        // Labels of another recording, or in the wrong unit: say so, not "too many phone
        // events waiting" from the animator.
        let seconds = audio_seconds;
        if let Some(s) = segs.iter().find(|s| s.start > seconds + 0.5) {
            return Err(Error::Labels(labels::LabelError {
                path: path.clone(),
                line: 0,
                message: format!(
                    "phone `{}` at {:.3} s starts after the audio ends ({seconds:.3} s, {}): are \
                     these the labels of this recording, in seconds?",
                    s.phone.name(),
                    s.start,
                    input.display()
                ),
            }));
        }
    }
    // Frame times, rates and durations on the audio's clock, never the nominal fps.
    let clock = model.clock();
    let fps = clock.rate();
    let req = runtime::requirements(&model).map_err(|source| Error::Runtime {
        path: model_path.to_owned(),
        source,
    })?;
    if opts.visemes == Some(Source::Phones) && segments.is_none() {
        return Err(Error::Output {
            path: input.to_owned(),
            message: "visemes from phones need `--phones ALIGN`; use `--visemes landmarks` \
                      without labels"
                .into(),
        });
    }
    let events = segments.as_deref().map(runtime::events).unwrap_or_default();
    let viewport = Viewport::fit(model.frame_px(), opts.frame.0, opts.frame.1);
    let chunk = opts.chunk.unwrap_or((sample_rate / 100) as usize).max(1);

    let head = Head {
        model: model.name().to_owned(),
        precision,
        sample_rate,
        fps,
        clock,
        lookahead_ms: req.lookahead_ms,
    };
    // Reserved once, so a long recording's vectors never hold twice what they need.
    let geometry = model.geometry();
    let expected = (samples.div_ceil((geometry.hop * geometry.ratio) as u64) + 1) as usize;
    // Landmark visemes need the whole clip: each frame's two lip measures are kept for them.
    let keep = opts.keep_frames;
    let landmark_visemes = opts.visemes == Some(Source::Landmarks);
    let mut raw = Vec::with_capacity(if landmark_visemes { expected } else { 0 });
    let mut frame_weights = Vec::new();
    let k = model.dims().components;
    let mut frames = Vec::with_capacity(if keep { expected } else { 0 });
    let (mut times, mut gap) = (Vec::with_capacity(expected), Vec::with_capacity(expected));
    let mut pca = Vec::with_capacity(expected * k);
    let mut shown = Vec::with_capacity(expected);
    let scale = f64::from(viewport.scale).max(1e-9);
    let mut failed = None;

    let bar = crate::io::progress::bar(samples, "animate", opts.progress);
    let started = Instant::now();
    let seen = runtime::animate_with(
        opts.front_end,
        &model,
        &mut runtime::Streamed::new(reader),
        &events,
        viewport,
        chunk,
        |n| bar.inc(n),
        |f| {
            // Phones to show: the model's own for models that read them, the labels' otherwise.
            let phone = match (&segments, arch.uses_phones()) {
                (Some(s), false) => labels::phone_at(s, f.time),
                _ => f.phone,
            };
            let w = match (opts.visemes, &segments) {
                (Some(Source::Phones), Some(s)) => visemes::from_phones(s, &[f.time]).pop(),
                (Some(Source::Stream), _) => Some(f.visemes),
                _ => None,
            };
            if failed.is_none() {
                failed = sink(&head, &f, phone, w.as_ref()).err();
            }
            frame_weights.extend(w);
            times.push(f.time);
            gap.push(inner_gap(&f.landmarks) / scale);
            pca.extend_from_slice(&f.pca);
            shown.push(phone);
            if landmark_visemes {
                raw.push(visemes::measures(&to_model_frame(&f.landmarks, viewport)));
            }
            if keep {
                frames.push(f);
            }
        },
    )?;
    let runtime_seconds = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(e) = failed {
        return Err(e);
    }
    if seen.clipped > 0 {
        notes.push(format!(
            "{} float samples of {} lie outside [-1, 1] and were clipped to ±1 (normalise the \
             recording to avoid it)",
            seen.clipped,
            input.display()
        ));
    }

    let visemes = opts.visemes.map(|source| match source {
        Source::Phones | Source::Stream => frame_weights,
        Source::Landmarks => visemes::from_measures(&raw, fps),
    });
    Ok(Computed {
        frames,
        times,
        gap,
        pca,
        shown,
        segments,
        visemes,
        model: model.name().to_owned(),
        precision,
        lookahead_ms: req.lookahead_ms,
        fps,
        clock,
        sample_rate,
        audio_seconds,
        runtime_seconds,
        viewport,
        notes,
    })
}

/// Runs `model` (the bytes of `model_path`) over `input` and writes the outputs into `out`.
pub fn run(
    model_bytes: &[u8],
    model_path: &Path,
    input: &Path,
    opts: &Options,
    out: &Path,
) -> Result<Outputs, Error> {
    let csv = out.join("landmarks.csv");
    let json = out.join("landmarks.json");
    // Both files are written as the frames come (opened at the first, so a refused input
    // leaves nothing behind).
    let shapes_csv = out.join("blendshapes.csv");
    let mut files: Option<(Csv, Csv, std::io::BufWriter<std::fs::File>)> = None;
    let mut written = 0usize;
    // Streamed, the GIF and MP4 are drawn as frames come too (unless landmark visemes, known
    // only at the end, are in their captions).
    let stream_video =
        !opts.keep_frames && !opts.no_video && opts.visemes != Some(Source::Landmarks);
    let canvas = Canvas::new(opts.frame, opts.video_width);
    let gif_path = out.join("animation.gif");
    let mp4_path = out.join("animation.mp4");
    let ffmpeg = render::find_ffmpeg(opts.ffmpeg.as_deref());
    let mut video: Option<(render::GifStream, Option<render::Mp4Stream>)> = None;
    // Streamed with landmark visemes, the pictures need captions known only at the end: each
    // frame's landmarks wait in a file of `f32`s, read back once for the GIF and the MP4.
    let replay_path = out.join(".landmarks.f32");
    let replay_to_file = !opts.keep_frames && !opts.no_video && !stream_video;
    let mut replay_file: Option<std::io::BufWriter<std::fs::File>> = None;
    // Removed however `run` ends, also on an error midway.
    let _remove_replay = RemoveOnDrop(replay_to_file.then(|| replay_path.clone()));
    let mut write_frame = |head: &Head,
                           f: &AnimatedFrame,
                           phone: Phone,
                           w: Option<&visemes::Weights>|
     -> Result<(), Error> {
        if files.is_none() {
            std::fs::create_dir_all(out).map_err(io(out))?;
            let c = Csv::landmarks(&csv)?;
            let b = Csv::blendshapes(&shapes_csv)?;
            let file = std::fs::File::create(&json).map_err(io(&json))?;
            let mut j = std::io::BufWriter::new(file);
            write_json_head(&mut j, head, model_path, input, opts, &json)?;
            files = Some((c, b, j));
            if stream_video {
                let gif = render::GifStream::create(&gif_path, &canvas, head.fps)?;
                let mp4 = match &ffmpeg {
                    Some(ff) => Some(render::Mp4Stream::spawn(
                        ff,
                        &mp4_path,
                        input,
                        &canvas,
                        &head.clock,
                    )?),
                    None => None,
                };
                video = Some((gif, mp4));
            }
        }
        if replay_to_file {
            if replay_file.is_none() {
                let f = std::fs::File::create(&replay_path).map_err(io(&replay_path))?;
                replay_file = Some(std::io::BufWriter::new(f));
            }
            if let Some(w) = &mut replay_file {
                for v in f.landmarks.iter().flatten() {
                    std::io::Write::write_all(w, &v.to_le_bytes()).map_err(io(&replay_path))?;
                }
            }
        }
        if let Some((gif, mp4)) = &mut video {
            let picture = Picture {
                landmarks: &f.landmarks,
                caption: caption(f.time, phone, w),
            };
            gif.push(written, |rgb| canvas.draw(&picture, rgb))?;
            if let Some(mp4) = mp4 {
                mp4.push(|rgb| canvas.draw(&picture, rgb))?;
            }
        }
        if let Some((c, b, j)) = &mut files {
            c.row(f)?;
            b.weights_row(f)?;
            let sep: &[u8] = if written == 0 { b"" } else { b"," };
            std::io::Write::write_all(j, sep).map_err(io(&json))?;
            let frame = JsonFrame {
                frame: f.index,
                time: f.time,
                phone: phone.name(),
                pca: &f.pca,
                landmarks: &f.landmarks,
                blendshapes: Named(&speechface::blendshapes::NAMES, &f.blendshapes),
                visemes: Named(&speechface::visemes::NAMES, &f.visemes),
                viseme: speechface::visemes::NAMES[visemes::strongest(&f.visemes)],
            };
            serde_json::to_writer(&mut *j, &frame).map_err(|e| Error::Output {
                path: json.clone(),
                message: e.to_string(),
            })?;
        }
        written += 1;
        Ok(())
    };
    let Computed {
        frames,
        times,
        gap,
        pca,
        shown,
        segments,
        visemes: weights,
        model,
        precision,
        lookahead_ms,
        fps,
        clock,
        sample_rate: _,
        audio_seconds,
        runtime_seconds,
        viewport: _,
        notes,
    } = compute_with(model_bytes, model_path, input, opts, &mut write_frame)?;
    let (c, b, mut j) = files.ok_or_else(|| Error::Output {
        path: csv.clone(),
        message: "no frames were made".into(),
    })?;
    c.finish()?;
    b.finish()?;
    std::io::Write::write_all(&mut j, b"]}")
        .and_then(|()| std::io::Write::flush(&mut j))
        .map_err(io(&json))?;

    let viseme_file = match &weights {
        Some(w) => {
            let p = out.join("visemes.csv");
            visemes::write_csv(&p, &times, w)?;
            Some(p)
        }
        None => None,
    };

    let plot = out.join("pca.png");
    let components = (pca.len() / times.len().max(1)).max(1);
    let pca: Vec<&[f32]> = pca.chunks_exact(components).collect();
    let derived;
    let shown_segments: &[PhoneSegment] = match &segments {
        Some(s) => s,
        None => {
            derived = segments_of(&times, &shown, clock.period());
            &derived
        }
    };
    crate::animate::plot::pca_over_time(&times, &pca, &gap, Some(shown_segments), &model, &plot)
        .map_err(|e| Error::Output {
            path: e.path,
            message: e.message,
        })?;

    let n = times.len();
    let (mut gif, mut mp4, mut mp4_note) = (None, None, None);
    let no_ffmpeg = || {
        "no MP4: ffmpeg is not on PATH (install it, e.g. `apt-get install ffmpeg`, or pass \
         --ffmpeg PATH)"
            .to_owned()
    };
    let mut finish = |g: render::GifStream, m: Option<render::Mp4Stream>| -> Result<(), Error> {
        g.finish(n)?;
        gif = Some(gif_path.clone());
        match m {
            Some(m) => {
                m.finish()?;
                mp4 = Some(mp4_path.clone());
            }
            None => mp4_note = Some(no_ffmpeg()),
        }
        Ok(())
    };
    if let Some((g, m)) = video {
        // Drawn as the frames came.
        finish(g, m)?;
    } else if !opts.no_video {
        // Drawn now, from the kept frames or the landmarks' file, in one pass for both.
        let mut replay = match replay_file {
            Some(w) => {
                drop(
                    w.into_inner()
                        .map_err(|e| io(&replay_path)(e.into_error()))?,
                );
                let f = std::fs::File::open(&replay_path).map_err(io(&replay_path))?;
                Some(std::io::BufReader::new(f))
            }
            None => None,
        };
        let bar = crate::io::progress::bar(n as u64, "video", opts.progress);
        let mut g = render::GifStream::create(&gif_path, &canvas, fps)?;
        let mut m = match &ffmpeg {
            Some(ff) => Some(render::Mp4Stream::spawn(
                ff, &mp4_path, input, &canvas, &clock,
            )?),
            None => None,
        };
        let mut buf = [0u8; 8 * LANDMARK_COUNT];
        for i in 0..n {
            let lm: [[f32; 2]; LANDMARK_COUNT] = match (&mut replay, frames.get(i)) {
                (Some(r), _) => {
                    std::io::Read::read_exact(r, &mut buf).map_err(io(&replay_path))?;
                    let v = |k: usize| {
                        f32::from_le_bytes([
                            buf[4 * k],
                            buf[4 * k + 1],
                            buf[4 * k + 2],
                            buf[4 * k + 3],
                        ])
                    };
                    std::array::from_fn(|p| [v(2 * p), v(2 * p + 1)])
                }
                (None, Some(f)) => f.landmarks,
                (None, None) => [[0.0; 2]; LANDMARK_COUNT],
            };
            let picture = Picture {
                landmarks: &lm,
                caption: caption(times[i], shown[i], weights.as_ref().and_then(|w| w.get(i))),
            };
            g.push(i, |rgb| canvas.draw(&picture, rgb))?;
            if let Some(m) = &mut m {
                m.push(|rgb| canvas.draw(&picture, rgb))?;
            }
            bar.inc(1);
        }
        bar.finish_and_clear();
        drop(replay);
        finish(g, m)?;
    }
    Ok(Outputs {
        fps,
        audio_seconds,
        runtime_seconds,
        precision,
        lookahead_ms,
        csv,
        json,
        blendshapes: shapes_csv,
        plot,
        gif,
        mp4,
        mp4_note,
        visemes: viseme_file,
        notes,
        frames: if opts.keep_frames { frames } else { Vec::new() },
        frame_count: written,
    })
}

/// The JSON document up to its frames: `{"format":…,"lookahead_ms":…,"frames":[`.
fn write_json_head(
    w: &mut impl std::io::Write,
    head: &Head,
    model_path: &Path,
    input: &Path,
    opts: &Options,
    json: &Path,
) -> Result<(), Error> {
    let doc = JsonOut {
        format: "speechface-animation",
        model: &head.model,
        model_file: model_path.display().to_string(),
        precision: head.precision,
        audio: input.display().to_string(),
        sample_rate: head.sample_rate,
        phones: opts.phones.as_ref().map(|p| p.display().to_string()),
        fps: head.fps,
        frame_px: [opts.frame.0, opts.frame.1],
        lookahead_ms: head.lookahead_ms,
    };
    let text = serde_json::to_string(&doc).map_err(|e| Error::Output {
        path: json.to_owned(),
        message: e.to_string(),
    })?;
    // The object without its closing brace, then the frames' array.
    let open = text.strip_suffix('}').unwrap_or(&text);
    write!(w, "{open},\"frames\":[").map_err(io(json))
}

/// Removes its file, if any, when dropped.
struct RemoveOnDrop(Option<PathBuf>);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        if let Some(p) = &self.0 {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// A picture's caption: time, phone and, when asked for, the strongest viseme.
fn caption(time: f64, phone: Phone, weights: Option<&visemes::Weights>) -> String {
    let mut caption = format!("{time:6.2} s   {}", phone.name());
    if let Some(w) = weights {
        caption.push_str("   viseme ");
        caption.push_str(visemes::NAMES[visemes::strongest(w)]);
    }
    caption
}

/// The inner-lip gap of a frame (px of its frame).
pub fn inner_gap(landmarks: &[[f32; 2]; LANDMARK_COUNT]) -> f64 {
    f64::from(landmarks[INNER_LIP_BOTTOM][1] - landmarks[INNER_LIP_TOP][1])
}

/// Landmarks back in the model's 150 px frame.
fn to_model_frame(f: &[[f32; 2]; LANDMARK_COUNT], v: Viewport) -> crate::io::landmarks::Shape {
    let s = f64::from(v.scale).max(1e-9);
    std::array::from_fn(|i| {
        let [x, y] = f[i];
        [
            (f64::from(x) - f64::from(v.x)) / s,
            (f64::from(y) - f64::from(v.y)) / s,
        ]
    })
}

/// Runs of equal phones as segments (for the plot, when no labels were read), frames `period`
/// seconds long.
fn segments_of(times: &[f64], phones: &[Phone], period: f64) -> Vec<PhoneSegment> {
    let half = 0.5 * period;
    let mut out: Vec<PhoneSegment> = Vec::new();
    for (&t, &p) in times.iter().zip(phones) {
        match out.last_mut() {
            Some(s) if s.phone == p => s.end = t + half,
            _ => out.push(PhoneSegment {
                start: t - half,
                end: t + half,
                phone: p,
            }),
        }
    }
    out
}

/// `landmarks.csv` (`frame,time,x0,y0,…,x35,y35`), a row at a time.
struct Csv {
    w: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
}

impl Csv {
    fn create(path: &Path, head: &str) -> Result<Csv, Error> {
        use std::io::Write as _;
        let file = std::fs::File::create(path).map_err(io(path))?;
        let mut w = std::io::BufWriter::new(file);
        writeln!(w, "{head}").map_err(io(path))?;
        Ok(Csv {
            w,
            path: path.to_owned(),
        })
    }

    /// `landmarks.csv` (`frame,time,x0,y0,…,x35,y35`).
    fn landmarks(path: &Path) -> Result<Csv, Error> {
        let mut head = String::from("frame,time");
        for i in 0..LANDMARK_COUNT {
            head.push_str(&format!(",x{i},y{i}"));
        }
        Csv::create(path, &head)
    }

    /// `blendshapes.csv` (`frame,time,jawOpen,…`).
    fn blendshapes(path: &Path) -> Result<Csv, Error> {
        Csv::create(
            path,
            &format!("frame,time,{}", speechface::blendshapes::NAMES.join(",")),
        )
    }

    fn row(&mut self, f: &AnimatedFrame) -> Result<(), Error> {
        use std::fmt::Write as _;
        let mut line = format!("{},{:.6}", f.index, f.time);
        for [x, y] in f.landmarks {
            let _ = write!(line, ",{x:.4},{y:.4}");
        }
        self.line(&line)
    }

    fn weights_row(&mut self, f: &AnimatedFrame) -> Result<(), Error> {
        use std::fmt::Write as _;
        let mut line = format!("{},{:.6}", f.index, f.time);
        for v in f.blendshapes {
            let _ = write!(line, ",{v:.4}");
        }
        self.line(&line)
    }

    fn line(&mut self, line: &str) -> Result<(), Error> {
        use std::io::Write as _;
        writeln!(self.w, "{line}").map_err(io(&self.path))
    }

    fn finish(mut self) -> Result<(), Error> {
        use std::io::Write as _;
        self.w.flush().map_err(io(&self.path))
    }
}

impl Outputs {
    /// A summary for the terminal.
    pub fn summary(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} frames at {} fps from {:.2} s of audio; the runtime ({}) took {:.3} s ({:.0}× real \
             time), lookahead {:.1} ms",
            self.frame_count,
            render::rate_text(self.fps),
            self.audio_seconds,
            self.precision,
            self.runtime_seconds,
            self.audio_seconds / self.runtime_seconds.max(1e-9),
            self.lookahead_ms
        );
        let mut line = |what: &str, p: &Path| {
            let _ = writeln!(s, "  {what:<11} {}", p.display());
        };
        line("landmarks", &self.csv);
        line("json", &self.json);
        line("blendshapes", &self.blendshapes);
        line("plot", &self.plot);
        if let Some(p) = &self.gif {
            line("animation", p);
        }
        if let Some(p) = &self.mp4 {
            line("video", p);
        }
        if let Some(p) = &self.visemes {
            line("visemes", p);
        }
        for n in self.mp4_note.iter().chain(&self.notes) {
            let _ = writeln!(s, "  note: {n}");
        }
        s
    }
}
