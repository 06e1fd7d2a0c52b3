//! The colour reference a converted model carries ([`speechface::colour`]): the long-term
//! spectrum of the speech it was trained on, so that the animator can move a real channel's
//! colour towards it as the audio streams.

use speechface::colour::SpeechGate;
use speechface::model::{self, Extras, Model};

use super::ConvertError;
use crate::data::prepare::{Part, Prepared};

/// The training split's long-term spectrum: per band, the mean log energy (the front-end's
/// units, the z-scores undone) of every speech frame, each utterance's frames picked by the
/// runtime's own [`SpeechGate`] from its start. An error if the split has no speech frame.
pub fn reference(prepared: &Prepared) -> Result<Vec<f32>, ConvertError> {
    let p = &prepared.pipeline;
    let bands = usize::from(p.mfsc.bands);
    let (mean, std) = (&p.zscore.mean, &p.zscore.std);
    if mean.len() != bands || std.len() != bands {
        return Err(ConvertError::Mismatch(format!(
            "the pipeline's z-scores have {} means and {} deviations for {bands} bands",
            mean.len(),
            std.len()
        )));
    }
    let hop = speechface::colour::frame_seconds(&p.mfsc.config());
    let mut sum = vec![0f64; bands];
    let mut frames = 0u64;
    let mut raw = vec![0f32; bands];
    for u in prepared
        .data
        .utterances
        .iter()
        .filter(|u| u.part == Part::Train)
    {
        let mut gate = SpeechGate::new(hop);
        for z in u.mfsc.chunks_exact(bands) {
            for ((r, &z), (&m, &s)) in raw.iter_mut().zip(z).zip(mean.iter().zip(std)) {
                *r = z * s + m;
            }
            if gate.is_speech(&raw) {
                for (a, &r) in sum.iter_mut().zip(&raw) {
                    *a += f64::from(r);
                }
                frames += 1;
            }
        }
    }
    if frames == 0 {
        return Err(ConvertError::Mismatch(
            "the prepared data has no speech frame in its training split: a colour reference needs one (leave out --colour)".into(),
        ));
    }
    Ok(sum.iter().map(|a| (a / frames as f64) as f32).collect())
}

/// `model_bytes` (an unsigned model file that reads audio) with `reference` as its colour
/// reference: format version 3, everything else unchanged.
pub fn with_reference(model_bytes: &[u8], reference: &[f32]) -> Result<Vec<u8>, ConvertError> {
    let m = Model::from_bytes(model_bytes).map_err(ConvertError::Runtime)?;
    let colour: Vec<u8> = reference.iter().flat_map(|x| x.to_le_bytes()).collect();
    let extras = Extras { colour: &colour };
    let mut buf = vec![0u8; model_bytes.len() + colour.len() + 16];
    let n = model::encode_with(m.blob(), &extras, &mut buf).map_err(ConvertError::Runtime)?;
    buf.truncate(n);
    // Read back: the runtime checks the reference (one bounded value per band, audio models).
    Model::from_bytes(&buf).map_err(ConvertError::Runtime)?;
    Ok(buf)
}
