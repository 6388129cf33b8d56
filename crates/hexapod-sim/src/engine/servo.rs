//! The AX-12 position servo, as a DC motor behind a proportional position controller.
//!
//! The servo drives its motor with a duty cycle proportional to the position error, full duty
//! beyond the error its *compliance slope* sets (AX-12 e-Manual, control table "CW/CCW
//! Compliance Slope", default 32 position units of 300°/1023 each). The motor follows the
//! linear torque-speed line of the data sheet, `tau = tau_stall (u - w / w_0)`: stall torque
//! `tau_stall` at full duty and rest, no-load speed `w_0` at full duty and no torque. With the
//! duty `u = clamp((K e + tau_ff) / tau_stall, -1, 1)`, `e` the error and `tau_ff` an optional
//! feed-forward torque, the joint receives
//!
//! ```text
//! tau = tau_stall u - D w,   K = tau_stall / slope,   D = tau_stall / w_0.
//! ```
//!
//! The torque limit (`tau_stall` at rest) and the speed limit (`w_0` at full duty) both follow
//! from the torque-speed line. `tau_stall` and `w_0` are the joint's URDF `effort` and
//! `velocity` limits (1.5 N.m and 6.178 rad/s for the AX-12 at 12 V).
//!
//! In the simulation the linear part is integrated implicitly: while the duty is unsaturated
//! the servo is a joint spring of stiffness `K` towards `target + tau_ff / K` with damping `D`,
//! both implicit in the multibody's velocity update (stable for any gains at any time step).
//! Saturated, it is the constant torque `±tau_stall` with the same implicit damping.

use hexapod_kin::JointLimits;

use crate::engine::SimError;

/// One AX-12 position unit (rad): 300° over 1023 steps.
pub const AX12_POSITION_UNIT: f64 = 300.0 / 1023.0 * std::f64::consts::PI / 180.0;

/// The AX-12's default compliance slope (position units).
pub const AX12_DEFAULT_SLOPE_UNITS: f64 = 32.0;

/// The servo model shared by every joint: the part of it the URDF does not hold.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoModel {
    /// Position error (rad, > 0) at which the duty saturates: the compliance slope. Default:
    /// the AX-12's 32 units, 0.164 rad.
    pub compliance_slope: f64,
    /// Reflected rotor inertia added to each joint (kg.m^2, >= 0). Default 0: the AX-12's is
    /// not published.
    pub armature: f64,
    /// Factor (in `[0.1, 10]`) on every joint's stall torque, the URDF `effort` limit: a
    /// supply voltage or a servo off its data sheet. The gain `tau_stall / slope` and the
    /// damping `tau_stall / w_0` scale with it (the torque-speed line's no-load speed stays).
    /// Default 1.
    pub stall_torque_scale: f64,
}

impl Default for ServoModel {
    fn default() -> Self {
        Self {
            compliance_slope: AX12_DEFAULT_SLOPE_UNITS * AX12_POSITION_UNIT,
            armature: 0.0,
            stall_torque_scale: 1.0,
        }
    }
}

impl ServoModel {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), SimError> {
        crate::engine::check("servo.compliance_slope", self.compliance_slope, 1e-6, 10.0)?;
        crate::engine::check("servo.armature", self.armature, 0.0, 1.0)?;
        crate::engine::check(
            "servo.stall_torque_scale",
            self.stall_torque_scale,
            0.1,
            10.0,
        )
    }

    /// The servo of a joint with these URDF limits (stall torque `effort` times
    /// [`ServoModel::stall_torque_scale`], no-load speed `velocity`).
    pub fn servo(&self, limits: &JointLimits) -> Servo {
        let stall_torque = limits.effort * self.stall_torque_scale;
        Servo {
            stall_torque,
            stiffness: stall_torque / self.compliance_slope,
            damping: stall_torque / limits.velocity,
        }
    }
}

/// One joint's servo: the constants of its law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// Stall torque `tau_stall` (N.m).
    pub stall_torque: f64,
    /// Proportional gain `K` (N.m/rad) below saturation.
    pub stiffness: f64,
    /// Back-EMF damping `D` (N.m.s/rad).
    pub damping: f64,
}

/// How a servo drives its joint over one step: what the multibody integrates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// Unsaturated: an implicit spring of `stiffness` (N.m/rad) towards `rest` (rad).
    Spring {
        /// Stiffness (N.m/rad).
        stiffness: f64,
        /// Rest angle (rad): the target shifted by the feed-forward torque.
        rest: f64,
    },
    /// Saturated: a constant torque (N.m).
    Constant {
        /// Torque (N.m), `±tau_stall`.
        torque: f64,
    },
    /// The whole law evaluated at the start of the step and applied as a constant torque,
    /// damping included: for a joint outside a multibody (an impulse hip).
    Explicit {
        /// Torque (N.m).
        torque: f64,
    },
}

impl Servo {
    /// The drive for one step from joint angle `q` (rad) towards `target` (rad), with the
    /// feed-forward torque `feedforward` (N.m, 0 for none).
    pub fn drive(&self, q: f64, target: f64, feedforward: f64) -> Drive {
        let duty = (self.stiffness * (target - q) + feedforward) / self.stall_torque;
        if duty.abs() <= 1.0 {
            Drive::Spring {
                stiffness: self.stiffness,
                rest: target + feedforward / self.stiffness,
            }
        } else {
            Drive::Constant {
                torque: self.stall_torque.copysign(duty),
            }
        }
    }

    /// The explicit drive from angle `q` (rad) and rate `rate` (rad/s) towards `target`
    /// (rad) with feed-forward `feedforward` (N.m): `tau_stall u - D w`.
    pub fn explicit(&self, q: f64, rate: f64, target: f64, feedforward: f64) -> Drive {
        let duty = (self.stiffness * (target - q) + feedforward) / self.stall_torque;
        Drive::Explicit {
            torque: self.stall_torque * duty.clamp(-1.0, 1.0) - self.damping * rate,
        }
    }

    /// The torque (N.m) the joint received over a step of `dt` s that started at angle `q`
    /// (rad) under `drive` and ended at joint rate `rate` (rad/s): the implicit update
    /// evaluates the spring and damper at the end-of-step rate.
    pub fn applied_torque(&self, drive: Drive, q: f64, rate: f64, dt: f64) -> f64 {
        match drive {
            Drive::Spring { stiffness, rest } => {
                stiffness * (rest - q) - (stiffness * dt + self.damping) * rate
            }
            Drive::Constant { torque } => torque - self.damping * rate,
            Drive::Explicit { torque } => torque,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ax12() -> Servo {
        ServoModel::default().servo(&JointLimits {
            lower: -2.6,
            upper: 2.6,
            effort: 1.5,
            velocity: 6.178,
        })
    }

    #[test]
    fn gains_follow_the_data_sheet() {
        let s = ax12();
        assert!((s.stiffness - 1.5 / (32.0 * AX12_POSITION_UNIT)).abs() < 1e-12);
        assert!((s.stiffness - 9.158).abs() < 1e-3, "{}", s.stiffness);
        assert!((s.damping - 0.2428).abs() < 1e-4, "{}", s.damping);
    }

    #[test]
    fn saturates_beyond_the_compliance_slope() {
        let s = ax12();
        let slope = ServoModel::default().compliance_slope;
        assert!(matches!(
            s.drive(0.0, 0.99 * slope, 0.0),
            Drive::Spring { .. }
        ));
        assert_eq!(
            s.drive(0.0, 1.01 * slope, 0.0),
            Drive::Constant { torque: 1.5 }
        );
        assert_eq!(
            s.drive(0.0, -1.01 * slope, 0.0),
            Drive::Constant { torque: -1.5 }
        );
        // Feed-forward shifts the rest point and counts towards saturation.
        let Drive::Spring { rest, .. } = s.drive(0.0, 0.0, 0.5) else {
            panic!("0.5 N.m is within the stall torque");
        };
        assert!((s.stiffness * rest - 0.5).abs() < 1e-12);
        assert_eq!(
            s.drive(0.0, 0.5 * slope, 1.0),
            Drive::Constant { torque: 1.5 }
        );
    }

    #[test]
    fn torque_speed_line() {
        let s = ax12();
        let full = Drive::Constant { torque: 1.5 };
        // Stall torque at rest, none at the no-load speed, at full duty.
        assert!((s.applied_torque(full, 0.0, 0.0, 1e-3) - 1.5).abs() < 1e-12);
        assert!(s.applied_torque(full, 0.0, 6.178, 1e-3).abs() < 1e-12);
        // The spring at its rest angle and still gives nothing.
        let spring = s.drive(0.3, 0.3, 0.0);
        assert_eq!(s.applied_torque(spring, 0.3, 0.0, 1e-3), 0.0);
        // The explicit law is the same line.
        let slope = ServoModel::default().compliance_slope;
        assert_eq!(
            s.explicit(0.0, 6.178, 2.0 * slope, 0.0),
            Drive::Explicit { torque: 0.0 }
        );
        let Drive::Explicit { torque } = s.explicit(0.0, 1.0, 0.5 * slope, 0.0) else {
            unreachable!()
        };
        assert!((torque - (0.75 - s.damping)).abs() < 1e-12);
    }
}
