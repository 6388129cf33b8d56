//! The walk's MCAP log, in protobuf with Foxglove's well-known schemas (and the project's own,
//! package `hexapod`, for the numeric topics), so that the file opens in Foxglove, Rerun and
//! the ROS 2 tools with nothing to set up.
//!
//! Topics (`log_time` is the simulated time in nanoseconds, from 0 at the start of the walk):
//!
//! | topic | schema | rate |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms`: world to base, and every joint frame | scene rate, and at 0 |
//! | `/scene` | `foxglove.SceneUpdate`: the feet's force arrows, all of them in each message | scene rate, and at 0 |
//! | `/robot_description` | `hexapod.RobotDescription`: the URDF (also an attachment), which Foxglove's 3D panel draws | once, at 0 |
//! | `/joint_states` | `hexapod.JointState`: angles, rates, applied torques, targets, feed-forward (names in `robot`) | log rate |
//! | `/foot_forces` | `hexapod.FootForces`: measured normal and friction forces, contacts | log rate |
//! | `/distributor` | `hexapod.PredictedForces`: the force distributor's prediction | log rate |
//! | `/newton_euler` | `hexapod.JointTorques`: Newton-Euler torques of the measured motion | log rate |
//! | `/base` | `foxglove.PoseInFrame`: base pose in the world | log rate |
//! | `/base_twist` | `hexapod.Twist`: base velocity and angular velocity (world) | log rate |
//! | `/gait` | `hexapod.GaitPhase`: cycle phase, stance legs, planned position | log rate |
//! | `/external_force` | `hexapod.ExternalForce`: the pushes' force on the robot (world) | log rate |
//! | `/events` | `foxglove.Log`: faults (warning), their detection and re-plans (info) | as they happen |
//!
//! The log rate (250 Hz by default) and the scene rate (50 Hz) are [`LogRates`]; the numbers
//! are `f32`-precise (vectors in Foxglove's `double` fields hold `f32` values).
//!
//! Every `/scene` message holds every arrow of its instant, and the robot's geometry comes
//! from `/robot_description`, so a viewer that seeks and keeps only the latest message of each
//! topic shows all of it; `/tf` starts at 0, so every frame is known from the first message.
//!
//! Metadata records: `config` (the effective configuration), `robot` (mass, legs, limits),
//! and at the end `summary` (the walk's figures of merit, or the error that stopped it).
//!
//! The file is written as `<path>.partial` and renamed to `<path>` when finished, so an
//! existing log is never half-overwritten; the `.partial` file is locked while it is written,
//! so a second walk on the same path is refused. A run killed outright leaves the `.partial`
//! file, whose complete chunks a reader that streams it recovers
//! ([`crate::log::reader`]; not one that starts from the summary at the end).
//!
//! The writer is the `mcap` crate's (as under Foxglove's own `McapWriter`, whose sink reports a
//! failed write only as a `tracing` warning): a full disk is an error that names the OS's.

#[cfg(feature = "live")]
pub mod live;
pub mod messages;
pub mod reader;

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use foxglove::Encode;
use foxglove::messages::{
    ArrowPrimitive, Color, FrameTransform, FrameTransforms, Log, Pose, PoseInFrame, Quaternion,
    SceneEntity, SceneUpdate, Timestamp, Vector3,
};
use hexapod_kin::{JointVector, NUM_JOINTS, NUM_LEGS, Robot};
use mcap::records::{MessageHeader, Metadata};
use nalgebra::{Isometry3, UnitQuaternion};
use serde_json::{Value, json};
use thiserror::Error;

use crate::control::{WalkEvent, WalkEventKind};
use crate::engine::{Sensors, SimError};
use crate::walk::WalkSample;
use messages::{
    ExternalForce, FootForce, FootForces, GaitPhase, JointState, JointTorques, PredictedForces,
    RobotDescription, Twist,
};

/// The log's topic names (readers use these rather than their own copies).
pub mod topics {
    /// `/tf`.
    pub const TF: &str = "/tf";
    /// `/scene`.
    pub const SCENE: &str = "/scene";
    /// `/robot_description`.
    pub const ROBOT_DESCRIPTION: &str = "/robot_description";
    /// `/joint_states`.
    pub const JOINT_STATES: &str = "/joint_states";
    /// `/foot_forces`.
    pub const FOOT_FORCES: &str = "/foot_forces";
    /// `/distributor`.
    pub const DISTRIBUTOR: &str = "/distributor";
    /// `/newton_euler`.
    pub const NEWTON_EULER: &str = "/newton_euler";
    /// `/base`.
    pub const BASE: &str = "/base";
    /// `/base_twist`.
    pub const BASE_TWIST: &str = "/base_twist";
    /// `/gait`.
    pub const GAIT: &str = "/gait";
    /// `/external_force`.
    pub const EXTERNAL_FORCE: &str = "/external_force";
    /// `/events`.
    pub const EVENTS: &str = "/events";
}

/// What can go wrong writing a log.
#[derive(Debug, Error)]
pub enum LogError {
    /// The file could not be created, written or renamed.
    #[error("log {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The MCAP writer refused a record, or the file under it failed (the OS error named).
    #[error("log {path}: {}", mcap_reason(source))]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: mcap::McapError,
    },
    /// The live view's server could not start (`walk --live`).
    #[cfg(feature = "live")]
    #[error("live view: {0}")]
    Live(String),
    /// Another walk is writing the same log now (it holds the lock on `<path>.partial`).
    #[error(
        "log {path}: being written by another walk now (wait for it, or give another --output)"
    )]
    Busy {
        /// The `.partial` file that is locked.
        path: PathBuf,
    },
}

/// What an MCAP error says, with the OS error under an I/O failure (`File too large (os error
/// 27)`), which the writer's own message leaves out.
fn mcap_reason(error: &mcap::McapError) -> String {
    match error {
        mcap::McapError::Io(io) => format!("write failed: {io}"),
        other => other.to_string(),
    }
}

/// `ns` nanoseconds of simulated time as a protobuf time stamp.
fn stamp(ns: u64) -> Option<Timestamp> {
    Some(Timestamp::new(
        (ns / 1_000_000_000) as u32,
        (ns % 1_000_000_000) as u32,
    ))
}

/// `time` (s) in nanoseconds.
fn nanos(time: f64) -> u64 {
    (time * 1e9).round() as u64
}

/// `x` rounded to the nearest `f32`: what the log keeps of every number.
fn rounded(x: f64) -> f64 {
    f64::from(x as f32)
}

fn vector(v: &nalgebra::Vector3<f64>) -> Option<Vector3> {
    Some(Vector3 {
        x: rounded(v.x),
        y: rounded(v.y),
        z: rounded(v.z),
    })
}

fn quaternion(q: &UnitQuaternion<f64>) -> Option<Quaternion> {
    Some(Quaternion {
        x: rounded(q.i),
        y: rounded(q.j),
        z: rounded(q.k),
        w: rounded(q.w),
    })
}

fn pose(p: &Isometry3<f64>) -> Option<Pose> {
    Some(Pose {
        position: vector(&p.translation.vector),
        orientation: quaternion(&p.rotation),
    })
}

/// Sets `values` to the 18 joint values of `v` (keeping its allocation).
fn set_joints(values: &mut Vec<f32>, v: &JointVector) {
    values.clear();
    values.extend(v.iter().map(|&x| x as f32));
}

/// Shaft length of a force arrow per newton of force (m/N).
const ARROW_LENGTH_PER_NEWTON: f64 = 0.01;
/// Shaft diameter of a force arrow (m).
const ARROW_SHAFT_DIAMETER: f64 = 0.004;
/// Head length of a force arrow (m).
const ARROW_HEAD_LENGTH: f64 = 0.01;
/// Head diameter of a force arrow (m).
const ARROW_HEAD_DIAMETER: f64 = 0.008;
/// The id of the `/scene` entity that holds the force arrows.
const ARROWS_ENTITY: &str = "foot_forces";

/// The arrow of a loaded foot: drawn from its contact point out of the foot, along the
/// foot's push on the ground (the reaction of the ground force `force`, N), so that no part of
/// it is inside the robot; [`ARROW_LENGTH_PER_NEWTON`] long per newton, plus its head.
fn force_arrow(
    contact_point: &nalgebra::Vector3<f64>,
    force: &nalgebra::Vector3<f64>,
) -> ArrowPrimitive {
    let push = -force;
    let along = UnitQuaternion::rotation_between(&nalgebra::Vector3::x(), &push)
        .unwrap_or_else(|| UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI));
    ArrowPrimitive {
        pose: pose(&Isometry3::from_parts((*contact_point).into(), along)),
        shaft_length: ARROW_LENGTH_PER_NEWTON * force.norm(),
        shaft_diameter: ARROW_SHAFT_DIAMETER,
        head_length: ARROW_HEAD_LENGTH,
        head_diameter: ARROW_HEAD_DIAMETER,
        color: Some(Color {
            r: 0.95,
            g: 0.45,
            b: 0.05,
            a: 1.0,
        }),
    }
}

/// Channel ids of the log's topics.
#[derive(Debug, Clone, Copy)]
struct Channels {
    tf: u16,
    scene: u16,
    robot_description: u16,
    joint_states: u16,
    foot_forces: u16,
    distributor: u16,
    newton_euler: u16,
    base: u16,
    base_twist: u16,
    gait: u16,
    external_force: u16,
    events: u16,
}

/// The messages of one step, built once with their names and sizes and updated in place, so
/// that recording a step allocates nothing.
#[derive(Debug)]
struct Messages {
    tf: FrameTransforms,
    scene: SceneUpdate,
    joint_states: JointState,
    newton_euler: JointTorques,
    foot_forces: FootForces,
    distributor: PredictedForces,
    base: PoseInFrame,
    base_twist: Twist,
    gait: GaitPhase,
    external_force: ExternalForce,
}

impl Messages {
    fn new(robot: &Robot) -> Messages {
        let transform = |parent: &str, child: &str| FrameTransform {
            parent_frame_id: parent.into(),
            child_frame_id: child.into(),
            ..Default::default()
        };
        // The URDF's own tree, so that Foxglove draws the robot from its own file: the root
        // placed in the world, then every joint as written.
        let mut transforms = vec![transform("world", &robot.report().root_link)];
        transforms.extend(
            robot
                .urdf_joints()
                .iter()
                .map(|joint| transform(&joint.parent, &joint.child)),
        );
        let joints = || Vec::with_capacity(NUM_JOINTS);
        let world = || "world".to_string();
        Messages {
            tf: FrameTransforms { transforms },
            scene: SceneUpdate {
                deletions: Vec::new(),
                entities: vec![SceneEntity {
                    frame_id: world(),
                    id: ARROWS_ENTITY.into(),
                    arrows: Vec::with_capacity(NUM_LEGS),
                    ..Default::default()
                }],
            },
            joint_states: JointState {
                position: joints(),
                velocity: joints(),
                effort: joints(),
                target: joints(),
                feedforward: joints(),
                ..Default::default()
            },
            newton_euler: JointTorques {
                effort: joints(),
                ..Default::default()
            },
            foot_forces: FootForces {
                feet: vec![FootForce::default(); NUM_LEGS],
                ..Default::default()
            },
            distributor: PredictedForces {
                forces: vec![Vector3::default(); NUM_LEGS],
                ..Default::default()
            },
            base: PoseInFrame {
                frame_id: world(),
                ..Default::default()
            },
            base_twist: Twist {
                frame_id: world(),
                ..Default::default()
            },
            gait: GaitPhase {
                stance: Vec::with_capacity(NUM_LEGS),
                ..Default::default()
            },
            external_force: ExternalForce {
                frame_id: world(),
                ..Default::default()
            },
        }
    }

    /// `/tf` and `/scene` of the state `s` at `t` ns.
    fn set_scene(&mut self, robot: &Robot, s: &Sensors, t: u64) {
        let base = Isometry3::from_parts(s.base_position.into(), s.base_orientation);
        let mut transforms = self.tf.transforms.iter_mut();
        let mut set = |pose: &Isometry3<f64>| {
            let transform = transforms.next().expect("one transform per frame");
            transform.timestamp = stamp(t);
            transform.translation = vector(&pose.translation.vector);
            transform.rotation = quaternion(&pose.rotation);
        };
        set(&(base * robot.body_in_root().inverse()));
        for joint in robot.urdf_joints() {
            set(&joint.pose(&s.q));
        }
        let arrows = &mut self.scene.entities[0];
        arrows.timestamp = stamp(t);
        arrows.arrows.clear();
        arrows.arrows.extend(
            s.feet
                .iter()
                .filter(|f| f.in_contact && f.force().norm() > 1e-6)
                .map(|f| force_arrow(&f.contact_point, &f.force())),
        );
    }

    /// The numeric topics of `sample`.
    fn set_data(&mut self, sample: &WalkSample) {
        let s = &sample.sensors;
        let t = stamp(nanos(s.time));
        let joints = &mut self.joint_states;
        joints.timestamp = t;
        set_joints(&mut joints.position, &s.q);
        set_joints(&mut joints.velocity, &s.dq);
        set_joints(&mut joints.effort, &s.torque);
        set_joints(&mut joints.target, &sample.target);
        set_joints(&mut joints.feedforward, &sample.feedforward);
        if let Some(tau) = &sample.newton_euler_torque {
            self.newton_euler.timestamp = t;
            set_joints(&mut self.newton_euler.effort, tau);
        }
        self.foot_forces.timestamp = t;
        for (message, foot) in self.foot_forces.feet.iter_mut().zip(&s.feet) {
            message.contact = foot.in_contact;
            message.normal = vector(&foot.normal_force);
            message.friction = vector(&foot.friction_force);
        }
        self.distributor.timestamp = t;
        self.distributor.available = sample.predicted_forces.is_some();
        for (leg, force) in self.distributor.forces.iter_mut().enumerate() {
            let predicted = sample.predicted_forces.map(|p| p[leg]).unwrap_or_default();
            *force = vector(&predicted).unwrap_or_default();
        }
        self.base.timestamp = t;
        self.base.pose = pose(&Isometry3::from_parts(
            s.base_position.into(),
            s.base_orientation,
        ));
        self.base_twist.timestamp = t;
        self.base_twist.linear = vector(&s.base_linear_velocity);
        self.base_twist.angular = vector(&s.base_angular_velocity);
        self.gait.timestamp = t;
        self.gait.cycle_phase = sample.cycle_phase as f32;
        self.gait.stance.clear();
        self.gait.stance.extend_from_slice(&sample.stance);
        self.gait.planned_position = vector(&sample.planned_position);
        self.external_force.timestamp = t;
        self.external_force.force = vector(&sample.external_force);
    }
}

/// A channel of the log: its MCAP id, topic, schema and message encoding.
type ChannelSpec = (u16, &'static str, foxglove::Schema, String);

/// Adds the channel `topic` of messages `T` (and its schema) to `writer`, and to `specs`.
fn add_channel<T: Encode>(
    writer: &mut mcap::Writer<BufWriter<File>>,
    specs: &mut Vec<ChannelSpec>,
    topic: &'static str,
) -> Result<u16, mcap::McapError> {
    let schema = T::get_schema().expect("every message of the log has a schema");
    let encoding = T::get_message_encoding();
    let schema_id = writer.add_schema(&schema.name, &schema.encoding, &schema.data)?;
    let id = writer.add_channel(schema_id, topic, &encoding, &BTreeMap::new())?;
    specs.push((id, topic, schema, encoding));
    Ok(id)
}

/// The MCAP writer and what each message written needs.
struct Output {
    writer: mcap::Writer<BufWriter<File>>,
    partial: PathBuf,
    sequence: u32,
    /// The encoded message, reused.
    buffer: Vec<u8>,
    /// The live view the messages are also served to (`walk --live`).
    #[cfg(feature = "live")]
    live: Option<live::LiveView>,
}

impl Output {
    fn error(&self, source: mcap::McapError) -> LogError {
        LogError::Mcap {
            path: self.partial.clone(),
            source,
        }
    }

    /// Writes `message` on `channel_id` at `log_time` ns.
    fn write(
        &mut self,
        channel_id: u16,
        log_time: u64,
        message: &impl prost::Message,
    ) -> Result<(), LogError> {
        self.buffer.clear();
        message
            .encode(&mut self.buffer)
            .expect("a Vec grows to fit any message");
        #[cfg(feature = "live")]
        if let Some(live) = &mut self.live {
            live.publish(channel_id, log_time, &self.buffer);
        }
        self.sequence += 1;
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        let result = self.writer.write_to_known_channel(&header, &self.buffer);
        result.map_err(|e| self.error(e))
    }
}
/// How often the log records the walk: every `data_every` steps for the numeric topics,
/// every `scene_every` steps for `/tf` and the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogRates {
    /// Steps between two records of the numeric topics (>= 1).
    pub data_every: usize,
    /// Steps between two records of `/tf` and the scene (>= 1).
    pub scene_every: usize,
}

impl LogRates {
    /// The rates closest to `data_hz` and `scene_hz` (Hz, > 0) at a time step of
    /// `time_step` s; at most one record a step.
    pub fn from_hz(time_step: f64, data_hz: f64, scene_hz: f64) -> Result<LogRates, SimError> {
        let every = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(((1.0 / value) / time_step).round().max(1.0) as usize)
            } else {
                Err(SimError::BadRate { name, value })
            }
        };
        Ok(LogRates {
            data_every: every("output.log_rate", data_hz)?,
            scene_every: every("output.scene_rate", scene_hz)?,
        })
    }

    /// Whether step `step` (from 1) records anything: each topic records at the end of each
    /// of its intervals, steps `every`, `2 every`, ...
    fn records(&self, step: usize) -> bool {
        step.is_multiple_of(self.data_every) || step.is_multiple_of(self.scene_every)
    }
}

/// An open log.
pub struct WalkLog {
    out: Output,
    path: PathBuf,
    /// A handle on the `.partial` file holding its exclusive lock until after the rename.
    lock: File,
    channels: Channels,
    rates: LogRates,
    steps: usize,
    robot: Robot,
    messages: Messages,
    /// The log's channels, for a live view.
    #[cfg(feature = "live")]
    specs: Vec<ChannelSpec>,
}

impl std::fmt::Debug for WalkLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WalkLog")
            .field("path", &self.path)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

/// The `.partial` file a log is written to before it is complete.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

impl WalkLog {
    /// Opens a log at `path` (written as `<path>.partial` until [`WalkLog::finish`]) for
    /// `robot`, with `config` (the effective configuration, any JSON) as metadata, writing
    /// at `rates`.
    pub fn create(
        path: &Path,
        robot: &Robot,
        config: &Value,
        rates: LogRates,
    ) -> Result<WalkLog, LogError> {
        let partial = partial_path(path);
        let io = |source| LogError::Io {
            path: partial.clone(),
            source,
        };
        // Opened without truncating, so that a walk writing this log now keeps its file: the
        // lock tells the two apart, and is held until the log is renamed into place.
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(&partial)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            // The file is the other walk's: it stays.
            Err(TryLockError::WouldBlock) => return Err(LogError::Busy { path: partial }),
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        // From here the file is this log's: if the log cannot be started, it goes while its
        // lock is still held (by `held`, a handle on the same open file), so that nothing
        // half-written is left.
        let held = match file.try_clone() {
            Ok(held) => held,
            Err(e) => {
                let _ = std::fs::remove_file(&partial);
                return Err(io(e));
            }
        };
        let result = Self::start(file, path, partial.clone(), robot, config, rates);
        if result.is_err() {
            let _ = std::fs::remove_file(&partial);
        }
        drop(held);
        result
    }

    /// Starts the log in `file` (the locked `partial` of `path`): its header, channels,
    /// metadata, the URDF attachment and `/robot_description`.
    fn start(
        file: File,
        path: &Path,
        partial: PathBuf,
        robot: &Robot,
        config: &Value,
        rates: LogRates,
    ) -> Result<WalkLog, LogError> {
        let io = |source| LogError::Io {
            path: partial.clone(),
            source,
        };
        file.set_len(0).map_err(io)?;
        let lock = file.try_clone().map_err(io)?;
        let mcap_error = |source| LogError::Mcap {
            path: partial.clone(),
            source,
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .profile("")
            .create(BufWriter::new(file))
            .map_err(mcap_error)?;
        let (w, mut specs) = (&mut writer, Vec::new());
        let s = &mut specs;
        let channels = (|| {
            Ok::<_, mcap::McapError>(Channels {
                tf: add_channel::<FrameTransforms>(w, s, topics::TF)?,
                scene: add_channel::<SceneUpdate>(w, s, topics::SCENE)?,
                robot_description: add_channel::<RobotDescription>(
                    w,
                    s,
                    topics::ROBOT_DESCRIPTION,
                )?,
                joint_states: add_channel::<JointState>(w, s, topics::JOINT_STATES)?,
                foot_forces: add_channel::<FootForces>(w, s, topics::FOOT_FORCES)?,
                distributor: add_channel::<PredictedForces>(w, s, topics::DISTRIBUTOR)?,
                newton_euler: add_channel::<JointTorques>(w, s, topics::NEWTON_EULER)?,
                base: add_channel::<PoseInFrame>(w, s, topics::BASE)?,
                base_twist: add_channel::<Twist>(w, s, topics::BASE_TWIST)?,
                gait: add_channel::<GaitPhase>(w, s, topics::GAIT)?,
                external_force: add_channel::<ExternalForce>(w, s, topics::EXTERNAL_FORCE)?,
                events: add_channel::<Log>(w, s, topics::EVENTS)?,
            })
        })()
        .map_err(mcap_error)?;
        writer
            .write_metadata(&metadata("config", config))
            .map_err(mcap_error)?;
        writer
            .write_metadata(&metadata("robot", &robot_metadata(robot)))
            .map_err(mcap_error)?;
        writer
            .attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: format!("{}.urdf", robot.name()),
                media_type: "application/xml".into(),
                data: std::borrow::Cow::Borrowed(robot.urdf().as_bytes()),
            })
            .map_err(mcap_error)?;
        let mut log = WalkLog {
            out: Output {
                writer,
                partial,
                sequence: 0,
                buffer: Vec::with_capacity(4096),
                #[cfg(feature = "live")]
                live: None,
            },
            path: path.to_path_buf(),
            lock,
            channels,
            rates,
            steps: 0,
            robot: robot.clone(),
            messages: Messages::new(robot),
            #[cfg(feature = "live")]
            specs,
        };
        log.out
            .write(log.channels.robot_description, 0, &robot_description(robot))?;
        Ok(log)
    }

    /// Serves the log's topics over Foxglove's WebSocket protocol on 127.0.0.1:`port` (0 for
    /// any free port) from now on, as they are written; returns the server's address.
    #[cfg(feature = "live")]
    pub fn serve_live(&mut self, port: u16) -> Result<String, LogError> {
        let mut view = live::LiveView::serve(port, &self.specs, self.channels.robot_description)?;
        view.publish(
            self.channels.robot_description,
            0,
            &prost::Message::encode_to_vec(&robot_description(&self.robot)),
        );
        let url = view.url();
        self.out.live = Some(view);
        Ok(url)
    }

    /// The file the log is written to now (`<path>.partial`).
    pub fn partial(&self) -> &Path {
        &self.out.partial
    }

    /// Drops the log and removes its `.partial` file while its lock is still held, for a
    /// walk that never started: nothing of it stays.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.out.partial);
    }

    /// Writes `/tf` and `/scene` of the state the walk starts from (at its time, 0 for a
    /// walk), so that every frame is known from the log's first instant.
    pub fn write_start(&mut self, start: &Sensors) -> Result<(), LogError> {
        self.write_scene(start, nanos(start.time))
    }

    /// Writes an event of the walk on `/events`, at its time: a fault, a failed re-plan and a
    /// level plan as warnings, the rest as information.
    pub fn write_event(&mut self, event: &WalkEvent) -> Result<(), LogError> {
        use foxglove::messages::log::Level;
        let t = nanos(event.time);
        let level = match event.kind {
            WalkEventKind::Fault(_)
            | WalkEventKind::ReplanFailed(_)
            | WalkEventKind::LevelPlan(_) => Level::Warning,
            _ => Level::Info,
        };
        let message = Log {
            timestamp: stamp(t),
            level: level as i32,
            message: event.to_string(),
            name: "walk".into(),
            ..Default::default()
        };
        self.out.write(self.channels.events, t, &message)
    }

    /// Writes one step of the walk (the topics due at this step, by the log's rates).
    pub fn write(&mut self, sample: &WalkSample) -> Result<(), LogError> {
        self.steps += 1;
        self.write_step(self.steps, sample)
    }

    /// Writes step `step` (from 1) of the walk: the topics due at it.
    fn write_step(&mut self, step: usize, sample: &WalkSample) -> Result<(), LogError> {
        // Record at the end of each interval: steps `every`, `2 every`, ... (the last step of
        // a walk of whole intervals included).
        if step.is_multiple_of(self.rates.scene_every) {
            self.write_scene(&sample.sensors, nanos(sample.sensors.time))?;
        }
        if step.is_multiple_of(self.rates.data_every) {
            self.write_data(sample)?;
        }
        Ok(())
    }

    /// `/tf` and the force arrows of the state `s`, at `t` ns.
    fn write_scene(&mut self, s: &Sensors, t: u64) -> Result<(), LogError> {
        self.messages.set_scene(&self.robot, s, t);
        let (out, m, c) = (&mut self.out, &self.messages, self.channels);
        out.write(c.tf, t, &m.tf)?;
        out.write(c.scene, t, &m.scene)
    }

    /// The numeric topics of one step.
    fn write_data(&mut self, sample: &WalkSample) -> Result<(), LogError> {
        self.messages.set_data(sample);
        let t = nanos(sample.sensors.time);
        let (out, m, c) = (&mut self.out, &self.messages, self.channels);
        out.write(c.joint_states, t, &m.joint_states)?;
        if sample.newton_euler_torque.is_some() {
            out.write(c.newton_euler, t, &m.newton_euler)?;
        }
        out.write(c.foot_forces, t, &m.foot_forces)?;
        out.write(c.distributor, t, &m.distributor)?;
        out.write(c.base, t, &m.base)?;
        out.write(c.base_twist, t, &m.base_twist)?;
        out.write(c.gait, t, &m.gait)?;
        out.write(c.external_force, t, &m.external_force)
    }

    /// Ends the log: writes `outcome` (the summary, or the error that stopped the walk) as
    /// the `summary` metadata record, the MCAP summary section, and renames the file into
    /// place. Returns the final path.
    pub fn finish(mut self, outcome: &Value) -> Result<PathBuf, LogError> {
        let out = &mut self.out;
        out.writer
            .write_metadata(&metadata("summary", outcome))
            .map_err(|e| out.error(e))?;
        out.writer.finish().map_err(|e| out.error(e))?;
        drop(self.out.writer);
        std::fs::rename(&self.out.partial, &self.path).map_err(|source| LogError::Io {
            path: self.path.clone(),
            source,
        })?;
        drop(self.lock);
        Ok(self.path)
    }
}

/// `/robot_description`: the robot's URDF.
fn robot_description(robot: &Robot) -> RobotDescription {
    RobotDescription {
        data: robot.urdf().to_string(),
    }
}

/// A metadata record `name` holding `value` as JSON under the one key `json`.
fn metadata(name: &str, value: &Value) -> Metadata {
    Metadata {
        name: name.into(),
        metadata: BTreeMap::from([(
            "json".to_string(),
            serde_json::to_string(value).expect("a JSON value serializes"),
        )]),
    }
}

/// The robot's parameters, for the `robot` metadata record.
fn robot_metadata(robot: &Robot) -> Value {
    let legs: Vec<Value> = robot
        .legs()
        .iter()
        .map(|leg| {
            json!({
                "leg": leg.id.number(),
                "name": leg.id.to_string(),
                "hip_position": [leg.hip_position.x, leg.hip_position.y, leg.hip_position.z],
                "hip_yaw": leg.hip_yaw,
                "lengths": [leg.lengths.coxa, leg.lengths.femur, leg.lengths.tibia],
                "masses": leg.links.iter().map(|l| l.inertial.mass).collect::<Vec<_>>(),
                "joints": leg.joints.iter().map(|j| json!({
                    "name": j.name, "lower": j.limits.lower, "upper": j.limits.upper,
                    "effort": j.limits.effort, "velocity": j.limits.velocity})).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "name": robot.name(),
        "total_mass": robot.total_mass(),
        "body_mass": robot.base().inertial.mass,
        "joint_names": robot.legs().iter().flat_map(|l| l.joints.iter().map(|j| j.name.clone())).collect::<Vec<_>>(),
        "legs": legs,
    })
}

/// Steps handed to the log's thread at a time: one wake-up of the thread per batch, not per
/// step.
const BATCH: usize = 100;
/// Batches in flight between the simulation and the log's thread (1 s of a 1 kHz walk).
const QUEUE: usize = 10;

/// What the log's thread is handed.
#[derive(Debug)]
// Steps are nearly all of the traffic: boxing them would allocate for each one.
#[allow(clippy::large_enum_variant)]
enum Entry {
    /// A step: its number (from 1) and sample.
    Step(usize, WalkSample),
    /// An event of the walk.
    Event(WalkEvent),
    /// The state the walk starts from.
    Start(Sensors),
}

/// Entries queued for the log's thread.
type Batch = Vec<Entry>;

/// A [`WalkLog`] written on a thread of its own, so that encoding and compression run beside
/// the simulation instead of inside its loop. Only the steps that record something are
/// queued, in batches whose buffers come back for reuse: after the first few, queueing a step
/// allocates nothing.
#[derive(Debug)]
pub struct BackgroundLog {
    rates: LogRates,
    steps: usize,
    /// Entries handed over at a time.
    batch_size: usize,
    batch: Batch,
    sender: Option<std::sync::mpsc::SyncSender<Batch>>,
    recycled: std::sync::mpsc::Receiver<Batch>,
    worker: Option<std::thread::JoinHandle<Result<WalkLog, LogError>>>,
    partial: PathBuf,
}

impl BackgroundLog {
    /// Moves `log` to a new thread that writes the steps it is sent: in batches, or one by
    /// one when it is served live, so that a viewer sees each step as it is simulated.
    pub fn spawn(mut log: WalkLog) -> BackgroundLog {
        let (partial, rates) = (log.out.partial.clone(), log.rates);
        #[cfg(feature = "live")]
        let batch_size = if log.out.live.is_some() { 1 } else { BATCH };
        #[cfg(not(feature = "live"))]
        let batch_size = BATCH;
        let (sender, receiver) = std::sync::mpsc::sync_channel::<Batch>(QUEUE);
        let (give_back, recycled) = std::sync::mpsc::channel();
        let worker = std::thread::spawn(move || {
            for mut batch in receiver {
                for entry in &batch {
                    match entry {
                        Entry::Step(step, sample) => log.write_step(*step, sample)?,
                        Entry::Event(event) => log.write_event(event)?,
                        Entry::Start(start) => log.write_start(start)?,
                    }
                }
                batch.clear();
                // The simulation may have finished and gone: then the buffer is dropped.
                let _ = give_back.send(batch);
            }
            Ok(log)
        });
        BackgroundLog {
            rates,
            steps: 0,
            batch_size,
            batch: Vec::with_capacity(batch_size),
            sender: Some(sender),
            recycled,
            worker: Some(worker),
            partial,
        }
    }

    fn send_batch(&mut self) -> bool {
        let next = self
            .recycled
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(self.batch_size));
        let batch = std::mem::replace(&mut self.batch, next);
        self.sender
            .as_ref()
            .is_some_and(|sender| sender.send(batch).is_ok())
    }

    /// Queues one step for the log. False when the log's thread has stopped on an error,
    /// which [`BackgroundLog::finish`] then returns.
    pub fn write(&mut self, sample: &WalkSample) -> bool {
        self.write_at(self.steps + 1, sample)
    }

    /// Queues step `step` (from 1, after the last one queued; steps between them are not
    /// logged, and the rates count them), for a walk logged at some of its steps. False as
    /// for [`BackgroundLog::write`].
    pub fn write_at(&mut self, step: usize, sample: &WalkSample) -> bool {
        debug_assert!(step > self.steps, "steps are queued in order");
        self.steps = step;
        if !self.rates.records(step) {
            return true;
        }
        self.batch.push(Entry::Step(step, *sample));
        self.batch.len() < self.batch_size || self.send_batch()
    }

    /// Queues the state the walk starts from (written as [`WalkLog::write_start`] does). False
    /// as for [`BackgroundLog::write`].
    pub fn start(&mut self, start: &Sensors) -> bool {
        self.batch.push(Entry::Start(*start));
        self.batch.len() < self.batch_size || self.send_batch()
    }

    /// Queues an event of the walk for the log (written with the next batch). False as for
    /// [`BackgroundLog::write`].
    pub fn event(&mut self, event: &WalkEvent) -> bool {
        self.batch.push(Entry::Event(event.clone()));
        self.batch.len() < self.batch_size || self.send_batch()
    }

    /// Stops the log and removes its `.partial` file, for a walk that never started: nothing
    /// of it stays. The file goes while its lock is still held.
    pub fn abandon(mut self) {
        drop(self.sender.take());
        let log = self.worker.take().map(std::thread::JoinHandle::join);
        let _ = std::fs::remove_file(&self.partial);
        drop(log);
    }

    /// Waits for every queued step to be written, then ends the log as
    /// [`WalkLog::finish`] does.
    pub fn finish(mut self, outcome: &Value) -> Result<PathBuf, LogError> {
        if !self.batch.is_empty() {
            self.send_batch();
        }
        drop(self.sender.take());
        let worker = self.worker.take().expect("finish runs once");
        let log = worker.join().map_err(|_| LogError::Io {
            path: self.partial.clone(),
            source: std::io::Error::other("the log's thread panicked"),
        })??;
        log.finish(outcome)
    }
}
