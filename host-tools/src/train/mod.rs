//! Stage 3, training and evaluation: with burn (cargo feature `train`), the paper's text,
//! speech and multimodal networks (`model`), mini-batches (`data`), the training loop
//! (`training`), inference on prepared data (`inference`) and the paper's study (`study`);
//! always, the evaluation figures ([`eval`]) and reports ([`report`]).

#[cfg(feature = "train")]
pub mod data;
pub mod eval;
#[cfg(feature = "train")]
pub mod inference;
#[cfg(feature = "train")]
pub mod model;
pub mod report;
#[cfg(feature = "train")]
pub mod study;
#[cfg(feature = "train")]
pub mod training;
