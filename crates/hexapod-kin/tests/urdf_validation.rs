//! Loading the robot description: the built-in PhantomX has the paper's parameters, and every
//! kind of bad URDF is refused with the typed error that names the element.

use hexapod_kin::{LegId, Robot, UrdfError};

const URDF: &str = include_str!("../../../assets/phantomx.urdf");

/// The built-in URDF with the first `from` after `anchor` replaced by `to`.
fn edit_after(anchor: &str, from: &str, to: &str) -> String {
    let start = URDF
        .find(anchor)
        .unwrap_or_else(|| panic!("anchor {anchor} not in URDF"));
    let offset = URDF[start..]
        .find(from)
        .unwrap_or_else(|| panic!("{from} not after {anchor}"));
    let at = start + offset;
    format!("{}{}{}", &URDF[..at], to, &URDF[at + from.len()..])
}

fn load_err(text: &str) -> UrdfError {
    Robot::from_urdf_str(text).expect_err("the edited URDF must be refused")
}

#[test]
fn builtin_robot_has_the_papers_parameters() {
    let robot = Robot::phantomx();
    assert_eq!(robot.name(), "phantomx_ax12");
    assert!(
        (robot.total_mass() - 2.65).abs() < 1e-9,
        "total {}",
        robot.total_mass()
    );
    for leg in robot.legs() {
        assert_eq!(
            (leg.lengths.coxa, leg.lengths.femur, leg.lengths.tibia),
            (0.052, 0.082, 0.140)
        );
        let masses: Vec<f64> = leg.links.iter().map(|l| l.inertial.mass).collect();
        assert_eq!(masses, [0.021931, 0.120017, 0.073685]);
        for joint in &leg.joints {
            assert_eq!(joint.limits.effort, 1.5);
            assert!((joint.limits.upper - 150f64.to_radians()).abs() < 1e-12);
            assert!((joint.limits.velocity - 6.178).abs() < 1e-3);
        }
        // Table 2, coxa Ixx = 8633.6 g.mm^2 = 8.6336e-6 kg.m^2 about its link axis (x).
        assert!((leg.links[0].inertial.inertia[(0, 0)] - 8.6336e-6).abs() < 1e-15);
        // Table 2, femur Iyy = 127028.3 g.mm^2 is about the horizontal axis across the femur,
        // which is the DH frame's z axis.
        assert!((leg.links[1].inertial.inertia[(2, 2)] - 1.270283e-4).abs() < 1e-15);
        assert!((leg.links[1].inertial.inertia[(1, 1)] - 1.208394e-4).abs() < 1e-15);
    }
    let front = robot.leg(LegId::LeftFront);
    assert_eq!(front.hip_position.as_slice(), &[0.12, 0.06, 0.0]);
    assert!((front.hip_yaw - 45f64.to_radians()).abs() < 1e-15);
    let right_middle = robot.leg(LegId::RightMiddle);
    assert_eq!(right_middle.hip_position.as_slice(), &[0.0, -0.1, 0.0]);
    assert!((right_middle.hip_yaw + 90f64.to_radians()).abs() < 1e-15);
}

#[test]
fn file_loading_matches_the_builtin_and_reports_missing_files() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/phantomx.urdf");
    assert_eq!(Robot::from_urdf_file(path).unwrap(), Robot::phantomx());
    let err = Robot::from_urdf_file("/no/such/robot.urdf").unwrap_err();
    assert!(
        matches!(err, UrdfError::Io { ref path, .. } if path == "/no/such/robot.urdf"),
        "{err}"
    );
}

#[test]
fn text_that_is_not_urdf_is_a_parse_error() {
    assert!(matches!(
        load_err("this is not xml"),
        UrdfError::Parse { .. }
    ));
}

#[test]
fn missing_joint_is_named() {
    let start = URDF.find(r#"<joint name="leg3_tibia_joint""#).unwrap();
    let end = start + URDF[start..].find("</joint>").unwrap() + "</joint>".len();
    let text = format!("{}{}", &URDF[..start], &URDF[end..]);
    assert_eq!(
        load_err(&text),
        UrdfError::MissingJoint {
            name: "leg3_tibia_joint".into()
        }
    );
}

#[test]
fn extra_joint_and_link_are_named() {
    let extra = r#"<link name="imu"/><joint name="imu_joint" type="fixed"><parent link="base_link"/><child link="imu"/></joint></robot>"#;
    let text = URDF.replace("</robot>", extra);
    assert_eq!(
        load_err(&text),
        UrdfError::UnexpectedJoint {
            name: "imu_joint".into()
        }
    );
    let text = URDF.replace("</robot>", r#"<link name="camera"/></robot>"#);
    assert_eq!(
        load_err(&text),
        UrdfError::UnexpectedLink {
            name: "camera".into()
        }
    );
}

#[test]
fn duplicate_names_are_refused() {
    let text = URDF.replace("</robot>", r#"<link name="leg1_foot"/></robot>"#);
    assert!(
        matches!(load_err(&text), UrdfError::DuplicateName { kind: "link", ref name } if name == "leg1_foot")
    );
}

#[test]
fn wrong_topology_is_named() {
    let text = URDF.replace(
        r#"<parent link="leg2_coxa"/>"#,
        r#"<parent link="base_link"/>"#,
    );
    assert_eq!(
        load_err(&text),
        UrdfError::WrongTopology {
            joint: "leg2_femur_joint".into(),
            end: "parent",
            expected: "leg2_coxa".into(),
            found: "base_link".into(),
        }
    );
}

#[test]
fn wrong_joint_type_is_named() {
    let text = URDF.replace(
        r#"<joint name="leg1_coxa_joint" type="revolute">"#,
        r#"<joint name="leg1_coxa_joint" type="continuous">"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::WrongJointType { ref joint, expected: "revolute", ref found } if joint == "leg1_coxa_joint" && found == "continuous")
    );
}

/// Masses out of (0, 1e4] kg are refused: 1e308 once loaded and gave an infinite weight.
#[test]
fn masses_out_of_physical_range_are_named() {
    for (link, from) in [
        ("leg4_femur", r#"<mass value="0.120017"/>"#),
        ("base_link", r#"<mass value="1.356202"/>"#),
    ] {
        for mass in ["0", "-0.1", "1e308", "10001"] {
            let text = edit_after(
                &format!(r#"<link name="{link}">"#),
                from,
                &format!(r#"<mass value="{mass}"/>"#),
            );
            let e = load_err(&text);
            assert!(
                matches!(e, UrdfError::MassOutOfRange { link: ref l, .. } if l == link),
                "{e:?}"
            );
            assert!(e.to_string().ends_with("kg: allowed is (0, 1e4] kg"), "{e}");
        }
    }
    // The heaviest allowed loads.
    let text = edit_after(
        r#"<link name="base_link">"#,
        r#"<mass value="1.356202"/>"#,
        r#"<mass value="10000"/>"#,
    );
    Robot::from_urdf_str(&text).unwrap();
    let robot = Robot::phantomx();
    assert!(robot.with_payload(1e308, &Default::default()).is_err());
    assert!(robot.with_mass_scale(1e300).is_err());
}

/// Principal moments over 1e4 kg.m^2 are refused: 1e300 once loaded and gave inf torques.
#[test]
fn inertia_out_of_physical_range_is_named() {
    let text = edit_after(
        r#"<link name="base_link">"#,
        r#"<inertia ixx="0.00470150027" ixy="0" ixz="0" iyy="0.00669059653" iyz="0" izz="0.0110304429"/>"#,
        r#"<inertia ixx="1e300" ixy="0" ixz="0" iyy="1e300" iyz="0" izz="1e300"/>"#,
    );
    let e = load_err(&text);
    assert!(
        matches!(e, UrdfError::InertiaTooLarge { ref link, principal } if link == "base_link" && principal[2] == 1e300),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("allowed are moments up to 1e4 kg.m^2"),
        "{e}"
    );
}

#[test]
fn massive_foot_is_refused() {
    let inertial = r#"<link name="leg6_foot"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>"#;
    let text = URDF.replace(r#"<link name="leg6_foot">"#, inertial);
    assert!(
        matches!(load_err(&text), UrdfError::MassiveFoot { ref link, mass } if link == "leg6_foot" && mass == 0.01)
    );
}

#[test]
fn inertia_that_is_not_positive_definite_is_named() {
    let text = edit_after(
        r#"<link name="leg5_tibia">"#,
        r#"izz="2.10833e-04""#,
        r#"izz="-2.10833e-04""#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::InertiaNotPositiveDefinite { ref link, .. } if link == "leg5_tibia")
    );
}

#[test]
fn inertia_that_breaks_the_triangle_inequality_is_named() {
    let text = edit_after(
        r#"<link name="leg5_tibia">"#,
        r#"izz="2.10833e-04""#,
        r#"izz="9e-04""#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::InertiaTriangleInequality { ref link, .. } if link == "leg5_tibia")
    );
}

#[test]
fn zero_length_link_is_named() {
    let text = edit_after(
        r#"<joint name="leg1_tibia_joint""#,
        r#"<origin xyz="0.082 0 0""#,
        r#"<origin xyz="0 0 0""#,
    );
    assert_eq!(
        load_err(&text),
        UrdfError::ZeroLengthLink {
            link: "leg1_femur".into()
        }
    );
}

#[test]
fn nan_is_named() {
    let text = edit_after(
        r#"<link name="leg2_coxa">"#,
        r#"<mass value="0.021931"/>"#,
        r#"<mass value="NaN"/>"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::NotFinite { ref element, field: "mass", .. } if element.contains("leg2_coxa"))
    );
    let text = edit_after(
        r#"<joint name="leg2_coxa_joint""#,
        r#"<origin xyz="0 0.1 0""#,
        r#"<origin xyz="0 inf 0""#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::NotFinite { ref element, field: "origin xyz", .. } if element.contains("leg2_coxa_joint"))
    );
}

#[test]
fn frames_that_break_the_dh_structure_are_named() {
    let text = edit_after(
        r#"<joint name="leg3_femur_joint""#,
        r#"rpy="1.5707963267948966 0 0""#,
        r#"rpy="1.5708 0 0""#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::NotDhChain { ref joint, .. } if joint == "leg3_femur_joint")
    );
    let text = edit_after(
        r#"<joint name="leg3_tibia_joint""#,
        r#"<axis xyz="0 0 1"/>"#,
        r#"<axis xyz="0 1 0"/>"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::NotDhChain { ref joint, .. } if joint == "leg3_tibia_joint")
    );
}

#[test]
fn invalid_limits_are_named() {
    let text = edit_after(
        r#"<joint name="leg6_tibia_joint""#,
        r#"effort="1.5""#,
        r#"effort="0""#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::InvalidLimits { ref joint, effort, .. } if joint == "leg6_tibia_joint" && effort == 0.0)
    );
    let text = edit_after(
        r#"<joint name="leg6_coxa_joint""#,
        r#"lower="-2.6179938779914944""#,
        r#"lower="3""#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::InvalidLimits { ref joint, .. } if joint == "leg6_coxa_joint")
    );
}

#[test]
fn errors_say_what_is_allowed() {
    let msg = UrdfError::MissingJoint {
        name: "leg3_tibia_joint".into(),
    }
    .to_string();
    assert!(
        msg.contains("leg3_tibia_joint") && msg.contains("revolute"),
        "{msg}"
    );
}
