//! `speechface demo`: the main job on a bundled real clip.
//!
//! CMU ARCTIC a0009 (speaker slt, 16 kHz, "He turned sharply, and faced Gregson across the
//! table.") with its real phone labels (the ARCTIC HTS full-context `.lab`) goes through the
//! shipped multimodal model (`models/tiny-multimodal.sfm`, int8), exactly as
//! `speechface animate` runs it. Everything it needs is compiled in: nothing to download.

use std::path::{Path, PathBuf};

use crate::Error;
use crate::animate::visemes::Source;
use crate::animate::{self, Options, Outputs};

/// The shipped multimodal model.
pub const MODEL: &[u8] = include_bytes!("../../../models/tiny-multimodal.sfm");
/// Its file name.
pub const MODEL_NAME: &str = "tiny-multimodal.sfm";
/// CMU ARCTIC a0009, speaker slt, 16 kHz mono.
pub const CLIP: &[u8] = include_bytes!("../../assets/arctic_a0009.wav");
/// Its file name.
pub const CLIP_NAME: &str = "arctic_a0009.wav";
/// Its phone labels (HTS full-context labels from the ARCTIC distribution).
pub const LABELS: &[u8] = include_bytes!("../../assets/arctic_a0009_phone.lab");
/// Their file name.
pub const LABELS_NAME: &str = "arctic_a0009_phone.lab";
/// What the speaker says.
pub const SENTENCE: &str = "He turned sharply, and faced Gregson across the table.";

/// Writes the bundled model, clip and labels into `out/input/`, animates the clip into `out`,
/// and returns what was made.
pub fn run(out: &Path, progress: bool) -> Result<Outputs, Error> {
    let input = out.join("input");
    std::fs::create_dir_all(&input).map_err(|source| Error::Io {
        path: input.clone(),
        source,
    })?;
    let write = |name: &str, bytes: &[u8]| -> Result<PathBuf, Error> {
        let p = input.join(name);
        std::fs::write(&p, bytes).map_err(|source| Error::Io {
            path: p.clone(),
            source,
        })?;
        Ok(p)
    };
    let model = write(MODEL_NAME, MODEL)?;
    let clip = write(CLIP_NAME, CLIP)?;
    let labels = write(LABELS_NAME, LABELS)?;
    let opts = Options {
        phones: Some(labels),
        visemes: Some(Source::Phones),
        progress,
        ..Options::default()
    };
    animate::run(MODEL, &model, &clip, &opts, out)
}
