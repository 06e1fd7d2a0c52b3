//! Streaming animation: audio samples and phone events in, landmark frames out.
//!
//! The [`Animator`] runs the front-end, keeps the input windows, runs the network once per video
//! frame and averages the overlapping output windows (the paper's temporal mean), exactly as the
//! host computes the same model on a whole recording (the tests compare them): frame `v`'s PCA
//! parameters are the mean of the `Kv` predictions whose windows cover it, and its landmarks are
//! the shape model's reconstruction.
//!
//! # Timing
//! Video frame `v` covers audio samples `[v·r·H, (v+1)·r·H)` (`H` the hop) and its phone is the
//! one sounding at its centre, `(v + ½)·r·H / R` seconds: the frames' clock is the audio's
//! ([`VideoClock`]), not the nominal `(v + ½) / fps`, from which it differs where the hop is
//! rounded (0.25 % at 16 kHz and 60 fps, 9 s an hour; the two are the same where `fps · r`
//! divides the sample rate, as at 16 kHz and 25 fps). Frame `v` comes out once the audio has
//! reached as far past it as its windows look ([`Windows`](crate::model::Windows): centred ones
//! half their length, a live model's a few audio frames), plus the analysis window's overhang:
//! [`Requirements::lookahead_samples`] in all. At the start and, after [`Animator::finish`], at
//! the end, windows are padded by repeating the first and last frames, as in training.
//!
//! # Phones
//! [`Animator::push_phone`] takes events — a phone and the time it starts — in time order; a
//! phone lasts until the next event (push `sil` for pauses). An event must be pushed before the
//! audio that reaches its start time (a TTS engine knows them in advance; an aligner must run
//! ahead of the audio it hands over); one that comes after the animator has used the frames it
//! covers is refused with [`Error::PhoneTooLate`]. Models without a text branch ignore phones
//! (frames then report `sil`), and text-only models still take the audio: it is their clock.
//!
//! # Memory
//! [`Animator::requirements`] tells, before anything runs, the workspace the animator needs (a
//! caller-provided `&mut [u32]`, e.g. a `static`), its own size and its lookahead. Nothing is
//! allocated.

use crate::Error;
use crate::colour::ColourNorm;
use crate::landmarks::LANDMARK_COUNT;
use crate::mfsc::{Frame as MfscFrame, FrontEnd, Mfsc, MfscFixed, VideoClock};
use crate::model::{Model, Precision};
use crate::network;
use crate::phones::Phone;

/// Phone events the animator holds before the audio reaches them.
pub const PHONE_QUEUE: usize = 32;

/// What an [`Animator`] for a model needs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Requirements {
    /// Workspace `u32` words to pass to [`Animator::new`].
    pub workspace_words: usize,
    /// Size of the `Animator` value itself, bytes (the MFSC extractor is most of it).
    pub state_bytes: usize,
    /// Video frames of input needed past a frame before it is emitted.
    pub lookahead_frames: u32,
    /// Samples needed past the end of a video frame before it is emitted (frames plus the
    /// analysis window's overhang).
    pub lookahead_samples: u32,
    /// The same in milliseconds.
    pub lookahead_ms: f32,
}

impl Requirements {
    /// Workspace bytes.
    pub const fn workspace_bytes(&self) -> usize {
        4 * self.workspace_words
    }
}

/// How landmarks are placed in the caller's frame: `p' = p · scale + offset`, with `p` in the
/// model's 150 × 150 px shape-space frame.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Viewport {
    /// Scale factor.
    pub scale: f32,
    /// Offset, x.
    pub x: f32,
    /// Offset, y.
    pub y: f32,
}

impl Viewport {
    /// The model's own frame (150 px).
    pub const IDENTITY: Viewport = Viewport {
        scale: 1.0,
        x: 0.0,
        y: 0.0,
    };

    /// Fits the model's square frame of `frame_px` pixels, centred, into `width` × `height`.
    pub fn fit(frame_px: f32, width: f32, height: f32) -> Viewport {
        let side = if width < height { width } else { height };
        let scale = side / frame_px;
        Viewport {
            scale,
            x: (width - side) / 2.0,
            y: (height - side) / 2.0,
        }
    }
}

/// One animated video frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimFrame<'a> {
    /// Video frame index from the start of the signal.
    pub index: u64,
    /// Time of the frame's centre, seconds: `(index + ½)·r·H / R`, on the audio's clock
    /// ([`VideoClock::centre`]).
    pub time: f64,
    /// The phone at the frame's centre (`sil` for models without phones).
    pub phone: Phone,
    /// PCA parameters (pixels), `k` values.
    pub pca: &'a [f32],
    /// The 36 landmarks, placed by the [`Viewport`].
    pub landmarks: &'a [[f32; 2]; LANDMARK_COUNT],
    /// The viewport that placed them.
    pub viewport: Viewport,
}

impl AnimFrame<'_> {
    /// The frame's ARKit blendshape weights ([`crate::blendshapes`]), whatever the viewport.
    pub fn blendshapes(
        &self,
        config: &crate::blendshapes::BlendshapeConfig,
    ) -> [f32; crate::blendshapes::COUNT] {
        crate::blendshapes::weights(config, self.landmarks, self.viewport.scale)
    }

    /// The frame's OVR viseme weights from a [`LipVisemes`](crate::visemes::LipVisemes) that
    /// has seen the frames before it (and only them), whatever the viewport.
    pub fn visemes(&self, visemes: &mut crate::visemes::LipVisemes) -> crate::visemes::Weights {
        visemes.push(self.landmarks, self.viewport.scale)
    }

    /// The frame as [`RECORD_FLOATS`] `f32`s ([`record`]), its blendshapes from `config` and
    /// its visemes from `visemes`.
    pub fn record(
        &self,
        config: &crate::blendshapes::BlendshapeConfig,
        visemes: &mut crate::visemes::LipVisemes,
    ) -> [f32; RECORD_FLOATS] {
        record(
            self.index,
            self.phone,
            self.landmarks,
            &self.blendshapes(config),
            &self.visemes(visemes),
        )
    }
}

/// `f32`s in a frame's [`record`]: index, phone, 2 × 36 landmark coordinates, the
/// [`COUNT`](crate::blendshapes::COUNT) blendshapes, the [`COUNT`](crate::visemes::COUNT)
/// visemes.
pub const RECORD_FLOATS: usize =
    2 + 2 * LANDMARK_COUNT + crate::blendshapes::COUNT + crate::visemes::COUNT;

/// A frame as flat `f32`s, the layout the WebAssembly and Python bindings hand out: the frame
/// index, the phone's index ([`Phone::index`]), the landmarks' x and y in order, the
/// blendshape weights, the viseme weights. (Indices are exact below 2²⁴, 7.7 days at 25 fps.)
pub fn record(
    index: u64,
    phone: Phone,
    landmarks: &[[f32; 2]; LANDMARK_COUNT],
    blendshapes: &[f32; crate::blendshapes::COUNT],
    visemes: &crate::visemes::Weights,
) -> [f32; RECORD_FLOATS] {
    let mut out = [0.0f32; RECORD_FLOATS];
    out[0] = index as f32;
    out[1] = phone.index() as f32;
    let values = landmarks.iter().flatten().chain(blendshapes).chain(visemes);
    for (o, v) in out.iter_mut().skip(2).zip(values) {
        *o = *v;
    }
    out
}

/// Streaming animator for an FFT of `N` points (512 for 25 ms windows at 16 kHz; see
/// [`Mfsc`]). See the [module docs](self).
///
/// `F` is the front-end: [`Mfsc`] (`f32`, the default) or [`MfscFixed`] (integers, for cores
/// without an FPU: [`FixedAnimator`]); the network and the output stages are the same.
pub struct Animator<'m, 'w, const N: usize, F: FrontEnd = Mfsc<N>> {
    mfsc: F,
    core: Core<'m, 'w>,
}

impl<'m, 'w> Core<'m, 'w> {
    /// The animator's state apart from the front-end, its buffers carved out of `workspace`.
    fn build(model: &'m Model<'m>, workspace: &'w mut [u32]) -> Result<Self, Error> {
        let layout = Layout::of(model);
        let need = layout.words();
        if workspace.len() < need {
            return Err(Error::BufferTooSmall {
                needed: need as u32,
                actual: workspace.len() as u32,
            });
        }
        let mut ws = workspace;
        let int8 = model.precision() == Precision::Int8;
        let audio = take(&mut ws, layout.audio_words);
        let window = take(&mut ws, layout.window_words);
        let (audio_i8, audio_f32): (&mut [i8], &mut [f32]) = if int8 {
            (bytemuck::cast_slice_mut(audio), &mut [])
        } else {
            (&mut [], bytemuck::cast_slice_mut(audio))
        };
        let (window_i8, window_f32): (&mut [i8], &mut [f32]) = if int8 {
            (bytemuck::cast_slice_mut(window), &mut [])
        } else {
            (&mut [], bytemuck::cast_slice_mut(window))
        };
        let phones: &mut [u8] = bytemuck::cast_slice_mut(take(&mut ws, layout.phone_words));
        let preds: &mut [f32] = bytemuck::cast_slice_mut(take(&mut ws, layout.pred_words));
        let pca: &mut [f32] = bytemuck::cast_slice_mut(take(&mut ws, layout.pca_words));
        let scratch = take(&mut ws, layout.scratch_words);
        let colour_estimate: &mut [f32] =
            bytemuck::cast_slice_mut(take(&mut ws, layout.colour_words));
        let d = model.dims();
        let g = model.geometry();
        Ok(Core {
            model,
            viewport: Viewport::IDENTITY,
            clock: model.clock(),
            bands: d.bands,
            ratio: d.ratio as u64,
            hop: g.hop as u64,
            shape: Shape::of(model),
            audio_cap: layout.audio_cap as u64,
            phone_cap: layout.phone_cap as u64,
            audio_i8,
            audio_f32,
            window_i8,
            window_f32,
            phones: &mut phones[..layout.phone_cap],
            preds,
            pca,
            scratch,
            landmarks: [[0.0; 2]; LANDMARK_COUNT],
            samples: 0,
            audio_rows: 0,
            next_centre: 0,
            next_emit: 0,
            assigned: 0,
            current: Phone::SIL.index() as u8,
            queue: heapless::Deque::new(),
            last_start: 0.0,
            colour: ColourNorm::of_model(model, colour_estimate),
        })
    }
}

struct Core<'m, 'w> {
    model: &'m Model<'m>,
    viewport: Viewport,
    /// The video frames' clock (the audio's).
    clock: VideoClock,
    bands: usize,
    ratio: u64,
    hop: u64,
    /// The windows' shape ([`Shape`]).
    shape: Shape,
    /// Rings: audio rows, phones per frame, predictions per centre.
    audio_cap: u64,
    phone_cap: u64,
    audio_i8: &'w mut [i8],
    audio_f32: &'w mut [f32],
    window_i8: &'w mut [i8],
    window_f32: &'w mut [f32],
    phones: &'w mut [u8],
    preds: &'w mut [f32],
    pca: &'w mut [f32],
    scratch: &'w mut [u32],
    landmarks: [[f32; 2]; LANDMARK_COUNT],
    /// Stream position.
    samples: u64,
    audio_rows: u64,
    next_centre: u64,
    next_emit: u64,
    /// Frames whose phone is fixed: `[0, assigned)`.
    assigned: u64,
    current: u8,
    queue: heapless::Deque<(u64, u8), PHONE_QUEUE>,
    last_start: f64,
    /// The model's colour normalisation ([`crate::colour`]), if it carries a reference (its
    /// estimate in the workspace).
    colour: Option<ColourNorm<'m, 'w>>,
}

fn take<'w>(ws: &mut &'w mut [u32], words: usize) -> &'w mut [u32] {
    let all = core::mem::take(ws);
    let (head, tail) = all.split_at_mut(words.min(all.len()));
    *ws = tail;
    head
}

/// Which ring rows make a centre's audio window: rows `first ..` (`rows` of them), clamped to
/// `[0, last_row]`, row `j` at ring slot `j mod cap`.
struct Gather {
    first: i64,
    rows: u64,
    last_row: u64,
    cap: u64,
    bands: usize,
}

impl Gather {
    fn copy<T: Copy>(&self, ring: &[T], window: &mut [T]) {
        let bands = self.bands;
        for i in 0..self.rows {
            let j = (self.first + i as i64).clamp(0, self.last_row as i64) as u64;
            let src = ((j % self.cap) as usize) * bands;
            let dst = i as usize * bands;
            if let (Some(s), Some(t)) =
                (ring.get(src..src + bands), window.get_mut(dst..dst + bands))
            {
                t.copy_from_slice(s);
            }
        }
    }
}

/// Where a model's windows lie around the predicted frame, in the animator's units.
#[derive(Debug, Clone, Copy)]
struct Shape {
    /// Audio rows after the predicted frame's last one.
    fa: u64,
    /// Phone frames before and after the predicted one.
    pp: u64,
    fp: u64,
    /// Output frames before and after the centre.
    po: u64,
    fo: u64,
    /// Rows past the end of frame `c` that must be in before centre `c` is predicted (the
    /// larger of the used inputs' futures).
    need_rows: u64,
    /// The same, rounded up to video frames.
    need_frames: u64,
}

impl Shape {
    fn of(model: &Model<'_>) -> Shape {
        let d = model.dims();
        let arch = model.arch();
        let r = d.ratio.max(1) as u64;
        let (fa, fp, fo) = (
            d.audio_future as u64,
            d.phone_future as u64,
            d.output_future as u64,
        );
        let a = if arch.uses_audio() { fa } else { 0 };
        let p = if arch.uses_phones() { fp * r } else { 0 };
        let need_rows = a.max(p);
        Shape {
            fa,
            pp: (d.phone_frames as u64).saturating_sub(1 + fp),
            fp,
            po: (d.output_frames as u64).saturating_sub(1 + fo),
            fo,
            need_rows,
            need_frames: need_rows.div_ceil(r),
        }
    }
}

struct Layout {
    audio_cap: usize,
    phone_cap: usize,
    audio_words: usize,
    window_words: usize,
    phone_words: usize,
    pred_words: usize,
    pca_words: usize,
    scratch_words: usize,
    /// The colour normalisation's estimate: one `f32` per band, for models with a reference.
    colour_words: usize,
}

impl Layout {
    fn of(model: &Model<'_>) -> Layout {
        let d = model.dims();
        let sh = Shape::of(model);
        let int8 = model.precision() == Precision::Int8;
        // Centre c reads rows from (c + 1)·r + fa − audio; the newest row in when it is
        // predicted is (c + 1)·r + need_rows − 1.
        let audio_cap = if model.arch().uses_audio() {
            (sh.need_rows - sh.fa) as usize + d.audio_rows
        } else {
            0
        };
        let bytes_to_words = |n: usize| if int8 { n.div_ceil(4) } else { n };
        // Frames from the oldest still read (c − pp by the window, c − po by the next frame to
        // emit) to the newest assigned.
        let phone_cap = (sh.pp.max(sh.po) + sh.need_frames + 1) as usize;
        let k = d.components;
        let kv = d.output_frames;
        let window = if model.arch().uses_audio() {
            d.audio_rows * d.bands
        } else {
            0
        };
        Layout {
            audio_cap,
            phone_cap,
            audio_words: bytes_to_words(audio_cap * d.bands),
            window_words: bytes_to_words(window),
            phone_words: phone_cap.div_ceil(4),
            pred_words: kv * kv * k,
            pca_words: k,
            scratch_words: network::scratch_words(model),
            colour_words: if model.colour_reference().is_some() {
                d.bands
            } else {
                0
            },
        }
    }

    fn words(&self) -> usize {
        self.audio_words
            + self.window_words
            + self.phone_words
            + self.pred_words
            + self.pca_words
            + self.scratch_words
            + self.colour_words
    }
}

/// Phone events in time order — `(phone, start in seconds)` — handed to an animator as the
/// audio reaches them: before each push of samples, [`until`](Self::until) the end of that push
/// pushes every event that starts by then; before [`Animator::finish`], [`rest`](Self::rest)
/// pushes the others. The one schedule the host tools, the firmware and the tests use.
#[derive(Debug, Clone)]
pub struct PhoneFeed<'e> {
    events: &'e [(Phone, f64)],
    next: usize,
    rate: f64,
}

impl<'e> PhoneFeed<'e> {
    /// A feed of `events` for audio at `sample_rate` Hz.
    pub fn new(events: &'e [(Phone, f64)], sample_rate: u32) -> Self {
        PhoneFeed {
            events,
            next: 0,
            rate: f64::from(sample_rate),
        }
    }

    /// Pushes to `anim` the events that start at or before sample `end` (the end of the audio
    /// about to be pushed) and were not pushed yet.
    pub fn until<const N: usize, F: FrontEnd>(
        &mut self,
        anim: &mut Animator<'_, '_, N, F>,
        end: u64,
    ) -> Result<(), Error> {
        while let Some(&(p, s)) = self.events.get(self.next) {
            if s * self.rate > end as f64 {
                break;
            }
            anim.push_phone(p, s)?;
            self.next += 1;
        }
        Ok(())
    }

    /// Pushes every event not pushed yet (at the end of the audio).
    pub fn rest<const N: usize, F: FrontEnd>(
        &mut self,
        anim: &mut Animator<'_, '_, N, F>,
    ) -> Result<(), Error> {
        self.until(anim, u64::MAX)
    }
}

/// An [`Animator`] with the integer front-end [`MfscFixed`].
pub type FixedAnimator<'m, 'w, const N: usize> = Animator<'m, 'w, N, MfscFixed<N>>;

impl<'m, 'w, const N: usize, F: FrontEnd> Animator<'m, 'w, N, F> {
    /// What an animator for `model` needs (workspace, own size, lookahead).
    pub fn requirements(model: &Model<'_>) -> Requirements {
        let layout = Layout::of(model);
        let g = model.geometry();
        let sh = Shape::of(model);
        let frames = sh.po + sh.need_frames;
        // Emitting frame v needs centre v + po, so audio row (v + po + 1)·r + need_rows − 1
        // complete: (po·r + need_rows) hops past the frame's end, plus the analysis window's
        // overhang.
        let overhang = if model.arch().uses_audio() {
            (g.window as i64 + g.offset as i64 - g.hop as i64).max(0)
        } else {
            0
        };
        let rows = (sh.po * g.ratio as u64 + sh.need_rows) as i64;
        let samples = rows * g.hop as i64 + overhang;
        Requirements {
            workspace_words: layout.words(),
            state_bytes: core::mem::size_of::<Self>(),
            lookahead_frames: frames as u32,
            lookahead_samples: samples as u32,
            lookahead_ms: samples as f32 * 1000.0 / model.mfsc_config().sample_rate as f32,
        }
    }

    /// An animator for `model`, working in `workspace` (at least
    /// [`requirements`](Self::requirements)`.workspace_words` words).
    pub fn new(model: &'m Model<'m>, workspace: &'w mut [u32]) -> Result<Self, Error> {
        let config = model.mfsc_config();
        let geometry = F::checked(&config)?;
        let core = Core::build(model, workspace)?;
        let mut animator = Animator {
            mfsc: F::blank(),
            core,
        };
        animator.mfsc.fill(&config, geometry);
        Ok(animator)
    }

    /// [`new`](Self::new), built in place in `slot` (a `static` or a local `None`): the
    /// animator is never moved, so the stack holds no temporary copy of its ~10 KB. For small
    /// stacks (the firmware example uses it).
    pub fn new_in<'s>(
        slot: &'s mut Option<Self>,
        model: &'m Model<'m>,
        workspace: &'w mut [u32],
    ) -> Result<&'s mut Self, Error> {
        let config = model.mfsc_config();
        let geometry = F::checked(&config)?;
        let core = Core::build(model, workspace)?;
        let animator = slot.insert(Animator {
            mfsc: F::blank(),
            core,
        });
        animator.mfsc.fill(&config, geometry);
        Ok(animator)
    }

    /// The model.
    pub fn model(&self) -> &'m Model<'m> {
        self.core.model
    }

    /// Places the landmarks of the frames that follow (default: the model's 150 px frame).
    pub fn set_viewport(&mut self, viewport: Viewport) {
        self.core.viewport = viewport;
    }

    /// Queues a phone starting at `start` seconds (see the [module docs](self)).
    pub fn push_phone(&mut self, phone: Phone, start: f64) -> Result<(), Error> {
        self.core.push_phone(phone, start)
    }

    /// Pushes 16-bit PCM samples; calls `on_frame` for each landmark frame they complete.
    /// Returns the number of frames emitted.
    pub fn push_i16(&mut self, samples: &[i16], mut on_frame: impl FnMut(&AnimFrame<'_>)) -> usize {
        let core = &mut self.core;
        let before = core.next_emit;
        if core.model.arch().uses_audio() {
            self.mfsc
                .push_i16(samples, |f| core.on_audio_frame(&f, &mut on_frame));
            core.samples += samples.len() as u64;
        } else {
            core.advance_clock(samples.len() as u64, &mut on_frame);
        }
        (core.next_emit - before) as usize
    }

    /// Pushes `f32` samples (nominally in `[-1, 1)`; NaN and out-of-range values are repaired as
    /// [`Mfsc`] describes); calls `on_frame` for each landmark frame they complete.
    pub fn push_f32(&mut self, samples: &[f32], mut on_frame: impl FnMut(&AnimFrame<'_>)) -> usize {
        let core = &mut self.core;
        let before = core.next_emit;
        if core.model.arch().uses_audio() {
            self.mfsc
                .push_f32(samples, |f| core.on_audio_frame(&f, &mut on_frame));
            core.samples += samples.len() as u64;
        } else {
            core.advance_clock(samples.len() as u64, &mut on_frame);
        }
        (core.next_emit - before) as usize
    }

    /// Ends the signal: emits the remaining frames (windows padded by repeating the last
    /// frame), then resets for a new signal. Returns the number of frames emitted.
    pub fn finish(&mut self, mut on_frame: impl FnMut(&AnimFrame<'_>)) -> usize {
        let core = &mut self.core;
        let before = core.next_emit;
        if core.model.arch().uses_audio() {
            self.mfsc.finish(|f| core.on_audio_frame(&f, &mut on_frame));
        }
        core.finish(&mut on_frame);
        let n = (core.next_emit - before) as usize;
        self.reset();
        n
    }

    /// Forgets the current signal (and queued phones).
    pub fn reset(&mut self) {
        self.mfsc.reset();
        let c = &mut self.core;
        c.samples = 0;
        c.audio_rows = 0;
        c.next_centre = 0;
        c.next_emit = 0;
        c.assigned = 0;
        c.current = Phone::SIL.index() as u8;
        c.queue.clear();
        c.last_start = 0.0;
        if let Some(colour) = &mut c.colour {
            colour.reset();
        }
    }

    /// Audio samples pushed since the start of the signal.
    pub fn samples_pushed(&self) -> u64 {
        self.core.samples
    }

    /// Frames emitted since the start of the signal.
    pub fn frames_emitted(&self) -> u64 {
        self.core.next_emit
    }
}

impl Core<'_, '_> {
    fn push_phone(&mut self, phone: Phone, start: f64) -> Result<(), Error> {
        // Beyond 10⁹ s (32 years) frame indices would lose precision: refuse rather than guess.
        if !(start.is_finite() && (0.0..=1e9).contains(&start)) {
            return Err(Error::InvalidTime);
        }
        if start < self.last_start {
            return Err(Error::PhoneOutOfOrder);
        }
        // The first frame whose centre is at or after `start`, with the clock the host reads
        // phones with, so that the two agree on ties.
        let v = self.clock.first_centre_from(start);
        if v < self.assigned {
            return Err(Error::PhoneTooLate {
                frame: v,
                open_from: self.assigned,
            });
        }
        if self.queue.is_full() {
            return Err(Error::PhoneQueueFull);
        }
        self.last_start = start;
        // A later event for the same frame replaces an earlier one.
        if let Some(back) = self.queue.back_mut()
            && back.0 == v
        {
            back.1 = phone.index() as u8;
            return Ok(());
        }
        self.queue
            .push_back((v, phone.index() as u8))
            .map_err(|_| Error::PhoneQueueFull)
    }

    /// Fixes the phones of frames up to `last` (inclusive).
    fn assign_phones(&mut self, last: u64) {
        while self.assigned <= last {
            let f = self.assigned;
            while let Some(&(v, p)) = self.queue.front() {
                if v > f {
                    break;
                }
                self.current = p;
                self.queue.pop_front();
            }
            if let Some(slot) = self.phones.get_mut((f % self.phone_cap) as usize) {
                *slot = self.current;
            }
            self.assigned += 1;
        }
    }

    fn phone_of(&self, f: u64) -> u8 {
        self.phones
            .get((f % self.phone_cap) as usize)
            .copied()
            .unwrap_or(Phone::SIL.index() as u8)
    }

    fn on_audio_frame(&mut self, f: &MfscFrame<'_>, on_frame: &mut impl FnMut(&AnimFrame<'_>)) {
        let row = (f.index % self.audio_cap.max(1)) as usize;
        let bands = self.bands;
        let model = self.model;
        if model.precision() == Precision::Int8 {
            let mut z = [0f32; crate::mfsc::MAX_BANDS];
            let z = &mut z[..bands.min(crate::mfsc::MAX_BANDS)];
            z.copy_from_slice(&f.bands[..z.len()]);
            if let Some(colour) = &mut self.colour {
                colour.apply(z);
            }
            model.normalise(z);
            if let Some(dst) = self.audio_i8.get_mut(row * bands..(row + 1) * bands) {
                network::quantize_audio(model, z, dst);
            }
        } else if let Some(dst) = self.audio_f32.get_mut(row * bands..(row + 1) * bands) {
            dst.copy_from_slice(&f.bands[..bands.min(f.bands.len())]);
            if let Some(colour) = &mut self.colour {
                colour.apply(dst);
            }
            model.normalise(dst);
        }
        self.audio_rows = f.index + 1;
        self.rows_complete(self.audio_rows, None, on_frame);
    }

    /// Text-only models: the audio only advances the clock.
    fn advance_clock(&mut self, n: u64, on_frame: &mut impl FnMut(&AnimFrame<'_>)) {
        self.samples += n;
        let complete = self.samples / (self.ratio * self.hop);
        self.rows_complete(complete * self.ratio, None, on_frame);
    }

    /// Audio rows `[0, complete)` have all their input (for text-only models, the clock's);
    /// `total`: the signal's length in video frames, once it has ended. Predicts and emits
    /// what that allows.
    fn rows_complete(
        &mut self,
        complete: u64,
        total: Option<u64>,
        on_frame: &mut impl FnMut(&AnimFrame<'_>),
    ) {
        // Centre c needs rows up to (c + 1)·r + need_rows − 1 (clamped to the end once it is
        // known).
        loop {
            let c = self.next_centre;
            let ready = match total {
                Some(t) => c < t,
                None => (c + 1) * self.ratio + self.shape.need_rows <= complete,
            };
            if !ready {
                break;
            }
            self.predict(c, total);
            self.next_centre += 1;
            // Frame v needs centres up to v + po.
            while self.next_emit + self.shape.po <= c {
                self.emit(self.next_emit, total, on_frame);
            }
        }
        if let Some(t) = total {
            while self.next_emit < t {
                self.emit(self.next_emit, total, on_frame);
            }
        }
    }

    fn finish(&mut self, on_frame: &mut impl FnMut(&AnimFrame<'_>)) {
        let audio_frames = if self.model.arch().uses_audio() {
            self.audio_rows
        } else {
            self.samples.div_ceil(self.hop)
        };
        let total = audio_frames.div_ceil(self.ratio);
        self.rows_complete(total * self.ratio, Some(total), on_frame);
    }

    fn predict(&mut self, c: u64, total: Option<u64>) {
        let model = self.model;
        let d = *model.dims();
        let last_frame = total.map_or(u64::MAX, |t| t.saturating_sub(1));
        // Phones.
        let mut phones = [0u8; 64];
        let kp = d.phone_frames.min(64);
        let reach = if model.arch().uses_phones() {
            self.shape.fp
        } else {
            0
        };
        self.assign_phones((c + reach).min(last_frame));
        for (i, p) in phones.iter_mut().take(kp).enumerate() {
            let f = (c + i as u64).saturating_sub(self.shape.pp).min(last_frame);
            *p = self.phone_of(f);
        }
        let phones = if model.arch().uses_phones() {
            &phones[..kp]
        } else {
            &phones[..0]
        };
        // Audio rows (c + 1)·r + fa − rows … (c + 1)·r + fa − 1, clamped to the rows that exist.
        let bands = self.bands;
        let rows = d.audio_rows as u64;
        let last_row = self.audio_rows.saturating_sub(1);
        let first = ((c + 1) * self.ratio + self.shape.fa) as i64 - rows as i64;
        let cap = self.audio_cap.max(1);
        let slot = (c % d.output_frames as u64) as usize * d.output_frames * d.components;
        let out_len = d.output_frames * d.components;
        let Some(out) = self.preds.get_mut(slot..slot + out_len) else {
            return;
        };
        let audio = model.arch().uses_audio();
        let gather = Gather {
            first,
            rows,
            last_row,
            cap,
            bands,
        };
        let result = if model.precision() == Precision::Int8 {
            if audio {
                gather.copy(self.audio_i8, self.window_i8);
            }
            network::forward_i8(model, phones, self.window_i8, self.scratch, out)
        } else {
            if audio {
                gather.copy(self.audio_f32, self.window_f32);
            }
            network::forward_f32(model, phones, self.window_f32, self.scratch, out)
        };
        if result.is_err() {
            // Unreachable for a checked model and the workspace `new` checked; emit zeros rather
            // than stale numbers.
            out.fill(0.0);
        }
    }

    fn emit(&mut self, v: u64, total: Option<u64>, on_frame: &mut impl FnMut(&AnimFrame<'_>)) {
        let model = self.model;
        let d = *model.dims();
        let (k, kv) = (d.components, d.output_frames);
        let last = total.map_or(u64::MAX, |t| t.saturating_sub(1));
        // The centres whose output windows cover v.
        let (po, fo) = (self.shape.po, self.shape.fo);
        let lo = v.saturating_sub(fo);
        let hi = (v + po).min(last);
        self.pca.fill(0.0);
        let mut n = 0u32;
        for c in lo..=hi {
            let slot = (c % kv as u64) as usize * kv * k;
            let off = (v + po - c) as usize * k;
            if let Some(w) = self.preds.get(slot + off..slot + off + k) {
                for (a, &x) in self.pca.iter_mut().zip(w) {
                    *a += x;
                }
                n += 1;
            }
        }
        let n = n.max(1) as f32;
        self.pca.iter_mut().for_each(|a| *a /= n);
        let mut flat = [0f32; 2 * LANDMARK_COUNT];
        model.reconstruct(self.pca, &mut flat);
        let vp = self.viewport;
        for (p, xy) in self.landmarks.iter_mut().zip(flat.chunks_exact(2)) {
            *p = [xy[0] * vp.scale + vp.x, xy[1] * vp.scale + vp.y];
        }
        let phone = Phone::from_index(usize::from(self.phone_of(v))).unwrap_or(Phone::SIL);
        on_frame(&AnimFrame {
            index: v,
            time: self.clock.centre(v),
            phone,
            pca: self.pca,
            landmarks: &self.landmarks,
            viewport: self.viewport,
        });
        self.next_emit = v + 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_lays_out_index_phone_landmarks_blendshapes_visemes() {
        let lm: [[f32; 2]; LANDMARK_COUNT] = core::array::from_fn(|i| [i as f32, -(i as f32)]);
        let bs: [f32; crate::blendshapes::COUNT] = core::array::from_fn(|i| 100.0 + i as f32);
        let vs: crate::visemes::Weights = core::array::from_fn(|i| 200.0 + i as f32);
        let p = Phone::parse("m").unwrap();
        let r = record(41, p, &lm, &bs, &vs);
        assert_eq!(r[..2], [41.0, p.index() as f32]);
        assert_eq!(r[2 + 2 * 35..2 + 2 * 36], [35.0, -35.0]);
        let b = 2 + 2 * LANDMARK_COUNT;
        assert_eq!(r[b..b + crate::blendshapes::COUNT], bs);
        assert_eq!(r[b + crate::blendshapes::COUNT..], vs);
    }
    use crate::mfsc::{Samples, extract};
    use crate::model::testing::{K, Lcg, TestModel};
    use crate::model::{Arch, Windows};
    use std::vec::Vec;

    fn clip(n: usize, seed: u64) -> Vec<i16> {
        let mut rng = Lcg(seed);
        (0..n)
            .map(|t| {
                let env = libm::sinf(t as f32 * 0.0007).abs();
                (env * (9000.0 * libm::sinf(t as f32 * 0.05) + 3000.0 * rng.unit())) as i16
            })
            .collect()
    }

    fn events() -> Vec<(Phone, f64)> {
        ["sil", "hh", "ah", "l", "ow", "sp", "m", "aa", "sil"]
            .iter()
            .enumerate()
            .map(|(i, p)| (Phone::parse(p).unwrap(), 0.02 + 0.11 * i as f64))
            .collect()
    }

    /// The whole recording at once, written from the definitions (clamped windows, temporal
    /// mean), independently of the animator's rings.
    fn batch(m: &Model<'_>, audio: &[i16], ev: &[(Phone, f64)]) -> Vec<Vec<f32>> {
        let d = *m.dims();
        let g = *m.geometry();
        let mut rows: Vec<Vec<f32>> = Vec::new();
        let mut estimate = vec![0f32; m.dims().bands];
        let mut colour = crate::colour::ColourNorm::of_model(m, &mut estimate);
        extract(&m.mfsc_config(), Samples::I16(audio), |f| {
            let mut z = f.bands.to_vec();
            if let Some(c) = &mut colour {
                c.apply(&mut z);
            }
            m.normalise(&mut z);
            rows.push(z);
        })
        .unwrap();
        let n = (audio.len() as u64).div_ceil(g.hop as u64) as usize;
        let t = n.div_ceil(d.ratio);
        let clock = m.clock();
        let phone_of = |v: usize| {
            let c = clock.centre(v as u64);
            ev.iter()
                .rfind(|e| e.1 <= c)
                .map_or(Phone::SIL.index() as u8, |e| e.0.index() as u8)
        };
        // Windows as `Windows` defines them: past parts and futures.
        let (fa, fp, fo) = (d.audio_future, d.phone_future, d.output_future);
        let pp = d.phone_frames - 1 - fp;
        let po = d.output_frames - 1 - fo;
        let mut scratch = vec![0u32; network::scratch_words(m)];
        let mut preds = Vec::new();
        for c in 0..t {
            let phones: Vec<u8> = (0..d.phone_frames)
                .map(|i| phone_of((c + i).saturating_sub(pp).min(t - 1)))
                .collect();
            let mut win = Vec::new();
            for i in 0..d.audio_rows {
                let j = ((c + 1) * d.ratio + fa) as i64 - d.audio_rows as i64 + i as i64;
                win.extend_from_slice(&rows[j.clamp(0, n as i64 - 1) as usize]);
            }
            let mut out = vec![0f32; d.output_frames * d.components];
            let ph = if m.arch().uses_phones() {
                &phones[..]
            } else {
                &[][..]
            };
            match m.precision() {
                Precision::Int8 => {
                    let mut q = vec![0i8; win.len()];
                    network::quantize_audio(m, &win, &mut q);
                    network::forward_i8(m, ph, &q, &mut scratch, &mut out).unwrap()
                }
                Precision::F32 => {
                    network::forward_f32(m, ph, &win, &mut scratch, &mut out).unwrap()
                }
            }
            preds.push(out);
        }
        (0..t)
            .map(|v| {
                let mut acc = vec![0f32; d.components];
                let mut cnt = 0;
                let lo = v.saturating_sub(fo);
                for (c, pred) in preds
                    .iter()
                    .enumerate()
                    .take((v + po).min(t - 1) + 1)
                    .skip(lo)
                {
                    let off = (v + po - c) * d.components;
                    for (a, x) in acc.iter_mut().zip(&pred[off..off + d.components]) {
                        *a += x;
                    }
                    cnt += 1;
                }
                acc.iter_mut().for_each(|a| *a /= cnt as f32);
                acc
            })
            .collect()
    }

    type Emitted = (u64, Vec<f32>, Phone, [[f32; 2]; 36]);

    fn stream(m: &Model<'_>, audio: &[i16], ev: &[(Phone, f64)], chunk: usize) -> Vec<Emitted> {
        let req = Animator::<512>::requirements(m);
        let mut ws = vec![0u32; req.workspace_words];
        let mut a = Animator::<512>::new(m, &mut ws).unwrap();
        drive(&mut a, audio, ev, chunk)
    }

    fn drive(
        a: &mut Animator<'_, '_, 512>,
        audio: &[i16],
        ev: &[(Phone, f64)],
        chunk: usize,
    ) -> Vec<Emitted> {
        let mut out = Vec::new();
        // Phones known before the audio reaching their start.
        let mut feed = PhoneFeed::new(ev, 16_000);
        let mut pushed = 0u64;
        for c in audio.chunks(chunk) {
            pushed += c.len() as u64;
            feed.until(a, pushed).unwrap();
            a.push_i16(c, |f| {
                out.push((f.index, f.pca.to_vec(), f.phone, *f.landmarks))
            });
        }
        feed.rest(a).unwrap();
        a.finish(|f| out.push((f.index, f.pca.to_vec(), f.phone, *f.landmarks)));
        out
    }

    #[test]
    fn built_in_place_it_computes_the_same() {
        let audio = clip(9_000, 3);
        let ev = events();
        let t = TestModel::new(Arch::Multimodal, true, 5);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        let want = stream(&m, &audio, &ev, 160);
        let req = Animator::<512>::requirements(&m);
        let mut ws = vec![0u32; req.workspace_words];
        let mut slot = None;
        let a = Animator::<512>::new_in(&mut slot, &m, &mut ws).unwrap();
        assert_eq!(drive(a, &audio, &ev, 160), want);
        // A failed build leaves the slot empty.
        let mut small = vec![0u32; req.workspace_words - 1];
        let mut slot = None;
        let e = Animator::<512>::new_in(&mut slot, &m, &mut small).map(|_| ());
        assert!(matches!(e, Err(Error::BufferTooSmall { .. })));
        assert!(slot.is_none());
        let mut slot = None;
        let e = Animator::<1024>::new_in(&mut slot, &m, &mut ws).map(|_| ());
        assert!(matches!(e, Err(Error::FftLenMismatch { .. })));
        assert!(slot.is_none());
    }

    /// `t`'s file with a colour reference (format version 3): a tilt across the bands.
    fn with_colour(t: &TestModel) -> Vec<u8> {
        let blob = t.blob();
        let colour: Vec<u8> = (0..blob.mfsc.bands)
            .flat_map(|b| (-3.0 - 0.2 * f32::from(b)).to_le_bytes())
            .collect();
        let extras = crate::model::Extras { colour: &colour };
        let mut buf = vec![0u8; t.bytes().len() + colour.len() + 16];
        let n = crate::model::encode_with(&blob, &extras, &mut buf).unwrap();
        buf.truncate(n);
        buf
    }

    #[test]
    fn colour_normalisation_streams_as_its_definition_and_restarts_with_the_signal() {
        let audio = clip(16_000 + 123, 1);
        let ev = events();
        for arch in [Arch::Speech, Arch::Multimodal] {
            for int8 in [true, false] {
                let t = TestModel::new(arch, int8, 21);
                let bytes = with_colour(&t);
                let m = Model::from_bytes(&bytes).unwrap();
                assert!(m.colour_reference().is_some());
                let want = batch(&m, &audio, &ev);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                for chunk in [1, 160, 4000] {
                    let got = stream(&m, &audio, &ev, chunk);
                    assert_eq!(got.len(), want.len());
                    for ((_, pca, _, _), w) in got.iter().zip(&want) {
                        assert_eq!(bits(pca), bits(w), "{arch:?} int8 {int8} chunk {chunk}");
                    }
                }
                // It changes what the network hears: not the plain model's frames.
                let plain_bytes = t.bytes();
                let plain = Model::from_bytes(&plain_bytes).unwrap();
                let other = stream(&plain, &audio, &ev, 160);
                assert!(other.iter().zip(&want).any(|(o, w)| bits(&o.1) != bits(w)));
                // A second clip on the same animator starts from the reference again.
                let req = Animator::<512>::requirements(&m);
                let mut ws = vec![0u32; req.workspace_words];
                let mut a = Animator::<512>::new(&m, &mut ws).unwrap();
                let first = drive(&mut a, &audio, &ev, 160);
                let second = drive(&mut a, &audio, &ev, 160);
                assert_eq!(first, second);
            }
        }
    }

    #[test]
    fn streaming_equals_the_whole_recording_bit_for_bit() {
        let audio = clip(16_000 + 123, 1);
        let ev = events();
        for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
            for int8 in [true, false] {
                let t = TestModel::new(arch, int8, 21);
                let bytes = t.bytes();
                let m = Model::from_bytes(&bytes).unwrap();
                let want = batch(&m, &audio, &ev);
                assert_eq!(want.len(), 26, "ceil(ceil(16123 / 160) / 4)");
                for chunk in [1, 37, 160, 640, 4000, audio.len()] {
                    let got = stream(&m, &audio, &ev, chunk);
                    assert_eq!(got.len(), want.len(), "{arch:?} chunk {chunk}");
                    for (i, ((idx, pca, _, lm), w)) in got.iter().zip(&want).enumerate() {
                        assert_eq!(*idx, i as u64);
                        assert_eq!(
                            pca.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                            w.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                            "{arch:?} int8 {int8} chunk {chunk} frame {i}"
                        );
                        let mut flat = [0f32; 72];
                        m.reconstruct(w, &mut flat);
                        assert_eq!(lm[7], [flat[14], flat[15]]);
                    }
                }
            }
        }
    }

    /// Windows of every kind: live (no future), short futures, lengths that are not `r` times an
    /// odd number, futures longer than the past, and the centred ones written as version 2.
    fn window_shapes() -> [Windows; 5] {
        let w = |audio, phones, output, audio_future, phones_future, output_future| Windows {
            audio,
            phones,
            output,
            audio_future,
            phones_future,
            output_future,
        };
        [
            w(9, 3, 1, 0, 0, 0),
            w(10, 4, 2, 1, 1, 1),
            w(12, 5, 3, 11, 4, 0),
            w(7, 6, 3, 2, 0, 2),
            w(12, 5, 3, 4, 2, 1),
        ]
    }

    #[test]
    fn any_windows_stream_as_their_definition_bit_for_bit() {
        let audio = clip(16_000 + 123, 6);
        let ev = events();
        for windows in window_shapes() {
            for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
                for int8 in [true, false] {
                    let t = TestModel::with_windows(arch, int8, 8, windows);
                    let bytes = t.bytes();
                    let m = Model::from_bytes(&bytes).unwrap();
                    let want = batch(&m, &audio, &ev);
                    for chunk in [1, 37, 640, audio.len()] {
                        let got = stream(&m, &audio, &ev, chunk);
                        assert_eq!(got.len(), want.len());
                        for (i, ((idx, pca, ..), w)) in got.iter().zip(&want).enumerate() {
                            assert_eq!(*idx, i as u64);
                            assert_eq!(
                                pca.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                                w.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                                "{windows:?} {arch:?} int8 {int8} chunk {chunk} frame {i}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_lookahead_follows_the_futures() {
        // Frame v comes out exactly when `lookahead_samples` past its end ((v + 1) · 640) are
        // in: frame 2 at sample 3 · 640 + lookahead.
        let audio = clip(16_000, 4);
        for windows in window_shapes() {
            for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
                let t = TestModel::with_windows(arch, true, 8, windows);
                let bytes = t.bytes();
                let m = Model::from_bytes(&bytes).unwrap();
                let req = Animator::<512>::requirements(&m);
                let mut ws = vec![0u32; req.workspace_words];
                let mut a = Animator::<512>::new(&m, &mut ws).unwrap();
                let before = 3 * 640 + req.lookahead_samples as usize - 1;
                let mut n = 0;
                a.push_i16(&audio[..before], |_| n += 1);
                assert_eq!(n, 2, "{windows:?} {arch:?}");
                a.push_i16(&audio[before..][..1], |_| n += 1);
                assert_eq!(n, 3, "{windows:?} {arch:?}");
            }
        }
        // A live audio model: no future audio, one output frame: only the analysis window's
        // overhang (120 samples, 7.5 ms) is waited for.
        let t = TestModel::with_windows(Arch::Speech, true, 8, window_shapes()[0]);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        let req = Animator::<512>::requirements(&m);
        assert_eq!((req.lookahead_frames, req.lookahead_samples), (0, 120));
        assert_eq!(req.lookahead_ms, 7.5);
        // Audio future 1 row (160 samples) and output past 0: 280 samples.
        let t = TestModel::with_windows(Arch::Speech, true, 8, window_shapes()[1]);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        let req = Animator::<512>::requirements(&m);
        assert_eq!((req.lookahead_frames, req.lookahead_samples), (1, 280));
    }

    #[test]
    fn modes_use_the_inputs_they_were_trained_on() {
        let ev = events();
        let (a1, a2) = (clip(12_000, 1), clip(12_000, 2));
        let pcas = |m: &Model<'_>, audio: &[i16], ev: &[(Phone, f64)]| {
            stream(m, audio, ev, 500)
                .into_iter()
                .map(|f| f.1)
                .collect::<Vec<_>>()
        };
        // Speech-only: phones change nothing but the reported phone; audio changes the output.
        let t = TestModel::new(Arch::Speech, true, 3);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        assert_eq!(pcas(&m, &a1, &ev), pcas(&m, &a1, &[]));
        assert_ne!(pcas(&m, &a1, &ev), pcas(&m, &a2, &ev));
        let frames = stream(&m, &a1, &ev, 500);
        assert_eq!(
            frames[5].2.name(),
            "hh",
            "frame 5's centre is 0.22 s: `ah` (0.24 s) not yet"
        );
        assert_eq!(frames[6].2.name(), "ah", "frame 6's centre is 0.26 s");
        // Text-only: audio content changes nothing; phones do.
        let t = TestModel::new(Arch::Text, true, 3);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        assert_eq!(pcas(&m, &a1, &ev), pcas(&m, &a2, &ev));
        assert_ne!(pcas(&m, &a1, &ev), pcas(&m, &a1, &[]));
        // Multimodal: both matter.
        let t = TestModel::new(Arch::Multimodal, true, 3);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        assert_ne!(pcas(&m, &a1, &ev), pcas(&m, &a2, &ev));
        assert_ne!(pcas(&m, &a1, &ev), pcas(&m, &a1, &[]));
    }

    #[test]
    fn requirements_lookahead_and_phone_contract() {
        let t = TestModel::new(Arch::Multimodal, true, 3);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        let req = Animator::<512>::requirements(&m);
        // Half windows: audio 1, phones 2, output 1 → 3 frames; overhang W + offset − H = 400 +
        // (80 − 200) − 160 = 120 samples.
        assert_eq!(req.lookahead_frames, 3);
        assert_eq!(req.lookahead_samples, 3 * 640 + 120);
        assert_eq!(req.lookahead_ms, 127.5);
        let mut small = vec![0u32; req.workspace_words - 1];
        assert!(matches!(
            Animator::<512>::new(&m, &mut small),
            Err(Error::BufferTooSmall { .. })
        ));
        let mut ws = vec![0u32; req.workspace_words];
        assert!(matches!(
            Animator::<1024>::new(&m, &mut ws),
            Err(Error::FftLenMismatch { .. })
        ));
        let mut a = Animator::<512>::new(&m, &mut ws).unwrap();
        // Frame v comes out once lookahead_samples past its end have been pushed.
        let audio = clip(16_000, 4);
        let mut n = 0;
        let end_of_frame_0 = 640;
        a.push_i16(
            &audio[..end_of_frame_0 + req.lookahead_samples as usize - 1],
            |_| n += 1,
        );
        assert_eq!(n, 0);
        a.push_i16(
            &audio[end_of_frame_0 + req.lookahead_samples as usize - 1..][..1],
            |_| n += 1,
        );
        assert_eq!(n, 1);
        let aa = Phone::parse("aa").unwrap();
        assert_eq!(
            a.push_phone(aa, 0.01),
            Err(Error::PhoneTooLate {
                frame: 0,
                open_from: 4
            }),
            "frame 0 came out after centre 1, whose phone window reaches frame 3"
        );
        a.push_phone(aa, 0.5).unwrap();
        assert_eq!(a.push_phone(aa, 0.4), Err(Error::PhoneOutOfOrder));
        assert_eq!(a.push_phone(aa, f64::NAN), Err(Error::InvalidTime));
        assert_eq!(a.push_phone(aa, 1e300), Err(Error::InvalidTime));
        assert_eq!(a.push_phone(aa, -1.0), Err(Error::InvalidTime));
        for i in 1..PHONE_QUEUE {
            a.push_phone(aa, 0.5 + i as f64).unwrap();
        }
        assert_eq!(a.push_phone(aa, 99.0), Err(Error::PhoneQueueFull));
        // A 150 px frame placed into a 300 × 200 image: scale 200/150, x offset 50.
        let vp = Viewport::fit(150.0, 300.0, 200.0);
        assert_eq!((vp.scale, vp.x, vp.y), (200.0 / 150.0, 50.0, 0.0));
        a.reset();
        let mut plain = Vec::new();
        a.push_i16(&audio, |f| plain.push(*f.landmarks));
        a.reset();
        a.set_viewport(vp);
        let mut placed = Vec::new();
        a.push_i16(&audio, |f| placed.push(*f.landmarks));
        assert_eq!(plain.len(), placed.len());
        for (p, q) in plain.iter().flatten().zip(placed.iter().flatten()) {
            assert_eq!(q[0], p[0] * vp.scale + 50.0);
            assert_eq!(q[1], p[1] * vp.scale);
        }
        let _ = K;
    }

    #[test]
    fn models_at_the_loaders_limits_give_finite_landmarks_for_any_audio() {
        // The "Bounded values" argument of the model module, tested at its extremes: every stored
        // number at a limit, with full-scale, silent, clipped-float and NaN audio, drawn into a
        // viewport that magnifies the smallest frame by 10^6.
        let loud: Vec<i16> = (0..6000)
            .map(|t| if (t / 3) % 2 == 0 { i16::MAX } else { i16::MIN })
            .collect();
        let signals: [Vec<f32>; 4] = [
            vec![0.0; 6000],
            loud.iter().map(|&s| f32::from(s) / 32768.0).collect(),
            clip(6000, 9)
                .iter()
                .map(|&s| f32::from(s) / 32768.0)
                .collect(),
            (0..6000)
                .map(|t| match t % 4 {
                    0 => f32::NAN,
                    1 => 1e30,
                    2 => -1.0,
                    _ => f32::NEG_INFINITY,
                })
                .collect(),
        ];
        for arch in [Arch::Text, Arch::Speech, Arch::Multimodal] {
            for int8 in [true, false] {
                for seed in 0..3 {
                    let t = TestModel::new(arch, int8, seed).at_the_limits(100 + seed);
                    let bytes = crate::model::testing::encode_vec(&t.extreme_blob());
                    let m = Model::from_bytes(&bytes).expect("limits are accepted");
                    let req = Animator::<512>::requirements(&m);
                    let mut ws = vec![0u32; req.workspace_words];
                    let mut a = Animator::<512>::new(&m, &mut ws).unwrap();
                    a.set_viewport(Viewport::fit(m.frame_px(), 1000.0, 1000.0));
                    for x in &signals {
                        a.reset();
                        for (i, (p, _)) in events().iter().enumerate() {
                            a.push_phone(*p, 0.02 + 0.03 * i as f64).unwrap();
                        }
                        let mut frames = 0;
                        let mut finite = true;
                        let mut check = |f: &AnimFrame<'_>| {
                            frames += 1;
                            finite &= f
                                .pca
                                .iter()
                                .chain(f.landmarks.iter().flatten())
                                .all(|v| v.is_finite());
                        };
                        a.push_f32(x, &mut check);
                        a.finish(&mut check);
                        assert!(frames > 5 && finite, "{arch:?} int8 {int8} seed {seed}");
                    }
                }
            }
        }
    }

    #[test]
    fn values_past_the_limits_are_refused() {
        use crate::model::{MAX_MAGNITUDE, MIN_SCALE};
        let t = TestModel::new(Arch::Multimodal, false, 4);
        let q = TestModel::new(Arch::Multimodal, true, 4);
        let out_of_range = |b: &crate::model::Blob<'_>| {
            let bytes = crate::model::testing::encode_vec(b);
            matches!(
                Model::from_bytes(&bytes),
                Err(Error::ModelOutOfRange { .. })
            )
        };
        let big = (MAX_MAGNITUDE * 1.01).to_le_bytes();
        let mut w = t.output.2.weights.clone();
        w[..4].copy_from_slice(&big);
        let mut b = t.blob();
        if let crate::model::Params::F32 { weights, .. } = &mut b.network.output.params {
            *weights = &w;
        }
        assert!(out_of_range(&b), "f32 weight above 1e6");
        // The case: an output scale of 3e38 gave NaN landmarks.
        let mut sc = q.output.2.scale.clone();
        sc[4..8].copy_from_slice(&3e38f32.to_le_bytes());
        let mut b = q.blob();
        if let crate::model::Params::Int8 { scale, .. } = &mut b.network.output.params {
            *scale = &sc;
        }
        assert!(out_of_range(&b), "accumulator scale 3e38");
        let mut sd = t.std.clone();
        sd[8..12].copy_from_slice(&(MIN_SCALE * 0.9).to_le_bytes());
        let mut b = t.blob();
        b.zscore.std = &sd;
        assert!(out_of_range(&b), "deviation under 1e-3");
        let mut mean = t.shape_mean.clone();
        mean[..4].copy_from_slice(&f32::NAN.to_le_bytes());
        let mut b = t.blob();
        b.shape.mean = &mean;
        assert!(out_of_range(&b), "NaN mean shape");
        for px in [0.0, MIN_SCALE * 0.5, 2e6, f32::INFINITY] {
            let mut b = t.blob();
            b.shape.frame_px = px;
            assert!(out_of_range(&b), "frame {px}");
        }
        for inv in [0.0, 2e6, f32::NAN] {
            let mut b = q.blob();
            b.network.audio_inv_scale = inv;
            assert!(out_of_range(&b), "input scale {inv}");
        }
    }

    #[test]
    fn minutes_at_a_rounded_hop_keep_the_audio_s_time() {
        // 16 kHz and 60 fps, r = 2: a hop of 133 samples, video frames of 266 (16.625 ms, not
        // 16.667): the nominal (v + ½) / 60 would run 0.25 % ahead, 0.45 s after 3 minutes.
        let rate = 16_000u32;
        let seconds = 180;
        let n = rate as usize * seconds;
        let audio: Vec<i16> = (0..n)
            .map(|t| {
                let env = libm::sinf(t as f32 * 0.0007).abs();
                (env * 9000.0 * libm::sinf(t as f32 * 0.05)) as i16
            })
            .collect();
        // A phone every 0.37 s (no multiple of the frame), cycling through the inventory.
        let events: Vec<(Phone, f64)> = (0..(seconds as f64 / 0.37) as usize)
            .map(|i| {
                let p = Phone::from_index(i % crate::phones::PHONE_COUNT).unwrap();
                (p, 0.013 + 0.37 * i as f64)
            })
            .collect();
        for arch in [Arch::Multimodal, Arch::Text] {
            let t = TestModel::with_windows(arch, true, 7, Windows::centred(10, 5, 3, 2));
            let mut blob = t.blob();
            blob.mfsc = crate::model::MfscParams::from(crate::mfsc::MfscConfig::savee(rate));
            let bytes = crate::model::testing::encode_vec(&blob);
            let m = Model::from_bytes(&bytes).unwrap();
            let clock = m.clock();
            assert_eq!(clock.frame_samples, 266);
            let req = Animator::<512>::requirements(&m);
            let mut ws = vec![0u32; req.workspace_words];
            let mut a = Animator::<512>::new(&m, &mut ws).unwrap();
            let mut got: Vec<(u64, f64, Phone)> = Vec::new();
            let mut feed = PhoneFeed::new(&events, rate);
            let mut pushed = 0u64;
            for c in audio.chunks(160) {
                pushed += c.len() as u64;
                feed.until(&mut a, pushed).unwrap();
                a.push_i16(c, |f| got.push((f.index, f.time, f.phone)));
            }
            feed.rest(&mut a).unwrap();
            a.finish(|f| got.push((f.index, f.time, f.phone)));
            // ⌈⌈n / 133⌉ / 2⌉ frames: 10 828 for 3 minutes, not the nominal 10 800.
            assert_eq!(got.len(), (n as u64).div_ceil(133).div_ceil(2) as usize);
            assert_eq!(got.len(), 10_828);
            for (k, &(index, time, phone)) in got.iter().enumerate() {
                assert_eq!(index, k as u64);
                // The time of the audio it came from, samples [266 k, 266 (k + 1)).
                let audio_centre = (266.0 * k as f64 + 133.0) / f64::from(rate);
                assert!((time - audio_centre).abs() < 1e-9, "{arch:?} frame {k}");
                assert_eq!(time.to_bits(), clock.centre(k as u64).to_bits());
                // Its phone is the one sounding at its centre.
                let want = events
                    .iter()
                    .rfind(|e| e.1 <= time)
                    .map_or(Phone::SIL, |e| e.0);
                assert_eq!(phone, want, "{arch:?} frame {k} at {time} s");
            }
            // Each event lands in the frame that contains it or the next, less than a frame
            // before that frame's centre.
            for &(p, start) in &events {
                let v = clock.first_centre_from(start) as usize;
                let at = clock.frame_at(start) as usize;
                assert!(v == at || v == at + 1);
                if let Some(&(_, time, phone)) = got.get(v) {
                    assert!(start <= time && time - start < clock.period());
                    assert_eq!(phone, p, "{arch:?} event at {start} s");
                }
            }
            // The last frame is at the end of the audio; the nominal clock, 27 frames ahead.
            let (last, time, _) = *got.last().unwrap();
            assert!((time - seconds as f64).abs() < clock.period());
            let nominal = (last as f64 + 0.5) / 60.0;
            assert!(
                ((nominal - time) * 60.0 - 27.0).abs() < 0.1,
                "{nominal} vs {time}"
            );
        }
    }

    #[test]
    fn nan_audio_is_repaired_not_propagated() {
        let t = TestModel::new(Arch::Speech, false, 3);
        let bytes = t.bytes();
        let m = Model::from_bytes(&bytes).unwrap();
        let req = Animator::<512>::requirements(&m);
        let mut ws = vec![0u32; req.workspace_words];
        let mut a = Animator::<512>::new(&m, &mut ws).unwrap();
        let mut x: Vec<f32> = clip(8000, 5)
            .iter()
            .map(|&s| f32::from(s) / 32768.0)
            .collect();
        x[1000] = f32::NAN;
        x[2000] = f32::INFINITY;
        x[3000] = 7.0;
        let mut ok = true;
        a.push_f32(&x, |f| {
            ok &= f
                .pca
                .iter()
                .chain(f.landmarks.iter().flatten())
                .all(|v| v.is_finite())
        });
        a.finish(|f| ok &= f.pca.iter().all(|v| v.is_finite()));
        assert!(ok);
    }
}
