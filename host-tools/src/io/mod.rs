//! Stage 1, the file formats: reading WAV audio ([`wav`]), phone labels as aligners and
//! synthesisers write them ([`labels`]), landmark tracks from face trackers ([`landmarks`]), and
//! progress bars for long work ([`progress`]).

pub mod labels;
pub mod landmarks;
pub mod progress;
pub mod wav;
