//! The project's own messages of the log, in protobuf (package `hexapod`), beside Foxglove's
//! well-known ones (`foxglove::messages`), so that every viewer that reads Foxglove's protobuf
//! schemas (Foxglove, Rerun, the ROS 2 tools) decodes every topic.
//!
//! Each type is a `prost` message (the log is written and read back with it) and a
//! [`foxglove::Encode`] (its schema is a `FileDescriptorSet` built here from [`MESSAGES`], with
//! the field numbers of the `prost` tags, which a test checks against the encoded bytes).
//! Vectors are `foxglove.Vector3` and time stamps `google.protobuf.Timestamp`, as in
//! Foxglove's own schemas; joint values are leg-major arrays of `float` (the names are in the
//! log's `robot` metadata record).

use std::sync::LazyLock;

use foxglove::Encode;
use foxglove::messages::{Log, Timestamp, Vector3};
use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// `/robot_description`: the robot's URDF (the field Foxglove's 3D panel reads on this topic).
#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotDescription {
    /// The URDF's XML.
    #[prost(string, tag = "1")]
    pub data: String,
}

/// `/joint_states`: the joints' state and commands, leg-major (18 values each).
#[derive(Clone, PartialEq, prost::Message)]
pub struct JointState {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Angles (rad).
    #[prost(float, repeated, tag = "2")]
    pub position: Vec<f32>,
    /// Rates (rad/s).
    #[prost(float, repeated, tag = "3")]
    pub velocity: Vec<f32>,
    /// Torques the servos applied (N.m).
    #[prost(float, repeated, tag = "4")]
    pub effort: Vec<f32>,
    /// The servos' target angles (rad).
    #[prost(float, repeated, tag = "5")]
    pub target: Vec<f32>,
    /// Feed-forward torques (N.m).
    #[prost(float, repeated, tag = "6")]
    pub feedforward: Vec<f32>,
}

/// `/newton_euler`: joint torques (N.m, leg-major).
#[derive(Clone, PartialEq, prost::Message)]
pub struct JointTorques {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Torques (N.m).
    #[prost(float, repeated, tag = "2")]
    pub effort: Vec<f32>,
}

/// One foot's measured ground force (N, world frame).
#[derive(Clone, PartialEq, prost::Message)]
pub struct FootForce {
    /// Whether the foot touches the ground.
    #[prost(bool, tag = "1")]
    pub contact: bool,
    /// Normal part of the force.
    #[prost(message, optional, tag = "2")]
    pub normal: Option<Vector3>,
    /// Friction part of the force.
    #[prost(message, optional, tag = "3")]
    pub friction: Option<Vector3>,
}

/// `/foot_forces`: the six feet's measured ground forces, legs 1-6.
#[derive(Clone, PartialEq, prost::Message)]
pub struct FootForces {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The feet, legs 1-6.
    #[prost(message, repeated, tag = "2")]
    pub feet: Vec<FootForce>,
}

/// `/distributor`: the force distributor's predicted ground forces (N, world frame).
#[derive(Clone, PartialEq, prost::Message)]
pub struct PredictedForces {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Whether the distributor found forces at this step (the forces are zero otherwise).
    #[prost(bool, tag = "2")]
    pub available: bool,
    /// The forces, legs 1-6.
    #[prost(message, repeated, tag = "3")]
    pub forces: Vec<Vector3>,
}

/// `/base_twist`: the base's velocity (m/s) and angular velocity (rad/s).
#[derive(Clone, PartialEq, prost::Message)]
pub struct Twist {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The frame both vectors are in (`world`).
    #[prost(string, tag = "2")]
    pub frame_id: String,
    /// Velocity of the base frame's origin (m/s).
    #[prost(message, optional, tag = "3")]
    pub linear: Option<Vector3>,
    /// Angular velocity (rad/s).
    #[prost(message, optional, tag = "4")]
    pub angular: Option<Vector3>,
}

/// `/gait`: the gait's phase and plan.
#[derive(Clone, PartialEq, prost::Message)]
pub struct GaitPhase {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Phase in the gait cycle, in [0, 1).
    #[prost(float, tag = "2")]
    pub cycle_phase: f32,
    /// Whether each leg is in stance, legs 1-6.
    #[prost(bool, repeated, tag = "3")]
    pub stance: Vec<bool>,
    /// The planned position of the base (m, world frame).
    #[prost(message, optional, tag = "4")]
    pub planned_position: Option<Vector3>,
}

/// `/external_force`: the pushes' force on the robot (N).
#[derive(Clone, PartialEq, prost::Message)]
pub struct ExternalForce {
    /// Simulated time of the step.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// The frame of the force (`world`).
    #[prost(string, tag = "2")]
    pub frame_id: String,
    /// The force (N).
    #[prost(message, optional, tag = "3")]
    pub force: Option<Vector3>,
}

/// A field's protobuf type in [`MESSAGES`].
#[derive(Debug, Clone, Copy)]
enum Field {
    Float,
    Floats,
    Bool,
    Bools,
    Text,
    Stamp,
    Vector,
    Vectors,
    /// A repeated message of this package, by its name.
    Messages(&'static str),
}

/// The package's messages and their fields, numbered from 1 in this order (the `prost` tags
/// of the types above).
const MESSAGES: [(&str, &[(&str, Field)]); 9] = {
    use Field::*;
    [
        ("RobotDescription", &[("data", Text)]),
        (
            "JointState",
            &[
                ("timestamp", Stamp),
                ("position", Floats),
                ("velocity", Floats),
                ("effort", Floats),
                ("target", Floats),
                ("feedforward", Floats),
            ],
        ),
        ("JointTorques", &[("timestamp", Stamp), ("effort", Floats)]),
        (
            "FootForce",
            &[("contact", Bool), ("normal", Vector), ("friction", Vector)],
        ),
        (
            "FootForces",
            &[("timestamp", Stamp), ("feet", Messages("FootForce"))],
        ),
        (
            "PredictedForces",
            &[
                ("timestamp", Stamp),
                ("available", Bool),
                ("forces", Vectors),
            ],
        ),
        (
            "Twist",
            &[
                ("timestamp", Stamp),
                ("frame_id", Text),
                ("linear", Vector),
                ("angular", Vector),
            ],
        ),
        (
            "GaitPhase",
            &[
                ("timestamp", Stamp),
                ("cycle_phase", Float),
                ("stance", Bools),
                ("planned_position", Vector),
            ],
        ),
        (
            "ExternalForce",
            &[("timestamp", Stamp), ("frame_id", Text), ("force", Vector)],
        ),
    ]
};

/// The protobuf package of the project's messages.
pub const PACKAGE: &str = "hexapod";

fn field(name: &str, number: i32, kind: Field) -> FieldDescriptorProto {
    let (repeated, r#type, type_name) = match kind {
        Field::Float => (false, Type::Float, None),
        Field::Floats => (true, Type::Float, None),
        Field::Bool => (false, Type::Bool, None),
        Field::Bools => (true, Type::Bool, None),
        Field::Text => (false, Type::String, None),
        Field::Stamp => (
            false,
            Type::Message,
            Some(".google.protobuf.Timestamp".into()),
        ),
        Field::Vector => (false, Type::Message, Some(".foxglove.Vector3".into())),
        Field::Vectors => (true, Type::Message, Some(".foxglove.Vector3".into())),
        Field::Messages(name) => (true, Type::Message, Some(format!(".{PACKAGE}.{name}"))),
    };
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(if repeated {
            Label::Repeated
        } else {
            Label::Optional
        } as i32),
        r#type: Some(r#type as i32),
        type_name,
        json_name: Some(lower_camel_case(name)),
        ..Default::default()
    }
}

/// A field's JSON name as protoc gives it: `frame_id` becomes `frameId`.
fn lower_camel_case(name: &str) -> String {
    let mut words = name.split('_');
    let first = words.next().unwrap_or_default().to_string();
    words.fold(first, |mut out, word| {
        let mut chars = word.chars();
        out.extend(chars.next().map(|c| c.to_ascii_uppercase()));
        out.push_str(chars.as_str());
        out
    })
}

/// The files a schema of [`PACKAGE`] needs: Foxglove's own descriptors of
/// `google/protobuf/timestamp.proto` and `foxglove/Vector3.proto`, then `hexapod.proto`.
fn descriptor_set() -> Vec<u8> {
    let mut files = Vec::new();
    for schema in [Log::get_schema(), Vector3::get_schema()]
        .into_iter()
        .flatten()
    {
        let set = FileDescriptorSet::decode(&schema.data[..])
            .expect("foxglove's schemas are FileDescriptorSets");
        for file in set.file {
            let wanted = matches!(
                file.name.as_deref(),
                Some("google/protobuf/timestamp.proto" | "foxglove/Vector3.proto")
            );
            if wanted
                && !files
                    .iter()
                    .any(|f: &FileDescriptorProto| f.name == file.name)
            {
                files.push(file);
            }
        }
    }
    let dependency = files.iter().filter_map(|f| f.name.clone()).collect();
    files.push(FileDescriptorProto {
        name: Some(format!("{PACKAGE}.proto")),
        package: Some(PACKAGE.into()),
        dependency,
        message_type: MESSAGES
            .iter()
            .map(|(name, fields)| DescriptorProto {
                name: Some((*name).into()),
                field: (1..)
                    .zip(fields.iter())
                    .map(|(number, (name, kind))| field(name, number, *kind))
                    .collect(),
                ..Default::default()
            })
            .collect(),
        syntax: Some("proto3".into()),
        ..Default::default()
    });
    FileDescriptorSet { file: files }.encode_to_vec()
}

/// [`descriptor_set`], built once.
static DESCRIPTOR_SET: LazyLock<Vec<u8>> = LazyLock::new(descriptor_set);

/// Makes the package's message types [`foxglove::Encode`]s, their schemas named
/// `hexapod.<Type>`.
macro_rules! hexapod_messages {
    ($($name:ident),*) => {$(
        impl Encode for $name {
            type Error = prost::EncodeError;

            fn get_schema() -> Option<foxglove::Schema> {
                Some(foxglove::Schema::new(
                    concat!("hexapod.", stringify!($name)),
                    "protobuf",
                    DESCRIPTOR_SET.as_slice(),
                ))
            }

            fn get_message_encoding() -> String {
                "protobuf".into()
            }

            fn encode(&self, buf: &mut impl foxglove::bytes::BufMut) -> Result<(), Self::Error> {
                prost::Message::encode(self, buf)
            }

            fn encoded_len(&self) -> Option<usize> {
                Some(prost::Message::encoded_len(self))
            }
        }
    )*};
}

hexapod_messages!(
    RobotDescription,
    JointState,
    JointTorques,
    FootForces,
    PredictedForces,
    Twist,
    GaitPhase,
    ExternalForce
);

#[cfg(test)]
mod tests {
    use super::*;

    /// The (field number, wire type) of each top-level field of an encoded message.
    fn wire_fields(mut bytes: &[u8]) -> Vec<(u32, u32)> {
        let mut fields = Vec::new();
        while !bytes.is_empty() {
            let key = prost::encoding::decode_varint(&mut bytes).unwrap();
            let (number, wire) = ((key >> 3) as u32, (key & 7) as u32);
            match wire {
                0 => drop(prost::encoding::decode_varint(&mut bytes).unwrap()),
                1 => bytes = &bytes[8..],
                2 => {
                    let n = prost::encoding::decode_varint(&mut bytes).unwrap() as usize;
                    bytes = &bytes[n..];
                }
                5 => bytes = &bytes[4..],
                other => panic!("wire type {other}"),
            }
            fields.push((number, wire));
        }
        fields
    }

    /// The wire type a field of the descriptor is written with (repeated scalars packed).
    fn wire_type(field: &FieldDescriptorProto) -> u32 {
        let repeated = field.label == Some(Label::Repeated as i32);
        match Type::try_from(field.r#type.unwrap()).unwrap() {
            _ if repeated => 2,
            Type::Float => 5,
            Type::Bool => 0,
            _ => 2,
        }
    }

    fn stamp() -> Option<Timestamp> {
        Some(Timestamp::new(1, 2))
    }

    fn vector() -> Option<Vector3> {
        Some(Vector3 {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        })
    }

    #[test]
    fn the_schemas_describe_the_bytes_the_messages_encode_to() {
        let set = FileDescriptorSet::decode(DESCRIPTOR_SET.as_slice()).unwrap();
        let file = set.file.iter().find(|f| f.package() == PACKAGE).unwrap();
        let floats = vec![1.5; 18];
        let messages: Vec<(&str, Vec<u8>)> = vec![
            (
                "RobotDescription",
                RobotDescription { data: "x".into() }.encode_to_vec(),
            ),
            (
                "JointState",
                JointState {
                    timestamp: stamp(),
                    position: floats.clone(),
                    velocity: floats.clone(),
                    effort: floats.clone(),
                    target: floats.clone(),
                    feedforward: floats.clone(),
                }
                .encode_to_vec(),
            ),
            (
                "JointTorques",
                JointTorques {
                    timestamp: stamp(),
                    effort: floats.clone(),
                }
                .encode_to_vec(),
            ),
            (
                "FootForce",
                FootForce {
                    contact: true,
                    normal: vector(),
                    friction: vector(),
                }
                .encode_to_vec(),
            ),
            (
                "FootForces",
                FootForces {
                    timestamp: stamp(),
                    feet: vec![FootForce::default()],
                }
                .encode_to_vec(),
            ),
            (
                "PredictedForces",
                PredictedForces {
                    timestamp: stamp(),
                    available: true,
                    forces: vec![Vector3::default()],
                }
                .encode_to_vec(),
            ),
            (
                "Twist",
                Twist {
                    timestamp: stamp(),
                    frame_id: "world".into(),
                    linear: vector(),
                    angular: vector(),
                }
                .encode_to_vec(),
            ),
            (
                "GaitPhase",
                GaitPhase {
                    timestamp: stamp(),
                    cycle_phase: 0.5,
                    stance: vec![true; 6],
                    planned_position: vector(),
                }
                .encode_to_vec(),
            ),
            (
                "ExternalForce",
                ExternalForce {
                    timestamp: stamp(),
                    frame_id: "world".into(),
                    force: vector(),
                }
                .encode_to_vec(),
            ),
        ];
        assert_eq!(messages.len(), file.message_type.len());
        for (name, bytes) in messages {
            let descriptor = file.message_type.iter().find(|m| m.name() == name).unwrap();
            let described: Vec<(u32, u32)> = descriptor
                .field
                .iter()
                .map(|f| (f.number() as u32, wire_type(f)))
                .collect();
            assert_eq!(wire_fields(&bytes), described, "{name}");
        }
        // Every type the package names is in the set.
        let names: Vec<String> = set
            .file
            .iter()
            .flat_map(|f| {
                f.message_type
                    .iter()
                    .map(move |m| format!(".{}.{}", f.package(), m.name()))
            })
            .collect();
        for field in file.message_type.iter().flat_map(|m| &m.field) {
            if let Some(type_name) = &field.type_name {
                assert!(names.contains(type_name), "{type_name} is not in the set");
            }
        }
    }
    /// The JSON names are protoc's: the same as in Foxglove's own descriptors (made by
    /// protoc) for every field of theirs with an underscore, and ours follow the same rule.
    #[test]
    fn json_names_are_protocs_lower_camel_case() {
        let mut checked = 0;
        for schema in [
            foxglove::messages::PoseInFrame::get_schema(),
            foxglove::messages::SceneUpdate::get_schema(),
            foxglove::messages::FrameTransforms::get_schema(),
        ]
        .into_iter()
        .flatten()
        {
            let set = FileDescriptorSet::decode(&schema.data[..]).unwrap();
            for field in set
                .file
                .iter()
                .flat_map(|f| &f.message_type)
                .flat_map(|m| &m.field)
            {
                if field.name().contains('_') {
                    assert_eq!(lower_camel_case(field.name()), field.json_name());
                    checked += 1;
                }
            }
        }
        assert!(checked >= 3, "{checked} fields with underscores");
        let set = FileDescriptorSet::decode(DESCRIPTOR_SET.as_slice()).unwrap();
        let file = set.file.iter().find(|f| f.package() == PACKAGE).unwrap();
        let twist = file
            .message_type
            .iter()
            .find(|m| m.name() == "Twist")
            .unwrap();
        assert_eq!(twist.field[1].json_name(), "frameId");
    }
}
