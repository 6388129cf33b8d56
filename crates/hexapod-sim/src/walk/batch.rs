//! Many worlds stepped together, for sweeps, randomized conditions and learned controllers.
//!
//! A [`Batch`] holds N walks, each a [`WorldSpec`]: a robot (the same or each its own: a
//! payload, say), a [`WalkConfig`] (the world's settings: engine, friction, servos, terrain;
//! the gait and its command), a control latency, sensor noise and a start. Each world is
//! settled on its feet when the batch is built and its gait planned as a reference. Every
//! [`Batch::step`] takes one action per world, 18 joint numbers read as [`ActionMode`] says
//! (offsets from the gait's targets, or the targets themselves), clamped to the joints'
//! limits, delayed by the world's latency and held for `substeps` simulation steps; the worlds
//! run on the machine's cores (rayon), and each one's [`Observation`] is refreshed in place.
//! Nothing is allocated per step. A world that fails (diverges) stops with its error and keeps
//! its last observation until [`Batch::reset`] starts it again; the others go on.
//!
//! A world runs the walk's gait, pushes and faults at their times; the walk's feed-forward and
//! cross-checks, and its recovery from faults, belong to [`crate::walk`] (here the action
//! is the controller), so a batch refuses a walk that asks for them.

use hexapod_kin::{GaitPlanner, GaitSample, JointVector, NUM_JOINTS, NUM_LEGS, Robot, WalkCommand};
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;

use crate::engine::split_mix;
use crate::engine::{SimError, SimState, Simulation};
use crate::walk::Reference;
use crate::walk::{WalkConfig, planner_and_command};

/// The largest control latency (simulation steps) a world may have.
pub const MAX_LATENCY: usize = 1000;

/// How a batch reads each world's action of 18 numbers (rad, leg-major).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActionMode {
    /// Offsets added to the gait's joint targets of every step.
    #[default]
    Offsets,
    /// The joint targets themselves.
    Absolute,
}

impl ActionMode {
    /// Every mode, in the order of [`ActionMode::name`].
    pub const ALL: [ActionMode; 2] = [ActionMode::Offsets, ActionMode::Absolute];

    /// The mode's name: `"offsets"` or `"absolute"`.
    pub fn name(self) -> &'static str {
        match self {
            ActionMode::Offsets => "offsets",
            ActionMode::Absolute => "absolute",
        }
    }

    /// The mode called `name`.
    pub fn from_name(name: &str) -> Option<ActionMode> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Zero-mean Gaussian noise on what a world's joint sensors report.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorNoise {
    /// Standard deviation of the joint angles (rad, in `[0, 1]`).
    pub angle: f64,
    /// Standard deviation of the joint rates (rad/s, in `[0, 10]`).
    pub rate: f64,
}

/// One world of a batch: its robot, its walk, and the conditions a controller meets in it.
#[derive(Debug, Clone)]
pub struct WorldSpec {
    /// The robot (with its payload, if any: [`Robot::with_payload`]).
    pub robot: Robot,
    /// The world's settings (`walk.sim`), the gait and its command, the settling time, pushes
    /// and faults. `feedforward` and `cross_checks` must be off.
    pub walk: WalkConfig,
    /// Control latency (simulation steps, at most [`MAX_LATENCY`]): the targets of an action
    /// reach the servos this many steps after they are given; until then the servos hold the
    /// gait's targets at the start.
    pub latency: usize,
    /// Noise on the observed joint angles and rates.
    pub noise: SensorNoise,
    /// Seed of the noise.
    pub seed: u64,
    /// Where the world starts: this state, or (`None`) the robot settled standing for
    /// `walk.settle_time` holding the gait's first targets, as a rollout starts.
    pub initial: Option<SimState>,
}

impl WorldSpec {
    /// The walk `walk` on `robot` with its feed-forward and cross-checks off, no latency, no
    /// noise, starting settled.
    pub fn new(robot: &Robot, walk: &WalkConfig) -> WorldSpec {
        WorldSpec {
            robot: robot.clone(),
            walk: WalkConfig {
                feedforward: false,
                cross_checks: false,
                ..walk.clone()
            },
            latency: 0,
            noise: SensorNoise::default(),
            seed: 0,
            initial: None,
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        if self.walk.feedforward || self.walk.cross_checks {
            return Err(SimError::Controller(
                "a batch's worlds run without the walk's feed-forward and cross-checks (the \
                 action is the controller): set feedforward and cross_checks off"
                    .into(),
            ));
        }
        crate::engine::check("latency", self.latency as f64, 0.0, MAX_LATENCY as f64)?;
        crate::engine::check("noise.angle", self.noise.angle, 0.0, 1.0)?;
        crate::engine::check("noise.rate", self.noise.rate, 0.0, 10.0)
    }
}

/// What a controller sees of one world after a step, and what its reward and end need. Joint
/// vectors are leg-major (rad, rad/s, N.m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Time (s) since the world's start or last reset.
    pub time: f64,
    /// Simulation steps since then.
    pub steps: u64,
    /// Joint angles (rad), with the world's noise.
    pub q: JointVector,
    /// Joint rates (rad/s), with the world's noise.
    pub dq: JointVector,
    /// Orientation of the base (base to world).
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the base frame's origin (m/s, base frame).
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity of the base (rad/s, base frame).
    pub angular_velocity: Vector3<f64>,
    /// Position of the base frame's origin (m, world frame).
    pub position: Vector3<f64>,
    /// Which feet touch the ground.
    pub contacts: [bool; NUM_LEGS],
    /// Each foot's normal force (N, the magnitude of the ground's push along the contact
    /// normal over the last step).
    pub normal_forces: [f64; NUM_LEGS],
    /// The gait's cycle phase in `[0, 1)` at the end of the next step.
    pub cycle_phase: f64,
    /// The command the gait walks (m/s, m/s, rad/s; body frame).
    pub command: WalkCommand,
    /// The gait's joint targets (rad) for the next step: what [`ActionMode::Offsets`] adds to.
    pub gait_targets: JointVector,
    /// The joint targets (rad) that drove the last step (after the latency).
    pub targets: JointVector,
    /// The torques (N.m) the servos applied over the last step.
    pub torque: JointVector,
    /// The servos' absolute mechanical work (J), `sum |torque * rate| dt` over the joints and
    /// the simulation steps of the last [`Batch::step`].
    pub energy: f64,
}

/// One world: its simulation, its gait's plan, its delay line and its noise.
struct World {
    spec: WorldSpec,
    sim: Simulation,
    planner: GaitPlanner,
    command: WalkCommand,
    reference: Reference,
    plan: GaitSample,
    /// The state every reset returns to.
    start: SimState,
    /// The gait's targets at the start, which the delay line holds after a reset.
    start_targets: JointVector,
    /// The targets given and not yet applied (a ring of `spec.latency`), its head, and the
    /// targets that drove the last step.
    delay: Vec<JointVector>,
    head: usize,
    applied: JointVector,
    /// The joints' limits (rad), lower and upper.
    lower: JointVector,
    upper: JointVector,
    rng: u64,
    steps: u64,
    observation: Observation,
    error: Option<SimError>,
}

impl World {
    fn new(spec: WorldSpec) -> Result<World, SimError> {
        spec.validate()?;
        let (planner, command, _) = planner_and_command(&spec.robot, &spec.walk)?;
        let mut sim = Simulation::new(&spec.robot, spec.walk.sim)?;
        let mut reference = Reference::new(planner.clone(), command);
        let mut plan = GaitSample::default();
        reference.evaluate(0.0, &mut plan)?;
        let start_targets = plan.q;
        match &spec.initial {
            Some(state) => sim.set_state(state)?,
            None => {
                sim.hold(&start_targets, spec.walk.settle_time)?;
            }
        }
        let start = sim.state();
        let limits = |f: fn(&hexapod_kin::JointLimits) -> f64| {
            JointVector::from_fn(|j, _| f(&spec.robot.legs()[j / 3].joints[j % 3].limits))
        };
        let (lower, upper) = (limits(|l| l.lower), limits(|l| l.upper));
        let mut world = World {
            // Filled, and the rest set, by `restart`.
            delay: vec![start_targets; spec.latency],
            rng: spec.seed,
            spec,
            sim,
            planner,
            command,
            reference,
            plan,
            start,
            start_targets,
            head: 0,
            applied: start_targets,
            lower,
            upper,
            steps: 0,
            observation: Observation {
                time: 0.0,
                steps: 0,
                q: JointVector::zeros(),
                dq: JointVector::zeros(),
                orientation: UnitQuaternion::identity(),
                linear_velocity: Vector3::zeros(),
                angular_velocity: Vector3::zeros(),
                position: Vector3::zeros(),
                contacts: [false; NUM_LEGS],
                normal_forces: [0.0; NUM_LEGS],
                cycle_phase: 0.0,
                command,
                gait_targets: start_targets,
                targets: start_targets,
                torque: JointVector::zeros(),
                energy: 0.0,
            },
            error: None,
        };
        world.restart()?;
        Ok(world)
    }

    /// The world's plan, delay line and clock from the start, the simulation being there: the
    /// gait standing at time 0, then walking, evaluated at the end of the first step (as a
    /// rollout plans its walk).
    fn restart(&mut self) -> Result<(), SimError> {
        self.reference = Reference::new(self.planner.clone(), self.command);
        self.reference.evaluate(0.0, &mut self.plan)?;
        self.reference.walk()?;
        self.reference
            .evaluate(self.spec.walk.sim.time_step, &mut self.plan)?;
        self.delay.fill(self.start_targets);
        self.head = 0;
        self.applied = self.start_targets;
        self.steps = 0;
        self.observe(0.0)
    }

    /// Back to the start; the noise reseeded with `seed` if given.
    fn reset(&mut self, seed: Option<u64>) -> Result<(), SimError> {
        if let Some(seed) = seed {
            self.rng = seed;
        }
        self.error = None;
        self.sim.set_state(&self.start)?;
        self.restart()
    }

    /// `substeps` simulation steps under `action`; a failure is kept as the world's error.
    fn step(&mut self, action: &[f64; NUM_JOINTS], mode: ActionMode, substeps: usize) {
        if self.error.is_some() {
            return;
        }
        let mut energy = 0.0;
        let result = (0..substeps)
            .try_for_each(|_| self.advance(action, mode, &mut energy))
            .and_then(|()| self.observe(energy));
        if let Err(error) = result {
            self.error = Some(error);
        }
    }

    /// One simulation step: the action on the gait's plan at its end (`self.plan`, which then
    /// moves on to the next step's end), through the delay line.
    fn advance(
        &mut self,
        action: &[f64; NUM_JOINTS],
        mode: ActionMode,
        energy: &mut f64,
    ) -> Result<(), SimError> {
        let dt = self.spec.walk.sim.time_step;
        self.spec
            .walk
            .apply_scheduled(&mut self.sim, self.steps, |_, _| {})?;
        let mut given = JointVector::from_fn(|j, _| match mode {
            ActionMode::Offsets => self.plan.q[j] + action[j],
            ActionMode::Absolute => action[j],
        });
        for j in 0..NUM_JOINTS {
            given[j] = given[j].clamp(self.lower[j], self.upper[j]);
        }
        let applied = match self.delay.get_mut(self.head) {
            Some(slot) => {
                let applied = std::mem::replace(slot, given);
                self.head = (self.head + 1) % self.spec.latency;
                applied
            }
            None => given,
        };
        *energy += self.sim.step(&applied, None)?.servo_power() * dt;
        self.steps += 1;
        self.applied = applied;
        self.reference
            .evaluate((self.steps + 1) as f64 * dt, &mut self.plan)
    }

    /// Refreshes the observation from the sensors (with noise) and the plan of the next step.
    fn observe(&mut self, energy: f64) -> Result<(), SimError> {
        let dt = self.spec.walk.sim.time_step;
        let next = &self.plan;
        let s = self.sim.sensors();
        let to_base = s.base_orientation.inverse();
        let noise = self.spec.noise;
        let rng = &mut self.rng;
        let o = &mut self.observation;
        for j in 0..NUM_JOINTS {
            o.q[j] = s.q[j] + noise.angle * gaussian(rng, noise.angle);
            o.dq[j] = s.dq[j] + noise.rate * gaussian(rng, noise.rate);
        }
        o.time = self.steps as f64 * dt;
        o.steps = self.steps;
        o.orientation = s.base_orientation;
        o.linear_velocity = to_base * s.base_linear_velocity;
        o.angular_velocity = to_base * s.base_angular_velocity;
        o.position = s.base_position;
        o.contacts = s.contacts();
        o.normal_forces = s.feet.map(|f| f.normal_force.norm());
        o.cycle_phase = next.cycle_phase;
        o.gait_targets = next.q;
        o.targets = self.applied;
        o.torque = s.torque;
        o.energy = energy;
        Ok(())
    }
}

/// A standard normal number from `state` (Box-Muller); none drawn (0) when `scale` is 0, so a
/// world without noise draws nothing.
fn gaussian(state: &mut u64, scale: f64) -> f64 {
    if scale == 0.0 {
        return 0.0;
    }
    let u = 1.0 - split_mix(state);
    let v = split_mix(state);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// An error of one world of a batch, or of an input to all of them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// A world that could not be built or reset.
    #[error("world {world}: {error}")]
    World {
        /// The world's index.
        world: usize,
        /// What went wrong.
        error: SimError,
    },
    /// An input whose size or values do not fit the batch.
    #[error("{0}")]
    Input(String),
}

/// N worlds stepped together (see the [module](self)).
pub struct Batch {
    worlds: Vec<World>,
    mode: ActionMode,
    substeps: usize,
    /// A pool of its own when the batch was given a thread count; else rayon's global one.
    pool: Option<rayon::ThreadPool>,
}

impl std::fmt::Debug for Batch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Batch")
            .field("worlds", &self.worlds.len())
            .field("mode", &self.mode)
            .field("substeps", &self.substeps)
            .finish_non_exhaustive()
    }
}

impl Batch {
    /// The worlds of `specs` (at least one), built and settled in parallel, stepped
    /// `substeps` (at least 1) simulation steps per [`Batch::step`] with actions read as
    /// `mode`, on `threads` threads (`None`: rayon's pool over every core).
    pub fn new(
        specs: Vec<WorldSpec>,
        mode: ActionMode,
        substeps: usize,
        threads: Option<usize>,
    ) -> Result<Batch, BatchError> {
        if specs.is_empty() {
            return Err(BatchError::Input("a batch needs at least one world".into()));
        }
        if !(1..=100_000).contains(&substeps) {
            return Err(BatchError::Input(format!(
                "substeps = {substeps} is not allowed: 1 to 100000 simulation steps per step"
            )));
        }
        let pool = match threads {
            None => None,
            Some(n @ 1..=1024) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| BatchError::Input(format!("a pool of {n} threads: {e}")))?,
            ),
            Some(n) => {
                return Err(BatchError::Input(format!(
                    "threads = {n} is not allowed: 1 to 1024"
                )));
            }
        };
        let build = || {
            specs
                .into_par_iter()
                .enumerate()
                .map(|(world, spec)| {
                    World::new(spec).map_err(|error| BatchError::World { world, error })
                })
                .collect::<Result<Vec<_>, _>>()
        };
        let worlds = match &pool {
            Some(pool) => pool.install(build),
            None => build(),
        }?;
        Ok(Batch {
            worlds,
            mode,
            substeps,
            pool,
        })
    }

    /// Number of worlds.
    pub fn len(&self) -> usize {
        self.worlds.len()
    }

    /// Whether the batch has no world (never: [`Batch::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.worlds.is_empty()
    }

    /// How actions are read.
    pub fn mode(&self) -> ActionMode {
        self.mode
    }

    /// Simulation steps per [`Batch::step`].
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Runs `work` on the batch's pool (or rayon's global one).
    fn run(&mut self, work: impl FnOnce(&mut [World]) + Send) {
        match &self.pool {
            Some(pool) => pool.install(|| work(&mut self.worlds)),
            None => work(&mut self.worlds),
        }
    }

    /// Steps every world that has not failed, and is in `active` if given (one flag per
    /// world), `substeps` simulation steps with its action (one per world, in order; an
    /// inactive world's is not read). Refuses, before stepping any, a count of actions or flags
    /// other than the batch's and an action of an active world that is not finite.
    pub fn step(
        &mut self,
        actions: &[[f64; NUM_JOINTS]],
        active: Option<&[bool]>,
    ) -> Result<(), BatchError> {
        let n = self.worlds.len();
        if actions.len() != n || active.is_some_and(|a| a.len() != n) {
            return Err(BatchError::Input(format!(
                "{} actions and {} flags for {n} worlds: one action of {NUM_JOINTS} numbers \
                 (and one flag) per world",
                actions.len(),
                active.map_or(n, <[_]>::len)
            )));
        }
        let is_active = |i: usize| active.is_none_or(|a| a[i]);
        for (world, action) in actions.iter().enumerate().filter(|(i, _)| is_active(*i)) {
            if let Some(joint) = action.iter().position(|a| !a.is_finite()) {
                return Err(BatchError::Input(format!(
                    "the action of world {world} at joint {joint} is {}: actions must be \
                     finite numbers (rad)",
                    action[joint]
                )));
            }
        }
        let (mode, substeps) = (self.mode, self.substeps);
        self.run(|worlds| {
            worlds
                .par_iter_mut()
                .zip(actions.par_iter())
                .enumerate()
                .filter(|(i, _)| is_active(*i))
                .for_each(|(_, (world, action))| world.step(action, mode, substeps));
        });
        Ok(())
    }

    /// Puts the worlds whose `mask` is set back at their start (the others go on untouched),
    /// clearing their errors; `seeds`, if given, reseeds their noise (one per world, `None`
    /// keeps the stream). A world whose reset fails is reported, and keeps its error.
    pub fn reset(
        &mut self,
        mask: &[bool],
        seeds: Option<&[Option<u64>]>,
    ) -> Result<(), BatchError> {
        let n = self.worlds.len();
        if mask.len() != n || seeds.is_some_and(|s| s.len() != n) {
            return Err(BatchError::Input(format!(
                "a mask of {} and {} seeds for {n} worlds: one of each per world",
                mask.len(),
                seeds.map_or(n, <[_]>::len)
            )));
        }
        let mut first: Option<BatchError> = None;
        let failed = std::sync::Mutex::new(&mut first);
        self.run(|worlds| {
            worlds
                .par_iter_mut()
                .enumerate()
                .filter(|(i, _)| mask[*i])
                .for_each(|(i, world)| {
                    let seed = seeds.and_then(|s| s[i]);
                    if let Err(error) = world.reset(seed) {
                        world.error = Some(error.clone());
                        let mut first = failed.lock().unwrap_or_else(|e| e.into_inner());
                        if first.as_ref().is_none_or(
                            |f| matches!(f, BatchError::World { world, .. } if *world > i),
                        ) {
                            **first = Some(BatchError::World { world: i, error });
                        }
                    }
                });
        });
        first.map_or(Ok(()), Err)
    }

    /// The observation of world `i` (panics if `i` is not below [`Batch::len`]).
    pub fn observation(&self, i: usize) -> &Observation {
        &self.worlds[i].observation
    }

    /// Every world's observation, in order.
    pub fn observations(&self) -> impl ExactSizeIterator<Item = &Observation> {
        self.worlds.iter().map(|w| &w.observation)
    }

    /// The error that stopped world `i`, if it failed.
    pub fn error(&self, i: usize) -> Option<&SimError> {
        self.worlds[i].error.as_ref()
    }

    /// The simulation of world `i`: its true state, sensors and settings.
    pub fn simulation(&self, i: usize) -> &Simulation {
        &self.worlds[i].sim
    }

    /// The spec world `i` was built from.
    pub fn spec(&self, i: usize) -> &WorldSpec {
        &self.worlds[i].spec
    }

    /// The joint limits (rad) of world `i`'s robot, lower and upper, leg-major.
    pub fn joint_limits(&self, i: usize) -> (JointVector, JointVector) {
        (self.worlds[i].lower, self.worlds[i].upper)
    }
}
