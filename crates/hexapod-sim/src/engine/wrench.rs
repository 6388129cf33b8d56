//! The external wrenches a user applies to the robot's bodies ([`Wrench`]), and the bodies
//! they act on ([`RobotBody`]).

use hexapod_kin::LegId;
use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

use crate::engine::SimError;

/// One rigid body of the robot, named as in the URDF: `base_link`, or `legN_coxa`,
/// `legN_femur`, `legN_tibia` (N = 1..6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum RobotBody {
    /// The body (`base_link`).
    Base,
    /// Link `link` (0 coxa, 1 femur, 2 tibia) of `leg`.
    Link {
        /// The leg.
        leg: LegId,
        /// 0 coxa, 1 femur, 2 tibia.
        link: usize,
    },
}

/// The link names after `legN_`, by link index.
const LINK_NAMES: [&str; 3] = ["coxa", "femur", "tibia"];

impl RobotBody {
    /// Every body: the base, then each leg's coxa, femur and tibia.
    pub fn all() -> impl Iterator<Item = RobotBody> {
        std::iter::once(RobotBody::Base).chain(
            LegId::ALL
                .into_iter()
                .flat_map(|leg| (0..3).map(move |link| RobotBody::Link { leg, link })),
        )
    }

    /// The body's URDF link name (`base_link`, `leg3_femur`...).
    pub fn name(self) -> String {
        match self {
            RobotBody::Base => "base_link".into(),
            RobotBody::Link { leg, link } => {
                format!("leg{}_{}", leg.number(), LINK_NAMES[link.min(2)])
            }
        }
    }

    /// The body of this [`RobotBody::name`].
    pub fn from_name(name: &str) -> Option<RobotBody> {
        RobotBody::all().find(|b| b.name() == name)
    }
}

impl TryFrom<String> for RobotBody {
    type Error = String;
    fn try_from(name: String) -> Result<Self, String> {
        RobotBody::from_name(&name).ok_or_else(|| {
            format!("'{name}' is not a body of the robot: base_link or legN_coxa, legN_femur, legN_tibia (N = 1..6)")
        })
    }
}

impl From<RobotBody> for String {
    fn from(body: RobotBody) -> String {
        body.name()
    }
}

/// The axes a [`Wrench`]'s force and torque are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WrenchFrame {
    /// The world's: a fixed direction, whatever the body does (a push, a pull on a rope).
    #[default]
    World,
    /// The body's own: the direction turns with the body (a thruster, a carried load's
    /// reaction in the body frame).
    Body,
}

impl WrenchFrame {
    /// Every choice.
    pub const ALL: [WrenchFrame; 2] = [WrenchFrame::World, WrenchFrame::Body];

    /// The choice's name in configurations: `world` or `body`.
    pub fn name(self) -> &'static str {
        match self {
            WrenchFrame::World => "world",
            WrenchFrame::Body => "body",
        }
    }

    /// The choice of this [`WrenchFrame::name`].
    pub fn from_name(name: &str) -> Option<WrenchFrame> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// An external force and torque on one body of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// The body it acts on.
    pub body: RobotBody,
    /// The force (N), in the axes of `frame`.
    pub force: Vector3<f64>,
    /// A pure torque besides the force (N.m), in the axes of `frame`.
    pub torque: Vector3<f64>,
    /// Where the force acts (m, in the body's own frame: its URDF link frame), a point that
    /// moves with the body.
    pub point: Vector3<f64>,
    /// The axes of `force` and `torque`.
    pub frame: WrenchFrame,
}

impl Wrench {
    /// A force (N, world axes) at the origin of the base frame, no torque.
    pub fn on_base(force: Vector3<f64>) -> Wrench {
        Wrench {
            body: RobotBody::Base,
            force,
            torque: Vector3::zeros(),
            point: Vector3::zeros(),
            frame: WrenchFrame::World,
        }
    }

    /// Checks that every component is finite.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, v) in [
            ("force", self.force),
            ("torque", self.torque),
            ("point", self.point),
        ] {
            if let Some(value) = v.iter().copied().find(|x| !x.is_finite()) {
                return Err(SimError::BadWrench {
                    name,
                    value,
                    allowed: "finite numbers (N, N.m, m)",
                });
            }
        }
        Ok(())
    }

    /// The force (N), the torque about the point (N.m) and the point (m), all in world axes,
    /// for the body at `pose` (world frame).
    pub(crate) fn in_world(&self, pose: &Isometry3<f64>) -> WorldWrench {
        let (force, torque) = match self.frame {
            WrenchFrame::World => (self.force, self.torque),
            WrenchFrame::Body => (pose.rotation * self.force, pose.rotation * self.torque),
        };
        WorldWrench {
            force,
            torque,
            point: pose.transform_point(&self.point.into()).coords,
        }
    }
}

/// A wrench in world axes: the force (N) at `point` (m) and a torque (N.m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WorldWrench {
    pub(crate) force: Vector3<f64>,
    pub(crate) torque: Vector3<f64>,
    pub(crate) point: Vector3<f64>,
}

/// A [`Wrench`] applied for a number of steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActiveWrench {
    /// The wrench.
    pub wrench: Wrench,
    /// Steps it still acts for, from the next one.
    pub steps_left: u64,
}
