//! The face's actuators: three servos on PWM channels (`embedded_hal::pwm::SetDutyCycle`), driven
//! by the runtime's [`speechface::rig`] (rate limits, dead band, minimum hold).

use embedded_hal::pwm::{ErrorType, SetDutyCycle};
use speechface::rig::{RigOutput, Servo};

/// Jaw, lip-width and lip-corner servos.
pub struct Actuators<J, W, C> {
    /// Jaw opening.
    pub jaw: J,
    /// Lip width.
    pub width: W,
    /// Lip corners.
    pub corners: C,
    /// Their pulse range.
    pub servo: Servo,
}

/// A PWM channel failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, defmt::Format)]
pub struct PwmFailed;

impl<J: SetDutyCycle, W: SetDutyCycle, C: SetDutyCycle> Actuators<J, W, C> {
    /// Sets the three duties for `out`; returns them.
    pub fn apply(&mut self, out: RigOutput) -> Result<[u16; 3], PwmFailed> {
        fn set(
            pwm: &mut impl SetDutyCycle,
            servo: &Servo,
            fraction: u16,
        ) -> Result<u16, PwmFailed> {
            let duty = servo.duty(fraction, pwm.max_duty_cycle());
            pwm.set_duty_cycle(duty).map_err(|_| PwmFailed)?;
            Ok(duty)
        }
        Ok([
            set(&mut self.jaw, &self.servo, out.jaw)?,
            set(&mut self.width, &self.servo, out.width)?,
            set(&mut self.corners, &self.servo, out.corners)?,
        ])
    }
}

/// A PWM channel that only remembers its duty: what QEMU's board model lacks. On a real board
/// use the HAL's timer channels instead (for example `stm32f4xx-hal`'s `PwmChannel`).
pub struct RecordingPwm {
    max: u16,
    /// The last duty set.
    pub duty: u16,
}

impl RecordingPwm {
    /// A channel with `max` counts per period.
    pub const fn new(max: u16) -> Self {
        RecordingPwm { max, duty: 0 }
    }
}

impl ErrorType for RecordingPwm {
    type Error = core::convert::Infallible;
}

impl SetDutyCycle for RecordingPwm {
    fn max_duty_cycle(&self) -> u16 {
        self.max
    }

    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Self::Error> {
        self.duty = duty.min(self.max);
        Ok(())
    }
}
