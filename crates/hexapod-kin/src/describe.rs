//! The robot as the toolkit reads it, in words: what `walk inspect` prints and Python's
//! `Robot.describe()` returns.

use std::fmt::Write;

use crate::{Frame, LegJoint, Robot};

impl Robot {
    /// A plain-text account of how the URDF was understood: the body link, the six legs in
    /// order with their joints' names and roles, hip positions and yaws, the closed form's
    /// lengths and whether it is exact, the feet and how each was found, masses and repairs,
    /// extra joints held fixed, merged links and every warning.
    pub fn describe(&self) -> String {
        let mut out = String::new();
        let w = &mut out;
        let report = self.report();
        // Writing to a String cannot fail.
        let _ = writeln!(
            w,
            "robot '{}': {:.4} kg, body link '{}' ({:.4} kg){}",
            self.name(),
            self.total_mass(),
            self.base().name,
            self.base().inertial.mass,
            if report.root_link == self.base().name {
                String::new()
            } else {
                format!(", under the root '{}'", report.root_link)
            }
        );
        let _ = writeln!(
            w,
            "legs, numbered by their hips' azimuth about the hips' centre, counter-clockwise \
             from the front:"
        );
        let q = self.standing_pose();
        let feet = self.feet_positions(&q, Frame::Body);
        for leg in self.legs() {
            let i = leg.id.index();
            let h = leg.hip_position;
            let _ = writeln!(
                w,
                "  {}: hip ({:.4}, {:.4}, {:.4}) m, yaw {:.2} deg, azimuth {:.2} deg; {}",
                leg.id,
                h.x,
                h.y,
                h.z,
                leg.hip_yaw.to_degrees(),
                report.hip_azimuths[i].to_degrees(),
                if leg.closed_form_is_exact() {
                    "closed form exact"
                } else {
                    "closed form approximate: kinematics on the exact chain"
                }
            );
            for (role, (joint, link)) in LegJoint::ALL.iter().zip(leg.joints.iter().zip(&leg.links))
            {
                let l = &joint.limits;
                let k = role.index();
                let _ = writeln!(
                    w,
                    "    {:<5} joint '{}' moves '{}' ({:.4} kg); limits [{:.1}, {:.1}] deg, {} N.m, \
                     {} rad/s; sign {:+}, offset {:.2} deg",
                    role.name(),
                    joint.name,
                    link.name,
                    link.inertial.mass,
                    l.lower.to_degrees(),
                    l.upper.to_degrees(),
                    l.effort,
                    l.velocity,
                    leg.angle_map.sign[k],
                    leg.angle_map.offset[k].to_degrees()
                );
            }
            let l = &leg.lengths;
            let f = feet[i];
            let _ = writeln!(
                w,
                "    lengths: coxa {:.4} m, femur {:.4} m, tibia {:.4} m, lateral offset {:.4} m; \
                 foot '{}' ({}), contact radius {:.4} m, standing at ({:.4}, {:.4}, {:.4}) m",
                l.coxa,
                l.femur,
                l.tibia,
                leg.lateral_offset,
                leg.foot_name,
                leg.foot_source,
                leg.foot_radius,
                f.x,
                f.y,
                f.z
            );
        }
        let list = |w: &mut String, title: &str, items: &[String]| {
            if !items.is_empty() {
                let _ = writeln!(w, "{title}:");
                for item in items {
                    let _ = writeln!(w, "  {item}");
                }
            }
        };
        let merged: Vec<String> = report
            .merged
            .iter()
            .map(|(link, into)| format!("'{link}' into '{into}'"))
            .collect();
        list(w, "links merged by fixed joints", &merged);
        list(w, "extra joints, held fixed at zero", &report.extra_joints);
        list(w, "mass repairs", &report.repairs);
        list(w, "warnings", &report.warnings);
        out
    }
}
