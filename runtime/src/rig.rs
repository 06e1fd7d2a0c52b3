//! From landmarks to actuators: jaw opening, lip width and lip corners as duty fractions, with
//! rate limits, a dead band and a minimum hold, so that servos follow the face without chatter.
//!
//! Each frame, [`Rig::update`] measures three things on the 36 landmarks (in the model's 150 px
//! frame, [`crate::animator::Viewport::IDENTITY`]):
//! - **jaw**: chin below the nose base (dlib 8 − dlib 33, vertical);
//! - **width**: mouth corner to mouth corner (dlib 54 − dlib 48, horizontal);
//! - **corners**: how far the mouth corners sit above the middle of the outer lips (dlib 51 and
//!   57; positive = smile),
//!
//! maps each linearly from its `[lo, hi]` range (px) onto `0 ..= DUTY_ONE` and moves the output
//! toward it: not while a hold is running, not for changes within the dead band, and at most
//! `max_step` per frame. Everything after the measure is integer arithmetic, and the measure
//! is plain `f32` subtraction, division and `libm::roundf`: the device and the host give the same
//! outputs bit for bit.
//!
//! ```
//! use speechface::rig::{Rig, RigConfig, DUTY_ONE};
//! let mut rig = Rig::new(RigConfig::default());
//! let mut face = [[75.0f32, 75.0]; 36];
//! face[5][1] = 170.0; // chin far below the nose: jaw wide open
//! let out = rig.update(&face);
//! assert!(out.jaw > 0 && out.jaw <= DUTY_ONE);
//! ```

use crate::landmarks::{CHIN, LANDMARK_COUNT, MOUTH_CORNER_LEFT, MOUTH_CORNER_RIGHT};

/// A duty fraction of one: outputs are `0 ..= DUTY_ONE`.
pub const DUTY_ONE: u16 = 10_000;

/// Nose base centre (dlib 33).
const NOSE_BASE: usize = 13;
/// Top of the outer upper lip (dlib 51).
const UPPER_LIP_TOP: usize = 19;
/// Bottom of the outer lower lip (dlib 57).
const LOWER_LIP_BOTTOM: usize = 25;

/// One actuator channel.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Channel {
    /// Measure (px) that maps to duty 0.
    pub lo_px: f32,
    /// Measure (px) that maps to [`DUTY_ONE`].
    pub hi_px: f32,
    /// Largest change per video frame (duty units).
    pub max_step: u16,
    /// Changes smaller than this are ignored (duty units).
    pub dead_band: u16,
    /// Frames to hold still after each move.
    pub hold_frames: u8,
}

/// The three channels.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RigConfig {
    /// Jaw opening.
    pub jaw: Channel,
    /// Lip width.
    pub width: Channel,
    /// Lip corners.
    pub corners: Channel,
}

impl Default for RigConfig {
    /// Ranges that span what the shipped models produce in the 150 px frame on running speech
    /// (on the bundled ARCTIC clip, 5th to 95th percentile: jaw 85.3–90.3 px, width 66.6–71.1
    /// px, corners −2.3–1.7 px); a step of 1/8 of the range per frame (a full swing in 8 frames,
    /// 320 ms at 25 fps), a dead band of 1%, a one-frame hold. Calibrate for your face and
    /// servos.
    fn default() -> RigConfig {
        let ch = |lo_px, hi_px| Channel {
            lo_px,
            hi_px,
            max_step: DUTY_ONE / 8,
            dead_band: DUTY_ONE / 100,
            hold_frames: 1,
        };
        RigConfig {
            jaw: ch(84.0, 92.0),
            width: ch(64.0, 73.0),
            corners: ch(-3.0, 3.0),
        }
    }
}

/// Duty fractions for the three actuators (`0 ..= DUTY_ONE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RigOutput {
    /// Jaw opening.
    pub jaw: u16,
    /// Lip width.
    pub width: u16,
    /// Lip corners.
    pub corners: u16,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct State {
    duty: u16,
    hold: u8,
    started: bool,
}

impl State {
    fn step(&mut self, ch: &Channel, measure: f32) -> u16 {
        let target = target(ch, measure);
        if !self.started {
            // The first frame sets the position outright.
            self.started = true;
            self.duty = target;
            return self.duty;
        }
        if self.hold > 0 {
            self.hold -= 1;
            return self.duty;
        }
        let diff = i32::from(target) - i32::from(self.duty);
        if diff.unsigned_abs() <= u32::from(ch.dead_band) {
            return self.duty;
        }
        let step = i32::from(ch.max_step.max(1));
        let moved = i32::from(self.duty) + diff.clamp(-step, step);
        self.duty = moved.clamp(0, i32::from(DUTY_ONE)) as u16;
        self.hold = ch.hold_frames;
        self.duty
    }
}

/// Where a measure puts the channel: `(m − lo) / (hi − lo)` of [`DUTY_ONE`], clamped, rounded
/// half away from zero. A degenerate range or a non-finite measure gives the middle.
fn target(ch: &Channel, m: f32) -> u16 {
    let span = ch.hi_px - ch.lo_px;
    let t = (m - ch.lo_px) / span;
    if !t.is_finite() {
        return DUTY_ONE / 2;
    }
    let t = t.clamp(0.0, 1.0);
    libm::roundf(t * f32::from(DUTY_ONE)) as u16
}

/// The three measures (px) of a face: jaw, width, corners.
pub fn measures(landmarks: &[[f32; 2]; LANDMARK_COUNT]) -> [f32; 3] {
    let y = |i: usize| landmarks[i][1];
    let jaw = y(CHIN) - y(NOSE_BASE);
    let width = landmarks[MOUTH_CORNER_LEFT][0] - landmarks[MOUTH_CORNER_RIGHT][0];
    let middle = 0.5 * (y(UPPER_LIP_TOP) + y(LOWER_LIP_BOTTOM));
    let corners = middle - 0.5 * (y(MOUTH_CORNER_LEFT) + y(MOUTH_CORNER_RIGHT));
    [jaw, width, corners]
}

/// A hobby servo's pulse range: the pulse grows from `min_us` (fraction 0) to `max_us`
/// ([`DUTY_ONE`]) in a PWM period of `period_us`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Servo {
    /// Pulse at fraction 0, µs.
    pub min_us: u32,
    /// Pulse at [`DUTY_ONE`], µs.
    pub max_us: u32,
    /// PWM period, µs.
    pub period_us: u32,
}

impl Servo {
    /// 1–2 ms pulses every 20 ms (50 Hz).
    pub const STANDARD: Servo = Servo {
        min_us: 1000,
        max_us: 2000,
        period_us: 20_000,
    };

    /// The duty value (out of `max_duty`, what `embedded_hal::pwm::SetDutyCycle::set_duty_cycle`
    /// takes) for `fraction`: pulse `min_us + fraction · (max_us − min_us) / DUTY_ONE`, then
    /// `pulse · max_duty / period_us`, both rounded down; integer arithmetic throughout.
    pub fn duty(&self, fraction: u16, max_duty: u16) -> u16 {
        let f = u64::from(fraction.min(DUTY_ONE));
        let span = u64::from(self.max_us.saturating_sub(self.min_us));
        let pulse = u64::from(self.min_us) + span * f / u64::from(DUTY_ONE);
        let period = u64::from(self.period_us.max(1));
        let duty = pulse.min(period) * u64::from(max_duty) / period;
        duty.min(u64::from(max_duty)) as u16
    }
}

/// The actuator state of one face.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    config: RigConfig,
    state: [State; 3],
}

impl Rig {
    /// A rig with `config`; the first frame sets every output directly.
    pub fn new(config: RigConfig) -> Rig {
        Rig {
            config,
            state: [State::default(); 3],
        }
    }

    /// The configuration.
    pub fn config(&self) -> &RigConfig {
        &self.config
    }

    /// One video frame: the new outputs.
    pub fn update(&mut self, landmarks: &[[f32; 2]; LANDMARK_COUNT]) -> RigOutput {
        let [jaw, width, corners] = measures(landmarks);
        let c = self.config;
        RigOutput {
            jaw: self.state[0].step(&c.jaw, jaw),
            width: self.state[1].step(&c.width, width),
            corners: self.state[2].step(&c.corners, corners),
        }
    }

    /// Forgets the outputs (the next frame sets them directly).
    pub fn reset(&mut self) {
        self.state = [State::default(); 3];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn face(jaw: f32, width: f32) -> [[f32; 2]; LANDMARK_COUNT] {
        let mut f = [[75.0f32, 60.0]; LANDMARK_COUNT];
        f[NOSE_BASE][1] = 50.0;
        f[CHIN][1] = 50.0 + jaw;
        f[MOUTH_CORNER_RIGHT][0] = 75.0 - width / 2.0;
        f[MOUTH_CORNER_LEFT][0] = 75.0 + width / 2.0;
        f
    }

    #[test]
    fn measures_read_the_face() {
        let mut f = face(70.0, 60.0);
        f[UPPER_LIP_TOP][1] = 80.0;
        f[LOWER_LIP_BOTTOM][1] = 90.0;
        f[MOUTH_CORNER_LEFT][1] = 82.0;
        f[MOUTH_CORNER_RIGHT][1] = 84.0;
        assert_eq!(measures(&f), [70.0, 60.0, 2.0]);
    }

    #[test]
    fn targets_map_the_range_and_survive_bad_input() {
        let ch = RigConfig::default().jaw;
        assert_eq!(target(&ch, ch.lo_px), 0);
        assert_eq!(target(&ch, ch.hi_px), DUTY_ONE);
        assert_eq!(target(&ch, 0.5 * (ch.lo_px + ch.hi_px)), DUTY_ONE / 2);
        assert_eq!(target(&ch, -1e30), 0);
        assert_eq!(target(&ch, 1e30), DUTY_ONE);
        assert_eq!(target(&ch, f32::NAN), DUTY_ONE / 2);
        let flat = Channel {
            hi_px: ch.lo_px,
            ..ch
        };
        assert_eq!(target(&flat, 3.0), DUTY_ONE / 2);
    }

    #[test]
    fn outputs_are_rate_limited_held_and_dead_banded() {
        let mut rig = Rig::new(RigConfig::default());
        // First frame: set directly.
        assert_eq!(rig.update(&face(84.0, 68.0)).jaw, 0);
        // A full swing: at most max_step per move, one frame of hold after each.
        let step = RigConfig::default().jaw.max_step;
        let mut seq = [0u16; 6];
        for s in &mut seq {
            *s = rig.update(&face(92.0, 68.0)).jaw;
        }
        assert_eq!(seq, [step, step, 2 * step, 2 * step, 3 * step, 3 * step]);
        // Tiny wobbles inside the dead band do not move it.
        let mut rig = Rig::new(RigConfig::default());
        rig.update(&face(88.0, 68.0));
        for i in 0..10 {
            let wobble = if i % 2 == 0 { 0.05 } else { -0.05 };
            assert_eq!(rig.update(&face(88.0 + wobble, 68.0)).jaw, DUTY_ONE / 2);
        }
        rig.reset();
        assert_eq!(rig.update(&face(92.0, 68.0)).jaw, DUTY_ONE);
    }

    #[test]
    fn servo_duty_spans_the_pulse_range() {
        // 1–2 ms pulses in a 20 ms period, on a PWM with 20 000 counts per period.
        let s = Servo::STANDARD;
        assert_eq!(s.duty(0, 20_000), 1000);
        assert_eq!(s.duty(DUTY_ONE, 20_000), 2000);
        assert_eq!(s.duty(DUTY_ONE / 2, 20_000), 1500);
        assert_eq!(s.duty(u16::MAX, 20_000), 2000);
        let wide = Servo {
            max_us: 50_000,
            ..s
        };
        assert_eq!(wide.duty(DUTY_ONE, 255), 255);
        let zero = Servo { period_us: 0, ..s };
        assert_eq!(zero.duty(DUTY_ONE, 255), 255);
    }
}
