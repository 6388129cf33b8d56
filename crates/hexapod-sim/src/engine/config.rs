//! What a simulation is built from, and its errors.

use crate::engine::{ServoModel, SimError, check};

/// The ground. The world is z-up (ROS); the robot starts above the origin facing +x.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Terrain {
    /// Level ground: the plane `z = 0`.
    Flat,
    /// A plane through the origin that rises along world +x by `angle` (rad, in
    /// `[-0.5, 0.5]`): uphill ahead of the robot for a positive angle.
    Slope {
        /// Inclination (rad).
        angle: f64,
    },
    /// A heightfield of `size` x `size` m centred on the origin, with grid spacing `cell` (m)
    /// and heights drawn uniformly in `[-amplitude, amplitude]` (m) from `seed`; the cell
    /// under the start is level at 0.
    Rough {
        /// Largest height above or below `z = 0` (m, in `[0, 0.05]`).
        amplitude: f64,
        /// Grid spacing (m, in `[0.01, 1]`).
        cell: f64,
        /// Side of the square field (m, in `[0.5, 50]`).
        size: f64,
        /// Seed of the heights.
        seed: u64,
    },
}

impl Terrain {
    /// The kinds of terrain, by name: `flat`, `slope`, `rough`.
    pub const KINDS: [&'static str; 3] = ["flat", "slope", "rough"];

    /// The terrain of kind `kind` (one of [`Terrain::KINDS`]) with the fields `field` gives by
    /// name (`angle`, rad, for a slope; `amplitude`, `cell` and `size`, m, for rough ground)
    /// and, for rough ground, the seed `seed` gives; `None` for a kind that is not one. The
    /// one reading of a terrain from its parts: `walk`'s configuration (`sim.terrain` with
    /// `sim.slope`, `sim.rough_*` and `seed`) and Python's `terrain` keyword both build
    /// through it (serde reads the tagged form itself). Each field is asked for once, in that
    /// order; its range is [`SimConfig::validate`]'s to check.
    pub fn from_parts<E>(
        kind: &str,
        mut field: impl FnMut(&'static str) -> Result<f64, E>,
        seed: impl FnOnce() -> Result<u64, E>,
    ) -> Option<Result<Terrain, E>> {
        let rough = || {
            Ok(Terrain::Rough {
                amplitude: field("amplitude")?,
                cell: field("cell")?,
                size: field("size")?,
                seed: seed()?,
            })
        };
        Some(match kind {
            "flat" => Ok(Terrain::Flat),
            "slope" => field("angle").map(|angle| Terrain::Slope { angle }),
            "rough" => rough(),
            _ => return None,
        })
    }

    /// This terrain's kind, one of [`Terrain::KINDS`].
    pub fn kind(&self) -> &'static str {
        match self {
            Terrain::Flat => Self::KINDS[0],
            Terrain::Slope { .. } => Self::KINDS[1],
            Terrain::Rough { .. } => Self::KINDS[2],
        }
    }
}

/// How the robot's joints are simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Articulation {
    /// The whole robot as one reduced-coordinate multibody (free base and 18 revolute
    /// joints): exact joints, all servos integrated implicitly.
    #[default]
    Multibody,
    /// Each leg a reduced-coordinate multibody (coxa, femur, tibia; femur and tibia joints
    /// exact, servos implicit) fixed to the body by an impulse revolute joint at the hip, which
    /// the contact solver holds together and whose servo is applied explicitly. Faster: six
    /// 8-dof mass matrices instead of one of 24 dofs (BENCHMARKS.md).
    LegMultibodies,
}

impl Articulation {
    /// Every articulation.
    pub const ALL: [Articulation; 2] = [Articulation::Multibody, Articulation::LegMultibodies];

    /// The articulation's name in configurations (TOML, `walk --articulation`, Python):
    /// `multibody` or `leg-multibodies`.
    pub fn name(self) -> &'static str {
        match self {
            Articulation::Multibody => "multibody",
            Articulation::LegMultibodies => "leg-multibodies",
        }
    }

    /// The articulation of this [`Articulation::name`].
    pub fn from_name(name: &str) -> Option<Articulation> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// Which engine steps the world. Both simulate the same robot, servos, ground and sensors;
/// README "Engines" says when to pick which, and BENCHMARKS.md how closely they agree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Engine {
    /// Rapier: the robot as multibodies ([`Articulation`]) with rigid contacts solved by
    /// projected Gauss-Seidel.
    #[default]
    Rapier,
    /// The workspace's own engine on hexapod-dyn: reduced coordinates (nq 25, nv 24), the
    /// mass matrix factorized along the robot's tree, and soft contacts with exact Coulomb
    /// cones solved by Newton's method ([`ContactModel`]). Several times faster.
    Native,
}

impl Engine {
    /// Every engine.
    pub const ALL: [Engine; 2] = [Engine::Rapier, Engine::Native];

    /// The engine's name in configurations (TOML `engine`, `walk --engine`, Python):
    /// `rapier` or `native`.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Rapier => "rapier",
            Engine::Native => "native",
        }
    }

    /// The engine of this [`Engine::name`].
    pub fn from_name(name: &str) -> Option<Engine> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// The native engine's contact model and the tolerance it is solved to.
///
/// Each contact (a foot sphere, or a corner of the body box, against the ground) is a soft
/// constraint, as in MuJoCo: along the normal a spring and a damper, integrated implicitly
/// with the step, that push only (the normal force is never negative); across it Coulomb
/// friction in the exact (elliptic, here circular) cone `|f_t| <= mu f_n`, with `mu` the
/// configuration's `friction`. The spring and damper are set in time units against the
/// effective mass `m` of the contact point (the inverse of the mean diagonal of `J A^-1 J^T`
/// at that step, `A` the mass matrix with the servos' implicit terms and armature): stiffness `k = m / (time_constant^2 damping_ratio^2)` (N/m) and damping
/// `c = 2 m / time_constant` (N.s/m), so the contact behaves alike under a light foot and the
/// heavy body. Stiction is regularized: a foot held by friction may creep at
/// `friction_regularization * dt / m` m/s per N of friction force (0.1 um/s per N at the
/// defaults, for a 1 ms step and a foot's effective mass of about 0.1 kg).
///
/// Each step's contact forces minimize one convex function of the velocity (Castro et al.,
/// "An unconstrained convex formulation of compliant contact", 2022; MuJoCo's primal
/// problem), solved by Newton's method with an exact line search, warm-started from the
/// previous step, to a relative `tolerance` on its gradient. TOML `[sim.contact]` holds the
/// same fields (a field left out keeps its default).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactModel {
    /// Time constant (s, in `[1e-4, 1]`) of the normal spring-damper against the contact's
    /// effective mass. Default 1 ms: the standing feet sink about 0.06 mm (Rapier's 0.18 mm),
    /// and the contact forces of the paper's walk follow Rapier's most closely of 0.5-4 ms
    /// (BENCHMARKS.md). The spring and damper are implicit in the step, so any time constant
    /// is stable; one much shorter than the step only damps more.
    pub time_constant: f64,
    /// Damping ratio (in `[0.1, 10]`) of the normal spring-damper. Default 1, critical: a foot
    /// lands without bouncing, as on Rapier's contacts with restitution 0.
    pub damping_ratio: f64,
    /// Stiction's regularization `sigma` (in `[1e-8, 1]`): the friction compliance relative to
    /// the contact's effective mass. Default 1e-5: the robot standing on its servos creeps
    /// less than 0.1 um in 2 s (at Castro et al.'s 1e-3, 7 um). Smaller values cost Newton
    /// iterations: at 1e-6 the paper's walk takes 3.0 a step against 1.75 (`native_profile`).
    pub friction_regularization: f64,
    /// Distance (m, in `[0, 0.01]`) within which a point enters the contact problem before it
    /// touches. Such a contact pushes only if the point would otherwise close the gap within
    /// `dt + 2 time_constant damping_ratio^2`, so a foot lands decelerating over that time
    /// instead of being stopped in one step by the damper. Default 0.5 mm.
    pub margin: f64,
    /// Relative tolerance (in `[1e-14, 1e-2]`) on the gradient of the contact problem, scaled
    /// by the momentum and the contact impulses. Default 1e-8.
    pub tolerance: f64,
    /// Newton iterations per step at most (in `[1, 1000]`). Default 50; a warm-started step
    /// takes one to three.
    pub max_iterations: usize,
}

impl Default for ContactModel {
    fn default() -> Self {
        Self {
            time_constant: 0.001,
            damping_ratio: 1.0,
            friction_regularization: 1e-5,
            margin: 5e-4,
            tolerance: 1e-8,
            max_iterations: 50,
        }
    }
}

impl ContactModel {
    /// Checks every value against its allowed range.
    pub fn validate(&self) -> Result<(), SimError> {
        check("contact.time_constant", self.time_constant, 1e-4, 1.0)?;
        check("contact.damping_ratio", self.damping_ratio, 0.1, 10.0)?;
        check(
            "contact.friction_regularization",
            self.friction_regularization,
            1e-8,
            1.0,
        )?;
        check("contact.margin", self.margin, 0.0, 0.01)?;
        check("contact.tolerance", self.tolerance, 1e-14, 1e-2)?;
        check(
            "contact.max_iterations",
            self.max_iterations as f64,
            1.0,
            1000.0,
        )
    }
}

/// Settings of the simulated world.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Time step (s, in `[1e-4, 1e-2]`). Default 1 ms.
    pub time_step: f64,
    /// Gravity (m/s^2 along world -z, in `[0, 100]`). Default 9.81, the paper's.
    pub gravity: f64,
    /// Coulomb friction coefficient of foot and ground (in `[0, 10]`). Default 0.8.
    pub friction: f64,
    /// Restitution of foot and ground (in `[0, 1]`; Rapier only, 0 for the native engine, whose
    /// contacts' damping sets their dissipation). Default 0.
    pub restitution: f64,
    /// Projected Gauss-Seidel iterations of Rapier's contact solver per step (in `[1, 50]`).
    /// Default 2: one lets the contact forces alternate from step to step (BENCHMARKS.md).
    pub solver_iterations: usize,
    /// The ground.
    pub terrain: Terrain,
    /// The servo model of every joint.
    pub servo: ServoModel,
    /// How Rapier simulates the joints (the native engine always uses reduced coordinates).
    pub articulation: Articulation,
    /// The engine that steps the world.
    pub engine: Engine,
    /// The native engine's contacts.
    pub contact: ContactModel,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            time_step: 1e-3,
            gravity: hexapod_dyn::GRAVITY,
            friction: 0.8,
            restitution: 0.0,
            solver_iterations: 2,
            terrain: Terrain::Flat,
            servo: ServoModel::default(),
            articulation: Articulation::default(),
            engine: Engine::default(),
            contact: ContactModel::default(),
        }
    }
}

impl SimConfig {
    /// Checks every value against its allowed range; the error names the first one outside.
    pub fn validate(&self) -> Result<(), SimError> {
        check("time_step", self.time_step, 1e-4, 1e-2)?;
        check("gravity", self.gravity, 0.0, 100.0)?;
        check("friction", self.friction, 0.0, 10.0)?;
        check("restitution", self.restitution, 0.0, 1.0)?;
        check(
            "solver_iterations",
            self.solver_iterations as f64,
            1.0,
            50.0,
        )?;
        match self.terrain {
            Terrain::Flat => {}
            Terrain::Slope { angle } => check("terrain.angle", angle, -0.5, 0.5)?,
            Terrain::Rough {
                amplitude,
                cell,
                size,
                ..
            } => {
                check("terrain.amplitude", amplitude, 0.0, 0.05)?;
                check("terrain.cell", cell, 0.01, 1.0)?;
                check("terrain.size", size, 0.5, 50.0)?;
                check("terrain.size / terrain.cell", size / cell, 2.0, 2000.0)?;
            }
        }
        if self.engine == Engine::Native && self.restitution != 0.0 {
            return Err(SimError::NotForEngine {
                name: "restitution",
                engine: Engine::Native.name(),
                allowed: "0 (the contacts' damping_ratio sets their dissipation)",
            });
        }
        self.contact.validate()?;
        self.servo.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_bad_values_are_named() {
        SimConfig::default().validate().unwrap();
        let bad = |c: SimConfig| c.validate().unwrap_err().to_string();
        let message = bad(SimConfig {
            time_step: 0.0,
            ..SimConfig::default()
        });
        assert!(message.starts_with("time_step = 0 "), "{message}");
        let message = bad(SimConfig {
            friction: f64::NAN,
            ..SimConfig::default()
        });
        assert!(message.starts_with("friction = NaN"), "{message}");
        let message = bad(SimConfig {
            terrain: Terrain::Slope { angle: 1.0 },
            ..SimConfig::default()
        });
        assert!(message.starts_with("terrain.angle = 1 "), "{message}");
        let message = bad(SimConfig {
            servo: ServoModel {
                compliance_slope: -1.0,
                ..ServoModel::default()
            },
            ..SimConfig::default()
        });
        assert!(message.starts_with("servo.compliance_slope"), "{message}");
    }
}
