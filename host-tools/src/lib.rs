//! # speechface-host — the desktop side of speechface
//!
//! Everything that needs `std`, in folders by pipeline stage, each using the stages before it
//! (two arrows still point forward: training uses [`convert`]'s calibration helpers, and
//! [`animate::plot`] draws its loss curves and shape modes):
//!
//! 1. [`io`]: the file formats read and written everywhere: WAV audio, phone labels, landmark
//!    tracks, and progress bars for long work.
//! 2. [`data`]: from recordings to training data: training features with the runtime's own
//!    MFSC code, the corpus tools (import, synthesis, augmentation), the shape model and
//!    `corpus prepare`.
//! 3. [`train`]: training with burn (feature `train`), the evaluation figures and reports, and
//!    the paper's study (feature `train`).
//! 4. [`convert`]: conversion to the runtime's model file (ONNX with feature `onnx`), the
//!    runtime itself run over whole files ([`convert::runtime`]) and signed models.
//! 5. [`parity`]: does the runtime compute what the float reference computed?
//! 6. [`animate`]: animation output: landmarks, blendshapes, visemes, pictures and plots, the
//!    bundled demo, live output to avatar apps, measurements on real speech, and model cards.
//! 7. [`cli`]: the command-line front-end, the `speechface` binary's commands.
//!
//! ```no_run
//! use speechface::mfsc::MfscConfig;
//! use speechface_host::data::features;
//! use speechface_host::io::wav;
//!
//! let audio = wav::read("tests/data/arctic_a0009.wav".as_ref())?;
//! let feats = features::compute(&audio, &MfscConfig::grid(audio.sample_rate))?;
//! println!("{} frames of {} bands", feats.frames(), feats.bands);
//! # Ok::<(), speechface_host::Error>(())
//! ```
#![deny(missing_docs)]

pub mod io;

pub mod data;

pub mod train;

pub mod convert;

pub mod parity;

pub mod animate;

pub mod cli;

mod error;
#[cfg(test)]
mod test_files;

pub use error::Error;
