//! # speechface-host — the desktop side of speechface
//!
//! Everything that needs `std`: reading audio, computing training features with the runtime's
//! own MFSC code, the corpus tools and shape model, training and evaluation (feature `train`),
//! conversion to the runtime's model file ([`convert`]; ONNX with feature `onnx`), parity checks
//! ([`parity`]) and the runtime itself run over whole files ([`runtime`]); animation output comes
//! next. The command-line front-end is the `speechface` binary; its commands live in [`cli`].
//!
//! ```no_run
//! use speechface::mfsc::MfscConfig;
//! use speechface_host::{features, wav};
//!
//! let audio = wav::read("tests/data/arctic_a0009.wav".as_ref())?;
//! let feats = features::compute(&audio, &MfscConfig::grid(audio.sample_rate))?;
//! println!("{} frames of {} bands", feats.frames(), feats.bands);
//! # Ok::<(), speechface_host::Error>(())
//! ```
#![deny(missing_docs)]

pub mod animate;
pub mod augment;
pub mod card;
pub mod cli;
pub mod convert;
pub mod corpus;
pub mod demo;
mod error;
pub mod eval;
pub mod features;
pub mod labels;
pub mod landmarks;
pub mod live;
pub mod lookahead;
pub mod parity;
pub mod plot;
pub mod prepare;
pub mod progress;
pub mod render;
pub mod report;
pub mod runtime;
pub mod shape;
pub mod signing;
pub mod speech_eval;
#[cfg(feature = "train")]
pub mod study;
pub mod synth;
#[cfg(test)]
mod test_files;
#[cfg(feature = "train")]
pub mod train;
pub mod visemes;
pub mod wav;

pub use error::Error;
