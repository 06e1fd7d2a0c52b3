//! # speechface — speech-driven lower-face animation for microcontrollers
//!
//! `speechface` is the device side of the project: `#![no_std]`, no heap, no panics on any
//! input. It holds the audio front-end, [`mfsc`]: log mel-frequency spectral coefficients
//! (MFSC, "log mel filterbank energies") computed exactly as defined in [`mfsc`]'s
//! documentation, streaming, bit for bit the same whatever the chunking of the input; the model
//! file ([`model`]: checked once, then read in place from flash); the int8 arithmetic
//! ([`quant`]), its kernels ([`kernels`], each a reference/fast pair) and the network
//! ([`network`], int8 and `f32`); the streaming [`animator`], which turns audio samples and phone
//! events into landmark frames; and the alphabets shared with the host: the 41-symbol phone
//! inventory ([`phones`]) and the 36 lower-face landmarks ([`landmarks`]); [`rig`], which turns
//! landmarks into rate-limited actuator commands (jaw, lip width, lip corners); and
//! [`blendshapes`], which turns them into ARKit-named mouth and jaw weights for avatars, and
//! [`visemes`], into OVR visemes frame by frame.
//! The same code computes the training features on the host (crate `speechface-host`) and the
//! inference features on the device, so the network sees on the device what it saw in training.
//!
//! ```
//! use speechface::mfsc::{Mfsc, MfscConfig};
//!
//! // GRID-like setting: 16 kHz audio, 25 video frames per second, 4 audio frames per video frame
//! // (a 160-sample hop), 25 ms Hamming windows zero-padded to a 512-point FFT, 40 HTK mel bands.
//! let config = MfscConfig::grid(16_000);
//! let mut mfsc = Mfsc::<512>::new(&config)?;
//! assert_eq!(mfsc.geometry().hop, 160);
//!
//! // Push audio in chunks of any size; each completed audio frame is handed to the closure.
//! let tone: [i16; 1000] = core::array::from_fn(|n| {
//!     (8000.0 * libm::sinf(n as f32 * 0.2)) as i16
//! });
//! let mut frames = 0;
//! for chunk in tone.chunks(37) {
//!     mfsc.push_i16(chunk, |frame| {
//!         assert_eq!(frame.bands.len(), 40);
//!         frames += 1;
//!     });
//! }
//! // At the end of the signal, `finish` emits the frames that reach past it (zero-padded).
//! mfsc.finish(|_| frames += 1);
//! assert_eq!(frames, 7); // ceil(1000 / 160)
//! # Ok::<(), speechface::Error>(())
//! ```
//!
//! ## Crate features
//! - `defmt`: derives `defmt::Format` for the error and configuration types.
//! - `dsp`: the int8 kernels use the Armv7E-M DSP instructions (`SMLAD`, `SXTB16`, `SSUB8`
//!   with `SEL`; Cortex-M4, M7, M33 with DSP), and on hard-float targets the MFSC window and
//!   filterbank use hand-scheduled FPU loops (`VLDM`, `VSTM`), through [`kernels::arm`], and
//!   the integer front-end's FFT, window, split and filterbank run as `SMULWB`/`SMLAWB`
//!   loops ([`kernels::arm::fixed`]): with `kernels::x86`'s calls of its AVX2 and AVX-512
//!   loops, the crate's only `unsafe` code; the same bits as without it, and no effect on other
//!   architectures.
//!
//! ## Guarantees
//! - Float maths go through `libm` and `core` only, so results do not depend on the platform's
//!   maths library; the code never relies on fused multiply-add.
//! - All state has a size fixed at compile time (see [`mfsc::Mfsc`]'s const parameter).
#![cfg_attr(not(test), no_std)]
#![deny(missing_docs)]
// Denied everywhere but in the Arm instructions of `kernels::arm` (and `kernels::arm::fixed`)
// and the AVX tier calls of `kernels::x86`.
#![deny(unsafe_code)]
// No panicking shortcuts in the device code (tests may use them).
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::todo,
        clippy::unimplemented,
        clippy::unreachable
    )
)]

/// The README's Rust snippet, compiled as a doctest (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
struct ReadmeSnippets;

pub mod animator;
pub mod blendshapes;
pub mod colour;
mod crc;
mod error;
pub mod kernels;
pub mod landmarks;
pub mod mfsc;
pub mod model;
pub mod network;
pub mod phones;
pub mod quant;
pub mod rig;
pub mod visemes;

pub use crc::crc32;
pub use error::Error;
