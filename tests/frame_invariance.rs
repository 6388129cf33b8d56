//! Frame invariance of the URDF compiler: the PhantomX written another way (extra fixed links
//! between the body and the hips, massless frames hung on the links, joint frames turned about
//! their own axes, axes negated with their limits flipped, every link and joint renamed, the
//! elements shuffled) is the same robot: the same masses, feet, Jacobians, joint torques, mass
//! matrix and forward dynamics to 1e-12 (joint coordinates negated where the axis is), and the
//! same walk.

use std::ops::ControlFlow;

use hexapod_dyn::{Configuration, DynData, DynModel, Tangent, crba, forward_dynamics, rnea};
use hexapod_kin::{Frame, JointVector, LegId, NUM_JOINTS, Robot};
use hexapod_sim::engine::Engine;
use hexapod_sim::walk::{WalkConfig, rollout};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// How the PhantomX is rewritten: per leg a fixed mount (xyz, rpy) between the body and the
/// coxa; per joint a turn (rad) of its frame about its axis and whether its axis is negated;
/// the seed of the renaming and shuffling.
#[derive(Debug, Clone)]
struct Rewrite {
    mounts: Vec<([f64; 3], [f64; 3])>,
    turns: Vec<f64>,
    negated: Vec<bool>,
    seed: u64,
}

fn rewrites() -> impl Strategy<Value = Rewrite> {
    let mount = (
        prop::array::uniform3(-0.1..0.1f64),
        prop::array::uniform3(-3.0..3.0f64),
    );
    (
        prop::collection::vec(mount, 6),
        prop::collection::vec(-3.0..3.0f64, NUM_JOINTS),
        prop::collection::vec(any::<bool>(), NUM_JOINTS),
        any::<u64>(),
    )
        .prop_map(|(mounts, turns, negated, seed)| Rewrite {
            mounts,
            turns,
            negated,
            seed,
        })
}

fn iso(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, w] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, w),
    )
}

fn pose(iso: &Isometry3<f64>) -> urdf_rs::Pose {
    let (r, p, w) = iso.rotation.euler_angles();
    let t = iso.translation.vector;
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3([t.x, t.y, t.z]),
        rpy: urdf_rs::Vec3([r, p, w]),
    }
}

/// `pose` premultiplied by `by`.
fn moved(by: &Isometry3<f64>, p: &mut urdf_rs::Pose) {
    *p = pose(&(by * iso(p)));
}

/// A massless link named `name`.
fn frame_link(name: &str) -> urdf_rs::Link {
    urdf_rs::Link {
        name: name.to_owned(),
        inertial: urdf_rs::Inertial::default(),
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

fn fixed_joint(name: &str, parent: &str, child: &str, origin: &Isometry3<f64>) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name: name.to_owned(),
        joint_type: urdf_rs::JointType::Fixed,
        origin: pose(origin),
        parent: urdf_rs::LinkName {
            link: parent.to_owned(),
        },
        child: urdf_rs::LinkName {
            link: child.to_owned(),
        },
        axis: urdf_rs::Axis::default(),
        limit: urdf_rs::JointLimit::default(),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// The PhantomX's URDF rewritten by `w`.
fn rewritten(w: &Rewrite) -> String {
    let mut u = urdf_rs::read_from_string(Robot::phantomx().urdf()).unwrap();
    let mut extra_links = vec![frame_link("imu")];
    let mut extra_joints = vec![fixed_joint(
        "imu_joint",
        "base_link",
        "imu",
        &Isometry3::translation(0.01, 0.0, 0.02),
    )];
    for (n, (xyz, rpy)) in w.mounts.iter().enumerate() {
        let mount = Isometry3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        );
        let name = format!("mount{}", n + 1);
        let coxa = u
            .joints
            .iter_mut()
            .find(|j| j.name == format!("leg{}_coxa_joint", n + 1))
            .unwrap();
        coxa.parent.link = name.clone();
        coxa.origin = pose(&(mount.inverse() * iso(&coxa.origin)));
        extra_links.push(frame_link(&name));
        extra_joints.push(fixed_joint(
            &format!("{name}_joint"),
            "base_link",
            &name,
            &mount,
        ));
        let femur = format!("leg{}_femur", n + 1);
        extra_links.push(frame_link(&format!("{femur}_marker")));
        extra_joints.push(fixed_joint(
            &format!("{femur}_marker_joint"),
            &femur,
            &format!("{femur}_marker"),
            &Isometry3::translation(0.02, 0.01, 0.0),
        ));
    }
    // Each revolute joint's frame turned about its axis by `a`: the child link's contents
    // turned back, so the body is where it was.
    let revolute: Vec<String> = u
        .joints
        .iter()
        .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
        .map(|j| j.name.clone())
        .collect();
    for (k, name) in revolute.iter().enumerate() {
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), w.turns[k]);
        let back = Isometry3::from_parts(Translation3::identity(), turn.inverse());
        let joint = u.joints.iter_mut().find(|j| &j.name == name).unwrap();
        joint.origin = pose(&(iso(&joint.origin) * back.inverse()));
        if w.negated[k] {
            joint.axis.xyz = urdf_rs::Vec3([0.0, 0.0, -1.0]);
            (joint.limit.lower, joint.limit.upper) = (-joint.limit.upper, -joint.limit.lower);
        }
        let child = joint.child.link.clone();
        let link = u.links.iter_mut().find(|l| l.name == child).unwrap();
        moved(&back, &mut link.inertial.origin);
        for v in &mut link.visual {
            moved(&back, &mut v.origin);
        }
        for c in &mut link.collision {
            moved(&back, &mut c.origin);
        }
        for j in u.joints.iter_mut().filter(|j| j.parent.link == child) {
            moved(&back, &mut j.origin);
        }
        for j in extra_joints.iter_mut().filter(|j| j.parent.link == child) {
            moved(&back, &mut j.origin);
        }
    }
    u.links.extend(extra_links);
    u.joints.extend(extra_joints);
    // Renamed and shuffled.
    let mut state = w.seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let rename = |name: &str| {
        format!(
            "part_{:x}_{}",
            name.len() * 7919 % 97,
            name.replace('_', "x")
        )
    };
    for link in &mut u.links {
        link.name = rename(&link.name);
    }
    for joint in &mut u.joints {
        joint.name = rename(&joint.name);
        joint.parent.link = rename(&joint.parent.link);
        joint.child.link = rename(&joint.child.link);
    }
    for i in (1..u.links.len()).rev() {
        u.links.swap(i, (next() % (i as u64 + 1)) as usize);
    }
    for i in (1..u.joints.len()).rev() {
        u.joints.swap(i, (next() % (i as u64 + 1)) as usize);
    }
    urdf_rs::write_to_string(&u).unwrap()
}

/// The signs of the 18 joint coordinates: -1 where the axis was negated.
fn signs(w: &Rewrite) -> JointVector {
    JointVector::from_fn(|i, _| if w.negated[i] { -1.0 } else { 1.0 })
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn the_phantomx_written_another_way_is_the_same_robot(
        w in rewrites(),
        angles in prop::array::uniform18(-1.2..1.2f64),
        rates in prop::array::uniform24(-2.0..2.0f64),
    ) {
        let plain = Robot::phantomx();
        let other = Robot::from_urdf_str(&rewritten(&w)).unwrap();
        let s = signs(&w);
        prop_assert!(close(other.total_mass(), plain.total_mass()));
        let q = JointVector::from_column_slice(&angles);
        let q_other = q.component_mul(&s);
        for leg in LegId::ALL {
            let i = 3 * leg.index();
            let ql = q.fixed_rows::<3>(i).into_owned();
            let qo = q_other.fixed_rows::<3>(i).into_owned();
            let (p, j) = plain.leg_fk_and_jacobian(leg, &ql, Frame::Body);
            let (po, jo) = other.leg_fk_and_jacobian(leg, &qo, Frame::Body);
            prop_assert!((p - po).norm() < 1e-12, "{leg}: {p} {po}");
            let sl = nalgebra::Matrix3::from_diagonal(&s.fixed_rows::<3>(i).into_owned());
            prop_assert!((j - jo * sl).norm() < 1e-12, "{leg}");
        }
        // Dynamics: the same in the other's coordinates, S (.) S for the joints.
        let sign_v = Tangent::from_fn(|i, _| if i < 6 { 1.0 } else { s[i - 6] });
        let base = (
            Vector3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
        );
        let config = |q: &JointVector| DynModel::configuration(&base.0, &base.1, q);
        let (qp, qo): (Configuration, Configuration) = (config(&q), config(&q_other));
        let v = Tangent::from_column_slice(&rates);
        let vo = v.component_mul(&sign_v);
        let (mp, mo) = (DynModel::new(&plain), DynModel::new(&other));
        let (mut dp, mut d_o) = (DynData::new(&mp), DynData::new(&mo));
        let tp = *rnea(&mp, &mut dp, &qp, &v, &v).unwrap();
        let to = *rnea(&mo, &mut d_o, &qo, &vo, &vo).unwrap();
        prop_assert!((tp - to.component_mul(&sign_v)).norm() < 1e-12 * (1.0 + tp.norm()));
        let m = *crba(&mp, &mut dp, &qp).unwrap();
        let mo_ = *crba(&mo, &mut d_o, &qo).unwrap();
        let sm = nalgebra::SMatrix::<f64, 24, 24>::from_diagonal(&sign_v);
        prop_assert!((m - sm * mo_ * sm).norm() < 1e-12 * (1.0 + m.norm()));
        let ap = *forward_dynamics(&mp, &mut dp, &qp, &v, &tp, None).unwrap();
        let ao = *forward_dynamics(&mo, &mut d_o, &qo, &vo, &to, None).unwrap();
        prop_assert!((ap - ao.component_mul(&sign_v)).norm() < 1e-10 * (1.0 + ap.norm()));
    }
}

/// The same walk: one rewriting of the PhantomX walks the paper's walk as the original
/// does (distance within 0.5 %, each leg's mean stance force within 0.05 N).
#[test]
fn the_phantomx_written_another_way_walks_the_same() {
    let w = Rewrite {
        mounts: (0..6)
            .map(|n| {
                (
                    [0.01 * n as f64, -0.02, 0.005],
                    [0.3, -1.1 + 0.2 * n as f64, 2.0],
                )
            })
            .collect(),
        turns: (0..NUM_JOINTS).map(|k| 0.37 * k as f64 - 3.0).collect(),
        negated: (0..NUM_JOINTS).map(|k| k % 3 != 0 || k % 5 == 0).collect(),
        seed: 12345,
    };
    let plain = Robot::phantomx();
    let other = Robot::from_urdf_str(&rewritten(&w)).unwrap();
    // Another file indeed: other names, other frames, negated coordinates.
    assert_ne!(
        other.leg(LegId::LeftFront).joints[0].name,
        "leg1_coxa_joint"
    );
    assert!(other.legs().iter().all(|leg| !leg.angle_map.is_identity()));
    assert_eq!(other.report().merged.len(), 6 + 6 + 6 + 1);
    let mut config = WalkConfig::paper();
    config.sim.engine = Engine::Native;
    config.duration = 4.0;
    let walk = |robot: &Robot| {
        rollout(robot, &config, |_| ControlFlow::Continue(()))
            .unwrap()
            .summary()
    };
    let (a, b) = (walk(&plain), walk(&other));
    assert!(
        (a.distance - b.distance).abs() <= 0.005 * a.distance,
        "{} {}",
        a.distance,
        b.distance
    );
    for leg in 0..6 {
        let (fa, fb) = (a.stance_normal_force[leg], b.stance_normal_force[leg]);
        assert!((fa - fb).abs() <= 0.05, "leg {}: {fa} {fb}", leg + 1);
    }
}
