//! Forward and inverse kinematics, Jacobians and body poses: properties over the workspace,
//! two independent forward-kinematics paths, and every typed error.

use std::f64::consts::{FRAC_PI_2, PI};

use hexapod_kin::{
    BodyPose, Frame, JointVector, KinError, LegId, LegJoint, Robot, SINGULARITY_TOLERANCE,
};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

fn robot() -> Robot {
    Robot::phantomx()
}

fn leg_strategy() -> impl Strategy<Value = LegId> {
    (0usize..6).prop_map(|i| LegId::ALL[i])
}

/// Joint angles within the AX-12 limits on the knee-up branch (tibia in (-150 deg, 0)), with
/// the foot in front of the coxa axis (r > 1 mm) so that the closed form returns them.
fn branch_angles() -> impl Strategy<Value = Vector3<f64>> {
    (-2.6f64..2.6, -2.6f64..2.6, -2.6f64..-0.01)
        .prop_map(|(a, b, c)| Vector3::new(a, b, c))
        .prop_filter("foot in front of the coxa axis", |q| {
            0.052 + 0.082 * q[1].cos() + 0.140 * (q[1] + q[2]).cos() > 1e-3
        })
}

fn pose_strategy() -> impl Strategy<Value = BodyPose> {
    (
        -0.1f64..0.1,
        -0.1f64..0.1,
        0.05f64..0.2,
        -0.3f64..0.3,
        -0.3f64..0.3,
        -PI..PI,
    )
        .prop_map(|(x, y, z, r, p, w)| BodyPose::from_rpy(Vector3::new(x, y, z), r, p, w))
}

proptest! {
    #[test]
    fn fk_of_ik_returns_the_target_in_the_reachable_workspace(
        leg in leg_strategy(), x in -0.3f64..0.3, y in -0.3f64..0.3, z in -0.25f64..0.2,
    ) {
        let robot = robot();
        let target = Vector3::new(x, y, z);
        match robot.leg_ik(leg, &target, Frame::Hip) {
            Ok(q) => {
                let back = robot.foot_position(leg, &q, Frame::Hip);
                prop_assert!((back - target).norm() < 1e-9, "{back} vs {target}");
            }
            Err(KinError::Unreachable { .. } | KinError::JointLimit { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    #[test]
    fn ik_of_fk_returns_the_angles_on_the_chosen_branch(leg in leg_strategy(), q in branch_angles()) {
        let robot = robot();
        for frame in [Frame::Hip, Frame::Body] {
            let p = robot.foot_position(leg, &q, frame);
            let back = robot.leg_ik(leg, &p, frame).unwrap();
            prop_assert!((back - q).amax() < 1e-9, "{back} vs {q}");
        }
    }

    #[test]
    fn jacobian_equals_central_finite_differences(leg in leg_strategy(), q in branch_angles(), pose in pose_strategy()) {
        let robot = robot();
        for frame in [Frame::Hip, Frame::Body, Frame::World(&pose)] {
            let jacobian = robot.leg_jacobian(leg, &q, frame);
            let (foot, same_jacobian) = robot.leg_fk_and_jacobian(leg, &q, frame);
            prop_assert_eq!(foot, robot.foot_position(leg, &q, frame));
            prop_assert_eq!(same_jacobian, jacobian);
            let h = 1e-6;
            for k in 0..3 {
                let mut plus = q;
                let mut minus = q;
                plus[k] += h;
                minus[k] -= h;
                let column = (robot.foot_position(leg, &plus, frame) - robot.foot_position(leg, &minus, frame)) / (2.0 * h);
                prop_assert!((jacobian.column(k) - column).amax() < 1e-8, "column {k}: {} vs {column}", jacobian.column(k));
            }
        }
    }

    #[test]
    fn urdf_chain_equals_the_dh_closed_form(leg in leg_strategy(), a in -PI..PI, b in -PI..PI, c in -PI..PI) {
        let robot = robot();
        let q = Vector3::new(a, b, c);
        let chain = robot.leg(leg).link_frames(&q)[3].translation.vector;
        let closed_form = robot.foot_position(leg, &q, Frame::Body);
        prop_assert!((chain - closed_form).amax() < 1e-12, "{chain} vs {closed_form}");
    }

    #[test]
    fn six_legs_on_simd_lanes_equal_six_scalar_solves(qs in proptest::array::uniform6(branch_angles()), pose in pose_strategy()) {
        let robot = robot();
        let mut q = JointVector::zeros();
        for (i, leg_q) in qs.iter().enumerate() {
            q.fixed_rows_mut::<3>(3 * i).copy_from(leg_q);
        }
        for frame in [Frame::Hip, Frame::Body, Frame::World(&pose)] {
            let feet = robot.feet_positions(&q, frame);
            let together = robot.ik(&feet, frame).unwrap();
            for leg in LegId::ALL {
                let alone = robot.leg_ik(leg, &feet[leg.index()], frame).unwrap();
                prop_assert!((together.fixed_rows::<3>(3 * leg.index()) - alone).amax() < 1e-12);
            }
            prop_assert!((together - q).amax() < 1e-9);
        }
    }

    #[test]
    fn batches_equal_single_solves(leg in leg_strategy(), qs in proptest::collection::vec(branch_angles(), 1..11)) {
        let robot = robot();
        let targets: Vec<[f64; 3]> = qs.iter().map(|q| robot.foot_position(leg, q, Frame::Body).into()).collect();
        let mut out = vec![[0.0; 3]; targets.len()];
        robot.leg_ik_batch(leg, &targets, Frame::Body, &mut out).unwrap();
        for (target, angles) in targets.iter().zip(&out) {
            let single = robot.leg_ik(leg, &Vector3::from(*target), Frame::Body).unwrap();
            prop_assert!((Vector3::from(*angles) - single).amax() < 1e-12);
        }
    }

    #[test]
    fn rows_of_six_feet_equal_six_leg_solves(qs in proptest::collection::vec(proptest::array::uniform6(branch_angles()), 1..20)) {
        let robot = robot();
        let configurations: Vec<JointVector> = qs
            .iter()
            .map(|legs| JointVector::from_iterator(legs.iter().flat_map(|q| q.iter().copied())))
            .collect();
        let targets: Vec<[f64; 3]> = configurations
            .iter()
            .flat_map(|q| robot.feet_positions(q, Frame::Body).map(Into::into))
            .collect();
        let mut out = vec![[0.0; 3]; targets.len()];
        robot.ik_batch(&targets, Frame::Body, &mut out).unwrap();
        for (row, q) in configurations.iter().enumerate() {
            let feet = robot.feet_positions(q, Frame::Body);
            let single = robot.ik(&feet, Frame::Body).unwrap();
            let batch = JointVector::from_iterator(out[6 * row..6 * row + 6].iter().flatten().copied());
            prop_assert!((batch - single).amax() < 1e-12, "row {row}");
        }
    }

    #[test]
    fn joint_rates_solve_the_jacobian(leg in leg_strategy(), q in branch_angles(), v in proptest::array::uniform3(-1.0f64..1.0)) {
        let robot = robot();
        let v = Vector3::from(v);
        match robot.leg_joint_rates(leg, &q, &v, Frame::Body) {
            Ok(rates) => {
                let back = robot.leg_jacobian(leg, &q, Frame::Body) * rates;
                prop_assert!((back - v).amax() < 1e-9 * (1.0 + rates.amax()));
            }
            Err(KinError::Singular { measure, .. }) => prop_assert!(measure < SINGULARITY_TOLERANCE),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    #[test]
    fn body_ik_keeps_the_feet_planted(pose in pose_strategy()) {
        let robot = robot();
        // Feet planted where the standing robot puts them, body shifted and tilted over them.
        let standing = BodyPose::from_rpy(Vector3::new(0.0, 0.0, 0.14), 0.0, 0.0, pose.rpy().2);
        let feet = robot.feet_positions(&robot.standing_pose(), Frame::World(&standing));
        let shifted = Vector3::new(pose.position.x * 0.3, pose.position.y * 0.3, 0.12 + pose.position.z * 0.1);
        let moved = BodyPose::from_rpy(shifted, pose.rpy().0 * 0.5, pose.rpy().1 * 0.5, pose.rpy().2);
        let q = robot.body_ik(&moved, &feet).unwrap();
        let back = robot.feet_positions(&q, Frame::World(&moved));
        for (a, b) in back.iter().zip(&feet) {
            prop_assert!((a - b).norm() < 1e-9);
        }
    }
}

#[test]
fn errata_check_value() {
    // Foot at r = 134 mm, z = -140 mm gives t2 = 0, t3 = -90 deg (docs/paper-errata.md).
    let robot = robot();
    for leg in LegId::ALL {
        let q = robot
            .leg_ik(leg, &Vector3::new(0.134, 0.0, -0.140), Frame::Hip)
            .unwrap();
        assert!(q[0].abs() < 1e-15 && q[1].abs() < 1e-12, "{q}");
        assert!((q[2] + FRAC_PI_2).abs() < 1e-12, "{q}");
    }
}

#[test]
fn paper_body_matrix_with_corrected_entry() {
    let (alpha, beta, gamma) = (0.3_f64, -0.2_f64, 1.1_f64);
    let (ca, sa, cb, sb, cg, sg) = (
        alpha.cos(),
        alpha.sin(),
        beta.cos(),
        beta.sin(),
        gamma.cos(),
        gamma.sin(),
    );
    #[rustfmt::skip]
    let printed = Matrix3::new(
        ca * cg - sa * sb * sg, -cb * sg, cg * sa + ca * sb * sg,
        ca * sg + cg * sa * sb,  cb * cg, sa * sg - ca * cg * sb,
        -cb * sa,                sb,      ca * cb,
    );
    let pose = BodyPose::from_paper_angles(Vector3::zeros(), alpha, beta, gamma);
    assert!((pose.rotation.to_rotation_matrix().into_inner() - printed).amax() < 1e-15);
    // With one of the two tilts zero, the paper's alpha is the ROS pitch, beta the ROS roll.
    for (a, b) in [(alpha, 0.0), (0.0, beta)] {
        let paper = BodyPose::from_paper_angles(Vector3::zeros(), a, b, gamma);
        let ros = BodyPose::from_rpy(Vector3::zeros(), b, a, gamma);
        assert!(paper.rotation.angle_to(&ros.rotation) < 1e-15);
    }
    // With both, the sequences differ.
    let ros = BodyPose::from_rpy(Vector3::zeros(), beta, alpha, gamma);
    assert!(pose.rotation.angle_to(&ros.rotation) > 1e-3);
}

#[test]
fn unreachable_targets_say_how_far_out() {
    let robot = robot();
    let leg = LegId::LeftMiddle;
    match robot.leg_ik(leg, &Vector3::new(0.4, 0.0, 0.0), Frame::Hip) {
        Err(KinError::Unreachable {
            leg: l,
            distance,
            max,
            excess,
            ..
        }) => {
            assert_eq!(l, leg);
            assert!((distance - 0.348).abs() < 1e-12 && (max - 0.222).abs() < 1e-12);
            assert!((excess - 0.126).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    match robot.leg_ik(leg, &Vector3::new(0.062, 0.0, 0.0), Frame::Hip) {
        Err(KinError::Unreachable {
            distance,
            min,
            excess,
            ..
        }) => {
            assert!((distance - 0.010).abs() < 1e-12 && (min - 0.058).abs() < 1e-12);
            assert!((excess - 0.048).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    let msg = robot
        .leg_ik(leg, &Vector3::new(0.4, 0.0, 0.0), Frame::Hip)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("leg 2 (LM)") && msg.contains("unreachable") && msg.contains("0.126"),
        "{msg}"
    );
}

#[test]
fn joint_limit_violations_name_the_joint() {
    let robot = robot();
    // A knee folded to -160 deg: the femur joint 68.9 mm from the foot.
    let l = (0.082f64.powi(2) + 0.14f64.powi(2) + 2.0 * 0.082 * 0.14 * 160f64.to_radians().cos())
        .sqrt();
    match robot.leg_ik(
        LegId::RightRear,
        &Vector3::new(0.052 + l, 0.0, 0.0),
        Frame::Hip,
    ) {
        Err(KinError::JointLimit {
            joint: LegJoint::Tibia,
            value,
            lower,
            ..
        }) => {
            assert!((value + 160f64.to_radians()).abs() < 1e-9 && value < lower);
        }
        other => panic!("{other:?}"),
    }
    // A foot behind the hip needs the coxa beyond 150 deg.
    match robot.leg_ik(
        LegId::RightRear,
        &Vector3::new(-0.15, 0.01, -0.1),
        Frame::Hip,
    ) {
        Err(KinError::JointLimit {
            leg: LegId::RightRear,
            joint: LegJoint::Coxa,
            value,
            upper,
            ..
        }) => assert!(value > upper),
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_finite_input_is_refused() {
    let robot = robot();
    let nan = Vector3::new(0.1, f64::NAN, -0.1);
    assert!(matches!(
        robot.leg_ik(LegId::LeftFront, &nan, Frame::Body),
        Err(KinError::NonFinite { .. })
    ));
    let mut feet = robot.feet_positions(&robot.standing_pose(), Frame::Body);
    feet[4].z = f64::INFINITY;
    match robot.ik(&feet, Frame::Body) {
        Err(KinError::NonFinite { what, value }) => {
            assert!(what.contains("leg 5 (RM)"), "{what}");
            assert_eq!(value, f64::INFINITY);
        }
        other => panic!("{other:?}"),
    }
    let feet = robot.feet_positions(&robot.standing_pose(), Frame::Body);
    let bad_pose = BodyPose::from_rpy(Vector3::new(0.0, f64::NAN, 0.1), 0.0, 0.0, 0.0);
    assert!(matches!(
        robot.body_ik(&bad_pose, &feet),
        Err(KinError::NonFinite { .. })
    ));
    let q = Vector3::new(0.0, 0.0, -1.0);
    assert!(matches!(
        robot.leg_joint_rates(LegId::LeftFront, &q, &nan, Frame::Hip),
        Err(KinError::NonFinite { .. })
    ));
}

#[test]
fn singular_jacobians_are_detected() {
    let robot = robot();
    let v = Vector3::new(0.0, 0.0, 0.1);
    // Knee straight; knee folded; and the foot on the coxa axis (r = 0 with the knee at -90
    // deg: Lf cos t2 + Lt sin t2 = -Lc).
    let straight = Vector3::new(0.3, 0.2, 0.0);
    let folded = Vector3::new(0.3, 0.2, -PI);
    let (norm, phase) = (0.082f64.hypot(0.14), 0.14f64.atan2(0.082));
    let on_axis = Vector3::new(0.0, phase + (-0.052 / norm).acos(), -FRAC_PI_2);
    for q in [straight, folded, on_axis] {
        let r = 0.052 + 0.082 * q[1].cos() + 0.14 * (q[1] + q[2]).cos();
        assert!((r * q[2].sin()).abs() < 1e-9, "test pose is not singular");
        assert!(matches!(
            robot.leg_joint_rates(LegId::LeftRear, &q, &v, Frame::Hip),
            Err(KinError::Singular {
                leg: LegId::LeftRear,
                ..
            })
        ));
    }
}

#[test]
fn batch_errors_name_the_row_and_sizes_are_checked() {
    let robot = robot();
    let good = [0.134, 0.0, -0.14];
    let targets = [good, good, [0.5, 0.0, 0.0], good, good];
    let mut out = [[0.0; 3]; 5];
    match robot.leg_ik_batch(LegId::LeftFront, &targets, Frame::Hip, &mut out) {
        Err(KinError::InBatch { row: 2, source }) => {
            assert!(matches!(*source, KinError::Unreachable { .. }))
        }
        other => panic!("{other:?}"),
    }
    // A NaN late in a SIMD chunk does not hide an earlier unreachable row.
    let mut targets = [good; 10];
    targets[7][0] = f64::NAN;
    targets[3] = [0.5, 0.0, 0.0];
    let mut out = [[0.0; 3]; 10];
    match robot.leg_ik_batch(LegId::LeftFront, &targets, Frame::Hip, &mut out) {
        Err(KinError::InBatch { row: 3, source }) => {
            assert!(matches!(*source, KinError::Unreachable { .. }))
        }
        other => panic!("{other:?}"),
    }
    let targets = [good, good, [0.5, 0.0, 0.0], good, good];
    let mut short = [[0.0; 3]; 4];
    assert!(matches!(
        robot.leg_ik_batch(LegId::LeftFront, &targets, Frame::Hip, &mut short),
        Err(KinError::SizeMismatch { .. })
    ));
    assert!(matches!(
        robot.ik_batch(&targets, Frame::Hip, &mut out),
        Err(KinError::SizeMismatch { .. })
    ));
    // Rows of six feet: row 1 holds a NaN on leg 4, row 2 an unreachable foot on leg 1.
    let mut rows = vec![good; 18];
    rows[6 + 3][2] = f64::NAN;
    rows[12] = [0.5, 0.0, 0.0];
    let mut out = vec![[0.0; 3]; 18];
    match robot.ik_batch(&rows, Frame::Hip, &mut out) {
        Err(KinError::InBatch { row: 1, source }) => {
            assert!(matches!(*source, KinError::NonFinite { .. }))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn leg_numbers_follow_the_paper() {
    assert_eq!(LegId::from_number(1).unwrap(), LegId::LeftFront);
    assert_eq!(LegId::from_number(5).unwrap(), LegId::RightMiddle);
    for bad in [0, 7, -1] {
        assert_eq!(
            LegId::from_number(bad).unwrap_err(),
            KinError::InvalidLeg { number: bad }
        );
    }
    let names: Vec<&str> = LegId::ALL.iter().map(|l| l.short_name()).collect();
    assert_eq!(names, ["LF", "LM", "LR", "RR", "RM", "RF"]);
}
