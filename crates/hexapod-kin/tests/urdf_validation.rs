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
fn a_link_no_joint_reaches_is_a_second_root() {
    let start = URDF.find(r#"<joint name="leg3_tibia_joint""#).unwrap();
    let end = start + URDF[start..].find("</joint>").unwrap() + "</joint>".len();
    let text = format!("{}{}", &URDF[..start], &URDF[end..]);
    assert_eq!(
        load_err(&text),
        UrdfError::NotOneRoot {
            roots: vec!["base_link".into(), "leg3_tibia".into()]
        }
    );
    let text = URDF.replace("</robot>", r#"<link name="camera"/></robot>"#);
    assert_eq!(
        load_err(&text),
        UrdfError::NotOneRoot {
            roots: vec!["base_link".into(), "camera".into()]
        }
    );
}

/// A fixed link with mass is merged into its parent exactly: masses add, the centre of mass
/// and the inertia follow by the parallel-axis theorem, and the report names the merge.
#[test]
fn fixed_links_are_merged_into_their_parent() {
    let extra = r#"<link name="imu"><inertial><origin xyz="0.01 0.02 0.03"/><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="3e-5"/></inertial></link><joint name="imu_joint" type="fixed"><parent link="base_link"/><child link="imu"/><origin xyz="0.05 0 0.01"/></joint></robot>"#;
    let robot = Robot::from_urdf_str(&URDF.replace("</robot>", extra)).unwrap();
    let plain = Robot::phantomx();
    let (b, p) = (robot.base().inertial, plain.base().inertial);
    assert!((b.mass - p.mass - 0.1).abs() < 1e-15);
    let centre = (p.com * p.mass + nalgebra::Vector3::new(0.06, 0.02, 0.04) * 0.1) / b.mass;
    assert!((b.com - centre).norm() < 1e-15, "{:?}", b.com);
    // About the new centre: each body's own inertia plus m (|d|^2 I - d d^T).
    let shift = |m: f64, d: nalgebra::Vector3<f64>| {
        (nalgebra::Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
    };
    let expected = p.inertia
        + nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-5, 2e-5, 3e-5))
        + shift(p.mass, p.com - centre)
        + shift(0.1, nalgebra::Vector3::new(0.06, 0.02, 0.04) - centre);
    assert!((b.inertia - expected).norm() < 1e-15);
    assert_eq!(
        robot.report().merged[0],
        ("imu".to_owned(), "base_link".to_owned())
    );
    assert_eq!(
        robot.report().merged[1],
        ("leg1_foot".to_owned(), "leg1_tibia".to_owned())
    );
    assert_eq!(robot.base().merged, vec!["imu".to_owned()]);
}

#[test]
fn duplicate_names_are_refused() {
    let text = URDF.replace("</robot>", r#"<link name="leg1_foot"/></robot>"#);
    assert!(
        matches!(load_err(&text), UrdfError::DuplicateName { kind: "link", ref name } if name == "leg1_foot")
    );
}

#[test]
fn a_body_without_six_legs_is_refused() {
    // Leg 2's femur hung from the body: a chain of one joint and one of two, five legs.
    let text = URDF.replace(
        r#"<parent link="leg2_coxa"/>"#,
        r#"<parent link="base_link"/>"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::LegCount { ref body, found: 7, .. } if body == "base_link")
    );
}

#[test]
fn wrong_joint_type_is_named() {
    let text = URDF.replace(
        r#"<joint name="leg1_coxa_joint" type="revolute">"#,
        r#"<joint name="leg1_coxa_joint" type="continuous">"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::WrongJointType { ref joint, expected, ref found } if joint == "leg1_coxa_joint" && found == "continuous" && expected.contains("--continuous-limits"))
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
            assert!(
                e.to_string()
                    .contains("kg: allowed is (0, 1e4] kg (repair: --bound-mass"),
                "{e}"
            );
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
fn a_foot_frame_with_mass_is_merged_into_its_tibia() {
    let inertial = r#"<link name="leg6_foot"><inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>"#;
    let robot =
        Robot::from_urdf_str(&URDF.replace(r#"<link name="leg6_foot">"#, inertial)).unwrap();
    let plain = Robot::phantomx();
    let (tibia, before) = (
        &robot.leg(LegId::RightFront).links[2],
        &plain.leg(LegId::RightFront).links[2],
    );
    assert!((tibia.inertial.mass - before.inertial.mass - 0.01).abs() < 1e-15);
    assert_eq!(robot.leg(LegId::RightFront).foot_name, "leg6_foot");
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
fn legs_outside_the_solved_structure_are_named() {
    let text = edit_after(
        r#"<joint name="leg3_tibia_joint""#,
        r#"<axis xyz="0 0 1"/>"#,
        r#"<axis xyz="0 1 0"/>"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::UnsupportedLeg { leg: LegId::LeftRear, ref first_joint } if first_joint == "leg3_coxa_joint")
    );
    let text = edit_after(
        r#"<joint name="leg3_coxa_joint""#,
        r#"<axis xyz="0 0 1"/>"#,
        r#"<axis xyz="1 0 0"/>"#,
    );
    assert!(
        matches!(load_err(&text), UrdfError::CoxaNotVertical { ref joint, .. } if joint == "leg3_coxa_joint")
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
    let msg = UrdfError::LegCount {
        body: "base_link".into(),
        found: 5,
        chains: vec!["a".into()],
    }
    .to_string();
    assert!(
        msg.contains("base_link") && msg.contains("six legs of three revolute joints"),
        "{msg}"
    );
}
