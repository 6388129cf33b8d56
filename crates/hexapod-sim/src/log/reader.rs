//! Reading back the MCAP log of `walk` ([`crate::log`]): its per-step topics as columns in
//! the layout of a rollout's (Python's `read_log` makes them numpy arrays), its metadata
//! records and its URDF.
//!
//! The file is read from start to end by the `mcap` crate's streaming reader
//! ([`mcap::sans_io::LinearReader`]), never through the summary section at the end, so the
//! `.partial` file of a killed run reads too: up to its last complete chunk (each chunk's CRC
//! is checked before any of its records is used; the chunk being written has the writer's
//! placeholder header, so a file without the end magic ends there). Lengths read from the file
//! allocate at most [`MAX_INFLATION`] times its size, so a damaged or hostile file is an error,
//! never an abort.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{ErrorKind, Read, Seek, SeekFrom};
use std::path::Path;

use foxglove::messages::{PoseInFrame, Vector3};
use hexapod_kin::{NUM_JOINTS, NUM_LEGS};
use mcap::McapError;
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::log::messages::{
    FootForces, GaitPhase, JointState, JointTorques, PredictedForces, Twist,
};
use crate::log::topics;

/// How a message of a topic becomes a row: its fields of [`FIELDS`], in their order there,
/// appended as numbers (bools as 0 and 1).
type Parse = fn(&[u8], &mut Vec<f64>) -> Result<(), String>;

/// The per-step topics read, with whether every logged step has one (`/newton_euler` is
/// missing at the steps without the check).
const TOPICS: [(&str, bool, Parse); 7] = [
    (topics::JOINT_STATES, true, joint_state),
    (topics::FOOT_FORCES, true, foot_forces),
    (topics::BASE, true, base_pose),
    (topics::BASE_TWIST, true, base_twist),
    (topics::NEWTON_EULER, false, joint_torques),
    (topics::DISTRIBUTOR, true, predicted_forces),
    (topics::GAIT, true, gait_phase),
];

/// The columns of a [`LogSeries`] after `time`, in the order of a rollout's fields: the name,
/// the index of the topic in `TOPICS`, the shape of a row and whether it is bool (read as 0
/// and 1).
pub const FIELDS: [(&str, usize, &[usize], bool); 17] = [
    ("q", 0, &[NUM_JOINTS], false),
    ("dq", 0, &[NUM_JOINTS], false),
    ("torque", 0, &[NUM_JOINTS], false),
    ("normal_force", 1, &[NUM_LEGS, 3], false),
    ("friction_force", 1, &[NUM_LEGS, 3], false),
    ("contact", 1, &[NUM_LEGS], true),
    ("base_position", 2, &[3], false),
    ("base_orientation", 2, &[4], false),
    ("base_linear_velocity", 3, &[3], false),
    ("base_angular_velocity", 3, &[3], false),
    ("target", 0, &[NUM_JOINTS], false),
    ("feedforward", 0, &[NUM_JOINTS], false),
    ("newton_euler_torque", 4, &[NUM_JOINTS], false),
    ("predicted_force", 5, &[NUM_LEGS, 3], false),
    ("stance", 6, &[NUM_LEGS], true),
    ("cycle_phase", 6, &[], false),
    ("planned_position", 6, &[3], false),
];

/// The metadata records read, each a JSON document under the key `json`.
pub const METADATA: [&str; 3] = ["config", "robot", "summary"];

/// The number of values in a row of `shape`.
fn size(shape: &[usize]) -> usize {
    shape.iter().product()
}

// ------------------------------------------------------------------------------- messages

/// The protobuf message `data`.
fn decode<M: prost::Message + Default>(data: &[u8]) -> Result<M, String> {
    M::decode(data).map_err(|e| format!("not a {}: {e}", std::any::type_name::<M>()))
}

/// The `n` values of the array `key`.
fn exactly<'a, T>(values: &'a [T], key: &str, n: usize) -> Result<&'a [T], String> {
    if values.len() == n {
        Ok(values)
    } else {
        Err(format!("`{key}` has {} values, not {n}", values.len()))
    }
}

/// The array of `n` numbers `key`.
fn numbers(values: &[f32], key: &str, n: usize, out: &mut Vec<f64>) -> Result<(), String> {
    out.extend(exactly(values, key, n)?.iter().map(|&x| f64::from(x)));
    Ok(())
}

/// A vector's x, y, z (all zero when the message leaves it out, as protobuf does for zeros).
fn vector(v: &Option<Vector3>, out: &mut Vec<f64>) {
    let v = v.unwrap_or_default();
    out.extend([v.x, v.y, v.z]);
}

/// `hexapod.JointState`: position, velocity, effort (the torque), target, feedforward.
fn joint_state(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: JointState = decode(data)?;
    numbers(&m.position, "position", NUM_JOINTS, out)?;
    numbers(&m.velocity, "velocity", NUM_JOINTS, out)?;
    numbers(&m.effort, "effort", NUM_JOINTS, out)?;
    numbers(&m.target, "target", NUM_JOINTS, out)?;
    numbers(&m.feedforward, "feedforward", NUM_JOINTS, out)
}

/// `hexapod.JointTorques`: the Newton-Euler torques.
fn joint_torques(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: JointTorques = decode(data)?;
    numbers(&m.effort, "effort", NUM_JOINTS, out)
}

/// `hexapod.FootForces`: the normal forces, the friction forces, the contacts.
fn foot_forces(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: FootForces = decode(data)?;
    let feet = exactly(&m.feet, "feet", NUM_LEGS)?;
    feet.iter().for_each(|f| vector(&f.normal, out));
    feet.iter().for_each(|f| vector(&f.friction, out));
    out.extend(feet.iter().map(|f| f64::from(u8::from(f.contact))));
    Ok(())
}

/// `foxglove.PoseInFrame`: the base position and orientation (x, y, z, w).
fn base_pose(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: PoseInFrame = decode(data)?;
    let pose = m.pose.unwrap_or_default();
    vector(&pose.position, out);
    let q = pose.orientation.unwrap_or_default();
    out.extend([q.x, q.y, q.z, q.w]);
    Ok(())
}

/// `hexapod.Twist`: the base velocity and angular velocity.
fn base_twist(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: Twist = decode(data)?;
    vector(&m.linear, out);
    vector(&m.angular, out);
    Ok(())
}

/// `hexapod.PredictedForces`: the predicted forces, NaN when not `available`.
fn predicted_forces(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: PredictedForces = decode(data)?;
    for force in exactly(&m.forces, "forces", NUM_LEGS)? {
        if m.available {
            out.extend([force.x, force.y, force.z]);
        } else {
            out.extend([f64::NAN; 3]);
        }
    }
    Ok(())
}

/// `hexapod.GaitPhase`: the stance legs, the cycle phase, the planned position.
fn gait_phase(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    let m: GaitPhase = decode(data)?;
    let stance = exactly(&m.stance, "stance", NUM_LEGS)?;
    out.extend(stance.iter().map(|&s| f64::from(u8::from(s))));
    out.push(f64::from(m.cycle_phase));
    vector(&m.planned_position, out);
    Ok(())
}

// ------------------------------------------------------------------------------- reading

/// What a log holds ([`read_log`]).
#[derive(Debug, Default)]
pub struct LogContents {
    /// The channels read: topic and message encoding by id.
    channels: HashMap<u16, (String, String)>,
    /// The rows of each topic of `TOPICS`, by log time (ns).
    rows: [BTreeMap<u64, Vec<f64>>; TOPICS.len()],
    /// The JSON text of the metadata records of [`METADATA`] found, by name.
    pub metadata: BTreeMap<String, String>,
    /// The URDF attachment.
    pub urdf: Option<String>,
    /// Whether the file ends as a finished MCAP file does (with its footer and magic).
    pub complete: bool,
}

/// The time series of a log: one row per step at which every topic that each step has holds
/// a message.
#[derive(Debug)]
pub struct LogSeries {
    /// The log time of each row (s from the start of the walk).
    pub time: Vec<f64>,
    /// The columns of [`FIELDS`], in its order, each row-major with rows of its shape.
    pub columns: Vec<Vec<f64>>,
}

impl LogContents {
    /// Takes in one record.
    fn add(&mut self, record: Record<'_>) -> Result<(), String> {
        match record {
            Record::Channel(channel) => {
                self.channels
                    .insert(channel.id, (channel.topic, channel.message_encoding));
            }
            Record::Message { header, data } => {
                let (topic, encoding) = self.channels.get(&header.channel_id).ok_or_else(|| {
                    format!("a message on channel {}, not defined", header.channel_id)
                })?;
                let Some(k) = TOPICS.iter().position(|(name, ..)| name == topic) else {
                    return Ok(());
                };
                let t = header.log_time;
                let at = || format!("{topic} at {} s", t as f64 / 1e9);
                if encoding != "protobuf" {
                    return Err(format!(
                        "{}: message encoding '{encoding}', not 'protobuf'",
                        at()
                    ));
                }
                let mut row = Vec::new();
                (TOPICS[k].2)(&data, &mut row).map_err(|e| format!("{}: {e}", at()))?;
                self.rows[k].insert(t, row);
            }
            Record::Metadata(record) if METADATA.contains(&record.name.as_str()) => {
                let json = record.metadata.get("json").ok_or_else(|| {
                    format!("the metadata record '{}' has no key 'json'", record.name)
                })?;
                self.metadata.insert(record.name.clone(), json.clone());
            }
            Record::Attachment { header, data, .. }
                if self.urdf.is_none() && header.name.ends_with(".urdf") =>
            {
                let text = String::from_utf8(data.into_owned())
                    .map_err(|_| format!("the attachment '{}' is not UTF-8", header.name))?;
                self.urdf = Some(text);
            }
            _ => {}
        }
        Ok(())
    }

    /// The steps as columns.
    pub fn series(&self) -> LogSeries {
        let times: Vec<u64> = self.rows[0]
            .keys()
            .copied()
            .filter(|t| {
                TOPICS
                    .iter()
                    .zip(&self.rows)
                    .all(|((_, every_step, _), rows)| !every_step || rows.contains_key(t))
            })
            .collect();
        // Where each field starts in its topic's rows.
        let mut offsets = [0; TOPICS.len()];
        let columns = FIELDS
            .iter()
            .map(|&(_, topic, shape, _)| {
                let (start, n) = (offsets[topic], size(shape));
                offsets[topic] += n;
                let mut column = Vec::with_capacity(times.len() * n);
                for t in &times {
                    match self.rows[topic].get(t) {
                        Some(row) => column.extend_from_slice(&row[start..start + n]),
                        None => column.extend(std::iter::repeat_n(f64::NAN, n)),
                    }
                }
                column
            })
            .collect();
        LogSeries {
            time: times.iter().map(|&t| t as f64 / 1e9).collect(),
            columns,
        }
    }
}

/// Whether `file` ends with the MCAP magic, as a finished file does.
fn ends_with_magic(file: &mut (impl Read + Seek)) -> bool {
    let mut end = [0; 8];
    file.seek(SeekFrom::End(-(end.len() as i64))).is_ok()
        && file.read_exact(&mut end).is_ok()
        && end[..] == mcap::MAGIC[..]
}

/// The records a log's reading uses: channel, message, attachment and metadata.
const USED_OPCODES: [u8; 4] = [
    mcap::records::op::CHANNEL,
    mcap::records::op::MESSAGE,
    mcap::records::op::ATTACHMENT,
    mcap::records::op::METADATA,
];

/// The fields of a record's bytes, read in order to check their length prefixes.
struct Fields<'a> {
    data: &'a [u8],
    at: usize,
}

impl Fields<'_> {
    /// Skips `n` bytes; false past the end.
    fn skip(&mut self, n: u64) -> bool {
        match usize::try_from(n).ok().and_then(|n| self.at.checked_add(n)) {
            Some(end) if end <= self.data.len() => {
                self.at = end;
                true
            }
            _ => false,
        }
    }

    /// A little-endian length prefix of `N` bytes (4 or 8).
    fn prefix<const N: usize>(&mut self) -> Option<u64> {
        let bytes: [u8; N] = self.data.get(self.at..self.at + N)?.try_into().ok()?;
        self.at += N;
        let mut wide = [0; 8];
        wide[..N].copy_from_slice(&bytes);
        Some(u64::from_le_bytes(wide))
    }

    /// A string: a u32 length and that many bytes.
    fn string(&mut self) -> bool {
        self.prefix::<4>().is_some_and(|n| self.skip(n))
    }

    /// A map of strings to strings: a u32 length in bytes and the pairs within it.
    fn map(&mut self) -> bool {
        let Some(len) = self.prefix::<4>() else {
            return false;
        };
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|n| self.at.checked_add(n))
        else {
            return false;
        };
        while self.at < end {
            if !(self.string() && self.string()) {
                return false;
            }
        }
        self.at == end
    }
}

/// Whether the length prefixes of the strings, maps and data of a record of [`USED_OPCODES`]
/// lie within its `data`: the `mcap` crate reserves what a prefix says before it reads, so
/// a string claiming 4 GB in a record of 100 bytes would allocate 4 GB.
fn prefixes_fit(opcode: u8, data: &[u8]) -> bool {
    let mut f = Fields { data, at: 0 };
    match opcode {
        // id, schema id; topic, message encoding; metadata.
        mcap::records::op::CHANNEL => f.skip(4) && f.string() && f.string() && f.map(),
        // log and create time; name, media type; data length and data.
        mcap::records::op::ATTACHMENT => {
            f.skip(16) && f.string() && f.string() && f.prefix::<8>().is_some_and(|n| f.skip(n))
        }
        // name; metadata.
        mcap::records::op::METADATA => f.string() && f.map(),
        // A message's data is the rest of the record.
        _ => true,
    }
}

/// How many times its file's size a record or a chunk's decompressed content may be: far
/// above what zstd makes of a walk's JSON (about 10x), far below what would exhaust memory.
pub const MAX_INFLATION: u64 = 1024;

/// Reads the log at `path` ([`read_log_from`] of the file). Errors name the file.
pub fn read_log(path: &Path) -> Result<LogContents, String> {
    let name = path.display().to_string();
    let mut file = File::open(path).map_err(|e| format!("cannot open {name}: {e}"))?;
    let file_len = file
        .metadata()
        .map_err(|e| format!("cannot read {name}: {e}"))?
        .len();
    read_log_from(&mut file, file_len, &name)
}

/// Reads a log of `file_len` bytes from `file`, records in file order, up to the end of a
/// cut-off file. Errors (one line, starting with `name`): not an MCAP file, a record or
/// message that does not parse (a chunk whose CRC does not match, a message that is not JSON
/// or lacks a field), no `/joint_states` topic.
pub fn read_log_from(
    file: &mut (impl Read + Seek),
    file_len: u64,
    name: &str,
) -> Result<LogContents, String> {
    // No record is longer than the file, nor a chunk's content more than MAX_INFLATION times
    // it: lengths read from a damaged or hostile file allocate no more than that.
    let limit = usize::try_from(file_len.saturating_mul(MAX_INFLATION)).unwrap_or(usize::MAX);
    // Chunk by chunk, each checked whole: a `.partial` file ends inside its last chunk.
    let options = LinearReaderOptions::default()
        .with_prevalidate_chunk_crcs(true)
        .with_record_length_limit(limit);
    let mut reader = LinearReader::new_with_options(options);
    let mut log = LogContents::default();
    let mut started = false;
    loop {
        match reader.next_event() {
            None => {
                log.complete = true;
                break;
            }
            Some(Ok(LinearReadEvent::ReadRequest(need))) => {
                let read = loop {
                    match file.read(reader.insert(need)) {
                        Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                        other => break other,
                    }
                };
                reader.notify_read(read.map_err(|e| format!("cannot read {name}: {e}"))?);
            }
            Some(Ok(LinearReadEvent::Record { opcode, data })) => {
                started = true;
                // The records the log does not use are not parsed at all.
                if !USED_OPCODES.contains(&opcode) {
                    continue;
                }
                if !prefixes_fit(opcode, data) {
                    return Err(format!(
                        "{name}: a record (opcode {opcode:#04x}) whose field lengths exceed it"
                    ));
                }
                let record =
                    mcap::parse_record(opcode, data).map_err(|e| format!("{name}: {e}"))?;
                log.add(record).map_err(|e| format!("{name}: {e}"))?;
            }
            Some(Err(McapError::UnexpectedEof)) if !started => {
                return Err(format!("{name} is not an MCAP file (too short)"));
            }
            Some(Err(e)) if !started => return Err(format!("{name} is not an MCAP file ({e})")),
            // A file cut off (a killed run's): its last chunk has the writer's placeholder
            // header (lengths of 2^64 - 1, beyond the limit) or ends early; the records before
            // it are whole.
            Some(Err(
                McapError::UnexpectedEof
                | McapError::UnexpectedEoc
                | McapError::ChunkTooLarge(_)
                | McapError::RecordTooLarge { .. },
            )) if !ends_with_magic(file) => {
                break;
            }
            Some(Err(e)) => return Err(format!("{name}: {e}")),
        }
    }
    if !log.channels.values().any(|(topic, _)| topic == TOPICS[0].0) {
        return Err(format!(
            "{name} has no {} topic: not a log of `walk`",
            TOPICS[0].0
        ));
    }
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The MCAP magic, then `records` as (opcode, content).
    fn mcap_file(records: &[(u8, Vec<u8>)]) -> Vec<u8> {
        let mut file = mcap::MAGIC.to_vec();
        for (opcode, content) in records {
            file.push(*opcode);
            file.extend_from_slice(&(content.len() as u64).to_le_bytes());
            file.extend_from_slice(content);
        }
        file
    }

    fn read_bytes(bytes: &[u8]) -> Result<LogContents, String> {
        read_log_from(
            &mut std::io::Cursor::new(bytes),
            bytes.len() as u64,
            "test.mcap",
        )
    }

    /// Found by the fuzzer: a string whose length prefix says 4 GB in a record of a few
    /// bytes made the `mcap` crate reserve 4 GB.
    #[test]
    fn length_prefixes_beyond_their_record_are_errors_not_allocations() {
        let huge = 0xFFFF_0000_u32.to_le_bytes();
        // A header (not used, so not parsed) with such a string, then the end.
        let header = [&huge[..], &[0; 4]].concat();
        let e = read_bytes(&mcap_file(&[(mcap::records::op::HEADER, header)])).unwrap_err();
        assert!(e.contains("no /joint_states topic"), "{e}");
        // A channel whose topic says 4 GB.
        let channel = [&[1, 0, 0, 0][..], &huge, b"/tf"].concat();
        let e = read_bytes(&mcap_file(&[(mcap::records::op::CHANNEL, channel)])).unwrap_err();
        assert_eq!(
            e,
            "test.mcap: a record (opcode 0x04) whose field lengths exceed it"
        );
        // Metadata whose map says more bytes than the record has.
        let metadata = [&0_u32.to_le_bytes()[..], &100_u32.to_le_bytes()].concat();
        let e = read_bytes(&mcap_file(&[(mcap::records::op::METADATA, metadata)])).unwrap_err();
        assert!(e.contains("opcode 0x0c"), "{e}");
    }

    #[test]
    fn fields_that_fit_pass_the_check() {
        let string = |s: &str| [&(s.len() as u32).to_le_bytes()[..], s.as_bytes()].concat();
        let pair = [string("json"), string("{}")].concat();
        let map = [&(pair.len() as u32).to_le_bytes()[..], &pair].concat();
        let metadata = [string("config"), map.clone()].concat();
        assert!(prefixes_fit(mcap::records::op::METADATA, &metadata));
        assert!(!prefixes_fit(
            mcap::records::op::METADATA,
            &metadata[..metadata.len() - 1]
        ));
        let channel = [&[1, 0, 0, 0][..], &string("/tf"), &string("json"), &map].concat();
        assert!(prefixes_fit(mcap::records::op::CHANNEL, &channel));
        let attachment = [
            &[0; 16][..],
            &string("robot.urdf"),
            &string("application/xml"),
            &3_u64.to_le_bytes(),
            b"<r>",
        ]
        .concat();
        assert!(prefixes_fit(mcap::records::op::ATTACHMENT, &attachment));
        assert!(!prefixes_fit(
            mcap::records::op::ATTACHMENT,
            &attachment[..attachment.len() - 1]
        ));
    }
}
