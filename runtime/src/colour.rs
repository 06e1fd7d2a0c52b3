//! Channel colour normalisation: the long-term spectrum of the speech coming in, moved towards
//! the training speech's, band by band, as it streams.
//!
//! A microphone, a room or a telephone line colours every frame the same way: in log energies,
//! a fixed offset per mel band. The shipped audio models learned from synthetic voices, whose
//! long-term spectrum differs from a real speaker's on a real channel, and that difference
//! costs them closures on real speech. A model file of format version 3 may carry its training
//! speech's long-term spectrum (the [`reference`](crate::model::Model::colour_reference): per
//! band, the mean log energy of the training split's speech frames, as [`SpeechGate`] picks
//! them); the animator then runs each MFSC frame through [`ColourNorm`] before the z-scores:
//!
//! 1. [`SpeechGate`]: a frame is speech when its mean log energy over the bands is at least the
//!    running loudness (an exponential average over [`LEVEL_TAU_S`]) minus [`GATE`];
//! 2. the estimate of the input's long-term spectrum, started at the reference, moves towards
//!    each speech frame by the fraction `1 − exp(−hop / TAU_S)` ([`TAU_S`] = 1 s);
//! 3. every band above the energy floor is shifted by `reference − estimate`, less that
//!    difference's mean over the bands (the colour changes, the overall level does not),
//!    clamped to ±[`LIMIT`].
//!
//! Causal (a frame's shift depends only on the frames up to it), so it adds no lookahead;
//! `f32` arithmetic in a fixed order, so every target computes the same bits; restarted with
//! the signal (the animator's `reset`), so a clip animates the same whatever came before it.
//!
//! ```
//! use speechface::colour::ColourNorm;
//! // Two bands, 10 ms frames; the training speech was 2 ln units brighter in band 1.
//! let reference: Vec<u8> = [-4.0f32, -2.0].iter().flat_map(|x| x.to_le_bytes()).collect();
//! let mut estimate = [0.0f32; 2];
//! let mut norm = ColourNorm::new(&reference, &mut estimate, 0.010);
//! let mut frame = [-4.0f32, -4.0];
//! for _ in 0..1000 {
//!     frame = [-4.0, -4.0];
//!     norm.apply(&mut frame);
//! }
//! // After 10 s the colour is the reference's: band 1 is 2 ln units above band 0.
//! assert!((frame[1] - frame[0] - 2.0).abs() < 1e-3);
//! ```

use crate::kernels::f32_at;
use crate::mfsc::{ENERGY_FLOOR, MAX_BANDS};

/// Time constant of the input spectrum's estimate, s.
pub const TAU_S: f32 = 1.0;
/// Time constant of the running loudness the speech gate compares with, s.
pub const LEVEL_TAU_S: f32 = 0.5;
/// A frame is speech when its mean log energy is at least the running loudness minus this (ln
/// units: 4.3 dB).
pub const GATE: f32 = 1.0;
/// The largest shift of one band, ln units (±8.7 dB): a band a channel has cut (a telephone
/// line's top octave) is not boosted into noise.
pub const LIMIT: f32 = 2.0;

/// Seconds between two MFSC frames of `config`: its hop in samples over the sample rate (the
/// hop is rounded to whole samples, so this is the frames' true spacing), or the nominal
/// `1 / (fps · ratio)` if the settings give no geometry. The spacing the normalisation and the
/// converter's reference both use.
pub fn frame_seconds(config: &crate::mfsc::MfscConfig) -> f32 {
    match config.geometry() {
        Ok(g) if config.sample_rate > 0 => g.hop as f32 / config.sample_rate as f32,
        _ => 1.0 / (config.fps * config.ratio as f32),
    }
}

/// The fraction an exponential average with time constant `tau` moves per step of `hop` s:
/// `1 − exp(−hop / tau)`, in `f32` with `libm` (the same bits everywhere).
fn rate(hop: f32, tau: f32) -> f32 {
    let r = 1.0 - libm::expf(-hop / tau);
    if r.is_finite() {
        r.clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Which frames are speech: the running loudness and the rule of the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeechGate {
    level: f32,
    started: bool,
    rate: f32,
}

impl SpeechGate {
    /// For frames `hop` s apart.
    pub fn new(hop: f32) -> SpeechGate {
        SpeechGate {
            level: 0.0,
            started: false,
            rate: rate(hop, LEVEL_TAU_S),
        }
    }

    /// Takes the next frame's log energies; whether it is speech.
    pub fn is_speech(&mut self, bands: &[f32]) -> bool {
        let e = mean(bands);
        if self.started {
            self.level += self.rate * (e - self.level);
        } else {
            self.level = e;
            self.started = true;
        }
        e >= self.level - GATE
    }

    /// Forgets the signal.
    pub fn reset(&mut self) {
        self.level = 0.0;
        self.started = false;
    }
}

/// The mean of `v` (0 when empty), summed in order.
fn mean(v: &[f32]) -> f32 {
    if v.is_empty() {
        return 0.0;
    }
    v.iter().sum::<f32>() / v.len() as f32
}

/// The streaming colour normalisation of the [module docs](self), towards a reference it
/// borrows (the model's bytes), with its estimate in memory the caller lends (one `f32` per
/// band: the animator's workspace), so that it costs a few words of state.
#[derive(Debug, PartialEq)]
pub struct ColourNorm<'r, 'e> {
    /// The reference, one little-endian `f32` per band.
    reference: &'r [u8],
    /// The input's long-term spectrum so far (the reference until the first speech frame).
    estimate: &'e mut [f32],
    rate: f32,
    /// `ln` of the front-end's energy floor: bands at it are left alone.
    floor: f32,
    gate: SpeechGate,
}

impl<'r, 'e> ColourNorm<'r, 'e> {
    /// Towards `reference` (one little-endian `f32` log energy per band, as a model stores it),
    /// for frames `hop` s apart, its estimate in `estimate` (as many bands as both hold are
    /// normalised; [`MAX_BANDS`] at most).
    pub fn new(reference: &'r [u8], estimate: &'e mut [f32], hop: f32) -> ColourNorm<'r, 'e> {
        let bands = (reference.len() / 4).min(estimate.len()).min(MAX_BANDS);
        let mut norm = ColourNorm {
            reference,
            estimate: &mut estimate[..bands],
            rate: rate(hop, TAU_S),
            floor: libm::logf(ENERGY_FLOOR),
            gate: SpeechGate::new(hop),
        };
        norm.reset();
        norm
    }

    /// For `model`'s audio frames, if it carries a [colour
    /// reference](crate::model::Model::colour_reference), with its estimate in `estimate` (at
    /// least one `f32` per band).
    pub fn of_model(
        model: &crate::model::Model<'r>,
        estimate: &'e mut [f32],
    ) -> Option<ColourNorm<'r, 'e>> {
        let hop = frame_seconds(&model.mfsc_config());
        Some(ColourNorm::new(model.colour_reference()?, estimate, hop))
    }

    /// Bands normalised.
    pub fn bands(&self) -> usize {
        self.estimate.len()
    }

    /// Shifts one frame's log energies (the first bands of `frame`) towards the reference's
    /// colour, after updating the estimate with it if it is speech.
    pub fn apply(&mut self, frame: &mut [f32]) {
        let n = self.estimate.len().min(frame.len());
        let frame = &mut frame[..n];
        let estimate = &mut self.estimate[..n];
        if self.gate.is_speech(frame) {
            for (e, &x) in estimate.iter_mut().zip(frame.iter()) {
                *e += self.rate * (x - *e);
            }
        }
        // The shift `reference − estimate`, less its mean over the bands.
        let reference = self.reference;
        let shift = |b: usize| f32_at(reference, b) - estimate[b];
        let m = if n == 0 {
            0.0
        } else {
            (0..n).map(shift).sum::<f32>() / n as f32
        };
        for (b, x) in frame.iter_mut().enumerate() {
            if *x > self.floor {
                *x += (shift(b) - m).clamp(-LIMIT, LIMIT);
            }
        }
    }

    /// Forgets the signal: the next frame starts again from the reference.
    pub fn reset(&mut self) {
        self.gate.reset();
        for (b, e) in self.estimate.iter_mut().enumerate() {
            *e = f32_at(self.reference, b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn le(v: &[f32]) -> std::vec::Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    #[test]
    fn a_constant_colour_is_moved_to_the_reference_s_and_the_level_is_kept() {
        let reference = [-4.0f32, -3.0, -6.0];
        let bytes = le(&reference);
        let mut estimate = [0f32; 3];
        let mut norm = ColourNorm::new(&bytes, &mut estimate, 0.010);
        let input = [-2.0f32, -2.0, -2.0];
        let mut out = input;
        // The first frame: the estimate is the reference, so nothing moves.
        norm.apply(&mut out);
        let moved: f32 = out.iter().zip(&input).map(|(a, b)| (a - b).abs()).sum();
        assert!(moved < 0.1, "{out:?}");
        for _ in 0..1000 {
            out = input;
            norm.apply(&mut out);
        }
        // The colour is the reference's, the mean level the input's.
        for b in 1..3 {
            let want = reference[b] - reference[0];
            assert!((out[b] - out[0] - want).abs() < 1e-3, "{out:?}");
        }
        assert!((mean(&out) - mean(&input)).abs() < 1e-4);
        // After a reset, the first frame is left alone again.
        norm.reset();
        out = input;
        norm.apply(&mut out);
        assert!(out.iter().zip(&input).all(|(a, b)| (a - b).abs() < 0.1));
    }

    #[test]
    fn shifts_are_clamped_floors_are_kept_and_quiet_frames_do_not_teach_the_estimate() {
        let reference = le(&[0.0f32, 20.0]);
        let floor = libm::logf(ENERGY_FLOOR);
        let mut estimate = [0f32; 2];
        let mut norm = ColourNorm::new(&reference, &mut estimate, 0.010);
        let mut out = [0.0f32, 0.0];
        for _ in 0..2000 {
            out = [0.0, 0.0];
            norm.apply(&mut out);
        }
        // 20 ln units of colour would be ±10 per band: clamped to ±LIMIT.
        assert_eq!(out, [-LIMIT, LIMIT]);
        let mut at_floor = [floor, 0.0];
        norm.apply(&mut at_floor);
        assert_eq!(at_floor[0], floor);
        // Frames far below the running loudness (pauses) leave the estimate alone.
        let mut estimate = [0f32; 2];
        let mut fresh = ColourNorm::new(&reference, &mut estimate, 0.010);
        let mut loud = [0.0f32, 0.0];
        fresh.apply(&mut loud);
        let before = [fresh.estimate[0], fresh.estimate[1]];
        let mut quiet = [-10.0f32, -30.0];
        fresh.apply(&mut quiet);
        assert_eq!(fresh.estimate, before);
    }

    #[test]
    fn odd_inputs_give_finite_numbers() {
        let big = le(&[1.0f32; MAX_BANDS + 5]);
        let mut estimate = [0f32; MAX_BANDS + 5];
        let mut norm = ColourNorm::new(&big, &mut estimate, f32::NAN);
        assert_eq!(norm.bands(), MAX_BANDS);
        let mut frame = [2.0f32; 3];
        norm.apply(&mut frame);
        assert!(frame.iter().all(|x| x.is_finite()));
        // Fewer estimate words than bands: only those bands.
        let mut two = [0f32; 2];
        assert_eq!(ColourNorm::new(&big, &mut two, 0.01).bands(), 2);
        let mut none: [f32; 0] = [];
        ColourNorm::new(&[], &mut [], 0.01).apply(&mut none);
        assert_eq!(rate(0.01, 0.0), 1.0);
    }
}
