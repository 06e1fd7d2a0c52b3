//! # speechface-ffi — the runtime from C
//!
//! The no_std runtime ([`speechface`]) behind a C API, built as `libspeechface_ffi.a` (and, on
//! hosts, `libspeechface_ffi.so`), with the header `include/speechface.h` generated from this file
//! by cbindgen. Everything the Rust firmware does, a C firmware can do the same way and gets
//! the same bits:
//!
//! - **the model is read in place**: [`sf_model_open`] checks a model file where it lies (flash,
//!   a `const` array, a file read into memory) and keeps pointers into it; nothing is copied;
//! - **the caller owns all memory**: [`sf_animator_requirements`] says how many bytes (and which
//!   alignment) an animator needs, [`sf_animator_init`] builds it in the caller's buffer (a
//!   `static` array on a microcontroller). [`sf_model`](SfModel), [`sf_rig`](SfRig) and [`sf_visemes`](SfVisemes) are
//!   plain structs of fixed size the caller declares;
//! - **no heap, no panics**: no function allocates; none can unwind into C; a null or
//!   uninitialised handle is refused with a status code, never dereferenced;
//! - **every error is a code**: functions return `0` ([`SF_OK`]) or a negative status; counts
//!   are never negative. [`sf_status_message`] turns a status into a sentence that says what was
//!   wrong and what to do.
//!
//! ```c
//! #include "speechface.h"
//!
//! static sf_model model;
//! static uint64_t memory[4096];              /* at least sf_requirements.memory_bytes */
//!
//! static void on_frame(void *user, const sf_frame *f) {
//!     /* f->landmarks[i][0], f->landmarks[i][1]: the 36 points; f->index, f->time, f->phone */
//! }
//!
//! int start(const uint8_t *file, size_t len) {
//!     sf_animator *a;
//!     int32_t s = sf_model_open(file, len, &model);
//!     if (s == SF_OK) s = sf_animator_init(memory, sizeof memory, &model, SF_FRONT_END_F32, &a);
//!     if (s != SF_OK) { puts(sf_status_message(s)); return s; }
//!     /* then, as audio arrives: */
//!     /* sf_animator_push_i16(a, samples, n, on_frame, NULL); */
//!     return 0;
//! }
//! ```
//!
//! # Lifetimes, in C terms
//! The model file's bytes must stay where they are, unchanged, as long as the `sf_model`
//! opened on them is used; the `sf_model` must stay where it is (not be copied or moved) as
//! long as an animator built on it is used; the animator's memory belongs to the animator until
//! the caller stops using it. Nothing needs closing: forgetting a handle frees it. Handles are
//! not thread-safe: use one from one thread at a time.
//!
//! # Features
//! `fft-256`, `fft-512`, `fft-1024`, `fft-2048` (all four and `signatures` by default): the front-ends the library
//! carries (a model needs the one of its sample rate; every shipped model is 16 kHz, 512);
//! `dsp`: the Armv7E-M DSP kernels; `signatures`: [`sf_model_open_signed`]. The header is the
//! same whatever the features: a function whose feature is off returns a status that says so.
#![no_std]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::todo,
    clippy::unimplemented,
    clippy::unreachable,
    clippy::undocumented_unsafe_blocks
)]
// The C names of the types (`sf_model`, …) are set in cbindgen.toml; the Rust ones follow Rust.

#[cfg(not(any(feature = "f32-front-end", feature = "fixed-front-end")))]
compile_error!(
    "speechface-ffi animates with an MFSC front-end: enable the cargo feature f32-front-end \
     (cores with an FPU), fixed-front-end (cores without one) or both"
);

// Hosts: std's panic handler (nothing here panics, but a cdylib or staticlib must name one).
#[cfg(not(target_os = "none"))]
extern crate std;

use core::ffi::{c_char, c_void};
use core::mem::{align_of, size_of};

use speechface::Error;
use speechface::animator::{AnimFrame, Animator, Viewport};
use speechface::blendshapes::BlendshapeConfig;
use speechface::landmarks::LANDMARK_COUNT;
use speechface::mfsc::FrontEnd;
use speechface::model::{Model, Precision};
use speechface::phones::Phone;
use speechface::rig::{Channel, Rig, RigConfig, RigOutput, Servo};
use speechface::visemes::LipVisemes;

/// Bare metal: a panic cannot happen (the runtime has none and this crate denies them), but the
/// library must name a handler; it stops the core.
#[cfg(all(target_os = "none", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

// ---------------------------------------------------------------------------------------------
// Status codes
// ---------------------------------------------------------------------------------------------

/// What a call returns: `SF_OK` (0) or a negative error (functions that count return a count,
/// 0 or more, instead of `SF_OK`). `sf_status_message` says what each means.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types)] // the C names, as C code spells them
pub enum SfStatus {
    /// Success.
    SF_OK = 0,
    /// A pointer argument is null.
    SF_ERR_NULL_POINTER = -1,
    /// A handle was never initialised (or its memory was overwritten).
    SF_ERR_NOT_INITIALISED = -2,
    /// The caller's buffer is smaller than `sf_requirements.memory_bytes`.
    SF_ERR_MEMORY_TOO_SMALL = -3,
    /// The caller's buffer is not aligned to `sf_requirements.memory_align`.
    SF_ERR_MEMORY_MISALIGNED = -4,
    /// The model's FFT length is not one this library was built with.
    SF_ERR_FFT_NOT_BUILT = -5,
    /// The library was built without Ed25519 signatures.
    SF_ERR_SIGNATURES_NOT_BUILT = -6,
    /// An argument is out of range (a non-finite or non-positive scale, a name buffer too small,
    /// a front-end that is not an `sf_front_end`).
    SF_ERR_INVALID_ARGUMENT = -7,
    /// The library was built without the front-end asked for.
    SF_ERR_FRONT_END_NOT_BUILT = -8,
    /// The file does not start with the magic bytes `SFMD`: not a speechface model.
    SF_ERR_MODEL_BAD_MAGIC = -10,
    /// The model's format version is newer than this library reads.
    SF_ERR_MODEL_VERSION = -11,
    /// The model file is shorter than its header says.
    SF_ERR_MODEL_TRUNCATED = -12,
    /// The model's CRC-32 does not match its payload.
    SF_ERR_MODEL_CHECKSUM = -13,
    /// The model's payload does not decode.
    SF_ERR_MODEL_CORRUPT = -14,
    /// The model decodes but its parts do not fit together, or its numbers are out of bounds.
    SF_ERR_MODEL_INCONSISTENT = -15,
    /// A signature was required and the file has none.
    SF_ERR_MODEL_UNSIGNED = -16,
    /// The file's signature is not the given key's.
    SF_ERR_MODEL_SIGNATURE = -17,
    /// The model uses a layer, size or front-end setting this runtime does not support.
    SF_ERR_MODEL_UNSUPPORTED = -18,
    /// A phone index is not one of the 41 symbols.
    SF_ERR_UNKNOWN_PHONE = -30,
    /// A phone event starts before the previous one.
    SF_ERR_PHONE_OUT_OF_ORDER = -31,
    /// A phone event came after the animator used the frames it covers.
    SF_ERR_PHONE_TOO_LATE = -32,
    /// More phone events wait than the animator's queue holds.
    SF_ERR_PHONE_QUEUE_FULL = -33,
    /// A time is negative, not finite, or beyond 10⁹ s.
    SF_ERR_INVALID_TIME = -34,
    /// Any other runtime error (see `sf_status_message`).
    SF_ERR_OTHER = -99,
}

use SfStatus::*;

impl SfStatus {
    /// Every status, for `sf_status_message`.
    const ALL: [SfStatus; 24] = [
        SF_OK,
        SF_ERR_NULL_POINTER,
        SF_ERR_NOT_INITIALISED,
        SF_ERR_MEMORY_TOO_SMALL,
        SF_ERR_MEMORY_MISALIGNED,
        SF_ERR_FFT_NOT_BUILT,
        SF_ERR_SIGNATURES_NOT_BUILT,
        SF_ERR_INVALID_ARGUMENT,
        SF_ERR_FRONT_END_NOT_BUILT,
        SF_ERR_MODEL_BAD_MAGIC,
        SF_ERR_MODEL_VERSION,
        SF_ERR_MODEL_TRUNCATED,
        SF_ERR_MODEL_CHECKSUM,
        SF_ERR_MODEL_CORRUPT,
        SF_ERR_MODEL_INCONSISTENT,
        SF_ERR_MODEL_UNSIGNED,
        SF_ERR_MODEL_SIGNATURE,
        SF_ERR_MODEL_UNSUPPORTED,
        SF_ERR_UNKNOWN_PHONE,
        SF_ERR_PHONE_OUT_OF_ORDER,
        SF_ERR_PHONE_TOO_LATE,
        SF_ERR_PHONE_QUEUE_FULL,
        SF_ERR_INVALID_TIME,
        SF_ERR_OTHER,
    ];
}

impl From<SfStatus> for i32 {
    fn from(s: SfStatus) -> i32 {
        s as i32
    }
}

/// The status of a runtime error.
fn status(e: Error) -> SfStatus {
    match e {
        Error::ModelBadMagic => SF_ERR_MODEL_BAD_MAGIC,
        Error::ModelVersion { .. } => SF_ERR_MODEL_VERSION,
        Error::ModelTruncated { .. } => SF_ERR_MODEL_TRUNCATED,
        Error::ModelChecksum { .. } => SF_ERR_MODEL_CHECKSUM,
        Error::ModelCorrupt => SF_ERR_MODEL_CORRUPT,
        Error::ModelInconsistent { .. } | Error::ModelOutOfRange { .. } => {
            SF_ERR_MODEL_INCONSISTENT
        }
        Error::ModelUnsigned => SF_ERR_MODEL_UNSIGNED,
        Error::ModelSignature => SF_ERR_MODEL_SIGNATURE,
        Error::UnsupportedOperator { .. }
        | Error::UnsupportedPreset { .. }
        | Error::UnsupportedSampleRate { .. }
        | Error::InvalidFrameRate
        | Error::InvalidRatio
        | Error::HopTooShort
        | Error::InvalidWindow
        | Error::WindowTooLong { .. }
        | Error::InvalidBands { .. }
        | Error::InvalidFrequencyRange { .. } => SF_ERR_MODEL_UNSUPPORTED,
        Error::BufferTooSmall { .. } => SF_ERR_MEMORY_TOO_SMALL,
        Error::UnknownPhone { .. } => SF_ERR_UNKNOWN_PHONE,
        Error::PhoneOutOfOrder => SF_ERR_PHONE_OUT_OF_ORDER,
        Error::PhoneTooLate { .. } => SF_ERR_PHONE_TOO_LATE,
        Error::PhoneQueueFull => SF_ERR_PHONE_QUEUE_FULL,
        Error::InvalidTime => SF_ERR_INVALID_TIME,
        _ => SF_ERR_OTHER,
    }
}

/// What a status means and what to do about it: a NUL-terminated sentence in static memory
/// (never null; an unknown code gets a sentence that says so).
#[unsafe(no_mangle)]
pub extern "C" fn sf_status_message(status: i32) -> *const c_char {
    let Some(status) = SfStatus::ALL.into_iter().find(|s| *s as i32 == status) else {
        return c"not a speechface status code".as_ptr();
    };
    let text: &'static core::ffi::CStr = match status {
        SF_OK => c"success",
        SF_ERR_NULL_POINTER => c"a pointer argument is NULL: pass the address of a real object",
        SF_ERR_NOT_INITIALISED => {
            c"the handle was never initialised (or its memory was overwritten): call sf_model_open, sf_animator_init, sf_rig_init or sf_visemes_init first and check that it returned SF_OK"
        }
        SF_ERR_MEMORY_TOO_SMALL => {
            c"the memory given is too small: give at least sf_requirements.memory_bytes bytes (sf_animator_requirements)"
        }
        SF_ERR_MEMORY_MISALIGNED => {
            c"the memory given is not aligned to sf_requirements.memory_align bytes: use a uint64_t array or _Alignas(8)"
        }
        SF_ERR_FFT_NOT_BUILT => {
            c"this build of libspeechface has no front-end for the model's FFT length (sf_model_info.fft_len): rebuild it with the cargo feature fft-N for that length, or use a model at the sample rate the build supports"
        }
        SF_ERR_SIGNATURES_NOT_BUILT => {
            c"this build of libspeechface cannot check signatures: rebuild it with the cargo feature signatures"
        }
        SF_ERR_INVALID_ARGUMENT => {
            c"an argument is out of range: a viewport scale must be finite and positive and its offsets finite; a name buffer must hold the name and its NUL; a front-end is SF_FRONT_END_F32 or SF_FRONT_END_FIXED"
        }
        SF_ERR_FRONT_END_NOT_BUILT => {
            c"this build of libspeechface lacks that front-end: rebuild it with the cargo feature f32-front-end or fixed-front-end"
        }
        SF_ERR_MODEL_BAD_MAGIC => {
            c"not a speechface model: the file does not start with SFMD; pass a .sfm file written by `speechface convert`"
        }
        SF_ERR_MODEL_VERSION => {
            c"the model's format is newer than this library reads: update libspeechface, or convert the model again with the matching speechface"
        }
        SF_ERR_MODEL_TRUNCATED => {
            c"the model file is shorter than its header says: it was cut off in copying or flashing; copy the whole file again"
        }
        SF_ERR_MODEL_CHECKSUM => {
            c"the model file's CRC-32 does not match its contents: it was damaged in copying or flashing; copy it again"
        }
        SF_ERR_MODEL_CORRUPT => {
            c"the model file's payload does not decode: it is damaged, or not written by `speechface convert`"
        }
        SF_ERR_MODEL_INCONSISTENT => {
            c"the model's parts do not fit together, or its numbers are out of the loader's bounds: convert it again with `speechface convert`"
        }
        SF_ERR_MODEL_UNSIGNED => {
            c"the model is not signed and a signature is required: sign it with `speechface sign`"
        }
        SF_ERR_MODEL_SIGNATURE => {
            c"the model's signature is not the given public key's: it was changed after signing, or signed with another key"
        }
        SF_ERR_MODEL_UNSUPPORTED => {
            c"the model uses a layer, size or front-end setting this runtime does not support: convert it with the preset sizes and settings of this release"
        }
        SF_ERR_UNKNOWN_PHONE => {
            c"the phone index is not one of the 41 symbols: use sf_phone_parse to get an index from a name"
        }
        SF_ERR_PHONE_OUT_OF_ORDER => {
            c"a phone event starts before the previous one: push phone events in time order"
        }
        SF_ERR_PHONE_TOO_LATE => {
            c"the phone event came after the audio that reaches it: push each phone event before the samples that reach its start time"
        }
        SF_ERR_PHONE_QUEUE_FULL => {
            c"more phone events wait than the animator holds (32): push audio between phone events"
        }
        SF_ERR_INVALID_TIME => {
            c"a time is negative, not finite, or beyond 1e9 seconds: give start times in seconds from the start of the signal"
        }
        SF_ERR_OTHER => c"the runtime refused the input (an error this C API has no code for)",
    };
    text.as_ptr()
}

/// The library's version (the crate's), NUL-terminated, in static memory.
#[unsafe(no_mangle)]
pub extern "C" fn sf_version() -> *const c_char {
    const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

// ---------------------------------------------------------------------------------------------
// Sizes of the model's world
// ---------------------------------------------------------------------------------------------

/// Landmarks per frame (jaw, nose, lips).
pub const SF_LANDMARKS: usize = 36;
/// ARKit blendshape weights per frame (`sf_blendshapes`).
pub const SF_BLENDSHAPES: usize = 16;
/// OVR viseme weights per frame (`sf_visemes_push`).
pub const SF_VISEMES: usize = 15;
/// Phone symbols (`sf_phone_parse`, `sf_phone_name`).
pub const SF_PHONES: u32 = 41;
/// The phone index of silence, `sil`.
pub const SF_PHONE_SIL: u32 = 39;
/// A duty fraction of one: `sf_rig_output` values run from 0 to this.
pub const SF_DUTY_ONE: u16 = 10_000;
/// Bytes of an Ed25519 public key (`sf_model_open_signed`).
pub const SF_PUBLIC_KEY_LEN: usize = 32;

const _: () = {
    assert!(SF_LANDMARKS == LANDMARK_COUNT);
    assert!(SF_BLENDSHAPES == speechface::blendshapes::COUNT);
    assert!(SF_VISEMES == speechface::visemes::COUNT);
    assert!(SF_PHONES as usize == speechface::phones::PHONE_COUNT);
    assert!(SF_PHONE_SIL as usize == Phone::SIL.index());
    assert!(SF_DUTY_ONE == speechface::rig::DUTY_ONE);
    assert!(SF_PUBLIC_KEY_LEN == speechface::model::PUBLIC_KEY_LEN);
};

// ---------------------------------------------------------------------------------------------
// Fixed-size handles in caller memory
// ---------------------------------------------------------------------------------------------

/// `u64` words of an `sf_model`'s storage.
pub const SF_MODEL_WORDS: usize = 256;
/// `u64` words of an `sf_rig`'s storage.
pub const SF_RIG_WORDS: usize = 12;
/// `u64` words of an `sf_visemes`' storage.
pub const SF_VISEMES_WORDS: usize = 16;

const MODEL_TAG: u64 = u64::from_le_bytes(*b"sfmodel1");
const RIG_TAG: u64 = u64::from_le_bytes(*b"sfrig001");
const VISEMES_TAG: u64 = u64::from_le_bytes(*b"sfvisem1");
const ANIMATOR_TAG: u64 = u64::from_le_bytes(*b"sfanima1");

/// An opened model: declare one (`static sf_model model;`), fill it with `sf_model_open`. It
/// points into the model file's bytes, which must stay in place as long as it is used.
#[repr(C)]
pub struct SfModel {
    tag: u64,
    storage: [u64; SF_MODEL_WORDS],
}

/// The servo rig's state (`sf_rig_init`, `sf_rig_update`).
#[repr(C)]
pub struct SfRig {
    tag: u64,
    storage: [u64; SF_RIG_WORDS],
}

/// The frame-by-frame viseme state (`sf_visemes_init`, `sf_visemes_push`).
#[repr(C)]
pub struct SfVisemes {
    tag: u64,
    storage: [u64; SF_VISEMES_WORDS],
}

/// An animator, built by `sf_animator_init` in the caller's memory (opaque).
pub struct SfAnimator {
    _private: [u8; 0],
}

/// A fixed-size handle holding one `T` in its `storage` after its `tag`.
trait Handle {
    type Inner;
    const TAG: u64;
    fn parts(&mut self) -> (&mut u64, *mut u64);
}

macro_rules! handle {
    ($handle:ty, $inner:ty, $tag:expr) => {
        const _: () = {
            assert!(size_of::<$inner>() <= size_of::<$handle>() - 8);
            assert!(align_of::<$inner>() <= 8);
        };
        impl Handle for $handle {
            type Inner = $inner;
            const TAG: u64 = $tag;
            fn parts(&mut self) -> (&mut u64, *mut u64) {
                (&mut self.tag, self.storage.as_mut_ptr())
            }
        }
    };
}
handle!(SfModel, Model<'static>, MODEL_TAG);
handle!(SfRig, Rig, RIG_TAG);
handle!(SfVisemes, LipVisemes, VISEMES_TAG);

/// Writes `value` into the handle at `h` and tags it.
///
/// # Safety
/// `h` is null or points to a writable `H`.
unsafe fn put<H: Handle>(h: *mut H, value: H::Inner) -> i32 {
    // SAFETY: the caller's contract; `as_mut` checks null.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let (tag, storage) = h.parts();
    // SAFETY: `storage` is 8-aligned and large enough for `Inner` (checked at compile time by
    // `handle!`); what was there before is plain old data or an earlier `Inner`, which owns
    // nothing (no `Drop`), so overwriting it leaks nothing.
    unsafe { storage.cast::<H::Inner>().write(value) };
    *tag = H::TAG;
    SF_OK.into()
}

/// The value in the handle at `h`, if it was put there.
///
/// # Safety
/// `h` is null or points to a readable `H` (initialised or not: its tag tells).
unsafe fn get<'a, H: Handle>(h: *mut H) -> Result<&'a mut H::Inner, SfStatus> {
    // SAFETY: the caller's contract; `as_mut` checks null.
    let h = unsafe { h.as_mut() }.ok_or(SF_ERR_NULL_POINTER)?;
    let (tag, storage) = h.parts();
    if *tag != H::TAG {
        return Err(SF_ERR_NOT_INITIALISED);
    }
    // SAFETY: the tag says `put` wrote an `Inner` there.
    Ok(unsafe { &mut *storage.cast::<H::Inner>() })
}

/// The model in the handle at `model` (shared).
///
/// # Safety
/// As [`get`].
unsafe fn model_ref<'a>(model: *const SfModel) -> Result<&'a Model<'static>, SfStatus> {
    // SAFETY: the caller's contract; `get` only reads through the pointer.
    unsafe { get::<SfModel>(model.cast_mut()) }.map(|m| &*m)
}

// ---------------------------------------------------------------------------------------------
// Models
// ---------------------------------------------------------------------------------------------

/// A slice from C's pointer and length (`len` 0 may come with a null pointer).
///
/// # Safety
/// `ptr` is null or valid for `len` bytes, unchanged for `'a`.
unsafe fn bytes<'a, T>(ptr: *const T, len: usize) -> Result<&'a [T], SfStatus> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(SF_ERR_NULL_POINTER);
    }
    // SAFETY: the caller's contract (non-null, `len` elements, unchanged).
    Ok(unsafe { core::slice::from_raw_parts(ptr, len) })
}

/// Checks the model file at `bytes` (`len` bytes) and opens it into `*out`, in place: `out`
/// keeps pointers into `bytes`, which must stay unchanged where they are as long as `out` is
/// used. Returns `SF_OK` or a status (`*out` is then left as it was).
///
/// # Safety
/// `bytes` is valid for `len` bytes; `out` points to a writable `sf_model`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_model_open(bytes: *const u8, len: usize, out: *mut SfModel) -> i32 {
    // SAFETY: the caller's contract.
    let file = match unsafe { self::bytes(bytes, len) } {
        Ok(b) => b,
        Err(s) => return s.into(),
    };
    if out.is_null() {
        return SF_ERR_NULL_POINTER.into();
    }
    match Model::from_bytes(file) {
        // SAFETY: `out` is a writable `sf_model`.
        Ok(m) => unsafe { put(out, m) },
        Err(e) => status(e).into(),
    }
}

/// [`sf_model_open`] for a signed model: opens it only if its Ed25519 signature is
/// `public_key`'s (32 bytes). Without the `signatures` feature: `SF_ERR_SIGNATURES_NOT_BUILT`.
///
/// # Safety
/// As [`sf_model_open`]; `public_key` points to 32 readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_model_open_signed(
    bytes: *const u8,
    len: usize,
    public_key: *const u8,
    out: *mut SfModel,
) -> i32 {
    // SAFETY: the caller's contract.
    let file = match unsafe { self::bytes(bytes, len) } {
        Ok(b) => b,
        Err(s) => return s.into(),
    };
    if out.is_null() || public_key.is_null() {
        return SF_ERR_NULL_POINTER.into();
    }
    #[cfg(feature = "signatures")]
    {
        // SAFETY: the caller's contract: 32 readable bytes.
        let key = unsafe { &*public_key.cast::<[u8; SF_PUBLIC_KEY_LEN]>() };
        match Model::from_bytes_signed(file, key) {
            // SAFETY: `out` is a writable `sf_model`.
            Ok(m) => unsafe { put(out, m) },
            Err(e) => status(e).into(),
        }
    }
    #[cfg(not(feature = "signatures"))]
    {
        let _ = file;
        SF_ERR_SIGNATURES_NOT_BUILT.into()
    }
}

/// What a model is.
#[repr(C)]
pub struct SfModelInfo {
    /// The model's name, UTF-8, `name_len` bytes, **not** NUL-terminated (it points into the
    /// model file).
    pub name: *const c_char,
    /// Bytes of `name`.
    pub name_len: usize,
    /// Audio sample rate, Hz: push samples at this rate.
    pub sample_rate: u32,
    /// Video frames per second.
    pub fps: f32,
    /// The front-end's FFT length (the library needs its `fft-N` feature).
    pub fft_len: u32,
    /// PCA components (`sf_frame.pca_len`).
    pub components: u32,
    /// The model listens to audio (speech and multimodal models).
    pub reads_audio: bool,
    /// The model reads phone events (text and multimodal models): push them with
    /// `sf_animator_push_phone`.
    pub reads_phones: bool,
    /// int8 weights and activations (else `f32`).
    pub int8: bool,
    /// Bytes of weights and biases.
    pub weight_bytes: usize,
}

/// Describes the model `model` into `*out`.
///
/// # Safety
/// `model` points to an `sf_model` (opened or not); `out` to a writable `sf_model_info`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_model_get_info(model: *const SfModel, out: *mut SfModelInfo) -> i32 {
    // SAFETY: the caller's contract.
    let m = match unsafe { model_ref(model) } {
        Ok(m) => m,
        Err(s) => return s.into(),
    };
    // SAFETY: the caller's contract.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let config = m.mfsc_config();
    *out = SfModelInfo {
        name: m.name().as_ptr().cast(),
        name_len: m.name().len(),
        sample_rate: config.sample_rate,
        fps: config.fps,
        fft_len: m.geometry().fft_len as u32,
        components: m.dims().components as u32,
        reads_audio: m.arch().uses_audio(),
        reads_phones: m.arch().uses_phones(),
        int8: m.precision() == Precision::Int8,
        weight_bytes: m.weight_bytes(),
    };
    SF_OK.into()
}

// ---------------------------------------------------------------------------------------------
// Animators
// ---------------------------------------------------------------------------------------------

/// Evaluates `$body` with `$n` bound to the FFT length `$len` among those built in, or `$none`.
macro_rules! with_fft {
    ($len:expr, $n:ident => $body:expr, $none:expr) => {
        match $len {
            #[cfg(feature = "fft-256")]
            256 => {
                const $n: usize = 256;
                $body
            }
            #[cfg(feature = "fft-512")]
            512 => {
                const $n: usize = 512;
                $body
            }
            #[cfg(feature = "fft-1024")]
            1024 => {
                const $n: usize = 1024;
                $body
            }
            #[cfg(feature = "fft-2048")]
            2048 => {
                const $n: usize = 2048;
                $body
            }
            _ => $none,
        }
    };
}

/// Which MFSC front-end an animator runs (`sf_animator_requirements`, `sf_animator_init`).
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types)] // the C names, as C code spells them
pub enum SfFrontEnd {
    /// The `f32` front-end: for cores with an FPU (Cortex-M4F, M7, M33, hosts).
    SF_FRONT_END_F32 = 0,
    /// The integer front-end (`speechface::mfsc::MfscFixed`): for cores without one (Cortex-M0+,
    /// M3, RISC-V RV32IMC); within a few thousandths of a ln unit of the `f32` one.
    SF_FRONT_END_FIXED = 1,
}

/// What an animator for a model needs.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SfRequirements {
    /// Bytes of memory to give `sf_animator_init` (state, workspace and bookkeeping).
    pub memory_bytes: usize,
    /// Alignment that memory needs, bytes.
    pub memory_align: usize,
    /// Of `memory_bytes`: the network's workspace (as the Rust `Requirements` says).
    pub workspace_bytes: usize,
    /// Of `memory_bytes`: the animator's own state (the front-end is most of it).
    pub state_bytes: usize,
    /// Video frames of input needed past a frame before it comes out.
    pub lookahead_frames: u32,
    /// Samples needed past the end of a video frame before it comes out.
    pub lookahead_samples: u32,
    /// The same in milliseconds.
    pub lookahead_ms: f32,
}

/// The bookkeeping at the start of an animator's memory.
#[repr(C)]
struct Header {
    tag: u64,
    fft_len: u32,
    state_offset: u32,
    front_end: u32,
}

/// Where the parts of an animator's memory go, for FFT length `N`.
struct Layout {
    state_offset: usize,
    workspace_offset: usize,
    workspace_words: usize,
    bytes: usize,
    align: usize,
}

type State<const N: usize, F> = Option<Animator<'static, 'static, N, F>>;

/// Evaluates `$body` with `$n` the FFT length and `$f` the front-end type of `($len, $front)`,
/// among those built in, or `$none` (FFT) or `$no_front` (front-end).
macro_rules! with_animator_type {
    ($len:expr, $front:expr, $n:ident, $f:ident => $body:expr, $none:expr, $no_front:expr) => {
        match $front {
            #[cfg(feature = "f32-front-end")]
            0 => with_fft!($len, $n => {
                type $f = speechface::mfsc::Mfsc<$n>;
                $body
            }, $none),
            #[cfg(feature = "fixed-front-end")]
            1 => with_fft!($len, $n => {
                type $f = speechface::mfsc::MfscFixed<$n>;
                $body
            }, $none),
            #[allow(unreachable_patterns)] // both built in
            0 | 1 => $no_front,
            _ => SF_ERR_INVALID_ARGUMENT.into(),
        }
    };
}

const fn align_up(n: usize, align: usize) -> usize {
    n.div_ceil(align) * align
}

fn layout<const N: usize, F: FrontEnd>(
    model: &Model<'_>,
) -> (Layout, speechface::animator::Requirements) {
    let req = Animator::<N, F>::requirements(model);
    let align = align_of::<State<N, F>>().max(align_of::<Header>());
    let state_offset = align_up(size_of::<Header>(), align_of::<State<N, F>>());
    let workspace_offset = align_up(state_offset + size_of::<State<N, F>>(), align_of::<u32>());
    let layout = Layout {
        state_offset,
        workspace_offset,
        workspace_words: req.workspace_words,
        bytes: workspace_offset + req.workspace_bytes(),
        align,
    };
    (layout, req)
}

/// What an animator for `model` with front-end `front_end` (an `sf_front_end`) needs, into
/// `*out`: the memory to give `sf_animator_init` and the lookahead. `SF_ERR_FFT_NOT_BUILT` or
/// `SF_ERR_FRONT_END_NOT_BUILT` if the library lacks the model's FFT length or that front-end.
///
/// # Safety
/// `model` points to an `sf_model`; `out` to a writable `sf_requirements`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_requirements(
    model: *const SfModel,
    front_end: u32,
    out: *mut SfRequirements,
) -> i32 {
    // SAFETY: the caller's contract.
    let m = match unsafe { model_ref(model) } {
        Ok(m) => m,
        Err(s) => return s.into(),
    };
    // SAFETY: the caller's contract.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let mut got: Option<(Layout, speechface::animator::Requirements)> = None;
    let s: i32 = with_animator_type!(m.geometry().fft_len, front_end, N, F => {
        got = Some(layout::<N, F>(m));
        SF_OK.into()
    }, SF_ERR_FFT_NOT_BUILT.into(), SF_ERR_FRONT_END_NOT_BUILT.into());
    let Some((l, req)) = got else {
        return s;
    };
    *out = SfRequirements {
        memory_bytes: l.bytes,
        memory_align: l.align,
        workspace_bytes: req.workspace_bytes(),
        state_bytes: size_of::<Header>() + req.state_bytes,
        lookahead_frames: req.lookahead_frames,
        lookahead_samples: req.lookahead_samples,
        lookahead_ms: req.lookahead_ms,
    };
    SF_OK.into()
}

/// Builds an animator for `model` with front-end `front_end` (an `sf_front_end`) in `memory`
/// (`len` bytes, at least `sf_requirements.memory_bytes` for that front-end, aligned to
/// `memory_align`) and sets `*out` to it. The animator borrows `model`, which must stay where it
/// is, opened, as long as the animator is used. Building again in the same memory starts
/// afresh.
///
/// # Safety
/// `memory` is valid for writes of `len` bytes and used for nothing else while the animator
/// is; `model` points to an `sf_model`; `out` to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_init(
    memory: *mut c_void,
    len: usize,
    model: *const SfModel,
    front_end: u32,
    out: *mut *mut SfAnimator,
) -> i32 {
    // SAFETY: the caller's contract.
    let m = match unsafe { model_ref(model) } {
        Ok(m) => m,
        Err(s) => return s.into(),
    };
    if memory.is_null() || out.is_null() {
        return SF_ERR_NULL_POINTER.into();
    }
    let fft = m.geometry().fft_len;
    let s: i32 = with_animator_type!(fft, front_end, N, F => {
        // SAFETY: the caller's contract, passed on.
        unsafe { init::<N, F>(memory.cast(), len, m, front_end) }
    }, SF_ERR_FFT_NOT_BUILT.into(), SF_ERR_FRONT_END_NOT_BUILT.into());
    if s == SF_OK as i32 {
        // SAFETY: `out` is a writable pointer.
        unsafe { out.write(memory.cast()) };
    }
    s
}

/// # Safety
/// As [`sf_animator_init`] (`memory` non-null).
unsafe fn init<const N: usize, F: FrontEnd>(
    memory: *mut u8,
    len: usize,
    model: &'static Model<'static>,
    front_end: u32,
) -> i32 {
    let (l, _) = layout::<N, F>(model);
    if len < l.bytes {
        return SF_ERR_MEMORY_TOO_SMALL.into();
    }
    if !(memory as usize).is_multiple_of(l.align) {
        return SF_ERR_MEMORY_MISALIGNED.into();
    }
    // SAFETY: `memory` holds `l.bytes` writable bytes aligned to `l.align`, which the header,
    // the state and the workspace fit at their offsets (each aligned for its type: `layout`),
    // without overlap. The state is written as `None` first and built in place (`new_in`): no
    // ~10 KB temporary on the caller's stack.
    unsafe {
        let header = memory.cast::<Header>();
        (*header).tag = 0;
        let state = memory.add(l.state_offset).cast::<State<N, F>>();
        state.write(None);
        let workspace = core::slice::from_raw_parts_mut(
            memory.add(l.workspace_offset).cast::<u32>(),
            l.workspace_words,
        );
        workspace.fill(0);
        if let Err(e) = Animator::<N, F>::new_in(&mut *state, model, workspace) {
            return status(e).into();
        }
        header.write(Header {
            tag: ANIMATOR_TAG,
            fft_len: N as u32,
            state_offset: l.state_offset as u32,
            front_end,
        });
    }
    SF_OK.into()
}

/// One animated video frame, as handed to an `sf_frame_fn`. Valid during the call only (copy
/// what you keep).
#[repr(C)]
pub struct SfFrame {
    /// Video frame index from the start of the signal.
    pub index: u64,
    /// Time of the frame's centre, seconds.
    pub time: f64,
    /// The phone at the frame's centre (`SF_PHONE_SIL` for audio-only models).
    pub phone: u32,
    /// PCA components at `pca`.
    pub pca_len: u32,
    /// The frame's PCA parameters (pixels).
    pub pca: *const f32,
    /// The 36 landmarks, x then y, placed by the viewport (`sf_animator_set_viewport`; by
    /// default the model's 150 px frame).
    pub landmarks: [[f32; 2]; SF_LANDMARKS],
    /// The viewport's scale (blendshapes and visemes undo it).
    pub viewport_scale: f32,
}

/// Called for each frame an animator makes, with the `user` pointer given to the push.
pub type SfFrameFn = Option<unsafe extern "C" fn(user: *mut c_void, frame: *const SfFrame)>;

/// Calls `f` on the animator at `a` for its FFT length.
///
/// # Safety
/// `a` is null or came from `sf_animator_init` on memory still holding it.
unsafe fn with_animator(a: *mut SfAnimator, f: impl FnOnce(&mut dyn Anim) -> i32) -> i32 {
    if a.is_null() {
        return SF_ERR_NULL_POINTER.into();
    }
    let memory = a.cast::<u8>();
    // SAFETY: `a` points to memory an animator was built in; its first bytes are a `Header`
    // (8-aligned: `init` checked the alignment).
    let header = unsafe { &*memory.cast::<Header>() };
    if header.tag != ANIMATOR_TAG {
        return SF_ERR_NOT_INITIALISED.into();
    }
    with_animator_type!(header.fft_len as usize, header.front_end, N, F => {
        // SAFETY: the tag says `init::<N, F>` built a `State<N, F>` at `state_offset`.
        let state =
            unsafe { &mut *memory.add(header.state_offset as usize).cast::<State<N, F>>() };
        match state {
            Some(animator) => f(animator),
            None => SF_ERR_NOT_INITIALISED.into(),
        }
    }, SF_ERR_NOT_INITIALISED.into(), SF_ERR_NOT_INITIALISED.into())
}

/// The animator's calls, whatever its FFT length.
trait Anim {
    fn push_i16(&mut self, samples: &[i16], on_frame: &mut dyn FnMut(&AnimFrame<'_>)) -> usize;
    fn push_f32(&mut self, samples: &[f32], on_frame: &mut dyn FnMut(&AnimFrame<'_>)) -> usize;
    fn finish(&mut self, on_frame: &mut dyn FnMut(&AnimFrame<'_>)) -> usize;
    fn push_phone(&mut self, phone: Phone, start: f64) -> Result<(), Error>;
    fn reset(&mut self);
    fn set_viewport(&mut self, viewport: Viewport);
}

impl<const N: usize, F: FrontEnd> Anim for Animator<'_, '_, N, F> {
    fn push_i16(&mut self, samples: &[i16], on_frame: &mut dyn FnMut(&AnimFrame<'_>)) -> usize {
        Animator::push_i16(self, samples, on_frame)
    }
    fn push_f32(&mut self, samples: &[f32], on_frame: &mut dyn FnMut(&AnimFrame<'_>)) -> usize {
        Animator::push_f32(self, samples, on_frame)
    }
    fn finish(&mut self, on_frame: &mut dyn FnMut(&AnimFrame<'_>)) -> usize {
        Animator::finish(self, on_frame)
    }
    fn push_phone(&mut self, phone: Phone, start: f64) -> Result<(), Error> {
        Animator::push_phone(self, phone, start)
    }
    fn reset(&mut self) {
        Animator::reset(self)
    }
    fn set_viewport(&mut self, viewport: Viewport) {
        Animator::set_viewport(self, viewport)
    }
}

/// A frame handler that hands each frame to C's `on_frame` (none: frames are only counted).
fn emitter(on_frame: SfFrameFn, user: *mut c_void) -> impl FnMut(&AnimFrame<'_>) {
    move |f| {
        if let Some(cb) = on_frame {
            let frame = SfFrame {
                index: f.index,
                time: f.time,
                phone: f.phone.index() as u32,
                pca_len: f.pca.len() as u32,
                pca: f.pca.as_ptr(),
                landmarks: *f.landmarks,
                viewport_scale: f.viewport.scale,
            };
            // SAFETY: C's callback, called as its type says, with a frame that lives across
            // the call.
            unsafe { cb(user, &frame) };
        }
    }
}

fn frames(n: usize) -> i32 {
    i32::try_from(n).unwrap_or(i32::MAX)
}

/// Pushes `count` 16-bit samples; calls `on_frame(user, frame)` for each frame they complete.
/// Returns the number of frames (0 or more) or a negative status.
///
/// # Safety
/// `a` came from `sf_animator_init`; `samples` is valid for `count` samples (or null with
/// `count` 0); `on_frame` is null or a function of that type.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_push_i16(
    a: *mut SfAnimator,
    samples: *const i16,
    count: usize,
    on_frame: SfFrameFn,
    user: *mut c_void,
) -> i32 {
    // SAFETY: the caller's contract.
    unsafe {
        push(a, samples, count, on_frame, user, |anim, x, emit| {
            anim.push_i16(x, emit)
        })
    }
}

/// [`sf_animator_push_i16`] for `f32` samples, nominally in `[-1, 1)` (NaN and out-of-range
/// values are repaired as the runtime's front-end describes).
///
/// # Safety
/// As [`sf_animator_push_i16`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_push_f32(
    a: *mut SfAnimator,
    samples: *const f32,
    count: usize,
    on_frame: SfFrameFn,
    user: *mut c_void,
) -> i32 {
    // SAFETY: the caller's contract.
    unsafe {
        push(a, samples, count, on_frame, user, |anim, x, emit| {
            anim.push_f32(x, emit)
        })
    }
}

/// Both pushes: `count` samples at `samples` through `f` on the animator at `a`.
///
/// # Safety
/// As [`sf_animator_push_i16`].
unsafe fn push<T>(
    a: *mut SfAnimator,
    samples: *const T,
    count: usize,
    on_frame: SfFrameFn,
    user: *mut c_void,
    f: impl FnOnce(&mut dyn Anim, &[T], &mut dyn FnMut(&AnimFrame<'_>)) -> usize,
) -> i32 {
    // SAFETY: the caller's contract.
    let samples = match unsafe { bytes(samples, count) } {
        Ok(s) => s,
        Err(s) => return s.into(),
    };
    let mut emit = emitter(on_frame, user);
    // SAFETY: the caller's contract.
    unsafe { with_animator(a, |anim| frames(f(anim, samples, &mut emit))) }
}

/// Ends the signal: hands out the frames still in the lookahead, then starts afresh (queued
/// phones forgotten). Returns the number of frames or a negative status.
///
/// # Safety
/// As [`sf_animator_push_i16`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_finish(
    a: *mut SfAnimator,
    on_frame: SfFrameFn,
    user: *mut c_void,
) -> i32 {
    let mut emit = emitter(on_frame, user);
    // SAFETY: the caller's contract.
    unsafe { with_animator(a, |anim| frames(anim.finish(&mut emit))) }
}

/// Queues phone `phone` (an index, `sf_phone_parse`) starting `start` seconds into the signal.
/// Events go in time order, each before the audio that reaches its start; a phone lasts until
/// the next event (push `SF_PHONE_SIL` for pauses). Audio-only models ignore them.
///
/// # Safety
/// `a` came from `sf_animator_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_push_phone(a: *mut SfAnimator, phone: u32, start: f64) -> i32 {
    let Some(p) = usize::try_from(phone).ok().and_then(Phone::from_index) else {
        return SF_ERR_UNKNOWN_PHONE.into();
    };
    // SAFETY: the caller's contract.
    unsafe {
        with_animator(a, |anim| match anim.push_phone(p, start) {
            Ok(()) => SF_OK.into(),
            Err(e) => status(e).into(),
        })
    }
}

/// Forgets the current signal and queued phones (no frames are handed out).
///
/// # Safety
/// `a` came from `sf_animator_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_reset(a: *mut SfAnimator) -> i32 {
    // SAFETY: the caller's contract.
    unsafe {
        with_animator(a, |anim| {
            anim.reset();
            SF_OK.into()
        })
    }
}

/// Places the landmarks of the frames that follow: `p' = p · scale + (x, y)`, `p` in the model's
/// 150 px frame (the default: scale 1, offset 0). The scale must be finite and positive, the
/// offsets finite.
///
/// # Safety
/// `a` came from `sf_animator_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_animator_set_viewport(
    a: *mut SfAnimator,
    scale: f32,
    x: f32,
    y: f32,
) -> i32 {
    if !(scale.is_finite() && scale > 0.0 && x.is_finite() && y.is_finite()) {
        return SF_ERR_INVALID_ARGUMENT.into();
    }
    // SAFETY: the caller's contract.
    unsafe {
        with_animator(a, |anim| {
            anim.set_viewport(Viewport { scale, x, y });
            SF_OK.into()
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Phones, blendshapes, visemes
// ---------------------------------------------------------------------------------------------

/// Copies `name` and a NUL into `buf` (`len` bytes): the name's length, or a status.
///
/// # Safety
/// `buf` is valid for `len` bytes (or null).
unsafe fn copy_name(name: &str, buf: *mut c_char, len: usize) -> i32 {
    if buf.is_null() {
        return SF_ERR_NULL_POINTER.into();
    }
    if len <= name.len() {
        return SF_ERR_INVALID_ARGUMENT.into();
    }
    // SAFETY: `buf` holds `len > name.len()` bytes.
    let out = unsafe { core::slice::from_raw_parts_mut(buf.cast::<u8>(), len) };
    out[..name.len()].copy_from_slice(name.as_bytes());
    out[name.len()] = 0;
    name.len() as i32
}

/// Entry `index` of `names` and a NUL into `buf` ([`copy_name`]), or `SF_ERR_INVALID_ARGUMENT`
/// past the end of the list.
///
/// # Safety
/// As [`copy_name`].
unsafe fn copy_listed_name(names: &[&str], index: u32, buf: *mut c_char, len: usize) -> i32 {
    match names.get(index as usize) {
        // SAFETY: the caller's contract.
        Some(name) => unsafe { copy_name(name, buf, len) },
        None => SF_ERR_INVALID_ARGUMENT.into(),
    }
}

/// The index of the phone named `name` (`len` bytes, ARPAbet as in `speechface::phones`: `aa`,
/// `b`, `sil`, …; upper case accepted), or `SF_ERR_UNKNOWN_PHONE`.
///
/// # Safety
/// `name` is valid for `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_phone_parse(name: *const c_char, len: usize) -> i32 {
    // SAFETY: the caller's contract.
    let raw = match unsafe { bytes(name.cast::<u8>(), len) } {
        Ok(b) => b,
        Err(s) => return s.into(),
    };
    core::str::from_utf8(raw)
        .ok()
        .and_then(Phone::parse)
        .map_or(SF_ERR_UNKNOWN_PHONE.into(), |p| p.index() as i32)
}

/// Writes the name of phone `phone` and a NUL into `buf` (`len` bytes): its length, or a status.
///
/// # Safety
/// `buf` is valid for `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_phone_name(phone: u32, buf: *mut c_char, len: usize) -> i32 {
    match usize::try_from(phone).ok().and_then(Phone::from_index) {
        // SAFETY: the caller's contract.
        Some(p) => unsafe { copy_name(p.name(), buf, len) },
        None => SF_ERR_UNKNOWN_PHONE.into(),
    }
}

/// The frame's 16 ARKit mouth and jaw weights (in `[0, 1]`, default ranges, whatever the
/// viewport) into `out`, in `sf_blendshape_name` order.
///
/// # Safety
/// `frame` points to a frame handed to an `sf_frame_fn`; `out` to 16 writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_blendshapes(frame: *const SfFrame, out: *mut f32) -> i32 {
    // SAFETY: the caller's contract.
    let (Some(f), false) = (unsafe { frame.as_ref() }, out.is_null()) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let w = speechface::blendshapes::weights(
        &BlendshapeConfig::DEFAULT,
        &f.landmarks,
        f.viewport_scale,
    );
    // SAFETY: `out` holds 16 floats.
    unsafe { core::slice::from_raw_parts_mut(out, SF_BLENDSHAPES) }.copy_from_slice(&w);
    SF_OK.into()
}

/// Writes the ARKit name of blendshape `index` (`jawOpen`, …) and a NUL into `buf`.
///
/// # Safety
/// `buf` is valid for `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_blendshape_name(index: u32, buf: *mut c_char, len: usize) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { copy_listed_name(&speechface::blendshapes::NAMES, index, buf, len) }
}

/// Starts frame-by-frame OVR visemes for frames at `fps` frames per second (the model's).
///
/// # Safety
/// `v` points to a writable `sf_visemes`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_visemes_init(v: *mut SfVisemes, fps: f64) -> i32 {
    if !(fps.is_finite() && fps > 0.0) {
        return SF_ERR_INVALID_ARGUMENT.into();
    }
    // SAFETY: the caller's contract.
    unsafe { put(v, LipVisemes::new(BlendshapeConfig::DEFAULT, fps)) }
}

/// The 15 OVR viseme weights of `frame` (which must follow the frames pushed before it) into
/// `out`, in `sf_viseme_name` order (`sil`, `PP`, `FF`, …).
///
/// # Safety
/// `v` points to an `sf_visemes`; `frame` to a frame; `out` to 15 writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_visemes_push(
    v: *mut SfVisemes,
    frame: *const SfFrame,
    out: *mut f32,
) -> i32 {
    // SAFETY: the caller's contract.
    let v = match unsafe { get(v) } {
        Ok(v) => v,
        Err(s) => return s.into(),
    };
    // SAFETY: the caller's contract.
    let (Some(f), false) = (unsafe { frame.as_ref() }, out.is_null()) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let w = v.push(&f.landmarks, f.viewport_scale);
    // SAFETY: `out` holds 15 floats.
    unsafe { core::slice::from_raw_parts_mut(out, SF_VISEMES) }.copy_from_slice(&w);
    SF_OK.into()
}

/// Writes the OVR name of viseme `index` (`sil`, `PP`, …) and a NUL into `buf`.
///
/// # Safety
/// `buf` is valid for `len` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_viseme_name(index: u32, buf: *mut c_char, len: usize) -> i32 {
    // SAFETY: the caller's contract.
    unsafe { copy_listed_name(&speechface::visemes::NAMES, index, buf, len) }
}

// ---------------------------------------------------------------------------------------------
// Servos
// ---------------------------------------------------------------------------------------------

/// One actuator channel of the rig: a measure's range mapped onto `0 ..= SF_DUTY_ONE`, with a
/// rate limit, a dead band and a hold.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SfRigChannel {
    /// Measure (px, model frame) that maps to duty 0.
    pub lo_px: f32,
    /// Measure that maps to `SF_DUTY_ONE`.
    pub hi_px: f32,
    /// Largest change per video frame (duty units).
    pub max_step: u16,
    /// Changes smaller than this are ignored.
    pub dead_band: u16,
    /// Frames to hold still after each move.
    pub hold_frames: u8,
}

/// The rig's three channels.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SfRigConfig {
    /// Jaw opening (chin below the nose base).
    pub jaw: SfRigChannel,
    /// Lip width (corner to corner).
    pub width: SfRigChannel,
    /// Lip corners (above the lips' middle: a smile).
    pub corners: SfRigChannel,
}

/// Duty fractions for the three actuators, `0 ..= SF_DUTY_ONE`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SfRigOutput {
    /// Jaw opening.
    pub jaw: u16,
    /// Lip width.
    pub width: u16,
    /// Lip corners.
    pub corners: u16,
}

impl From<Channel> for SfRigChannel {
    fn from(c: Channel) -> Self {
        SfRigChannel {
            lo_px: c.lo_px,
            hi_px: c.hi_px,
            max_step: c.max_step,
            dead_band: c.dead_band,
            hold_frames: c.hold_frames,
        }
    }
}

impl From<SfRigChannel> for Channel {
    fn from(c: SfRigChannel) -> Self {
        Channel {
            lo_px: c.lo_px,
            hi_px: c.hi_px,
            max_step: c.max_step,
            dead_band: c.dead_band,
            hold_frames: c.hold_frames,
        }
    }
}

/// The default rig (ranges that span the shipped models' output; calibrate for your face).
///
/// # Safety
/// `out` points to a writable `sf_rig_config`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_rig_config_default(out: *mut SfRigConfig) -> i32 {
    // SAFETY: the caller's contract.
    let Some(out) = (unsafe { out.as_mut() }) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let c = RigConfig::default();
    *out = SfRigConfig {
        jaw: c.jaw.into(),
        width: c.width.into(),
        corners: c.corners.into(),
    };
    SF_OK.into()
}

/// Starts a rig with `config` (null: the default).
///
/// # Safety
/// `rig` points to a writable `sf_rig`; `config` is null or points to an `sf_rig_config`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_rig_init(rig: *mut SfRig, config: *const SfRigConfig) -> i32 {
    // SAFETY: the caller's contract.
    let config = match unsafe { config.as_ref() } {
        Some(c) => RigConfig {
            jaw: c.jaw.into(),
            width: c.width.into(),
            corners: c.corners.into(),
        },
        None => RigConfig::default(),
    };
    // SAFETY: the caller's contract.
    unsafe { put(rig, Rig::new(config)) }
}

/// Moves the rig toward `frame`'s face (landmarks in the model's frame: the default viewport)
/// and writes the three duty fractions to `*out`.
///
/// # Safety
/// `rig` points to an `sf_rig`; `frame` to a frame; `out` to a writable `sf_rig_output`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sf_rig_update(
    rig: *mut SfRig,
    frame: *const SfFrame,
    out: *mut SfRigOutput,
) -> i32 {
    // SAFETY: the caller's contract.
    let rig = match unsafe { get(rig) } {
        Ok(r) => r,
        Err(s) => return s.into(),
    };
    // SAFETY: the caller's contract.
    let (Some(f), Some(out)) = (unsafe { frame.as_ref() }, unsafe { out.as_mut() }) else {
        return SF_ERR_NULL_POINTER.into();
    };
    let RigOutput {
        jaw,
        width,
        corners,
    } = rig.update(&f.landmarks);
    *out = SfRigOutput {
        jaw,
        width,
        corners,
    };
    SF_OK.into()
}

/// The PWM duty (of `max_duty` counts per period) that puts a standard hobby servo (1–2 ms
/// pulses in a 20 ms period) at `fraction` of its travel (`0 ..= SF_DUTY_ONE`).
#[unsafe(no_mangle)]
pub extern "C" fn sf_servo_duty(fraction: u16, max_duty: u16) -> u16 {
    Servo::STANDARD.duty(fraction, max_duty)
}
