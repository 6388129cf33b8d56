//! The standing pose and its static joint torques, without simulation (`walk --statics`).

use std::fmt::Write;

use hexapod_dyn::{DynModel, GRAVITY, leg_rnea};
use hexapod_kin::{Frame, JointVector, LegId, NUM_LEGS, Robot};
use nalgebra::{Matrix3, Vector3};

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
        robot.total_mass() * GRAVITY,
        robot.base().inertial.mass
    );
    let l = &robot.leg(LegId::LeftFront).lengths;
    let limits = &robot.leg(LegId::LeftFront).joints[0].limits;
    let _ = writeln!(
        w,
        "leg 1: coxa {:.3} m, femur {:.3} m, tibia {:.3} m; reach {:.3}..{:.3} m from the femur joint",
        l.coxa,
        l.femur,
        l.tibia,
        l.min_reach(),
        l.max_reach()
    );
    let _ = writeln!(
        w,
        "leg 1 coxa limits: [{:.3}, {:.3}] rad, {:.2} N.m, {:.2} rad/s",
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
    static_torques(w, robot, &q, &feet);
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

/// Vertical foot forces (N) that hold the robot still on the feet of `stance`: the equal
/// split over six feet (which balances moments on this symmetric robot), or the statically
/// determinate split over three (force and moments about x and y about the centre of mass,
/// taken at the body origin).
fn support_forces(
    feet: &[Vector3<f64>; NUM_LEGS],
    stance: &[LegId],
    weight: f64,
) -> Option<[f64; NUM_LEGS]> {
    let mut forces = [0.0; NUM_LEGS];
    match stance {
        [a, b, c] => {
            let f = |l: &LegId| feet[l.index()];
            #[rustfmt::skip]
            let statics = Matrix3::new(
                1.0,      1.0,      1.0,
                f(a).x,   f(b).x,   f(c).x,
                f(a).y,   f(b).y,   f(c).y,
            );
            let shares = statics.lu().solve(&Vector3::new(weight, 0.0, 0.0))?;
            for (leg, share) in [a, b, c].iter().zip(shares.iter()) {
                forces[leg.index()] = *share;
            }
        }
        _ => {
            for leg in stance {
                forces[leg.index()] = weight / stance.len() as f64;
            }
        }
    }
    Some(forces)
}

/// Appends the static joint torques of the standing pose with the weight on six feet and on
/// the tripod {2, 4, 6}, beside the servos' stall torque (the URDF's effort limit: the AX-12's for the PhantomX).
fn static_torques(w: &mut String, robot: &Robot, q: &JointVector, feet: &[Vector3<f64>; NUM_LEGS]) {
    let model = DynModel::new(robot);
    let weight = robot.total_mass() * GRAVITY;
    let stall = robot.leg(LegId::LeftFront).joints[0].limits.effort;
    let tripod = [LegId::LeftMiddle, LegId::RightRear, LegId::RightFront];
    let _ = writeln!(
        w,
        "\nstatic joint torques of the standing pose (N.m; stall torque {stall:.2} N.m, the URDF's effort limit):"
    );
    let _ = writeln!(
        w,
        "{:<10} {:>8} | {:>8} {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8}",
        "", "six feet", "coxa", "femur", "tibia", "tripod", "coxa", "femur", "tibia"
    );
    let six = support_forces(feet, &LegId::ALL, weight);
    let three = support_forces(feet, &tripod, weight);
    let (Some(six), Some(three)) = (six, three) else {
        let _ = writeln!(w, "(the support polygon is degenerate)");
        return;
    };
    let mut worst = (0.0, LegId::LeftFront, "");
    for leg in LegId::ALL {
        let leg_q = q.fixed_rows::<3>(3 * leg.index()).into_owned();
        let torques = |fz: f64| {
            leg_rnea(
                &model,
                leg,
                &leg_q,
                &Vector3::zeros(),
                &Vector3::zeros(),
                Some(&Vector3::new(0.0, 0.0, fz)),
            )
        };
        let (Ok(a), Ok(b)) = (torques(six[leg.index()]), torques(three[leg.index()])) else {
            continue;
        };
        for (value, joint) in b.iter().zip(["coxa", "femur", "tibia"]) {
            if value.abs() > worst.0 {
                worst = (value.abs(), leg, joint);
            }
        }
        let _ = writeln!(
            w,
            "{:<10} {:>7.2}N | {:>8.3} {:>8.3} {:>8.3} | {:>7.2}N {:>8.3} {:>8.3} {:>8.3}",
            leg.to_string(),
            six[leg.index()],
            a[0],
            a[1],
            a[2],
            three[leg.index()],
            b[0],
            b[1],
            b[2]
        );
    }
    let _ = writeln!(
        w,
        "largest on the tripod: {} {} at {:.3} N.m, {:.0} % of stall",
        worst.1,
        worst.2,
        worst.0,
        100.0 * worst.0 / stall
    );
}
