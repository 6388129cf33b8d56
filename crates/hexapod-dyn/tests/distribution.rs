//! Tests of the foot-force distributor: the wrench equalities and friction cones hold, the
//! statics of three feet and of the paper's tripod come out exactly, the answers are optimal
//! (against the closed-form minimum-norm solution and a KKT certificate built here; on six
//! feet and on the five of a robot with any one leg out, [`FIVE`]), mirror
//! symmetric, and identical for an updated and a fresh solver; infeasible requests name their
//! cause and bad input is a typed error; a call allocates nothing on the fast path.

use hexapod_dyn::{
    DistributionError, DistributionStatus, DistributorSettings, DynData, DynModel,
    ForceDistributor, ForceRequest, ForceSolution, FrictionModel, GRAVITY, InfeasibleCause,
    Objective, SolveMethod, centroidal, joint_effort_limits, leg_rnea, robot_com,
};
use hexapod_kin::{BodyPose, LegId, NUM_LEGS, Robot};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;

mod common;
use common::allocations;

// ---------------------------------------------------------------------------------------------
// Fixtures.

const TRIPOD_135: [bool; 6] = [true, false, true, false, true, false];
const TRIPOD_246: [bool; 6] = [false, true, false, true, false, true];
const ALL: [bool; 6] = [true; 6];

/// The five stances of a robot that walks on with one leg out (`FIVE[k]`: leg `k + 1` out):
/// every optimality test of six feet runs on these too.
const FIVE: [[bool; 6]; 6] = {
    let mut five = [[true; 6]; 6];
    let mut k = 0;
    while k < 6 {
        five[k][k] = false;
        k += 1;
    }
    five
};

/// The built-in robot standing (femur level, tibia vertical) with its body 0.15 m up, level.
fn standing() -> (Robot, BodyPose) {
    let robot = Robot::phantomx();
    let pose = BodyPose::from_rpy(Vector3::new(0.0, 0.0, 0.15), 0.0, 0.0, 0.0);
    (robot, pose)
}

fn standing_request(stance: [bool; 6], mu: f64) -> ForceRequest {
    let (robot, pose) = standing();
    ForceRequest::from_robot(&robot, &robot.standing_pose(), &pose, stance, mu)
}

fn distributor(settings: DistributorSettings) -> ForceDistributor {
    ForceDistributor::new(settings).expect("valid settings")
}

fn default_distributor() -> ForceDistributor {
    distributor(DistributorSettings::default())
}

fn conic_only(friction: FrictionModel) -> DistributorSettings {
    DistributorSettings {
        friction,
        fast_path: false,
        active_set: false,
        ..Default::default()
    }
}

fn weight(r: &ForceRequest) -> Vector3<f64> {
    r.mass * (r.com_acceleration + Vector3::new(0.0, 0.0, GRAVITY))
}

/// Residual of the wrench equalities: (force N, moment N.m).
fn wrench_residual(r: &ForceRequest, s: &ForceSolution) -> (f64, f64) {
    let mut force = -weight(r);
    let mut moment = -r.angular_momentum_rate;
    for i in 0..NUM_LEGS {
        force += s.forces[i];
        moment += (r.feet[i] - r.com).cross(&s.forces[i]);
    }
    (force.norm(), moment.norm())
}

/// Largest violation (N) of the friction cones (or pyramids), bounds and torque limits
/// (N.m) of a solution; and whether the swing feet carry exactly nothing.
fn worst_violation(r: &ForceRequest, s: &ForceSolution, model: FrictionModel) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..NUM_LEGS {
        let f = s.forces[i];
        if !r.stance[i] {
            assert_eq!(f, Vector3::zeros(), "swing foot {i} carries {f:?}");
            assert_eq!(s.torques[i], Vector3::zeros());
            continue;
        }
        match model {
            FrictionModel::Cone => worst = worst.max(f.x.hypot(f.y) - r.friction * f.z),
            FrictionModel::Pyramid => {
                let mu = r.friction / 2f64.sqrt();
                worst = worst.max(f.x.abs() - mu * f.z).max(f.y.abs() - mu * f.z);
            }
        }
        worst = worst.max(r.min_normal_force - f.z);
        if let Some(max) = r.max_normal_force {
            worst = worst.max(f.z - max);
        }
        if let Some(limits) = &r.torque_limits {
            for (tau, limit) in s.torques[i].iter().zip(limits[i].iter()) {
                worst = worst.max(tau.abs() - limit);
            }
        }
    }
    worst
}

/// Asserts that a solution is solved and meets the equalities to 1e-8 (N, N.m) and every cone,
/// bound and limit to 1e-8.
fn assert_valid(r: &ForceRequest, s: &ForceSolution, model: FrictionModel) {
    assert!(s.is_solved(), "not solved: {:?}", s.status);
    let (force, moment) = wrench_residual(r, s);
    assert!(
        force <= 1e-8 && moment <= 1e-8,
        "wrench residual {force:e} N, {moment:e} N.m"
    );
    let violation = worst_violation(r, s, model);
    assert!(violation <= 1e-8, "constraint violated by {violation:e}");
    for i in 0..NUM_LEGS {
        let tau = -r.jacobians[i].transpose() * s.forces[i];
        assert!((tau - s.torques[i]).norm() <= 1e-12 * (1.0 + tau.norm()));
    }
}

/// Objective value of forces, computed here: sum w |f|^2 or sum |J^T f|^2 + eps |f|^2.
fn objective(r: &ForceRequest, forces: &[Vector3<f64>; 6]) -> f64 {
    (0..NUM_LEGS)
        .filter(|&i| r.stance[i])
        .map(|i| match r.objective {
            Objective::ForceNorm { weights } => weights[i] * forces[i].norm_squared(),
            Objective::JointTorque { regularization } => {
                (r.jacobians[i].transpose() * forces[i]).norm_squared()
                    + regularization * forces[i].norm_squared()
            }
        })
        .sum()
}

/// The equality matrix `G` (6 x 3n) over the stance feet, with their indices.
fn equality_matrix(r: &ForceRequest) -> (DMatrix<f64>, Vec<usize>) {
    let legs: Vec<usize> = (0..NUM_LEGS).filter(|&i| r.stance[i]).collect();
    let mut g = DMatrix::zeros(6, 3 * legs.len());
    for (c, &i) in legs.iter().enumerate() {
        g.view_mut((0, 3 * c), (3, 3))
            .copy_from(&Matrix3::identity());
        g.view_mut((3, 3 * c), (3, 3))
            .copy_from(&(r.feet[i] - r.com).cross_matrix());
    }
    (g, legs)
}

/// An objective's 3x3 block for leg i (f^T Q f).
fn block(r: &ForceRequest, i: usize) -> Matrix3<f64> {
    match r.objective {
        Objective::ForceNorm { weights } => Matrix3::identity() * weights[i],
        Objective::JointTorque { regularization } => {
            r.jacobians[i] * r.jacobians[i].transpose() + Matrix3::identity() * regularization
        }
    }
}

/// The minimum-norm solution of the equalities, computed independently of the crate: the
/// least-norm solution of `G L^-T y = h`, `f = L^-T y`, with `Q = L L^T`, by a dense SVD.
fn independent_min_norm(r: &ForceRequest) -> [Vector3<f64>; 6] {
    let (g, legs) = equality_matrix(r);
    let n = 3 * legs.len();
    let mut l_inv_t = DMatrix::zeros(n, n);
    for (c, &i) in legs.iter().enumerate() {
        let l = block(r, i).cholesky().unwrap().l();
        let inv_t = l.try_inverse().unwrap().transpose();
        l_inv_t.view_mut((3 * c, 3 * c), (3, 3)).copy_from(&inv_t);
    }
    let mut h = DVector::zeros(6);
    h.rows_mut(0, 3).copy_from(&weight(r));
    h.rows_mut(3, 3).copy_from(&r.angular_momentum_rate);
    let gm = &g * &l_inv_t;
    let y = gm.svd(true, true).solve(&h, 1e-12).unwrap();
    let x = &l_inv_t * y;
    let mut forces = [Vector3::zeros(); 6];
    for (c, &i) in legs.iter().enumerate() {
        forces[i] = Vector3::new(x[3 * c], x[3 * c + 1], x[3 * c + 2]);
    }
    forces
}

/// The model's centre of mass at the standing pose, from the dynamics (an independent path to
/// `robot_com`).
fn dynamics_com(robot: &Robot, pose: &BodyPose) -> Vector3<f64> {
    let model = DynModel::new(robot);
    let mut data = DynData::new(&model);
    let q = DynModel::configuration(&pose.position, &pose.rotation, &robot.standing_pose());
    let zero = hexapod_dyn::Tangent::zeros();
    centroidal(&model, &mut data, &q, &zero, &zero).unwrap().com
}

// ---------------------------------------------------------------------------------------------
// Statics.

#[test]
fn robot_com_matches_the_dynamics() {
    let (robot, pose) = standing();
    let com = robot_com(&robot, &robot.standing_pose(), &pose);
    let reference = dynamics_com(&robot, &pose);
    assert!((com - reference).norm() < 1e-12, "{com:?} vs {reference:?}");
}

#[test]
fn paper_tripod_middle_leg_carries_the_statics_share() {
    let mut d = default_distributor();
    for (stance, middle, corners) in [
        (
            TRIPOD_246,
            LegId::LeftMiddle,
            [LegId::RightRear, LegId::RightFront],
        ),
        (
            TRIPOD_135,
            LegId::RightMiddle,
            [LegId::LeftFront, LegId::LeftRear],
        ),
    ] {
        let r = standing_request(stance, 0.5);
        let s = d.solve(&r).unwrap();
        assert_valid(&r, &s, FrictionModel::Cone);
        assert_eq!(s.status, DistributionStatus::Solved);
        assert_eq!(s.method, SolveMethod::ClosedForm);
        let w = weight(&r).z;
        // Lateral distances from the centre of mass (ERRATA: the middle foot carries
        // W d_c / (d_m + d_c), each corner half the rest).
        let d_m = (r.feet[middle.index()].y - r.com.y).abs();
        let d_c = (r.feet[corners[0].index()].y - r.com.y).abs();
        let share = w * d_c / (d_m + d_c);
        let f_m = s.forces[middle.index()];
        // The model's centre of mass sits off the body centre by the links' small
        // centre-of-gravity offsets (under a micrometre), which is all that separates the
        // two corner feet here.
        assert!(
            (f_m.z - share).abs() < 1e-4,
            "middle {} N, statics {share} N",
            f_m.z
        );
        for c in corners {
            let f_c = s.forces[c.index()];
            assert!(f_m.z > f_c.z);
            assert!((f_c.z - (w - share) / 2.0).abs() < 1e-4);
        }
        // The errata's numbers for the built-in robot: 10.35 N and 7.82 N.
        assert!(
            (f_m.z - 10.35).abs() < 5e-3 && (s.forces[corners[0].index()].z - 7.82).abs() < 5e-3
        );
        // No tangential force: the feet stand on one plane.
        for f in &s.forces {
            assert!(f.xy().norm() < 1e-12);
        }
    }
}

/// Vertical forces of three feet on one plane holding weight `w` still over the centre of mass
/// `c`: the 3x3 statics (force, and moments about the x and y axes through `c`).
fn three_feet_statics(feet: [Vector3<f64>; 3], c: &Vector3<f64>, w: f64) -> Vector3<f64> {
    #[rustfmt::skip]
    let statics = Matrix3::new(
        1.0,                1.0,                1.0,
        feet[0].x - c.x,    feet[1].x - c.x,    feet[2].x - c.x,
        feet[0].y - c.y,    feet[1].y - c.y,    feet[2].y - c.y,
    );
    statics.lu().solve(&Vector3::new(w, 0.0, 0.0)).unwrap()
}

#[test]
fn tripod_is_statically_determinate_exactly() {
    let mut d = default_distributor();
    let r = standing_request(TRIPOD_246, 0.5);
    let s = d.solve(&r).unwrap();
    let legs = [1, 3, 5];
    let expected = three_feet_statics(legs.map(|i| r.feet[i]), &r.com, weight(&r).z);
    for (k, &i) in legs.iter().enumerate() {
        assert!((s.forces[i].z - expected[k]).abs() < 1e-12 * weight(&r).z);
    }
    // The same through Clarabel: the statics do not depend on the objective or the solver.
    let mut conic = distributor(conic_only(FrictionModel::Cone));
    let c = conic.solve(&r).unwrap();
    assert_eq!(c.method, SolveMethod::Conic);
    assert_valid(&r, &c, FrictionModel::Cone);
    for (k, &i) in legs.iter().enumerate() {
        assert!(
            (c.forces[i].z - expected[k]).abs() < 1e-6,
            "{} vs {}",
            c.forces[i].z,
            expected[k]
        );
    }
    let mut torque = r.clone();
    torque.objective = Objective::joint_torque();
    let t = d.solve(&torque).unwrap();
    for (k, &i) in legs.iter().enumerate() {
        assert!((t.forces[i].z - expected[k]).abs() < 1e-9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Any three feet on flat ground (not collinear) holding the robot still over a point of
    /// their triangle: the vertical forces are the statics' unique ones, the tangential zero.
    #[test]
    fn any_three_feet_are_statically_determinate(
        legs in proptest::sample::subsequence((0..6).collect::<Vec<_>>(), 3),
        offsets in proptest::array::uniform3((-0.03..0.03f64, -0.03..0.03f64)),
        weights in proptest::array::uniform3(0.05..0.95f64),
        torque_objective in any::<bool>(),
    ) {
        let mut stance = [false; 6];
        for &i in &legs {
            stance[i] = true;
        }
        let mut r = standing_request(stance, 0.5);
        for (k, &i) in legs.iter().enumerate() {
            r.feet[i].x += offsets[k].0;
            r.feet[i].y += offsets[k].1;
        }
        let feet = [r.feet[legs[0]], r.feet[legs[1]], r.feet[legs[2]]];
        let area = (feet[1] - feet[0]).xy().perp(&(feet[2] - feet[0]).xy()).abs() / 2.0;
        prop_assume!(area > 1e-3);
        // The centre of mass above a point inside the triangle (weights normalized).
        let total: f64 = weights.iter().sum();
        let inside = (feet[0] * weights[0] + feet[1] * weights[1] + feet[2] * weights[2]) / total;
        r.com.x = inside.x;
        r.com.y = inside.y;
        if torque_objective {
            r.objective = Objective::joint_torque();
        }
        let s = default_distributor().solve(&r).unwrap();
        // The torque objective may lean on friction up to the cone; the vertical forces stay
        // the statics' whatever the tangential ones are.
        if !torque_objective {
            prop_assert_eq!(s.method, SolveMethod::ClosedForm);
        }
        assert_valid(&r, &s, FrictionModel::Cone);
        let expected = three_feet_statics(feet, &r.com, weight(&r).z);
        for (k, &i) in legs.iter().enumerate() {
            prop_assert!((s.forces[i].z - expected[k]).abs() < 1e-9 * weight(&r).z);
            if !torque_objective {
                prop_assert!(s.forces[i].xy().norm() < 1e-9);
            }
        }
    }
}

#[test]
fn six_feet_standing_share_the_weight() {
    let mut d = default_distributor();
    let r = standing_request(ALL, 0.5);
    let s = d.solve(&r).unwrap();
    assert_valid(&r, &s, FrictionModel::Cone);
    assert_eq!(s.method, SolveMethod::ClosedForm);
    let w = weight(&r).z;
    let total: f64 = s.forces.iter().map(|f| f.z).sum();
    assert!((total - w).abs() < 1e-12 * w);
    let reference = independent_min_norm(&r);
    for (f, reference) in s.forces.iter().zip(&reference) {
        assert!((f - reference).norm() < 1e-10);
    }
}

// ---------------------------------------------------------------------------------------------
// Torques.

#[test]
fn torques_are_the_contact_term_of_leg_rnea() {
    let (robot, _) = standing();
    let model = DynModel::new(&robot);
    let mut d = default_distributor();
    let r = standing_request(TRIPOD_246, 0.5);
    let s = d.solve(&r).unwrap();
    let q = robot.standing_pose();
    for leg in LegId::ALL {
        let i = leg.index();
        let leg_q = q.fixed_rows::<3>(3 * i).into_owned();
        let zero = Vector3::zeros();
        // The body is level, so the hip frame is the world turned by the mounting yaw.
        let yaw = robot.leg(leg).hip_yaw;
        let to_hip = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -yaw);
        let f_hip = to_hip * s.forces[i];
        let with = leg_rnea(&model, leg, &leg_q, &zero, &zero, Some(&f_hip)).unwrap();
        let without = leg_rnea(&model, leg, &leg_q, &zero, &zero, None).unwrap();
        assert!(
            ((with - without) - s.torques[i]).norm() < 1e-12,
            "{leg}: {:?} vs {:?}",
            with - without,
            s.torques[i]
        );
    }
    // The errata's middle femur: 0.756 N.m with the leg's own gravity.
    let middle = LegId::LeftMiddle;
    let leg_q = q.fixed_rows::<3>(3).into_owned();
    let zero = Vector3::zeros();
    let own = leg_rnea(&model, middle, &leg_q, &zero, &zero, None).unwrap();
    assert!(((own + s.torques[1])[1] + 0.756).abs() < 1e-3);
}

#[test]
fn torque_objective_lowers_torques_and_force_objective_lowers_forces() {
    let mut d = default_distributor();
    for stance in [ALL, [true, true, false, true, true, false], TRIPOD_246] {
        let by_force = standing_request(stance, 0.8);
        let mut by_torque = by_force.clone();
        by_torque.objective = Objective::joint_torque();
        let f = d.solve(&by_force).unwrap();
        let t = d.solve(&by_torque).unwrap();
        assert_valid(&by_force, &f, FrictionModel::Cone);
        assert_valid(&by_torque, &t, FrictionModel::Cone);
        let torque_sq = |s: &ForceSolution| s.torques.iter().map(|t| t.norm_squared()).sum::<f64>();
        let force_sq = |s: &ForceSolution| s.forces.iter().map(|f| f.norm_squared()).sum::<f64>();
        assert!(torque_sq(&t) <= torque_sq(&f) + 1e-9);
        assert!(force_sq(&f) <= force_sq(&t) + 1e-9);
        assert!((objective(&by_torque, &t.forces) - t.objective).abs() < 1e-9);
        eprintln!(
            "stance {stance:?}: force objective: sum|f|^2 {:.3} N^2, sum|tau|^2 {:.4} N^2m^2, \
             max|tau| {:.3} N.m; torque objective: sum|f|^2 {:.3}, sum|tau|^2 {:.4}, max|tau| {:.3} ({:?})",
            force_sq(&f),
            torque_sq(&f),
            f.torques.iter().map(|t| t.amax()).fold(0.0, f64::max),
            force_sq(&t),
            torque_sq(&t),
            t.torques.iter().map(|t| t.amax()).fold(0.0, f64::max),
            t.method,
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Optimality when cones are active.

/// Six feet standing, accelerating forward and left: the minimum-norm forces leave the front
/// feet's cones, so Clarabel is needed.
fn accelerating(stance: [bool; 6], mu: f64) -> ForceRequest {
    let mut r = standing_request(stance, mu);
    r.com_acceleration = Vector3::new(4.0, 1.0, 0.0);
    r
}

/// A KKT certificate built here, independent of the solver's multipliers: with `G` the
/// equality matrix, the forces are optimal for `min f^T Q f` over the cones iff there are
/// `lambda` (6) and `nu_i >= 0` with `2 Q_i f_i = G_i^T lambda - nu_i grad g_i(f_i)` for every
/// stance foot, `g_i = |f_t| - mu f_z`, and `nu_i = 0` where the cone is not active. Solves
/// for (lambda, nu) by least squares and returns (relative stationarity residual, smallest nu,
/// number of active cones).
fn cone_kkt_certificate(r: &ForceRequest, s: &ForceSolution) -> (f64, f64, usize) {
    let (g, legs) = equality_matrix(r);
    let active: Vec<usize> = legs
        .iter()
        .copied()
        .filter(|&i| {
            let f = s.forces[i];
            f.xy().norm() > r.friction * f.z - 1e-6 * (1.0 + f.norm())
        })
        .collect();
    let n = 3 * legs.len();
    let mut m = DMatrix::zeros(n, 6 + active.len());
    m.view_mut((0, 0), (n, 6)).copy_from(&g.transpose());
    let mut rhs = DVector::zeros(n);
    for (c, &i) in legs.iter().enumerate() {
        let f = s.forces[i];
        rhs.rows_mut(3 * c, 3).copy_from(&(2.0 * block(r, i) * f));
        if let Some(a) = active.iter().position(|&k| k == i) {
            let t = f.xy() / f.xy().norm();
            let grad = Vector3::new(t.x, t.y, -r.friction);
            // 2 Q f - G^T lambda + nu grad = 0  ->  G^T lambda - nu grad = 2 Q f.
            m.view_mut((3 * c, 6 + a), (3, 1)).copy_from(&(-grad));
        }
    }
    let sol = m.clone().svd(true, true).solve(&rhs, 1e-12).unwrap();
    let residual = (&m * &sol - &rhs).norm() / rhs.norm();
    let smallest_nu = (0..active.len())
        .map(|a| sol[6 + a])
        .fold(f64::INFINITY, f64::min);
    (residual, smallest_nu, active.len())
}

/// [`accelerating`] on `stance` with the largest friction coefficient (0.5 down to 0.41,
/// what the acceleration needs) at which the minimum-norm forces leave a cone.
fn cone_active_on(stance: [bool; 6]) -> ForceRequest {
    (0..10)
        .map(|k| accelerating(stance, 0.5 - 0.01 * k as f64))
        .find(|r| {
            let f = independent_min_norm(r);
            (0..NUM_LEGS).any(|i| r.stance[i] && f[i].xy().norm() > r.friction * f[i].z)
        })
        .expect("a friction coefficient that makes a cone active")
}

/// The cone-active cases of the optimality tests.
fn cone_active_cases() -> Vec<ForceRequest> {
    let mut tripod = standing_request(TRIPOD_246, 0.35);
    tripod.com_acceleration = Vector3::new(3.0, 0.0, 0.0);
    tripod.angular_momentum_rate = Vector3::new(0.0, 0.0, 0.1);
    let mut cases = vec![
        accelerating(ALL, 0.5),
        accelerating([true, true, false, true, true, false], 0.5),
        tripod,
    ];
    cases.extend(FIVE.map(cone_active_on));
    cases
}

#[test]
fn cone_active_solution_is_optimal_by_kkt_certificate() {
    // The active-set method's answer meets the KKT conditions to rounding. Clarabel's approaches
    // an active second-order cone as the square root of its duality gap, so its certificate
    // uses a tight tolerance; its default tolerance's answer is then compared with the others.
    let mut d = default_distributor();
    let mut tight = distributor(DistributorSettings {
        tolerance: 1e-11,
        max_iterations: 100,
        ..conic_only(FrictionModel::Cone)
    });
    let mut conic = distributor(conic_only(FrictionModel::Cone));
    for r in cone_active_cases() {
        let a = d.solve(&r).unwrap();
        let t = tight.solve(&r).unwrap();
        let c = conic.solve(&r).unwrap();
        // The six-leg cases settle in the active set; with a leg out it may hand over to
        // Clarabel (at its default tolerance: held to Clarabel's figures below).
        let five = r.stance.iter().filter(|s| **s).count() == 5;
        assert!(
            a.method == SolveMethod::ActiveSet || (five && a.method == SolveMethod::Conic),
            "{:?}: {:?}",
            r.stance,
            a.method
        );
        assert_eq!(t.method, SolveMethod::Conic);
        let a_tolerance = if a.method == SolveMethod::ActiveSet {
            1e-9
        } else {
            1e-3
        };
        for (s, tolerance) in [(&a, a_tolerance), (&t, 1e-6)] {
            assert_valid(&r, s, FrictionModel::Cone);
            let (residual, nu, active) = cone_kkt_certificate(&r, s);
            assert!(active > 0, "no cone active for {:?}", r.stance);
            assert!(
                residual < tolerance,
                "stationarity residual {residual:e} for {:?} ({:?})",
                r.stance,
                s.method
            );
            assert!(nu > 0.0, "negative cone multiplier {nu} for {:?}", r.stance);
        }
        // The minimum-norm forces violate a cone, and the optimum costs more than they do.
        let min_norm = independent_min_norm(&r);
        assert!(objective(&r, &min_norm) <= a.objective + 1e-9);
        // One optimum: the active set's cost no higher than tight Clarabel's, which comes
        // within 2e-9 of it (with three cones active Clarabel stops 1.2e-9 above), the
        // default tolerance's within 1e-8; forces to 1e-5 N (1e-3 N).
        assert_valid(&r, &c, FrictionModel::Cone);
        let gap = if a.method == SolveMethod::ActiveSet {
            assert!(a.objective <= t.objective * (1.0 + 1e-12));
            2e-9
        } else {
            1e-8
        };
        assert!(
            (a.objective - t.objective).abs() <= gap * t.objective,
            "{:?}: {} against {} ({} active cones)",
            r.stance,
            a.objective,
            t.objective,
            cone_kkt_certificate(&r, &a).2
        );
        assert!((c.objective - a.objective).abs() <= 1e-8 * a.objective);
        let force_gap = if a.method == SolveMethod::ActiveSet {
            1e-5
        } else {
            1e-3
        };
        for i in 0..6 {
            assert!((a.forces[i] - t.forces[i]).norm() < force_gap);
            assert!((c.forces[i] - a.forces[i]).norm() < 1e-3);
        }
    }
}

#[test]
fn cone_active_solution_beats_feasible_perturbations() {
    for (settings, method) in [
        (DistributorSettings::default(), SolveMethod::ActiveSet),
        (conic_only(FrictionModel::Cone), SolveMethod::Conic),
    ] {
        let mut d = distributor(settings);
        for stance in std::iter::once(ALL).chain(FIVE) {
            let r = cone_active_on(stance);
            let s = d.solve(&r).unwrap();
            // Where the active set does not settle, the default hands over to Clarabel.
            assert!(
                s.method == method || (stance != ALL && s.method == SolveMethod::Conic),
                "{stance:?}: {:?}",
                s.method
            );
            let (g, legs) = equality_matrix(&r);
            // Directions that keep the equalities: random vectors projected on the null space of
            // G, by I - G^T (G G^T)^-1 G.
            let n = g.ncols();
            let gg_inv = (&g * g.transpose()).try_inverse().unwrap();
            let projector = DMatrix::identity(n, n) - g.transpose() * gg_inv * &g;
            let mut rng = proptest::test_runner::TestRng::deterministic_rng(
                proptest::test_runner::RngAlgorithm::ChaCha,
            );
            let base = objective(&r, &s.forces);
            let mut tried = 0;
            for _ in 0..4000 {
                let random = DVector::from_fn(n, |_, _| rng.random::<f64>() - 0.5);
                let dir = &projector * random;
                assert!((&g * &dir).norm() < 1e-12);
                for step in [1e-2, 1e-3] {
                    let mut f = s.forces;
                    for (c, &i) in legs.iter().enumerate() {
                        f[i] += Vector3::new(dir[3 * c], dir[3 * c + 1], dir[3 * c + 2]) * step;
                    }
                    let feasible = legs
                        .iter()
                        .all(|&i| f[i].xy().norm() <= r.friction * f[i].z);
                    if feasible {
                        tried += 1;
                        assert!(
                            objective(&r, &f) >= base - 1e-7 * base,
                            "a feasible move lowers the cost ({method:?})"
                        );
                    }
                }
            }
            assert!(tried > 100, "only {tried} feasible perturbations");
        }
    }
}

#[test]
fn feet_the_optimum_unloads_carry_exactly_nothing() {
    // The centre of mass 16 cm forward of the six feet's centre: the minimum-norm answer
    // pulls on the rear feet, the optimum leaves them at the cone's apex (zero force).
    let mut tight = distributor(DistributorSettings {
        tolerance: 1e-11,
        max_iterations: 100,
        ..conic_only(FrictionModel::Cone)
    });
    for friction in [FrictionModel::Cone, FrictionModel::Pyramid] {
        let mut d = distributor(DistributorSettings {
            friction,
            ..Default::default()
        });
        let mut r = standing_request(ALL, 0.6);
        r.com.x += 0.16;
        assert!(independent_min_norm(&r)[2].z < 0.0);
        let s = d.solve(&r).unwrap();
        assert_eq!(s.method, SolveMethod::ActiveSet);
        assert_valid(&r, &s, friction);
        for rear in [LegId::LeftRear, LegId::RightRear] {
            assert_eq!(s.forces[rear.index()], Vector3::zeros());
        }
        if friction == FrictionModel::Cone {
            let t = tight.solve(&r).unwrap();
            assert!((t.objective - s.objective).abs() < 1e-9 * s.objective);
            for i in 0..6 {
                assert!((t.forces[i] - s.forces[i]).norm() < 1e-5);
            }
        }
    }
}

#[test]
fn pyramid_costs_at_least_the_cone_and_stays_inside_it() {
    let mut cone = default_distributor();
    let mut pyramid = distributor(DistributorSettings {
        friction: FrictionModel::Pyramid,
        ..Default::default()
    });
    let r = accelerating(ALL, 0.8);
    let c = cone.solve(&r).unwrap();
    let p = pyramid.solve(&r).unwrap();
    assert_valid(&r, &c, FrictionModel::Cone);
    assert_valid(&r, &p, FrictionModel::Pyramid);
    // The inscribed pyramid is inside the cone: its solutions are in the cone, and cost more.
    assert!(worst_violation(&r, &p, FrictionModel::Cone) <= 1e-8);
    assert!(p.objective >= c.objective - 1e-6);
}

#[test]
fn closed_form_is_what_clarabel_finds_when_no_cone_is_active() {
    let mut fast = default_distributor();
    for friction in [FrictionModel::Cone, FrictionModel::Pyramid] {
        let mut slow = distributor(conic_only(friction));
        for stance in [ALL, TRIPOD_135].into_iter().chain(FIVE) {
            let mut r = standing_request(stance, 0.9);
            r.com_acceleration = Vector3::new(0.3, -0.2, 0.1);
            r.angular_momentum_rate = Vector3::new(0.01, 0.02, 0.05);
            let a = fast.solve(&r).unwrap();
            let b = slow.solve(&r).unwrap();
            assert_eq!(a.method, SolveMethod::ClosedForm);
            assert_eq!(b.method, SolveMethod::Conic);
            assert_valid(&r, &b, friction);
            let reference = independent_min_norm(&r);
            for (i, reference) in reference.iter().enumerate() {
                assert!((a.forces[i] - reference).norm() < 1e-10);
                assert!(
                    (b.forces[i] - reference).norm() < 1e-5,
                    "{friction:?} {stance:?} leg {i}: {:?} vs {reference:?}",
                    b.forces[i],
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bounds and torque limits.

/// The two ways to an answer when a constraint is active: the active-set method (the default)
/// and Clarabel alone, with how close each meets an active constraint.
fn both_methods(settings: DistributorSettings) -> [(DistributorSettings, SolveMethod, f64); 2] {
    [
        (settings.clone(), SolveMethod::ActiveSet, 1e-9),
        (
            DistributorSettings {
                fast_path: false,
                active_set: false,
                ..settings
            },
            SolveMethod::Conic,
            1e-4,
        ),
    ]
}

#[test]
fn normal_force_bounds_hold_when_active() {
    let settings = DistributorSettings {
        max_normal_force_rows: true,
        ..Default::default()
    };
    for (settings, method, tolerance) in both_methods(settings) {
        let mut d = distributor(settings);
        let mut r = standing_request(ALL, 0.8);
        // Shift the centre of mass forward: the minimum-norm answer unloads the rear feet and
        // loads the front ones. Raise f_min above the rear feet's load, or lower f_max below
        // the front feet's: the others take the difference.
        r.com.x += 0.08;
        let free = d.solve(&r).unwrap();
        let z = free.forces.map(|f| f.z);
        let (lo, hi) = z.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &f| {
            (lo.min(f), hi.max(f))
        });
        for (min, max) in [(lo + 0.5, None), (0.0, Some(hi - 0.5))] {
            r.min_normal_force = min;
            r.max_normal_force = max;
            let s = d.solve(&r).unwrap();
            assert_eq!(s.method, method);
            assert_valid(&r, &s, FrictionModel::Cone);
            let z = s.forces.map(|f| f.z);
            let (lo2, hi2) = z.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &f| {
                (lo.min(f), hi.max(f))
            });
            match max {
                None => assert!((lo2 - min).abs() < tolerance, "{lo2} vs {min}"),
                Some(max) => assert!((hi2 - max).abs() < tolerance, "{hi2} vs {max}"),
            }
        }
        // Both at once cannot be met: the front feet must out-carry the rear ones by a fixed
        // sum.
        r.min_normal_force = lo + 0.5;
        r.max_normal_force = Some(hi - 0.5);
        assert_eq!(
            d.solve(&r).unwrap().status,
            DistributionStatus::Infeasible {
                cause: InfeasibleCause::NormalForceBounds
            }
        );
    }
}

#[test]
fn torque_limits_hold_when_active() {
    let (robot, _) = standing();
    let settings = DistributorSettings {
        torque_limit_rows: true,
        ..Default::default()
    };
    for (settings, method, tolerance) in both_methods(settings) {
        let mut d = distributor(settings);
        for stance in std::iter::once(TRIPOD_246).chain(FIVE) {
            let mut r = standing_request(stance, 0.8);
            let free = d.solve(&r).unwrap();
            let worst = free.torques.iter().map(|t| t.amax()).fold(0.0, f64::max);
            // Limit every joint to 70 % of the largest contact torque: friction then pushes the
            // feet inward to relieve the femurs.
            let limit = 0.7 * worst;
            r.torque_limits = Some([Vector3::repeat(limit); 6]);
            let s = d.solve(&r).unwrap();
            assert_eq!(s.method, method);
            assert_valid(&r, &s, FrictionModel::Cone);
            let worst_now = s.torques.iter().map(|t| t.amax()).fold(0.0, f64::max);
            assert!(worst_now <= limit + 1e-8 && worst_now > limit - tolerance);
            // With the AX-12's own limits the standing tripod is far inside them.
            r.torque_limits = Some(joint_effort_limits(&robot));
            let s = d.solve(&r).unwrap();
            assert!(s.method == SolveMethod::ClosedForm || method == SolveMethod::Conic);
            assert_valid(&r, &s, FrictionModel::Cone);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Symmetry.

/// The mirror image of a leg about the body's sagittal (x z) plane: 1 LF <-> 6 RF, 2 LM <-> 5
/// RM, 3 LR <-> 4 RR.
fn mirror_leg(i: usize) -> usize {
    5 - i
}

fn mirror_vector(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, v.z)
}

/// The request mirrored about the world x z plane: positions, forces and accelerations flip
/// y; the angular momentum rate, a pseudovector, flips x and z.
fn mirrored(r: &ForceRequest) -> ForceRequest {
    let mut m = r.clone();
    let flip = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    for i in 0..6 {
        let j = mirror_leg(i);
        m.stance[j] = r.stance[i];
        m.feet[j] = mirror_vector(&r.feet[i]);
        // Joint axes of the mirrored leg turn the other way for the coxa only; the torque
        // objective and limits use |J^T f|, which mirroring the rows preserves.
        m.jacobians[j] = flip * r.jacobians[i];
    }
    m.com = mirror_vector(&r.com);
    m.com_acceleration = mirror_vector(&r.com_acceleration);
    let l = r.angular_momentum_rate;
    m.angular_momentum_rate = Vector3::new(-l.x, l.y, -l.z);
    m
}

#[test]
fn mirrored_requests_give_mirrored_forces() {
    let mut d = default_distributor();
    let mut cases = cone_active_cases();
    // Legs 1, 2, 5, 6 stand in front of the centre of mass: decelerate, so that the
    // zero-moment point moves forward into their polygon.
    let mut r = standing_request([true, true, false, false, true, true], 0.6);
    r.com_acceleration = Vector3::new(-0.5, 0.8, 0.0);
    r.angular_momentum_rate = Vector3::new(0.05, -0.02, 0.04);
    cases.push(r.clone());
    r.objective = Objective::joint_torque();
    cases.push(r);
    for r in cases {
        let a = d.solve(&r).unwrap();
        let b = d.solve(&mirrored(&r)).unwrap();
        assert!(
            a.is_solved() && b.is_solved(),
            "{:?} {:?} for {:?}",
            a.status,
            b.status,
            r.stance
        );
        assert_eq!(a.method, b.method);
        let tol = if a.method == SolveMethod::ClosedForm {
            1e-10
        } else {
            1e-4
        };
        for i in 0..6 {
            let j = mirror_leg(i);
            assert!(
                (b.forces[j] - mirror_vector(&a.forces[i])).norm() < tol,
                "leg {i}: {:?} vs mirrored {:?}",
                a.forces[i],
                b.forces[j]
            );
        }
        assert!((a.objective - b.objective).abs() < 1e-8 * a.objective);
    }
    // The standing robot is its own mirror image: the tripods are mirrors of each other.
    let left = d.solve(&standing_request(TRIPOD_135, 0.5)).unwrap();
    let right = d.solve(&standing_request(TRIPOD_246, 0.5)).unwrap();
    for i in 0..6 {
        assert!((left.forces[i] - mirror_vector(&right.forces[mirror_leg(i)])).norm() < 1e-4);
    }
}

// ---------------------------------------------------------------------------------------------
// Random feasible requests.

/// A random request that is feasible by construction: random stance feet around the standing
/// footprint (uneven by up to 2 cm), random forces strictly inside their cones, and the
/// acceleration and momentum rate those forces produce. Returns it with the random forces.
fn feasible_request(
    stance: [bool; 6],
    offsets: [(f64, f64, f64); 6],
    loads: [(f64, f64, f64); 6],
    mu: f64,
    objective: Objective,
) -> (ForceRequest, [Vector3<f64>; 6]) {
    let mut r = standing_request(stance, mu);
    r.objective = objective;
    let mut forces = [Vector3::zeros(); 6];
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    for i in 0..6 {
        let (dx, dy, dz) = offsets[i];
        r.feet[i] += Vector3::new(dx, dy, dz);
        if stance[i] {
            let (fz, ratio, angle) = loads[i];
            let ft = ratio * mu * fz;
            forces[i] = Vector3::new(ft * angle.cos(), ft * angle.sin(), fz);
            force += forces[i];
            moment += (r.feet[i] - r.com).cross(&forces[i]);
        }
    }
    r.com_acceleration = force / r.mass - Vector3::new(0.0, 0.0, GRAVITY);
    r.angular_momentum_rate = moment;
    (r, forces)
}

fn stance_sets() -> impl Strategy<Value = [bool; 6]> {
    proptest::array::uniform6(any::<bool>()).prop_filter("three feet or more", |s| {
        s.iter().filter(|&&b| b).count() >= 3
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_feasible_requests_are_solved_within_their_constraints(
        stance in stance_sets(),
        offsets in proptest::array::uniform6((-0.02..0.02f64, -0.02..0.02f64, -0.02..0.02f64)),
        loads in proptest::array::uniform6((1.0..10.0f64, 0.0..0.95f64, -3.2..3.2f64)),
        mu in 0.2..1.2f64,
        pyramid in any::<bool>(),
        torque_objective in any::<bool>(),
    ) {
        let friction = if pyramid { FrictionModel::Pyramid } else { FrictionModel::Cone };
        // Random forces inside the pyramid are inside the cone too.
        let loads = if pyramid { loads.map(|(f, r, _)| (f, r, std::f64::consts::FRAC_PI_4)) } else { loads };
        let objective = if torque_objective { Objective::joint_torque() } else { Objective::default() };
        let (r, known) = feasible_request(stance, offsets, loads, mu, objective);
        let settings = DistributorSettings { friction, ..Default::default() };
        // One distributor per friction model serves every case of the run: its answers must
        // be those of a fresh one.
        let s = REUSED.with(|d| d.borrow_mut()[pyramid as usize].solve(&r).unwrap());
        prop_assert!(s.is_solved(), "{:?}", s.status);
        assert_valid(&r, &s, friction);
        // The optimum costs no more than the known feasible forces.
        prop_assert!(s.objective <= objective_value(&r, &known) * (1.0 + 1e-8) + 1e-12);
        let fresh = distributor(settings.clone()).solve(&r).unwrap();
        prop_assert_eq!(fresh.forces, s.forces);
        // Clarabel alone finds the same optimum.
        let conic = distributor(DistributorSettings { fast_path: false, active_set: false, ..settings }).solve(&r).unwrap();
        prop_assert!(conic.is_solved(), "{:?}", conic.status);
        assert_valid(&r, &conic, friction);
        // To Clarabel's duality-gap tolerances: 1e-8 relative and 1e-8 absolute (N^2), which
        // dominates for the smallest loads.
        prop_assert!((conic.objective - s.objective).abs() <= 1e-7 * s.objective + 1e-8, "{} vs {} ({:?})", conic.objective, s.objective, s.method);
    }
}

thread_local! {
    static REUSED: std::cell::RefCell<[ForceDistributor; 2]> = std::cell::RefCell::new([
        distributor(DistributorSettings::default()),
        distributor(DistributorSettings { friction: FrictionModel::Pyramid, ..Default::default() }),
    ]);
}

fn objective_value(r: &ForceRequest, forces: &[Vector3<f64>; 6]) -> f64 {
    objective(r, forces)
}

#[test]
fn an_updated_solver_answers_as_a_fresh_one() {
    // A sequence of different requests through one distributor: each answer is bit for bit
    // that of a distributor built for it alone (no state is carried from call to call), by
    // every path, and through Clarabel alone (whose data are then updated on every call,
    // swing feet and unused rows included).
    let mut requests = cone_active_cases();
    requests.push(standing_request(TRIPOD_135, 0.5));
    let mut limited = standing_request(TRIPOD_246, 0.8);
    limited.torque_limits = Some([Vector3::repeat(0.4); 6]);
    limited.min_normal_force = 1.0;
    requests.push(limited);
    let mut infeasible = standing_request(TRIPOD_246, 0.5);
    infeasible.com.x += 0.3;
    requests.push(infeasible);
    let mut yaw = standing_request(ALL, 0.3);
    yaw.angular_momentum_rate = Vector3::new(0.0, 0.0, 3.0);
    requests.push(yaw);
    requests.extend(cone_active_cases());
    requests.push(standing_request([true, true, true, true, false, true], 0.7));
    let settings = DistributorSettings {
        torque_limit_rows: true,
        max_normal_force_rows: true,
        ..Default::default()
    };
    for settings in [
        settings.clone(),
        DistributorSettings {
            fast_path: false,
            active_set: false,
            ..settings
        },
    ] {
        let mut reused = distributor(settings.clone());
        for r in &requests {
            let a = reused.solve(r).unwrap();
            let b = distributor(settings.clone()).solve(r).unwrap();
            assert_eq!(a.status, b.status);
            assert_eq!(a.method, b.method);
            assert_eq!(a.forces, b.forces);
            assert_eq!(a.iterations, b.iterations);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Infeasible requests.

fn cause(d: &mut ForceDistributor, r: &ForceRequest) -> InfeasibleCause {
    let s = d.solve(r).unwrap();
    assert_eq!(s.forces, [Vector3::zeros(); 6]);
    assert_eq!(s.torques, [Vector3::zeros(); 6]);
    assert_eq!(s.objective, 0.0);
    match s.status {
        DistributionStatus::Infeasible { cause } => cause,
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn com_outside_the_support_polygon_is_named() {
    let mut d = default_distributor();
    let mut r = standing_request(TRIPOD_246, 0.5);
    // The tripod {2, 4, 6}'s front edge runs from leg 2 (0, 0.234) to leg 6 (0.2148,
    // -0.1548) in the body; move the centre of mass 5 cm beyond it, normal to it.
    let (a, b) = (r.feet[1].xy(), r.feet[5].xy());
    let edge = (b - a).normalize();
    let outward = nalgebra::Vector2::new(-edge.y, edge.x);
    let foot_of = a + edge * (r.com.xy() - a).dot(&edge);
    let target = foot_of + outward * 0.05;
    r.com.x = target.x;
    r.com.y = target.y;
    match cause(&mut d, &r) {
        InfeasibleCause::ComOutsideSupportPolygon { distance } => {
            assert!((distance - 0.05).abs() < 1e-9, "{distance}")
        }
        other => panic!("{other:?}"),
    }
    // Through the solver alone (no analytic pre-check on uneven ground): lift one foot 1 cm.
    r.feet[3].z += 0.01;
    assert!(matches!(
        cause(&mut d, &r),
        InfeasibleCause::ComOutsideSupportPolygon { .. }
    ));
    // Accelerating forward moves the zero-moment point back (by h a_x / g): inside again.
    let mut inside = standing_request(TRIPOD_246, 0.8);
    inside.com.x += 0.15;
    assert!(matches!(
        cause(&mut d, &inside),
        InfeasibleCause::ComOutsideSupportPolygon { .. }
    ));
    inside.com_acceleration.x = 4.0;
    assert!(d.solve(&inside).unwrap().is_solved());
}

#[test]
fn too_few_stance_feet_are_named() {
    let mut d = default_distributor();
    for stance in [
        [false; 6],
        [true, false, false, false, false, false],
        [true, true, false, false, false, false],
        [true, false, false, false, false, true],
    ] {
        let r = standing_request(stance, 0.5);
        let count = stance.iter().filter(|&&b| b).count();
        assert_eq!(
            cause(&mut d, &r),
            InfeasibleCause::TooFewStanceFeet { count }
        );
    }
    // Two feet with the centre of mass exactly above the segment between them: balanced.
    let mut r = standing_request([false, true, false, false, true, false], 0.5);
    r.com.x = 0.0;
    r.com.y = 0.0;
    let s = d.solve(&r).unwrap();
    assert!(s.is_solved(), "{:?}", s.status);
    assert_valid(&r, &s, FrictionModel::Cone);
    // Free fall needs no foot at all.
    let mut fall = standing_request([false; 6], 0.5);
    fall.com_acceleration = Vector3::new(0.0, 0.0, -GRAVITY);
    let s = d.solve(&fall).unwrap();
    assert_eq!(s.status, DistributionStatus::Solved);
}

#[test]
fn friction_too_low_is_named() {
    let mut d = default_distributor();
    // A forward acceleration of 6 m/s^2 needs mu >= 6 / 9.81.
    let mut r = standing_request(ALL, 0.5);
    r.com_acceleration = Vector3::new(6.0, 0.0, 0.0);
    match cause(&mut d, &r) {
        InfeasibleCause::FrictionTooLow { min_required } => {
            assert!((min_required - 6.0 / GRAVITY).abs() < 1e-12)
        }
        other => panic!("{other:?}"),
    }
    // A yaw moment the feet cannot grip for: the total force needs no friction, so only the
    // solver (and the relaxation that follows) can tell.
    let mut r = standing_request(ALL, 0.3);
    r.angular_momentum_rate = Vector3::new(0.0, 0.0, 3.0);
    assert_eq!(
        cause(&mut d, &r),
        InfeasibleCause::FrictionTooLow { min_required: 0.3 }
    );
    r.friction = 1.0;
    assert!(d.solve(&r).unwrap().is_solved());
}

#[test]
fn pulling_bounds_and_torque_limits_are_named() {
    let mut d = distributor(DistributorSettings {
        torque_limit_rows: true,
        max_normal_force_rows: true,
        ..Default::default()
    });
    let mut r = standing_request(ALL, 0.5);
    r.com_acceleration = Vector3::new(0.0, 0.0, -12.0);
    assert!(
        matches!(cause(&mut d, &r), InfeasibleCause::GroundCannotPull { normal_force } if normal_force < 0.0)
    );
    let mut r = standing_request(ALL, 0.5);
    r.min_normal_force = 5.0; // 6 x 5 N > 26 N
    assert_eq!(cause(&mut d, &r), InfeasibleCause::NormalForceBounds);
    let mut r = standing_request(ALL, 0.5);
    r.max_normal_force = Some(4.0); // 6 x 4 N < 26 N
    assert_eq!(cause(&mut d, &r), InfeasibleCause::NormalForceBounds);
    // Bounds that the sums allow but the geometry does not: the centre of mass far forward
    // needs the rear feet below 4 N.
    let mut r = standing_request(ALL, 0.5);
    r.com.x += 0.12;
    r.min_normal_force = 4.0;
    assert_eq!(cause(&mut d, &r), InfeasibleCause::NormalForceBounds);
    let mut r = standing_request(TRIPOD_246, 0.5);
    r.torque_limits = Some([Vector3::repeat(0.02); 6]);
    assert_eq!(cause(&mut d, &r), InfeasibleCause::TorqueLimits);
}

// ---------------------------------------------------------------------------------------------
// Bad input.

#[test]
fn bad_input_is_a_typed_error() {
    let mut d = distributor(DistributorSettings {
        max_normal_force_rows: false,
        ..Default::default()
    });
    let base = standing_request(ALL, 0.5);
    let check = |d: &mut ForceDistributor,
                 change: &dyn Fn(&mut ForceRequest),
                 expected: &dyn Fn(&DistributionError) -> bool| {
        let mut r = base.clone();
        change(&mut r);
        let e = d.solve(&r).unwrap_err();
        assert!(expected(&e), "unexpected error {e:?}");
        assert!(!e.to_string().is_empty());
    };
    check(&mut d, &|r| r.feet[2].x = f64::NAN, &|e| {
        matches!(
            e,
            DistributionError::NonFinite {
                leg: Some(LegId::LeftRear),
                ..
            }
        )
    });
    check(&mut d, &|r| r.jacobians[0][(1, 1)] = f64::INFINITY, &|e| {
        matches!(
            e,
            DistributionError::NonFinite {
                leg: Some(LegId::LeftFront),
                ..
            }
        )
    });
    check(&mut d, &|r| r.com.z = f64::NAN, &|e| {
        matches!(e, DistributionError::NonFinite { leg: None, .. })
    });
    check(&mut d, &|r| r.com_acceleration.x = f64::NAN, &|e| {
        matches!(e, DistributionError::NonFinite { .. })
    });
    check(&mut d, &|r| r.mass = 0.0, &|e| {
        matches!(e, DistributionError::NonPositiveMass { .. })
    });
    check(&mut d, &|r| r.mass = f64::NAN, &|e| {
        matches!(e, DistributionError::NonFinite { .. })
    });
    check(&mut d, &|r| r.friction = -0.1, &|e| {
        matches!(e, DistributionError::BadFriction { .. })
    });
    check(&mut d, &|r| r.friction = 0.0, &|e| {
        matches!(e, DistributionError::BadFriction { .. })
    });
    check(&mut d, &|r| r.friction = f64::NAN, &|e| {
        matches!(e, DistributionError::BadFriction { .. })
    });
    check(&mut d, &|r| r.min_normal_force = -1.0, &|e| {
        matches!(e, DistributionError::NegativeMinNormalForce { .. })
    });
    check(
        &mut d,
        &|r| {
            r.min_normal_force = 2.0;
            r.max_normal_force = Some(1.0)
        },
        &|e| matches!(e, DistributionError::MaxBelowMin { .. }),
    );
    check(&mut d, &|r| r.max_normal_force = Some(10.0), &|e| {
        matches!(
            e,
            DistributionError::NotConfigured {
                setting: "max_normal_force_rows",
                ..
            }
        )
    });
    check(
        &mut d,
        &|r| r.torque_limits = Some([Vector3::repeat(1.5); 6]),
        &|e| {
            matches!(
                e,
                DistributionError::NotConfigured {
                    setting: "torque_limit_rows",
                    ..
                }
            )
        },
    );
    check(
        &mut d,
        &|r| r.torque_limits = Some([Vector3::new(1.5, -1.0, 1.5); 6]),
        &|e| {
            matches!(
                e,
                DistributionError::BadTorqueLimit {
                    leg: LegId::LeftFront,
                    joint: 1,
                    ..
                }
            )
        },
    );
    check(
        &mut d,
        &|r| {
            r.objective = Objective::ForceNorm {
                weights: [1.0, 1.0, 0.0, 1.0, 1.0, 1.0],
            }
        },
        &|e| {
            matches!(
                e,
                DistributionError::BadWeight {
                    leg: LegId::LeftRear,
                    ..
                }
            )
        },
    );
    check(
        &mut d,
        &|r| {
            r.objective = Objective::JointTorque {
                regularization: 0.0,
            }
        },
        &|e| matches!(e, DistributionError::BadRegularization { .. }),
    );
    let no_min = DistributorSettings {
        min_normal_force_rows: false,
        ..Default::default()
    };
    check(
        &mut distributor(no_min),
        &|r| r.min_normal_force = 1.0,
        &|e| {
            matches!(
                e,
                DistributionError::NotConfigured {
                    setting: "min_normal_force_rows",
                    ..
                }
            )
        },
    );
    // Swing legs' entries are ignored, NaN included.
    let mut r = standing_request(TRIPOD_246, 0.5);
    r.feet[0] = Vector3::repeat(f64::NAN);
    r.jacobians[2] = Matrix3::repeat(f64::NAN);
    let s = d.solve(&r).unwrap();
    assert!(s.is_solved());
    assert!(
        s.forces
            .iter()
            .chain(&s.torques)
            .all(|v| v.iter().all(|x| x.is_finite()))
    );
    // Settings.
    for bad in [
        DistributorSettings {
            tolerance: 0.0,
            ..Default::default()
        },
        DistributorSettings {
            tolerance: f64::NAN,
            ..Default::default()
        },
        DistributorSettings {
            max_iterations: 0,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            ForceDistributor::new(bad),
            Err(DistributionError::SolverSetup(_))
        ));
    }
}

#[test]
fn solver_failure_is_a_status_with_zero_forces() {
    let mut d = distributor(DistributorSettings {
        max_iterations: 2,
        ..conic_only(FrictionModel::Cone)
    });
    let r = accelerating(ALL, 0.5);
    let s = d.solve(&r).unwrap();
    assert_eq!(
        s.status,
        DistributionStatus::Failed {
            reason: hexapod_dyn::SolverFailure::MaxIterations
        }
    );
    assert_eq!(s.forces, [Vector3::zeros(); 6]);
    assert!(!s.is_solved());
}

// ---------------------------------------------------------------------------------------------
// Allocation.

#[test]
fn a_call_allocates_nothing_but_in_clarabel() {
    let mut d = default_distributor();
    let fast = standing_request(TRIPOD_246, 0.5);
    let active = accelerating(ALL, 0.5);
    let infeasible = {
        let mut r = standing_request(TRIPOD_246, 0.5);
        r.com.x += 0.3;
        r
    };
    let mut conic = distributor(conic_only(FrictionModel::Cone));
    for r in [&fast, &active, &infeasible] {
        d.solve(r).unwrap();
        conic.solve(r).unwrap();
    }
    assert_eq!(d.solve(&active).unwrap().method, SolveMethod::ActiveSet);
    let before = allocations();
    for _ in 0..10 {
        std::hint::black_box(d.solve(&fast).unwrap());
        std::hint::black_box(d.solve(&active).unwrap());
        std::hint::black_box(d.solve(&infeasible).unwrap());
    }
    assert_eq!(
        allocations() - before,
        0,
        "the closed form, the active-set method or the analytic checks allocate"
    );
    let before = allocations();
    for _ in 0..10 {
        std::hint::black_box(conic.solve(&active).unwrap());
    }
    let per_solve = (allocations() - before) as f64 / 10.0;
    // Clarabel's solve keeps timers in a map of maps, which it clears and refills: that is
    // the only allocation of a conic call.
    assert!(per_solve <= 2.0, "{per_solve} allocations per conic solve");
    eprintln!("allocations per Clarabel solve (its timers): {per_solve}");
}

// ---------------------------------------------------------------------------------------------
// Sloped ground.

/// On a slope the cones are about the ground's normal: the forces meet the wrench of the
/// weight (gravity still along world -z) and lie in the tilted cones, the least friction a
/// standing robot needs is the slope's `tan`, and with a cone active the answer meets the
/// KKT conditions of the problem turned onto the slope.
#[test]
fn on_a_slope_the_cones_are_about_the_ground_normal() {
    let angle: f64 = 0.3;
    let n = Vector3::new(-angle.sin(), 0.0, angle.cos());
    for friction in [FrictionModel::Cone, FrictionModel::Pyramid] {
        for (settings, _, _) in both_methods(DistributorSettings {
            friction,
            ..DistributorSettings::default()
        }) {
            let mut d = distributor(settings);
            let mut r = standing_request(ALL, 0.8);
            r.ground_normal = n;
            let s = d.solve(&r).unwrap();
            assert!(s.is_solved(), "{:?}", s.status);
            let (force, moment) = wrench_residual(&r, &s);
            assert!(force < 1e-8 && moment < 1e-8, "{force} {moment}");
            let slack = if friction == FrictionModel::Cone {
                1.0
            } else {
                std::f64::consts::FRAC_1_SQRT_2
            };
            // Just above the friction angle (tan 0.3 = 0.309) the tilted cones hold the
            // weight, each foot at their edge; below, nothing does, though level cones would.
            r.friction = 0.32 / slack;
            let s = d.solve(&r).unwrap();
            assert!(s.is_solved(), "{friction:?} {:?}", s.status);
            for i in 0..NUM_LEGS {
                let f = s.forces[i];
                let normal = n.dot(&f);
                let tangent = (f - n * normal).norm();
                assert!(normal > 0.0 && tangent <= r.friction * normal * (1.0 + 1e-6));
            }
            r.friction = 0.30 / slack;
            assert!(!d.solve(&r).unwrap().is_solved(), "{friction:?}");
            r.ground_normal = Vector3::z();
            assert!(d.solve(&r).unwrap().is_solved(), "{friction:?}");
        }
    }
    // A cone active on the slope: the active set's answer is optimal by the certificate of
    // the problem in the slope's frame (the forces turned with it).
    let mut d = default_distributor();
    let (r, s) = (0..60)
        .map(|k| {
            let mut r = standing_request(ALL, 0.6 - 0.005 * k as f64);
            r.com_acceleration = Vector3::new(0.0, 1.0, 0.0);
            r.angular_momentum_rate = Vector3::new(0.0, 0.0, 0.2);
            r.ground_normal = n;
            let s = d.solve(&r).unwrap();
            (r, s)
        })
        .find(|(_, s)| s.method == SolveMethod::ActiveSet)
        .expect("a friction coefficient where a tilted cone is active");
    let turn = nalgebra::UnitQuaternion::rotation_between(&n, &Vector3::z()).unwrap();
    let g = Vector3::new(0.0, 0.0, -GRAVITY);
    let mut level = r.clone();
    level.ground_normal = Vector3::z();
    level.feet = r.feet.map(|p| turn * p);
    level.com = turn * r.com;
    level.com_acceleration = turn * (r.com_acceleration - g) + g;
    let mut turned = s;
    turned.forces = s.forces.map(|f| turn * f);
    let (residual, nu, active) = cone_kkt_certificate(&level, &turned);
    assert!(
        active > 0 && residual < 1e-9 && nu > 0.0,
        "{residual} {nu} {active}"
    );
}

#[test]
fn a_ground_normal_that_is_not_unit_is_refused() {
    let mut r = standing_request(ALL, 0.8);
    r.ground_normal = Vector3::new(0.0, 0.0, 2.0);
    assert!(matches!(
        default_distributor().solve(&r),
        Err(DistributionError::BadGroundNormal { .. })
    ));
    r.ground_normal = Vector3::new(f64::NAN, 0.0, 1.0);
    assert!(matches!(
        default_distributor().solve(&r),
        Err(DistributionError::NonFinite { .. })
    ));
}
