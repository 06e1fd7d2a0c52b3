//! Stage 2, from recordings to training data: training features ([`features`]), corpora
//! imported from real datasets ([`corpus`]) or synthesised ([`synth`]), training-audio
//! augmentation ([`augment`]), the Active Shape Model ([`shape`]) and `corpus prepare`
//! ([`prepare`]).

pub mod augment;
pub mod corpus;
pub mod features;
pub mod prepare;
pub mod shape;
pub mod synth;
