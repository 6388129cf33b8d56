//! The corpus of public hexapod descriptions (`assets/robots`, each as its authors publish
//! it, read with the options of its `walk.toml`): each loads, its legs are numbered as the
//! project numbers them (front left first, counter-clockwise) with the roles of their joints,
//! and its kinematics holds together: the closed form against the joint chain, the Jacobian
//! against finite differences, the inverse kinematics' round trip, the standing pose.

use hexapod_kin::{Frame, LegId, LoadOptions, Robot, UrdfError};
use nalgebra::Vector3;

/// Each corpus robot and the first joint of its legs 1..6 (LF, LM, LR, RR, RM, RF), as the
/// files name them.
const CORPUS: [(&str, [&str; 6]); 6] = [
    (
        "pxmark4",
        [
            "left_front_coxa",
            "left_middle_coxa",
            "left_back_coxa",
            "right_back_coxa",
            "right_middle_coxa",
            "right_front_coxa",
        ],
    ),
    (
        "pexod",
        [
            "body_leg_2",
            "body_leg_1",
            "body_leg_0",
            "body_leg_5",
            "body_leg_4",
            "body_leg_3",
        ],
    ),
    // Kraby's hips are a hexagon with a leg straight ahead: that one is leg 1.
    (
        "kraby",
        [
            "servomotor_3",
            "servomotor_6",
            "servomotor_9",
            "servomotor_12",
            "servomotor_15",
            "servomotor_0",
        ],
    ),
    (
        "phantomx_huma",
        [
            "j_c1_lf", "j_c1_lm", "j_c1_lr", "j_c1_rr", "j_c1_rm", "j_c1_rf",
        ],
    ),
    (
        "phantomx_ochs",
        [
            "coxa_joint_LF",
            "coxa_joint_LM",
            "coxa_joint_LR",
            "coxa_joint_RR",
            "coxa_joint_RM",
            "coxa_joint_RF",
        ],
    ),
    ("daisy", ["J1", "J7", "J13", "J16", "J10", "J4"]),
];

/// `assets/robots/NAME`.
fn dir(name: &str) -> String {
    format!("{}/../../assets/robots/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The load options of a corpus robot: its `walk.toml`'s `[robot]` table.
fn options(name: &str) -> LoadOptions {
    let text = std::fs::read_to_string(format!("{}/walk.toml", dir(name))).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    table
        .get("robot")
        .cloned()
        .map(|robot| robot.try_into().unwrap())
        .unwrap_or_default()
}

fn load(name: &str) -> Robot {
    Robot::from_urdf_file_with(format!("{}/{name}.urdf", dir(name)), &options(name))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A small deterministic generator (xorshift), for joint angles near the standing pose.
struct Random(u64);

impl Random {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn every_corpus_robot_loads_with_its_legs_numbered_and_their_roles() {
    for (name, first_joints) in CORPUS {
        let robot = load(name);
        for (leg, expected) in robot.legs().iter().zip(first_joints) {
            assert_eq!(leg.joints[0].name, expected, "{name} {}", leg.id);
            let frames = leg.link_frames(&Vector3::zeros());
            let axes = frames.map(|f| f.rotation * Vector3::z());
            // Coxa: the joint nearest the body, about the body's vertical; femur and tibia:
            // parallel axes at right angles to it (to the rounding of the published files).
            assert!(
                axes[0].cross(&Vector3::z()).norm() < 1e-3,
                "{name} {}",
                leg.id
            );
            assert!(axes[1].z.abs() < 1e-3, "{name} {}", leg.id);
            assert!(axes[1].cross(&axes[2]).norm() < 1e-3, "{name} {}", leg.id);
        }
        let azimuths = robot.report().hip_azimuths;
        assert!(
            azimuths.windows(2).all(|w| w[0] < w[1]),
            "{name} {azimuths:?}"
        );
    }
}

#[test]
fn the_closed_form_the_chain_and_the_jacobian_agree_on_every_corpus_robot() {
    let mut random = Random(0x9E37_79B9_7F4A_7C15);
    for (name, _) in CORPUS {
        let robot = load(name);
        let standing = robot.standing_pose();
        for leg in LegId::ALL {
            let l = robot.leg(leg);
            for _ in 0..200 {
                let q = Vector3::from_fn(|k, _| {
                    let lim = &l.joints[k].limits;
                    (standing[3 * leg.index() + k] + random.uniform(-0.4, 0.4))
                        .clamp(lim.lower, lim.upper)
                });
                let closed = robot.foot_position(leg, &q, Frame::Body);
                let chain = l.link_frames(&q)[3].translation.vector;
                assert!(
                    (closed - chain).norm() < 1e-12,
                    "{name} {leg}: {closed} {chain}"
                );
                let jacobian = robot.leg_jacobian(leg, &q, Frame::Body);
                for k in 0..3 {
                    let h = 1e-6;
                    let mut up = q;
                    up[k] += h;
                    let mut down = q;
                    down[k] -= h;
                    let numeric = (robot.foot_position(leg, &up, Frame::Body)
                        - robot.foot_position(leg, &down, Frame::Body))
                        / (2.0 * h);
                    assert!(
                        (numeric - jacobian.column(k)).norm() < 1e-8,
                        "{name} {leg} column {k}"
                    );
                }
                // The round trip: the knee-up solution of the foot's point puts it back.
                let ik = robot
                    .leg_ik(leg, &closed, Frame::Body)
                    .unwrap_or_else(|e| panic!("{name} {leg} at {q}: {e}"));
                let back = robot.foot_position(leg, &ik, Frame::Body);
                assert!(
                    (back - closed).norm() < 1e-10,
                    "{name} {leg}: {back} {closed}"
                );
            }
        }
    }
}

#[test]
fn every_corpus_robot_stands_level_within_its_limits() {
    for (name, _) in CORPUS {
        let robot = load(name);
        let q = robot.standing_pose();
        let feet = robot.feet_positions(&q, Frame::Body);
        for leg in robot.legs() {
            let foot = feet[leg.id.index()];
            assert!((foot.z - feet[0].z).abs() < 1e-9, "{name} {}", leg.id);
            assert!(foot.z < leg.hip_position.z, "{name} {}", leg.id);
            for (k, joint) in leg.joints.iter().enumerate() {
                assert!(
                    joint.limits.contains(q[3 * leg.id.index() + k]),
                    "{name} {}",
                    joint.name
                );
            }
        }
    }
}

/// The corpus's two robots that are not hexapods of three-joint legs, refused as they are:
/// Bullet's legs have five joints, Daisy's joints are continuous (read with its walk.toml's
/// limits, it loads).
#[test]
fn corpus_robots_outside_the_model_are_refused_by_name() {
    let bullet = Robot::from_urdf_file(format!("{}/bullet.urdf", dir("bullet"))).unwrap_err();
    assert!(
        matches!(bullet, UrdfError::LegJointCount { ref first_joint, ref joints } if first_joint == "AL_coxa_joint" && joints.len() == 5),
        "{bullet}"
    );
    let daisy = Robot::from_urdf_file(format!("{}/daisy.urdf", dir("daisy"))).unwrap_err();
    assert!(
        matches!(daisy, UrdfError::WrongJointType { ref joint, ref found, .. } if joint == "J1" && found == "continuous"),
        "{daisy}"
    );
}
