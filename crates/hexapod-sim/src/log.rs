//! The walk's MCAP log, in Foxglove's well-known schemas (JSON encoding), so that the file
//! opens in Foxglove with nothing to set up.
//!
//! Topics (`log_time` is the simulated time in nanoseconds, from 0 at the start of the walk):
//!
//! | topic | schema | rate |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms`: world to base, and every joint frame | scene rate |
//! | `/scene` | `foxglove.SceneUpdate`: the robot's boxes and feet (once), force arrows | scene rate |
//! | `/robot_description` | `hexapod.RobotDescription`: the URDF (also an attachment) | once |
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
//! are `f32`.
//!
//! Metadata records: `config` (the effective configuration), `robot` (mass, legs, limits),
//! and at the end `summary` (the walk's figures of merit, or the error that stopped it).
//!
//! The file is written as `<path>.partial` and renamed to `<path>` when finished, so an
//! existing log is never half-overwritten; the `.partial` file is locked while it is written,
//! so a second walk on the same path is refused. A run killed outright leaves the `.partial`
//! file, whose complete chunks a reader that streams it recovers
//! ([`crate::log_reader`]; not one that starts from the summary at the end).

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use hexapod_kin::{NUM_JOINTS, NUM_LEGS, Robot};
use mcap::records::{MessageHeader, Metadata};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::{Value, json};
use thiserror::Error;

use crate::SimError;
use crate::recovery::{WalkEvent, WalkEventKind};
use crate::rollout::WalkSample;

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

/// A time stamp in Foxglove's `{sec, nsec}` form.
#[derive(Debug, Clone, Copy, Serialize)]
struct Time {
    sec: u64,
    nsec: u32,
}

impl Time {
    fn from_nanos(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// Logged numbers are `f32`: seven significant digits, half the bytes of `f64`'s seventeen.
#[derive(Debug, Clone, Copy, Serialize)]
struct Vec3 {
    x: f32,
    y: f32,
    z: f32,
}

impl From<&Vector3<f64>> for Vec3 {
    fn from(v: &Vector3<f64>) -> Self {
        Self {
            x: v.x as f32,
            y: v.y as f32,
            z: v.z as f32,
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
struct Quat {
    x: f32,
    y: f32,
    z: f32,
    w: f32,
}

impl From<&UnitQuaternion<f64>> for Quat {
    fn from(q: &UnitQuaternion<f64>) -> Self {
        Self {
            x: q.i as f32,
            y: q.j as f32,
            z: q.k as f32,
            w: q.w as f32,
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
struct PoseMsg {
    position: Vec3,
    orientation: Quat,
}

impl From<&Isometry3<f64>> for PoseMsg {
    fn from(p: &Isometry3<f64>) -> Self {
        Self {
            position: (&p.translation.vector).into(),
            orientation: (&p.rotation).into(),
        }
    }
}

#[derive(Debug, Serialize)]
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'a str,
    child_frame_id: &'a str,
    translation: Vec3,
    rotation: Quat,
}

#[derive(Debug, Serialize)]
struct FrameTransforms<'a> {
    transforms: &'a [FrameTransform<'a>],
}

/// Joint values in `f32`, leg-major (the names are in the `robot` metadata record).
type Joints = [f32; NUM_JOINTS];

fn joints(v: &hexapod_kin::JointVector) -> Joints {
    std::array::from_fn(|j| v[j] as f32)
}

#[derive(Debug, Serialize)]
struct JointState {
    timestamp: Time,
    position: Joints,
    velocity: Joints,
    effort: Joints,
    target: Joints,
    feedforward: Joints,
}

#[derive(Debug, Serialize)]
struct JointTorques {
    timestamp: Time,
    effort: Joints,
}

/// A foot's measured ground force: its normal and friction parts (world frame, N).
#[derive(Debug, Serialize)]
struct FootForce {
    contact: bool,
    normal: Vec3,
    friction: Vec3,
}

#[derive(Debug, Serialize)]
struct FootForces {
    timestamp: Time,
    feet: [FootForce; NUM_LEGS],
}

/// The distributor's predicted ground forces (world frame, N), when it found some.
#[derive(Debug, Serialize)]
struct PredictedForces {
    timestamp: Time,
    available: bool,
    forces: [Vec3; NUM_LEGS],
}

#[derive(Debug, Serialize)]
struct PoseInFrame {
    timestamp: Time,
    frame_id: &'static str,
    pose: PoseMsg,
}

#[derive(Debug, Serialize)]
struct Twist {
    timestamp: Time,
    frame_id: &'static str,
    linear: Vec3,
    angular: Vec3,
}

#[derive(Debug, Serialize)]
struct GaitPhase {
    timestamp: Time,
    cycle_phase: f32,
    stance: [bool; NUM_LEGS],
    planned_position: Vec3,
}

#[derive(Debug, Serialize)]
struct ExternalForce {
    timestamp: Time,
    frame_id: &'static str,
    force: Vec3,
}

/// JSON Schema pieces for Foxglove's types, written from its documented message fields.
mod schema {
    use serde_json::{Value, json};

    pub fn number() -> Value {
        json!({"type": "number"})
    }
    pub fn time() -> Value {
        json!({"type": "object", "title": "time", "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}}})
    }
    pub fn vector3(title: &str) -> Value {
        json!({"title": title, "type": "object", "properties": {
            "x": number(), "y": number(), "z": number()}})
    }
    pub fn quaternion() -> Value {
        json!({"title": "foxglove.Quaternion", "type": "object", "properties": {
            "x": number(), "y": number(), "z": number(), "w": number()}})
    }
    pub fn pose() -> Value {
        json!({"title": "foxglove.Pose", "type": "object", "properties": {
            "position": vector3("foxglove.Vector3"), "orientation": quaternion()}})
    }
    pub fn color() -> Value {
        json!({"title": "foxglove.Color", "type": "object", "properties": {
            "r": number(), "g": number(), "b": number(), "a": number()}})
    }
    pub fn array(items: Value) -> Value {
        json!({"type": "array", "items": items})
    }
    pub fn object(title: &str, properties: Value) -> Value {
        json!({"title": title, "type": "object", "properties": properties})
    }
    pub fn string() -> Value {
        json!({"type": "string"})
    }
    pub fn boolean() -> Value {
        json!({"type": "boolean"})
    }
    pub fn numbers() -> Value {
        array(number())
    }
}

fn frame_transforms_schema() -> Value {
    use schema::*;
    object(
        "foxglove.FrameTransforms",
        json!({"transforms": array(object("foxglove.FrameTransform", json!({
            "timestamp": time(), "parent_frame_id": string(), "child_frame_id": string(),
            "translation": vector3("foxglove.Vector3"), "rotation": quaternion()})))}),
    )
}

fn scene_update_schema() -> Value {
    use schema::*;
    let sized = |title: &str| {
        object(
            title,
            json!({"pose": pose(), "size": vector3("foxglove.Vector3"), "color": color()}),
        )
    };
    let arrow = object(
        "foxglove.ArrowPrimitive",
        json!({"pose": pose(), "shaft_length": number(), "shaft_diameter": number(),
               "head_length": number(), "head_diameter": number(), "color": color()}),
    );
    let duration = json!({"type": "object", "title": "duration", "properties": {
        "sec": {"type": "integer"}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}}});
    let entity = object(
        "foxglove.SceneEntity",
        json!({"timestamp": time(), "frame_id": string(), "id": string(), "lifetime": duration,
               "frame_locked": boolean(), "arrows": array(arrow),
               "cubes": array(sized("foxglove.CubePrimitive")),
               "spheres": array(sized("foxglove.SpherePrimitive"))}),
    );
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        json!({"timestamp": time(), "type": {"type": "integer"}, "id": string()}),
    );
    object(
        "foxglove.SceneUpdate",
        json!({"deletions": array(deletion), "entities": array(entity)}),
    )
}

fn pose_in_frame_schema() -> Value {
    use schema::*;
    object(
        "foxglove.PoseInFrame",
        json!({"timestamp": time(), "frame_id": string(), "pose": pose()}),
    )
}

fn joint_state_schema() -> Value {
    use schema::*;
    object(
        "hexapod.JointState",
        json!({"timestamp": time(), "position": numbers(), "velocity": numbers(),
               "effort": numbers(), "target": numbers(), "feedforward": numbers()}),
    )
}

fn joint_torques_schema() -> Value {
    use schema::*;
    object(
        "hexapod.JointTorques",
        json!({"timestamp": time(), "effort": numbers()}),
    )
}

fn foot_forces_schema() -> Value {
    use schema::*;
    let v = || vector3("foxglove.Vector3");
    let foot = object(
        "hexapod.FootForce",
        json!({"contact": boolean(), "normal": v(), "friction": v()}),
    );
    object(
        "hexapod.FootForces",
        json!({"timestamp": time(), "feet": array(foot)}),
    )
}

fn predicted_forces_schema() -> Value {
    use schema::*;
    object(
        "hexapod.PredictedForces",
        json!({"timestamp": time(), "available": boolean(),
               "forces": array(vector3("foxglove.Vector3"))}),
    )
}

fn twist_schema() -> Value {
    use schema::*;
    object(
        "hexapod.Twist",
        json!({"timestamp": time(), "frame_id": string(),
               "linear": vector3("foxglove.Vector3"), "angular": vector3("foxglove.Vector3")}),
    )
}

fn gait_schema() -> Value {
    use schema::*;
    object(
        "hexapod.GaitPhase",
        json!({"timestamp": time(), "cycle_phase": number(), "stance": array(boolean()),
               "planned_position": vector3("foxglove.Vector3")}),
    )
}

fn external_force_schema() -> Value {
    use schema::*;
    object(
        "hexapod.ExternalForce",
        json!({"timestamp": time(), "frame_id": string(), "force": vector3("foxglove.Vector3")}),
    )
}

/// Foxglove's `foxglove.Log` (its Log panel lists these).
fn log_schema() -> Value {
    use schema::*;
    object(
        "foxglove.Log",
        json!({"timestamp": time(), "level": {"type": "integer"}, "message": string(),
               "name": string(), "file": string(), "line": {"type": "integer"}}),
    )
}

fn robot_description_schema() -> Value {
    use schema::*;
    object("hexapod.RobotDescription", json!({"data": string()}))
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

/// The link frame names of each leg (URDF link names): coxa, femur, tibia, foot.
fn frame_names(robot: &Robot) -> Vec<[String; 4]> {
    robot
        .legs()
        .iter()
        .map(|leg| {
            let [coxa, femur, tibia] = &leg.links;
            [
                coxa.name.clone(),
                femur.name.clone(),
                tibia.name.clone(),
                leg.foot_name.clone(),
            ]
        })
        .collect()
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
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    partial: PathBuf,
    /// A handle on the `.partial` file holding its exclusive lock until after the rename.
    lock: File,
    channels: Channels,
    sequence: u32,
    rates: LogRates,
    steps: usize,
    robot: Robot,
    frames: Vec<[String; 4]>,
    buffer: Vec<u8>,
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
            Err(TryLockError::WouldBlock) => return Err(LogError::Busy { path: partial }),
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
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
        let mut channel = |topic: &str, schema: Value| -> Result<u16, LogError> {
            let title = schema["title"].as_str().unwrap_or(topic).to_string();
            let text = serde_json::to_vec(&schema).expect("a JSON value serializes");
            let schema_id = writer
                .add_schema(&title, "jsonschema", &text)
                .map_err(mcap_error)?;
            writer
                .add_channel(schema_id, topic, "json", &BTreeMap::new())
                .map_err(mcap_error)
        };
        let channels = Channels {
            tf: channel(topics::TF, frame_transforms_schema())?,
            scene: channel(topics::SCENE, scene_update_schema())?,
            robot_description: channel(topics::ROBOT_DESCRIPTION, robot_description_schema())?,
            joint_states: channel(topics::JOINT_STATES, joint_state_schema())?,
            foot_forces: channel(topics::FOOT_FORCES, foot_forces_schema())?,
            distributor: channel(topics::DISTRIBUTOR, predicted_forces_schema())?,
            newton_euler: channel(topics::NEWTON_EULER, joint_torques_schema())?,
            base: channel(topics::BASE, pose_in_frame_schema())?,
            base_twist: channel(topics::BASE_TWIST, twist_schema())?,
            gait: channel(topics::GAIT, gait_schema())?,
            external_force: channel(topics::EXTERNAL_FORCE, external_force_schema())?,
            events: channel(topics::EVENTS, log_schema())?,
        };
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
            writer,
            path: path.to_path_buf(),
            partial,
            lock,
            channels,
            sequence: 0,
            rates,
            steps: 0,
            robot: robot.clone(),
            frames: frame_names(robot),
            buffer: Vec::with_capacity(4096),
        };
        log.write_json(
            log.channels.robot_description,
            0,
            &json!({"data": robot.urdf()}),
        )?;
        let geometry = log.robot_geometry();
        log.write_json(log.channels.scene, 0, &geometry)?;
        Ok(log)
    }

    /// The file the log is written to now (`<path>.partial`).
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    fn mcap_error(&self, source: mcap::McapError) -> LogError {
        LogError::Mcap {
            path: self.partial.clone(),
            source,
        }
    }

    fn write_buffer(&mut self, channel_id: u16, log_time: u64) -> Result<(), LogError> {
        self.sequence += 1;
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        let result = self.writer.write_to_known_channel(&header, &self.buffer);
        result.map_err(|e| self.mcap_error(e))
    }

    fn write_json<T: Serialize>(
        &mut self,
        channel_id: u16,
        log_time: u64,
        message: &T,
    ) -> Result<(), LogError> {
        self.buffer.clear();
        serde_json::to_writer(&mut self.buffer, message).expect("the messages serialize");
        self.write_buffer(channel_id, log_time)
    }

    /// The robot's boxes and foot spheres as scene entities locked to their link frames.
    fn robot_geometry(&self) -> Value {
        let grey = json!({"r": 0.6, "g": 0.6, "b": 0.65, "a": 1.0});
        let identity = json!({"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                              "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}});
        let mut entities = vec![json!({
            "timestamp": Time::from_nanos(0), "frame_id": "base_link", "id": "body",
            "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true, "arrows": [], "spheres": [],
            "cubes": [{"pose": identity, "size": {"x": 0.24, "y": 0.20, "z": 0.04}, "color": grey}]
        })];
        for (leg, names) in self.robot.legs().iter().zip(&self.frames) {
            for (k, link) in leg.links.iter().enumerate() {
                let length = match k {
                    0 => leg.lengths.coxa,
                    1 => leg.lengths.femur,
                    _ => leg.lengths.tibia,
                };
                entities.push(json!({
                    "timestamp": Time::from_nanos(0), "frame_id": names[k],
                    "id": link.name, "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true,
                    "arrows": [], "spheres": [],
                    "cubes": [{"pose": {"position": {"x": length / 2.0, "y": 0.0, "z": 0.0},
                                        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                               "size": {"x": length, "y": 0.02, "z": 0.02}, "color": grey}]
                }));
            }
            entities.push(json!({
                "timestamp": Time::from_nanos(0), "frame_id": names[3], "id": names[3],
                "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true,
                "arrows": [], "cubes": [],
                "spheres": [{"pose": identity, "size": {"x": 0.02, "y": 0.02, "z": 0.02},
                             "color": {"r": 0.2, "g": 0.2, "b": 0.2, "a": 1.0}}]
            }));
        }
        json!({"deletions": [], "entities": entities})
    }

    /// Writes an event of the walk on `/events`, at its time: a fault as a warning (level 3),
    /// the rest as information (level 2).
    pub fn write_event(&mut self, event: &WalkEvent) -> Result<(), LogError> {
        let t = (event.time * 1e9).round() as u64;
        let level = match event.kind {
            WalkEventKind::Fault(_)
            | WalkEventKind::ReplanFailed(_)
            | WalkEventKind::LevelPlan(_) => 3,
            _ => 2,
        };
        let message = json!({"timestamp": Time::from_nanos(t), "level": level,
                             "message": event.to_string(), "name": "walk", "file": "", "line": 0});
        self.write_json(self.channels.events, t, &message)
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
            let s = &sample.sensors;
            let base = Isometry3::from_parts(s.base_position.into(), s.base_orientation);
            self.write_scene(sample, (s.time * 1e9).round() as u64, &base)?;
        }
        if step.is_multiple_of(self.rates.data_every) {
            self.write_data(sample)?;
        }
        Ok(())
    }

    /// The numeric topics of one step.
    fn write_data(&mut self, sample: &WalkSample) -> Result<(), LogError> {
        let s = &sample.sensors;
        let t = (s.time * 1e9).round() as u64;
        let stamp = Time::from_nanos(t);
        let channels = self.channels;
        self.write_json(
            channels.joint_states,
            t,
            &JointState {
                timestamp: stamp,
                position: joints(&s.q),
                velocity: joints(&s.dq),
                effort: joints(&s.torque),
                target: joints(&sample.target),
                feedforward: joints(&sample.feedforward),
            },
        )?;
        if let Some(tau) = &sample.newton_euler_torque {
            self.write_json(
                channels.newton_euler,
                t,
                &JointTorques {
                    timestamp: stamp,
                    effort: joints(tau),
                },
            )?;
        }

        self.write_json(
            channels.foot_forces,
            t,
            &FootForces {
                timestamp: stamp,
                feet: s.feet.map(|f| FootForce {
                    contact: f.in_contact,
                    normal: (&f.normal_force).into(),
                    friction: (&f.friction_force).into(),
                }),
            },
        )?;
        let predicted = sample.predicted_forces;
        let zero = Vector3::zeros();
        self.write_json(
            channels.distributor,
            t,
            &PredictedForces {
                timestamp: stamp,
                available: predicted.is_some(),
                forces: std::array::from_fn(|i| (&predicted.map_or(zero, |p| p[i])).into()),
            },
        )?;

        let base = Isometry3::from_parts(s.base_position.into(), s.base_orientation);
        self.write_json(
            channels.base,
            t,
            &PoseInFrame {
                timestamp: stamp,
                frame_id: "world",
                pose: (&base).into(),
            },
        )?;
        self.write_json(
            channels.base_twist,
            t,
            &Twist {
                timestamp: stamp,
                frame_id: "world",
                linear: (&s.base_linear_velocity).into(),
                angular: (&s.base_angular_velocity).into(),
            },
        )?;
        self.write_json(
            channels.gait,
            t,
            &GaitPhase {
                timestamp: stamp,
                cycle_phase: sample.cycle_phase as f32,
                stance: sample.stance,
                planned_position: (&sample.planned_position).into(),
            },
        )?;
        self.write_json(
            channels.external_force,
            t,
            &ExternalForce {
                timestamp: stamp,
                frame_id: "world",
                force: (&sample.external_force).into(),
            },
        )?;
        Ok(())
    }

    /// `/tf` and the force arrows of one step.
    fn write_scene(
        &mut self,
        sample: &WalkSample,
        t: u64,
        base: &Isometry3<f64>,
    ) -> Result<(), LogError> {
        let s = &sample.sensors;
        let stamp = Time::from_nanos(t);
        fn transform<'n>(
            timestamp: Time,
            parent: &'n str,
            child: &'n str,
            pose: &Isometry3<f64>,
        ) -> FrameTransform<'n> {
            FrameTransform {
                timestamp,
                parent_frame_id: parent,
                child_frame_id: child,
                translation: (&pose.translation.vector).into(),
                rotation: (&pose.rotation).into(),
            }
        }
        let mut message = Vec::with_capacity(1 + 4 * NUM_LEGS);
        message.push(transform(stamp, "world", "base_link", base));
        for (leg, names) in self.robot.legs().iter().zip(&self.frames) {
            let q = s.q.fixed_rows::<3>(3 * leg.id.index()).into_owned();
            let links = leg.link_frames(&q);
            let mut parent = Isometry3::identity();
            let mut parent_name = "base_link";
            for (k, frame) in links.iter().enumerate() {
                message.push(transform(
                    stamp,
                    parent_name,
                    &names[k],
                    &(parent.inverse() * frame),
                ));
                parent = *frame;
                parent_name = &names[k];
            }
        }
        self.buffer.clear();
        serde_json::to_writer(
            &mut self.buffer,
            &FrameTransforms {
                transforms: &message,
            },
        )
        .expect("the messages serialize");
        drop(message);
        self.write_buffer(self.channels.tf, t)?;

        // One arrow per loaded foot, from the contact point along the ground's force, 1 cm
        // per newton.
        let arrows: Vec<Value> = s
            .feet
            .iter()
            .filter(|f| f.in_contact && f.force().norm() > 1e-6)
            .map(|f| {
                let force = f.force();
                let along =
                    UnitQuaternion::rotation_between(&Vector3::x(), &force).unwrap_or_else(|| {
                        UnitQuaternion::from_euler_angles(0.0, -std::f64::consts::FRAC_PI_2, 0.0)
                    });
                let pose = Isometry3::from_parts(f.contact_point.into(), along);
                json!({"pose": PoseMsg::from(&pose), "shaft_length": 0.01 * force.norm(),
                       "shaft_diameter": 0.004, "head_length": 0.01, "head_diameter": 0.008,
                       "color": {"r": 0.9, "g": 0.3, "b": 0.1, "a": 1.0}})
            })
            .collect();
        let update = json!({"deletions": [], "entities": [{
            "timestamp": stamp, "frame_id": "world", "id": "foot_forces",
            "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "arrows": arrows,
            "cubes": [], "spheres": []}]});
        self.write_json(self.channels.scene, t, &update)
    }

    /// Ends the log: writes `outcome` (the summary, or the error that stopped the walk) as
    /// the `summary` metadata record, the MCAP summary section, and renames the file into
    /// place. Returns the final path.
    pub fn finish(mut self, outcome: &Value) -> Result<PathBuf, LogError> {
        self.writer
            .write_metadata(&metadata("summary", outcome))
            .map_err(|e| self.mcap_error(e))?;
        self.writer.finish().map_err(|e| self.mcap_error(e))?;
        drop(self.writer);
        std::fs::rename(&self.partial, &self.path).map_err(|source| LogError::Io {
            path: self.path.clone(),
            source,
        })?;
        drop(self.lock);
        Ok(self.path)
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
    batch: Batch,
    sender: Option<std::sync::mpsc::SyncSender<Batch>>,
    recycled: std::sync::mpsc::Receiver<Batch>,
    worker: Option<std::thread::JoinHandle<Result<WalkLog, LogError>>>,
    partial: PathBuf,
}

impl BackgroundLog {
    /// Moves `log` to a new thread that writes the steps it is sent.
    pub fn spawn(mut log: WalkLog) -> BackgroundLog {
        let (partial, rates) = (log.partial.clone(), log.rates);
        let (sender, receiver) = std::sync::mpsc::sync_channel::<Batch>(QUEUE);
        let (give_back, recycled) = std::sync::mpsc::channel();
        let worker = std::thread::spawn(move || {
            for mut batch in receiver {
                for entry in &batch {
                    match entry {
                        Entry::Step(step, sample) => log.write_step(*step, sample)?,
                        Entry::Event(event) => log.write_event(event)?,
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
            batch: Vec::with_capacity(BATCH),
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
            .unwrap_or_else(|_| Vec::with_capacity(BATCH));
        let batch = std::mem::replace(&mut self.batch, next);
        self.sender
            .as_ref()
            .is_some_and(|sender| sender.send(batch).is_ok())
    }

    /// Queues one step for the log. False when the log's thread has stopped on an error,
    /// which [`BackgroundLog::finish`] then returns.
    pub fn write(&mut self, sample: &WalkSample) -> bool {
        self.steps += 1;
        if !self.rates.records(self.steps) {
            return true;
        }
        self.batch.push(Entry::Step(self.steps, *sample));
        self.batch.len() < BATCH || self.send_batch()
    }

    /// Queues an event of the walk for the log (written with the next batch). False as for
    /// [`BackgroundLog::write`].
    pub fn event(&mut self, event: &WalkEvent) -> bool {
        self.batch.push(Entry::Event(event.clone()));
        self.batch.len() < BATCH || self.send_batch()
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
