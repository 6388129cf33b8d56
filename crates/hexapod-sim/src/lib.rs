//! Simulation of the hexapod and the `walk` program. The Rapier world, servo model and logs
//! are the next steps of the workspace (see the project's issues); for now `walk` reports the
//! robot model and its standing pose, computed by [`hexapod_kin`].

use std::fmt::Write;

use hexapod_kin::{Frame, LegId, Robot};

/// A plain-text report of `robot`: mass, leg geometry and limits, and the standing pose (joint
/// angles, foot positions in the body frame, body height above the feet), with a round trip
/// through the inverse kinematics as a check.
pub fn standing_report(robot: &Robot) -> String {
    let mut out = String::new();
    let q = robot.standing_pose();
    let feet = robot.feet_positions(&q, Frame::Body);
    let w = &mut out;
    // Writing to a String cannot fail.
    let _ = writeln!(
        w,
        "robot '{}': total mass {:.4} kg (weight {:.2} N), body {:.4} kg",
        robot.name(),
        robot.total_mass(),
        robot.total_mass() * 9.81,
        robot.base().inertial.mass
    );
    let l = &robot.leg(LegId::LeftFront).lengths;
    let limits = &robot.leg(LegId::LeftFront).joints[0].limits;
    let _ = writeln!(
        w,
        "legs: coxa {:.3} m, femur {:.3} m, tibia {:.3} m; reach {:.3}..{:.3} m from the femur joint",
        l.coxa,
        l.femur,
        l.tibia,
        l.min_reach(),
        l.max_reach()
    );
    let _ = writeln!(
        w,
        "joint limits: [{:.3}, {:.3}] rad, {:.2} N.m, {:.2} rad/s",
        limits.lower, limits.upper, limits.effort, limits.velocity
    );
    let _ = writeln!(w, "\nstanding pose (body frame, m; angles rad):");
    let _ = writeln!(
        w,
        "{:<10} {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} | {:>9} {:>8} {:>8}",
        "leg", "hip x", "hip y", "yaw", "coxa", "femur", "tibia", "foot x", "foot y", "foot z"
    );
    for leg in LegId::ALL {
        let m = robot.leg(leg);
        let i = 3 * leg.index();
        let f = feet[leg.index()];
        let _ = writeln!(
            w,
            "{:<10} {:>8.4} {:>8.4} {:>8.4} | {:>8.4} {:>8.4} {:>8.4} | {:>9.4} {:>8.4} {:>8.4}",
            leg.to_string(),
            m.hip_position.x,
            m.hip_position.y,
            m.hip_yaw,
            q[i],
            q[i + 1],
            q[i + 2],
            f.x,
            f.y,
            f.z
        );
    }
    let height = -feet.iter().map(|f| f.z).sum::<f64>() / feet.len() as f64;
    let _ = writeln!(w, "body height above the foot centres: {height:.4} m");
    match robot.ik(&feet, Frame::Body) {
        Ok(back) => {
            let _ = writeln!(
                w,
                "inverse kinematics of these feet returns the pose to {:.1e} rad",
                (back - q).amax()
            );
        }
        Err(e) => {
            let _ = writeln!(w, "inverse kinematics of the standing feet failed: {e}");
        }
    }
    out
}
