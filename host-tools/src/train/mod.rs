//! Training and evaluation with burn (cargo feature `train`): the paper's text, speech and
//! multimodal networks ([`model`]), mini-batches ([`data`]), the training loop ([`training`]) and
//! inference on prepared data ([`inference`]).

pub mod data;
pub mod inference;
pub mod model;
pub mod training;
