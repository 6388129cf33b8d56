//! The seam between [`Simulation`](crate::engine::Simulation) and the engines that do its
//! physics, as Drake's contact solvers sit behind one update manager: the simulation owns
//! the robot, servos, faults, wrenches and sensors' bookkeeping and calls an engine only
//! through [`Backend`]; which engine is built is decided in one place, [`build`]. Adding an
//! engine is a file that implements the trait, a variant of [`Engine`] (its name table) and
//! an arm of [`build`] (and, for a bit-identical restore, its field of the warm start).

use hexapod_dyn::{Configuration, Tangent};
use hexapod_kin::{LegId, NUM_JOINTS, NUM_LEGS, Robot};
use nalgebra::Isometry3;
use rapier3d_f64::prelude::PhysicsWorld;

use crate::engine::geometry::RobotShapes;
use crate::engine::native::NativeWorld;
use crate::engine::rapier::RapierWorld;
use crate::engine::state::WarmStart;
use crate::engine::wrench::WorldWrench;
use crate::engine::{Drive, Engine, Ground, RobotBody, Sensors, Servo, SimConfig, SimError};

/// What an engine's world is built from.
pub(crate) struct Build<'a> {
    /// The robot as built (its URDF masses).
    pub(crate) robot: &'a Robot,
    /// The simulation's settings.
    pub(crate) config: &'a SimConfig,
    /// The robot's collision shapes.
    pub(crate) shapes: &'a RobotShapes,
    /// The ground.
    pub(crate) ground: &'a Ground,
    /// Each joint's servo as built.
    pub(crate) servos: &'a [Servo; NUM_JOINTS],
}

/// One engine's world: the robot's bodies and the ground, stepped under the joints' drives.
pub(crate) trait Backend: Send + Sync {
    /// Starts over cold from the configuration `q` moving with `v` (checked, the quaternion
    /// unit), without any contact history.
    fn restart(
        &mut self,
        build: &Build<'_>,
        q: &Configuration,
        v: &Tangent,
    ) -> Result<(), SimError>;

    /// Puts the world in a warm start that this engine took of a world of the same robot and
    /// settings at the same `q` and `v`; `false` (the world unchanged) when `warm` holds
    /// nothing of this engine's.
    fn restore(&mut self, warm: &WarmStart) -> bool;

    /// Keeps what this engine needs to continue bit-identically in `warm`.
    fn save(&self, warm: &mut WarmStart);

    /// Takes the servos as faults leave them (`servos`) and the lost legs (`lost`, with the
    /// robot's masses as the dynamics see them, `loaded`; `lost_changed` when they changed).
    fn set_health(
        &mut self,
        loaded: &Robot,
        lost: &[bool; NUM_LEGS],
        lost_changed: bool,
        servos: &[Servo; NUM_JOINTS],
    );

    /// Whether joint `joint`'s servo is integrated implicitly (its spring and damper in the
    /// step's solve) rather than as an explicit torque.
    fn is_implicit(&self, joint: usize) -> bool;

    /// One step with each joint driven by `drives` of `servos` and the external `wrenches`;
    /// on failure, what went wrong.
    fn step(
        &mut self,
        drives: &[Drive; NUM_JOINTS],
        servos: &[Servo; NUM_JOINTS],
        wrenches: &[(RobotBody, WorldWrench)],
    ) -> Result<(), String>;

    /// Fills `s` from the world (time step `dt`, the robot's masses `loaded`); with
    /// `after_step`, also the contact forces of the step just taken.
    fn read_sensors(&self, s: &mut Sensors, after_step: bool, dt: f64, loaded: &Robot);

    /// The configuration and velocity (hexapod-dyn's layout) of the world, whose sensors read
    /// `sensors`.
    fn configuration_and_velocity(&self, sensors: &Sensors) -> (Configuration, Tangent);

    /// World pose of link `k` (0 coxa, 1 femur, 2 tibia) of `leg`.
    fn link_pose(&self, leg: LegId, k: usize) -> Isometry3<f64>;

    /// The Rapier world, on Rapier.
    fn physics(&self) -> Option<&PhysicsWorld> {
        None
    }

    /// The configuration the engine integrates, where it is hexapod-dyn's.
    fn native_configuration(&self) -> Option<&Configuration> {
        None
    }

    /// Newton iterations of the last step's contact solve, where there is one.
    fn contact_iterations(&self) -> Option<usize> {
        None
    }

    /// The largest gap (m) between the two sides of a joint (zero in reduced coordinates).
    fn joint_error(&self) -> f64 {
        0.0
    }
}

/// The world of `engine` built from `build` at the configuration `q` moving with `v`.
pub(crate) fn build(
    engine: Engine,
    build: &Build<'_>,
    q: &Configuration,
    v: &Tangent,
) -> Result<Box<dyn Backend>, SimError> {
    Ok(match engine {
        Engine::Rapier => Box::new(RapierWorld::new(
            build.robot,
            build.config,
            build.shapes,
            build.ground,
            build.servos,
            q,
            v,
        )?),
        Engine::Native => Box::new(NativeWorld::new(
            build.robot,
            build.config,
            build.shapes,
            build.ground,
            q,
            v,
        )?),
    })
}
