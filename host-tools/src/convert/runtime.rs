//! The device runtime, run on the host: model files, the animator over whole recordings, and the
//! network on prepared windows. This is the same code the firmware runs.

use std::path::Path;

use speechface::animator::{Animator, Requirements, Viewport};
use speechface::landmarks::LANDMARK_COUNT;
use speechface::mfsc::Samples;
use speechface::model::{Model, Precision};
use speechface::network;
use speechface::phones::Phone;

use crate::Error;
use crate::data::prepare::Prepared;
use crate::io::labels::PhoneSegment;
use crate::io::wav::Audio;

/// Calls `$body` with `N` bound to the model's FFT length (one loaded model always has a length
/// the runtime supports; any other is reported as a mismatch).
macro_rules! with_fft {
    ($model:expr, $n:ident => $body:expr) => {
        speechface::with_fft_len!($model.geometry().fft_len, $n => $body).ok_or(
            speechface::Error::FftLenMismatch {
                required: $model.geometry().fft_len as u32,
                compiled: 0,
            },
        )
    };
}

/// Reads a model file into memory (check it with [`Model::from_bytes`]).
pub fn read_model(path: &Path) -> Result<Vec<u8>, Error> {
    std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}

/// Opens model bytes, naming the file in errors.
pub fn open<'a>(path: &Path, bytes: &'a [u8]) -> Result<Model<'a>, Error> {
    Model::from_bytes(bytes).map_err(|source| Error::Runtime {
        path: path.to_owned(),
        source,
    })
}

/// The animator's requirements for `model`.
pub fn requirements(model: &Model<'_>) -> Result<Requirements, speechface::Error> {
    with_fft!(model, N => Animator::<N>::requirements(model))
}

/// One animated frame, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimatedFrame {
    /// Video frame index.
    pub index: u64,
    /// Centre time, s, on the audio's clock: `(index + ½)·r·H / R`
    /// ([`speechface::mfsc::VideoClock::centre`]).
    pub time: f64,
    /// Phone at the centre.
    pub phone: Phone,
    /// PCA parameters.
    pub pca: Vec<f32>,
    /// Landmarks.
    pub landmarks: [[f32; 2]; LANDMARK_COUNT],
    /// ARKit blendshape weights ([`speechface::blendshapes`], default ranges), in
    /// [`speechface::blendshapes::NAMES`] order.
    pub blendshapes: [f32; speechface::blendshapes::COUNT],
    /// OVR viseme weights, frame by frame ([`speechface::visemes::LipVisemes`], default
    /// ranges), in [`speechface::visemes::NAMES`] order.
    pub visemes: speechface::visemes::Weights,
}

impl AnimatedFrame {
    /// The frame as the bindings hand it out ([`speechface::animator::record`]).
    pub fn record(&self) -> [f32; speechface::animator::RECORD_FLOATS] {
        speechface::animator::record(
            self.index,
            self.phone,
            &self.landmarks,
            &self.blendshapes,
            &self.visemes,
        )
    }
}

/// Phone events (start times, `sil` for gaps and the end) from labelled segments.
pub fn events(segments: &[PhoneSegment]) -> Vec<(Phone, f64)> {
    let mut out = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        out.push((s.phone, s.start.max(0.0)));
        let next = segments.get(i + 1).map(|n| n.start);
        if next.is_none_or(|n| n > s.end) {
            out.push((Phone::SIL, s.end.max(0.0)));
        }
    }
    out
}

/// Where the animator's samples come from: a recording in memory or a WAV file read a chunk at
/// a time ([`crate::io::wav::Reader`]).
pub trait Source {
    /// The file the samples are from (for errors).
    fn path(&self) -> &Path;
    /// Sample rate in Hz.
    fn sample_rate(&self) -> u32;
    /// Samples in all.
    fn total_samples(&self) -> u64;
    /// The next `n` samples (fewer at the end).
    fn next(&mut self, n: usize) -> Result<Samples<'_>, Error>;
}

/// A boxed source (a choice of sources made at run time) is a source.
impl<S: Source + ?Sized> Source for Box<S> {
    fn path(&self) -> &Path {
        (**self).path()
    }
    fn sample_rate(&self) -> u32 {
        (**self).sample_rate()
    }
    fn total_samples(&self) -> u64 {
        (**self).total_samples()
    }
    fn next(&mut self, n: usize) -> Result<Samples<'_>, Error> {
        (**self).next(n)
    }
}

/// A recording in memory as a [`Source`].
pub struct InMemory<'a> {
    audio: &'a Audio,
    at: usize,
}

impl<'a> InMemory<'a> {
    /// From the start of `audio`.
    pub fn new(audio: &'a Audio) -> Self {
        InMemory { audio, at: 0 }
    }
}

impl Source for InMemory<'_> {
    fn path(&self) -> &Path {
        &self.audio.path
    }
    fn sample_rate(&self) -> u32 {
        self.audio.sample_rate
    }
    fn total_samples(&self) -> u64 {
        self.audio.len() as u64
    }
    fn next(&mut self, n: usize) -> Result<Samples<'_>, Error> {
        let (from, to) = (self.at, (self.at + n).min(self.audio.len()));
        self.at = to;
        Ok(match self.audio.samples() {
            Samples::I16(s) => Samples::I16(&s[from..to]),
            Samples::F32(s) => Samples::F32(&s[from..to]),
        })
    }
}

/// A WAV file streamed from disk as a [`Source`].
pub struct Streamed<R: std::io::Read> {
    reader: crate::io::wav::Reader<R>,
    buf: crate::io::wav::Pcm,
}

impl<R: std::io::Read> Streamed<R> {
    /// Streams `reader`'s samples.
    pub fn new(reader: crate::io::wav::Reader<R>) -> Self {
        let buf = reader.buffer();
        Streamed { reader, buf }
    }
}

impl<R: std::io::Read> Source for Streamed<R> {
    fn path(&self) -> &Path {
        self.reader.path()
    }
    fn sample_rate(&self) -> u32 {
        self.reader.sample_rate()
    }
    fn total_samples(&self) -> u64 {
        self.reader.declared()
    }
    fn next(&mut self, n: usize) -> Result<Samples<'_>, Error> {
        self.reader.next_chunk(n, &mut self.buf)?;
        Ok(match &self.buf {
            crate::io::wav::Pcm::I16(s) => Samples::I16(s),
            crate::io::wav::Pcm::F32(s) => Samples::F32(s),
        })
    }
}

/// What [`animate_from`] saw of the audio.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AudioSeen {
    /// Samples pushed.
    pub samples: u64,
    /// Float samples outside `[-1, 1]` (the runtime clips them to ±1).
    pub clipped: u64,
}

/// Runs the animator over a whole recording in chunks of `chunk` samples, pushing each phone
/// event before the audio that reaches it, as a device would.
pub fn animate(
    model: &Model<'_>,
    audio: &Audio,
    events: &[(Phone, f64)],
    viewport: Viewport,
    chunk: usize,
    progress: impl FnMut(u64),
) -> Result<Vec<AnimatedFrame>, Error> {
    animate_front(
        FrontEnd::F32,
        model,
        audio,
        events,
        viewport,
        chunk,
        progress,
    )
}

/// [`animate`] with the front-end `front_end`.
pub fn animate_front(
    front_end: FrontEnd,
    model: &Model<'_>,
    audio: &Audio,
    events: &[(Phone, f64)],
    viewport: Viewport,
    chunk: usize,
    progress: impl FnMut(u64),
) -> Result<Vec<AnimatedFrame>, Error> {
    let mut frames = Vec::new();
    animate_with(
        front_end,
        model,
        &mut InMemory::new(audio),
        events,
        viewport,
        chunk,
        progress,
        |f| frames.push(f),
    )?;
    Ok(frames)
}

/// Which MFSC front-end the animator runs: the `f32` one (as every shipped model was trained
/// with) or the integer one for cores without an FPU ([`speechface::mfsc::MfscFixed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum FrontEnd {
    /// [`speechface::mfsc::Mfsc`].
    #[default]
    F32,
    /// [`speechface::mfsc::MfscFixed`]: what a core without an FPU computes.
    Fixed,
}

/// [`animate`] from any [`Source`], each frame handed to `on_frame` as it comes: memory does not
/// grow with the recording.
pub fn animate_from(
    model: &Model<'_>,
    source: &mut impl Source,
    events: &[(Phone, f64)],
    viewport: Viewport,
    chunk: usize,
    progress: impl FnMut(u64),
    on_frame: impl FnMut(AnimatedFrame),
) -> Result<AudioSeen, Error> {
    animate_with(
        FrontEnd::F32,
        model,
        source,
        events,
        viewport,
        chunk,
        progress,
        on_frame,
    )
}

/// [`animate_from`] with the front-end `front_end`.
#[allow(clippy::too_many_arguments)]
pub fn animate_with(
    front_end: FrontEnd,
    model: &Model<'_>,
    source: &mut impl Source,
    events: &[(Phone, f64)],
    viewport: Viewport,
    chunk: usize,
    mut progress: impl FnMut(u64),
    mut on_frame: impl FnMut(AnimatedFrame),
) -> Result<AudioSeen, Error> {
    let path = source.path().to_owned();
    let rt = |source| Error::Runtime {
        path: path.clone(),
        source,
    };
    let len = source.total_samples();
    if len == 0 {
        // As `features` refuses it: no frame can come of no audio.
        return Err(rt(speechface::Error::EmptyInput));
    }
    let cfg = model.mfsc_config();
    let rate = source.sample_rate();
    if rate != cfg.sample_rate {
        return Err(Error::ModelRate {
            path: path.clone(),
            file: rate,
            model: cfg.sample_rate,
        });
    }
    let shapes = speechface::blendshapes::BlendshapeConfig::default();
    let mut lips = speechface::visemes::LipVisemes::new(shapes, model.clock().rate());
    let mut keep = |f: &speechface::animator::AnimFrame<'_>| {
        on_frame(AnimatedFrame {
            index: f.index,
            time: f.time,
            phone: f.phone,
            pca: f.pca.to_vec(),
            landmarks: *f.landmarks,
            blendshapes: f.blendshapes(&shapes),
            visemes: f.visemes(&mut lips),
        })
    };
    let req = requirements(model).map_err(rt)?;
    let mut ws = vec![0u32; req.workspace_words];
    let mut drive = |anim: &mut dyn Drive| -> Result<AudioSeen, Error> {
        anim.set_viewport(viewport);
        let mut feed = speechface::animator::PhoneFeed::new(events, rate);
        let chunk = chunk.max(1) as u64;
        let mut seen = AudioSeen::default();
        while seen.samples < len {
            let n = chunk.min(len - seen.samples);
            anim.feed(&mut feed, seen.samples + n).map_err(rt)?;
            let got = match source.next(n as usize)? {
                Samples::I16(s) => {
                    anim.push_i16(s, &mut keep);
                    s.len()
                }
                Samples::F32(s) => {
                    seen.clipped += s.iter().filter(|v| v.abs() > 1.0).count() as u64;
                    anim.push_f32(s, &mut keep);
                    s.len()
                }
            };
            if got == 0 {
                break;
            }
            seen.samples += got as u64;
            progress(got as u64);
        }
        anim.feed(&mut feed, u64::MAX).map_err(rt)?;
        anim.finish(&mut keep);
        Ok(seen)
    };
    with_fft!(model, N => match front_end {
        FrontEnd::F32 => drive(&mut Animator::<N>::new(model, &mut ws).map_err(rt)?),
        FrontEnd::Fixed => drive(
            &mut speechface::animator::FixedAnimator::<N>::new(model, &mut ws).map_err(rt)?,
        ),
    })
    .map_err(rt)?
}

/// An animator of either front-end, as [`animate_with`] drives it.
trait Drive {
    fn set_viewport(&mut self, viewport: Viewport);
    fn feed(
        &mut self,
        feed: &mut speechface::animator::PhoneFeed<'_>,
        end: u64,
    ) -> Result<(), speechface::Error>;
    fn push_i16(&mut self, s: &[i16], f: &mut dyn FnMut(&speechface::animator::AnimFrame<'_>));
    fn push_f32(&mut self, s: &[f32], f: &mut dyn FnMut(&speechface::animator::AnimFrame<'_>));
    fn finish(&mut self, f: &mut dyn FnMut(&speechface::animator::AnimFrame<'_>));
}

impl<const N: usize, F: speechface::mfsc::FrontEnd> Drive for Animator<'_, '_, N, F> {
    fn set_viewport(&mut self, viewport: Viewport) {
        Animator::set_viewport(self, viewport)
    }
    fn feed(
        &mut self,
        feed: &mut speechface::animator::PhoneFeed<'_>,
        end: u64,
    ) -> Result<(), speechface::Error> {
        feed.until(self, end)
    }
    fn push_i16(&mut self, s: &[i16], f: &mut dyn FnMut(&speechface::animator::AnimFrame<'_>)) {
        Animator::push_i16(self, s, f);
    }
    fn push_f32(&mut self, s: &[f32], f: &mut dyn FnMut(&speechface::animator::AnimFrame<'_>)) {
        Animator::push_f32(self, s, f);
    }
    fn finish(&mut self, f: &mut dyn FnMut(&speechface::animator::AnimFrame<'_>)) {
        Animator::finish(self, f);
    }
}

/// The network on prepared windows: the `[Kv, k]` PCA window of each sample, row-major.
pub fn predict(
    model: &Model<'_>,
    prepared: &Prepared,
    samples: &[(usize, usize)],
) -> Result<Vec<f32>, speechface::Error> {
    let d = model.dims();
    let out_len = d.output_frames * d.components;
    let mut scratch = vec![0u32; network::scratch_words(model)];
    let mut out = vec![0f32; samples.len() * out_len];
    let mut q = vec![0i8; d.audio_rows * d.bands];
    let uses = (model.arch().uses_phones(), model.arch().uses_audio());
    for (i, &(u, v)) in samples.iter().enumerate() {
        let (phones, audio) = crate::convert::frame_inputs(prepared, u, v);
        let phones = if uses.0 { &phones[..] } else { &[][..] };
        let audio = if uses.1 { &audio[..] } else { &[][..] };
        let o = &mut out[i * out_len..(i + 1) * out_len];
        match model.precision() {
            Precision::Int8 => {
                let q = &mut q[..audio.len()];
                network::quantize_audio(model, audio, q);
                network::forward_i8(model, phones, q, &mut scratch, o)?
            }
            Precision::F32 => network::forward_f32(model, phones, audio, &mut scratch, o)?,
        }
    }
    Ok(out)
}
