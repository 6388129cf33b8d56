//! The paper's reference values, through the `hexapod` facade: Table 1 and Table 2 as the
//! URDF carries them, the frame choice for the Table 2 centres of gravity, the weight of the
//! robot, and the standing pose that `walk` reports.

use std::f64::consts::FRAC_PI_2;

use hexapod::kin::{Frame, LegId, Robot};
use nalgebra::Vector3;

#[test]
fn table_1_dh_parameters_give_eq_1() {
    // Eq. 1 (corrected): T = Rx(alpha) Dx(a) Rz(theta) Dz(d), rows of Table 1.
    let robot = Robot::phantomx();
    let table_1 = [(0.0, 0.0), (FRAC_PI_2, 0.052), (0.0, 0.082), (0.0, 0.140)];
    let q = Vector3::new(0.4, -0.3, -1.2);
    for leg in LegId::ALL {
        let mut t = nalgebra::Matrix4::identity();
        for (i, (alpha, a)) in table_1.iter().enumerate() {
            let theta = if i < 3 { q[i] } else { 0.0 };
            let rx =
                nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), *alpha).to_homogeneous();
            let dx = nalgebra::Translation3::new(*a, 0.0, 0.0).to_homogeneous();
            let rz =
                nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), theta).to_homogeneous();
            t = t * rx * dx * rz;
        }
        let dh_foot = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        let model_foot = robot.foot_position(leg, &q, Frame::Hip);
        assert!(
            (dh_foot - model_foot).amax() < 1e-15,
            "{leg}: {dh_foot} vs {model_foot}"
        );
    }
}

#[test]
fn table_2_centres_of_gravity_hang_below_the_links() {
    // With the leg straight out (q = 0), the femur and tibia centres of gravity lie 20.1 and
    // 21.4 mm below their link axes (docs/paper-errata.md: the servos hang under the links), and 41.5 and
    // 75.8 mm along them.
    let robot = Robot::phantomx();
    let leg = robot.leg(LegId::LeftMiddle);
    let frames = leg.link_frames(&Vector3::zeros());
    let hip = frames[0];
    let femur = hip.inverse() * frames[1] * nalgebra::Point3::from(leg.links[1].inertial.com);
    let tibia = hip.inverse() * frames[2] * nalgebra::Point3::from(leg.links[2].inertial.com);
    assert!(
        (femur.coords - Vector3::new(0.052 + 0.0415, -0.000035, -0.020076)).amax() < 1e-12,
        "{femur}"
    );
    assert!(
        (tibia.coords - Vector3::new(0.134 + 0.075816, -0.001747, -0.021392)).amax() < 1e-12,
        "{tibia}"
    );
}

#[test]
fn the_robot_weighs_26_newtons() {
    let robot = Robot::phantomx();
    assert!(
        (robot.total_mass() * 9.81 - 26.0).abs() < 0.01,
        "{}",
        robot.total_mass()
    );
}

#[test]
fn walk_reports_the_standing_pose() {
    let report = hexapod::sim::app::standing_report(&Robot::phantomx());
    assert!(report.contains("total mass 2.6500 kg"), "{report}");
    assert!(
        report.contains("body height above the foot centres: 0.1400 m"),
        "{report}"
    );
    for leg in LegId::ALL {
        assert!(report.contains(&leg.to_string()), "{report}");
    }
    assert!(report.contains("returns the pose to"), "{report}");
    // On the tripod {2, 4, 6} the middle foot carries W d_c / (d_m + d_c) (docs/paper-errata.md): the
    // middle foot 0.234 m and the corner feet 0.1548 m from the body's x axis.
    let d_m = 0.100 + 0.134;
    let d_c = 0.060 + 0.134 * std::f64::consts::FRAC_1_SQRT_2;
    let middle = 2.65 * 9.81 * d_c / (d_m + d_c);
    let corner = (2.65 * 9.81 - middle) / 2.0;
    let torques = |leg: &str| {
        report
            .lines()
            .filter(|l| l.starts_with(leg))
            .nth(1)
            .unwrap()
    };
    let row = torques("leg 2 (LM)");
    assert!(row.contains(&format!("{middle:.2}N")), "{row} vs {middle}");
    let row = torques("leg 4 (RR)");
    assert!(row.contains(&format!("{corner:.2}N")), "{row} vs {corner}");
    assert!(
        report.contains("largest on the tripod: leg 2 (LM) femur"),
        "{report}"
    );
}
