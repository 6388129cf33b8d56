//! Identities of the dynamics over random states, the fixed-hip leg against the floating base,
//! and the paper's closed forms against the recursion.

use hexapod_dyn::{
    Configuration, DynData, DynError, DynModel, GRAVITY, RodLeg, Tangent, centroidal, crba,
    foot_jacobian, forward_dynamics, integrate, leg_mass_matrix, leg_rnea, leg_terms,
    nonlinear_effects, rnea, rnea_with_foot_forces, rnea_with_foot_wrenches,
};
use hexapod_kin::{JointVector, LegId, Robot};
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;

mod common;
use common::allocations;

fn model() -> DynModel {
    DynModel::new(&Robot::phantomx())
}

fn state() -> impl Strategy<Value = (Configuration, Tangent)> {
    (
        proptest::array::uniform3(-1.0f64..1.0),
        proptest::array::uniform3(-3.0f64..3.0),
        proptest::collection::vec(-2.5f64..2.5, 18),
        proptest::collection::vec(-2.0f64..2.0, 24),
    )
        .prop_map(|(p, r, joints, v)| {
            let q = DynModel::configuration(
                &Vector3::from(p),
                &UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
                &JointVector::from_vec(joints),
            );
            (q, Tangent::from_vec(v))
        })
}

fn vector24() -> impl Strategy<Value = Tangent> {
    proptest::collection::vec(-3.0f64..3.0, 24).prop_map(Tangent::from_vec)
}

fn forces() -> impl Strategy<Value = [Vector3<f64>; 6]> {
    proptest::array::uniform6(proptest::array::uniform3(-10.0f64..10.0).prop_map(Vector3::from))
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite((q, _) in state()) {
        let model = model();
        let mut data = DynData::new(&model);
        let m = *crba(&model, &mut data, &q).unwrap();
        prop_assert!((m - m.transpose()).amax() < 1e-14);
        let eigen = m.symmetric_eigenvalues();
        prop_assert!(eigen.min() > 0.0, "eigenvalues {eigen}");
        // The base block holds the total mass.
        prop_assert!((m[(0, 0)] - model.total_mass()).abs() < 1e-12);
    }

    #[test]
    fn rnea_is_mass_matrix_times_acceleration_plus_nonlinear_effects((q, v) in state(), a in vector24()) {
        let model = model();
        let mut data = DynData::new(&model);
        let tau = *rnea(&model, &mut data, &q, &v, &a).unwrap();
        let h = *nonlinear_effects(&model, &mut data, &q, &v).unwrap();
        let m = *crba(&model, &mut data, &q).unwrap();
        prop_assert!((tau - (m * a + h)).amax() < 1e-10);
    }

    #[test]
    fn inverse_dynamics_undoes_forward_dynamics((q, v) in state(), tau in vector24(), f in forces()) {
        let model = model();
        let mut data = DynData::new(&model);
        let a = *forward_dynamics(&model, &mut data, &q, &v, &tau, Some(&f)).unwrap();
        let back = *rnea_with_foot_forces(&model, &mut data, &q, &v, &a, &f).unwrap();
        prop_assert!((back - tau).amax() < 1e-9, "{}", (back - tau).amax());
    }

    #[test]
    fn foot_forces_enter_as_jacobian_transpose((q, v) in state(), a in vector24(), f in forces()) {
        let model = model();
        let mut data = DynData::new(&model);
        let with = *rnea_with_foot_forces(&model, &mut data, &q, &v, &a, &f).unwrap();
        let mut expected = *rnea(&model, &mut data, &q, &v, &a).unwrap();
        for leg in LegId::ALL {
            expected -= foot_jacobian(&model, &q, leg).unwrap().transpose() * f[leg.index()];
        }
        prop_assert!((with - expected).amax() < 1e-10);
    }

    /// A leg's mass matrix (its Fourier series) against the scalar Newton-Euler recursion,
    /// an independent computation: at rest and without gravity's share, the torques for a unit
    /// acceleration of joint k are column k of `M`.
    #[test]
    fn leg_mass_matrix_is_newton_euler_per_unit_acceleration(
        angles in proptest::array::uniform3(-3.2f64..3.2),
        leg in 0usize..6,
    ) {
        let model = model();
        let leg = LegId::ALL[leg];
        let q = Vector3::from(angles);
        let zero = Vector3::zeros();
        let at_rest = leg_rnea(&model, leg, &q, &zero, &zero, None).unwrap();
        let m = leg_mass_matrix(&model, leg, &q).unwrap();
        for k in 0..3 {
            let column = leg_rnea(&model, leg, &q, &zero, &Vector3::ith(k, 1.0), None).unwrap() - at_rest;
            prop_assert!((column - m.column(k)).amax() < 1e-15, "{leg:?} {q:?} column {k}");
        }
    }

    /// A moment on a tibia is felt by the base as that moment and by each joint of the leg
    /// along its axis: the joint axes from hexapod-kin's forward kinematics.
    #[test]
    fn foot_moments_enter_as_angular_jacobian_transpose(
        (q, v) in state(),
        a in vector24(),
        f in forces(),
        n in forces(),
    ) {
        let model = model();
        let mut data = DynData::new(&model);
        let with = *rnea_with_foot_wrenches(&model, &mut data, &q, &v, &a, &f, &n).unwrap();
        let mut expected = *rnea_with_foot_forces(&model, &mut data, &q, &v, &a, &f).unwrap();
        let base = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
        for leg in model.robot().legs() {
            let k = leg.id.index();
            let moment = n[k];
            let mut base_rows = expected.fixed_rows_mut::<3>(3);
            base_rows -= base.inverse_transform_vector(&moment);
            let frames = leg.link_frames(&q.fixed_rows::<3>(7 + 3 * k).into_owned());
            for (j, frame) in frames.iter().take(3).enumerate() {
                let axis = base * (frame.rotation * leg.joints[j].axis.into_inner());
                expected[6 + 3 * k + j] -= axis.dot(&moment);
            }
        }
        prop_assert!((with - expected).amax() < 1e-10, "{}", (with - expected).amax());
    }

    #[test]
    fn foot_jacobian_matches_finite_differences((q, v) in state()) {
        let model = model();
        let h = 1e-6;
        let foot = |q: &Configuration, leg: LegId| {
            let pose = hexapod_kin::BodyPose {
                position: q.fixed_rows::<3>(0).into_owned(),
                rotation: UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5])),
            };
            let leg_q = q.fixed_rows::<3>(7 + 3 * leg.index()).into_owned();
            model.robot().foot_position(leg, &leg_q, hexapod_kin::Frame::World(&pose))
        };
        for leg in LegId::ALL {
            let numeric = (foot(&integrate(&q, &v, h).unwrap(), leg) - foot(&integrate(&q, &v, -h).unwrap(), leg)) / (2.0 * h);
            let analytic = foot_jacobian(&model, &q, leg).unwrap() * v;
            prop_assert!((numeric - analytic).amax() < 1e-7);
        }
    }

    #[test]
    fn power_balance_without_gravity((q, v) in state(), tau in vector24()) {
        // dE/dt = v^T tau, with E = v^T M v / 2 and dM/dt by central differences along v.
        let model = model().with_gravity(Vector3::zeros());
        let mut data = DynData::new(&model);
        let a = *forward_dynamics(&model, &mut data, &q, &v, &tau, None).unwrap();
        let m = *crba(&model, &mut data, &q).unwrap();
        let h = 1e-6;
        let m_plus = *crba(&model, &mut data, &integrate(&q, &v, h).unwrap()).unwrap();
        let m_minus = *crba(&model, &mut data, &integrate(&q, &v, -h).unwrap()).unwrap();
        let m_dot = (m_plus - m_minus) / (2.0 * h);
        let power = v.dot(&(m * a)) + 0.5 * v.dot(&(m_dot * v));
        prop_assert!((power - v.dot(&tau)).abs() < 1e-6 * (1.0 + v.dot(&tau).abs()), "{power} vs {}", v.dot(&tau));
    }

    #[test]
    fn fixed_hip_leg_equals_floating_base_held(
        joints in proptest::collection::vec(-2.5f64..2.5, 18),
        rates in proptest::collection::vec(-3.0f64..3.0, 18),
        accelerations in proptest::collection::vec(-5.0f64..5.0, 18),
        f in forces(),
    ) {
        let model = model();
        let mut data = DynData::new(&model);
        let q = DynModel::configuration(&Vector3::zeros(), &UnitQuaternion::identity(), &JointVector::from_vec(joints));
        let mut v = Tangent::zeros();
        let mut a = Tangent::zeros();
        v.fixed_rows_mut::<18>(6).copy_from_slice(&rates);
        a.fixed_rows_mut::<18>(6).copy_from_slice(&accelerations);
        let tau = *rnea_with_foot_forces(&model, &mut data, &q, &v, &a, &f).unwrap();
        let m = *crba(&model, &mut data, &q).unwrap();
        for leg in LegId::ALL {
            let i = 3 * leg.index();
            let part = |x: &Tangent| x.fixed_rows::<3>(6 + i).into_owned();
            // The foot force in the hip frame: undo the mounting yaw.
            let yaw = model.robot().leg(leg).hip_yaw;
            let hip_force = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -yaw) * f[leg.index()];
            let alone = leg_rnea(&model, leg, &q.fixed_rows::<3>(7 + i).into_owned(), &part(&v), &part(&a), Some(&hip_force)).unwrap();
            prop_assert!((alone - tau.fixed_rows::<3>(6 + i)).amax() < 1e-10);
            let leg_q = q.fixed_rows::<3>(7 + i).into_owned();
            let leg_tau = alone;
            let leg_a = hexapod_dyn::leg_forward_dynamics(&model, leg, &leg_q, &part(&v), &leg_tau, Some(&hip_force)).unwrap();
            prop_assert!((leg_a - part(&a)).amax() < 1e-8, "{leg_a} vs {}", part(&a));
            let block = leg_mass_matrix(&model, leg, &q.fixed_rows::<3>(7 + i).into_owned()).unwrap();
            prop_assert!((block - m.fixed_view::<3, 3>(6 + i, 6 + i)).amax() < 1e-14);
        }
    }

    #[test]
    fn centroidal_quantities_are_consistent((q, v) in state(), a in vector24()) {
        let model = model();
        let mut data = DynData::new(&model);
        let c = centroidal(&model, &mut data, &q, &v, &a).unwrap();
        let h = 1e-6;
        let ahead = centroidal(&model, &mut data, &integrate(&q, &(v + a * h / 2.0), h).unwrap(), &(v + a * h), &a).unwrap();
        let behind = centroidal(&model, &mut data, &integrate(&q, &(v - a * h / 2.0), -h).unwrap(), &(v - a * h), &a).unwrap();
        prop_assert!(((ahead.com - behind.com) / (2.0 * h) - c.com_velocity).amax() < 1e-6);
        let rate = (ahead.linear_momentum - behind.linear_momentum) / (2.0 * h);
        prop_assert!((rate - c.linear_momentum_rate).amax() < 1e-5 * (1.0 + rate.amax()));
        let angular_rate = (ahead.angular_momentum - behind.angular_momentum) / (2.0 * h);
        prop_assert!((angular_rate - c.angular_momentum_rate).amax() < 1e-5 * (1.0 + angular_rate.amax()));
        // The base row of the recursion with gravity is that rate less gravity's force.
        let tau = *rnea(&model, &mut data, &q, &v, &a).unwrap();
        let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
        let net = r * tau.fixed_rows::<3>(0).into_owned();
        prop_assert!((net - (c.linear_momentum_rate - c.mass * model.gravity())).amax() < 1e-9);
    }
}

#[test]
fn corrected_closed_form_equals_the_recursion_on_rods() {
    let model = model();
    for leg in LegId::ALL {
        let rods = RodLeg::from_model(&model, leg);
        let simplified = rods.apply_to(&model);
        for q in [
            Vector3::new(0.3, 0.2, -1.1),
            Vector3::new(-0.7, -0.4, -2.0),
            Vector3::new(1.0, 0.9, -0.3),
        ] {
            let (m, g) = rods.corrected(&q);
            let terms = leg_terms(&simplified, leg, &q).unwrap();
            assert!(
                (terms.mass_matrix - m).amax() < 1e-14,
                "{leg} {q}: {} vs {m}",
                terms.mass_matrix
            );
            assert!(
                (terms.gravity - g).amax() < 1e-12,
                "{leg} {q}: {} vs {g}",
                terms.gravity
            );
        }
    }
}

#[test]
fn printed_closed_form_differs_where_the_errata_say() {
    let model = model();
    let rods = RodLeg::from_model(&model, LegId::LeftFront);
    let izz3 = rods.inertias[2].z;
    let mut largest_m11_error: f64 = 0.0;
    for q in [
        Vector3::new(0.3, 0.2, -1.1),
        Vector3::new(-0.7, -0.4, -2.0),
        Vector3::new(1.0, 0.9, -0.3),
        Vector3::new(0.0, 0.0, -std::f64::consts::FRAC_PI_2),
    ] {
        let (printed, printed_g) = rods.printed(&q);
        let (correct, correct_g) = rods.corrected(&q);
        // m22 misses Izz3; m23, m33 and G agree once the tibia sign is flipped.
        assert!((printed[(1, 1)] - correct[(1, 1)] + izz3).abs() < 1e-15);
        assert!((printed[(1, 2)] - correct[(1, 2)]).abs() < 1e-15);
        assert!((printed[(2, 2)] - correct[(2, 2)]).abs() < 1e-15);
        assert!((printed_g - correct_g).amax() < 1e-14);
        largest_m11_error =
            largest_m11_error.max((printed[(0, 0)] - correct[(0, 0)]).abs() / correct[(0, 0)]);
    }
    // m11: wrong sign of Izz1, wrong L1 L2 coefficient, missing terms. At these states the
    // printed m11 is off by more than 10 %.
    assert!(largest_m11_error > 0.1, "{largest_m11_error}");
}

#[test]
fn standing_robot_carries_its_weight() {
    // At rest with gravity, the base force is the weight and the femurs carry torque.
    let model = model();
    let mut data = DynData::new(&model);
    let q = DynModel::configuration(
        &Vector3::new(0.0, 0.0, 0.15),
        &UnitQuaternion::identity(),
        &model.robot().standing_pose(),
    );
    let g = *hexapod_dyn::gravity(&model, &mut data, &q).unwrap();
    assert!((g[2] - model.total_mass() * GRAVITY).abs() < 1e-12);
}

#[test]
fn bad_input_is_a_typed_error() {
    let model = model();
    let mut data = DynData::new(&model);
    let mut q = model.neutral();
    q[9] = f64::NAN;
    let zero = Tangent::zeros();
    assert!(matches!(
        rnea(&model, &mut data, &q, &zero, &zero),
        Err(DynError::NonFinite {
            what: "configuration",
            index: 9,
            ..
        })
    ));
    let mut q = model.neutral();
    q[6] = 2.0;
    assert!(matches!(
        crba(&model, &mut data, &q),
        Err(DynError::NotUnitQuaternion { .. })
    ));
    let mut v = zero;
    v[3] = f64::INFINITY;
    assert!(matches!(
        rnea(&model, &mut data, &model.neutral(), &v, &zero),
        Err(DynError::NonFinite {
            what: "velocity",
            ..
        })
    ));
    let mut far = model.neutral();
    far[3] = 0.5;
    assert!(matches!(
        integrate(&far, &zero, 0.1),
        Err(DynError::NotUnitQuaternion { .. })
    ));
    assert!(matches!(
        integrate(&model.neutral(), &zero, f64::NAN),
        Err(DynError::NonFinite { what: "dt", .. })
    ));
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    let mut moments = [Vector3::zeros(); 6];
    moments[4] = nan;
    assert!(matches!(
        rnea_with_foot_wrenches(
            &model,
            &mut data,
            &model.neutral(),
            &zero,
            &zero,
            &[Vector3::zeros(); 6],
            &moments
        ),
        Err(DynError::NonFinite {
            what: "foot moments",
            index: 12,
            ..
        })
    ));
    assert!(
        leg_rnea(
            &model,
            LegId::LeftFront,
            &nan,
            &Vector3::zeros(),
            &Vector3::zeros(),
            None
        )
        .is_err()
    );
}

#[test]
fn integration_keeps_a_unit_quaternion() {
    let model = model();
    let mut q = model.neutral();
    let v = Tangent::from_fn(|i, _| 0.3 + 0.1 * i as f64);
    for _ in 0..10_000 {
        q = integrate(&q, &v, 1e-3).unwrap();
    }
    assert!((q.fixed_rows::<4>(3).norm() - 1.0).abs() < 1e-12);
    // Pure forward velocity in a level base moves the base along x.
    let mut v = Tangent::zeros();
    v[0] = 0.5;
    let moved = integrate(&model.neutral(), &v, 2.0).unwrap();
    assert!((moved.fixed_rows::<3>(0) - Vector3::new(1.0, 0.0, 0.0)).amax() < 1e-15);
}

#[test]
fn calls_allocate_nothing() {
    let model = model();
    let mut data = DynData::new(&model);
    let joints = JointVector::from_fn(|i, _| 0.5 * (i as f64).sin());
    let q = DynModel::configuration(
        &Vector3::new(0.1, 0.0, 0.15),
        &UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
        &joints,
    );
    let v = Tangent::from_fn(|i, _| (i as f64).cos());
    let a = Tangent::from_fn(|i, _| (0.5 * i as f64).sin());
    let forces = [Vector3::new(0.5, -0.2, 4.0); 6];
    let (lq, lv) = (Vector3::new(0.1, 0.2, -1.2), Vector3::new(0.3, -0.1, 0.2));
    let before = allocations();
    for _ in 0..3 {
        rnea(&model, &mut data, &q, &v, &a).unwrap();
        rnea_with_foot_forces(&model, &mut data, &q, &v, &a, &forces).unwrap();
        rnea_with_foot_wrenches(&model, &mut data, &q, &v, &a, &forces, &forces).unwrap();
        crba(&model, &mut data, &q).unwrap();
        forward_dynamics(&model, &mut data, &q, &v, &a, Some(&forces)).unwrap();
        centroidal(&model, &mut data, &q, &v, &a).unwrap();
        foot_jacobian(&model, &q, LegId::RightMiddle).unwrap();
        leg_rnea(&model, LegId::LeftRear, &lq, &lv, &lv, None).unwrap();
        leg_mass_matrix(&model, LegId::LeftRear, &lq).unwrap();
        hexapod_dyn::leg_forward_dynamics(&model, LegId::LeftRear, &lq, &lv, &lv, None).unwrap();
        std::hint::black_box(integrate(&q, &v, 1e-3).unwrap());
    }
    assert_eq!(allocations() - before, 0);
}

/// The types the Python classes hold need no more alignment than Python's allocator gives (16
/// bytes): PyO3 classes do not honour more (PyO3 issue 3607), and a 64-byte SIMD field read
/// from a misaligned address faults.
#[test]
fn types_held_by_python_objects_need_at_most_16_byte_alignment() {
    assert!(std::mem::align_of::<DynModel>() <= 16);
    assert!(std::mem::align_of::<DynData>() <= 16);
    assert!(std::mem::align_of::<hexapod_dyn::ForceDistributor>() <= 16);
    assert!(std::mem::align_of::<Robot>() <= 16);
    assert!(std::mem::align_of::<hexapod_kin::Gait>() <= 16);
    assert!(std::mem::align_of::<hexapod_kin::GaitState>() <= 16);
    assert!(std::mem::align_of::<hexapod_kin::GaitPlanner>() <= 16);
}
