//! What a [`Simulation`](crate::engine::Simulation) is at one instant, engine-neutral ([`SimState`]),
//! and the external wrenches a user applies to the robot's bodies ([`Wrench`]).

use hexapod_dyn::{Configuration, Tangent};
use hexapod_kin::Interval;
use serde::{Deserialize, Serialize};

use crate::engine::{ActiveWrench, Sensors};
use crate::engine::{SimError, check_duration};

/// Everything a simulation is at one instant, engine-neutral: the time, the configuration and
/// the velocity in hexapod-dyn's layout, the wrenches still acting, and what the sensors read
/// there; besides, privately, the engine's warm start (Rapier's contact manifolds and their
/// impulses, the native engine's last velocity change).
///
/// [`Simulation::set_state`](crate::engine::Simulation::set_state) of a state that
/// [`Simulation::state`](crate::engine::Simulation::state) gave continues bit-identically. A state
/// whose `q` or `v` was changed (or one taken on the other engine) starts from that
/// configuration and velocity cold, as [`Simulation::reset_to`](crate::engine::Simulation::reset_to)
/// does, at its time and with its wrenches.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SimState {
    /// Simulated time (s).
    pub time: f64,
    /// Configuration (`nq` 25: base position (m, world frame), base orientation quaternion x
    /// y z w (base to world), 18 joint angles (rad, leg-major)).
    pub q: Configuration,
    /// Velocity (`nv` 24: the base's linear velocity (m/s) of its origin and angular
    /// velocity (rad/s), both in the base frame, then the 18 joint rates (rad/s)).
    pub v: Tangent,
    /// The wrenches still acting.
    pub wrenches: Vec<ActiveWrench>,
    /// What the sensors read in this state.
    pub sensors: Sensors,
    /// The joints' and legs' faults in this state ([`crate::engine::Simulation::apply_fault`]).
    #[serde(default)]
    pub health: crate::engine::Health,
    /// The engine's own state when it was taken, and the `q` and `v` it goes with (kept
    /// through serialization, with the robot and settings it belongs to).
    #[serde(default)]
    pub(crate) warm: Option<WarmStart>,
}

impl PartialEq for SimState {
    /// States are equal when their public parts are (the warm start is the engine's cache).
    fn eq(&self, other: &SimState) -> bool {
        self.time == other.time
            && self.q == other.q
            && self.v == other.v
            && self.wrenches == other.wrenches
            && self.sensors == other.sensors
            && self.health == other.health
    }
}

/// An engine's warm start, with the configuration and velocity it was taken at.
#[derive(Clone, Serialize, Deserialize)]
pub(crate) struct WarmStart {
    /// The robot and settings of the simulation it was taken from: only one of the same takes
    /// it (it holds that world).
    pub(crate) origin: Option<std::sync::Arc<(hexapod_kin::Robot, crate::engine::SimConfig)>>,
    pub(crate) q: Configuration,
    pub(crate) v: Tangent,
    /// The native engine's velocity change of the last step.
    pub(crate) native: Option<Tangent>,
    /// The whole Rapier world (bodies, colliders, joints, contact manifolds, islands, broad
    /// phase), shared between the copies of a state; serialized as MessagePack bytes, so that
    /// any serde format carries it exactly (it holds infinities, which JSON does not).
    #[serde(with = "rapier_bytes")]
    pub(crate) rapier: Option<std::sync::Arc<crate::engine::rapier::RapierWorld>>,
}

/// Rapier's world as MessagePack bytes in any serde format.
mod rapier_bytes {
    use std::sync::Arc;

    use serde::de::{Error, SeqAccess, Visitor};
    use serde::{Deserializer, Serializer};

    use crate::engine::rapier::RapierWorld;

    pub(crate) fn serialize<S: Serializer>(
        world: &Option<Arc<RapierWorld>>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        match world {
            None => serializer.serialize_none(),
            Some(world) => {
                let bytes = rmp_serde::to_vec(&**world).map_err(serde::ser::Error::custom)?;
                serializer.serialize_some(&Bytes(bytes))
            }
        }
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<Arc<RapierWorld>>, D::Error> {
        let bytes: Option<Bytes> = serde::Deserialize::deserialize(deserializer)?;
        bytes
            .map(|Bytes(bytes)| rmp_serde::from_slice(&bytes).map(Arc::new))
            .transpose()
            .map_err(D::Error::custom)
    }

    /// Bytes, written as bytes (a list of numbers where the format has no bytes, as JSON).
    struct Bytes(Vec<u8>);

    impl serde::Serialize for Bytes {
        fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            serializer.serialize_bytes(&self.0)
        }
    }

    impl<'de> serde::Deserialize<'de> for Bytes {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Bytes, D::Error> {
            deserializer.deserialize_byte_buf(BytesVisitor)
        }
    }

    struct BytesVisitor;

    impl<'de> Visitor<'de> for BytesVisitor {
        type Value = Bytes;

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("the bytes of a Rapier world")
        }

        fn visit_bytes<E: Error>(self, bytes: &[u8]) -> Result<Bytes, E> {
            Ok(Bytes(bytes.to_vec()))
        }

        fn visit_byte_buf<E: Error>(self, bytes: Vec<u8>) -> Result<Bytes, E> {
            Ok(Bytes(bytes))
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Bytes, A::Error> {
            let mut bytes = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 20));
            while let Some(byte) = seq.next_element()? {
                bytes.push(byte);
            }
            Ok(Bytes(bytes))
        }
    }
}

impl std::fmt::Debug for WarmStart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WarmStart")
            .field("native", &self.native.is_some())
            .field("rapier", &self.rapier.is_some())
            .finish()
    }
}

impl SimState {
    /// A state at `time` (s) in the configuration `q` with the velocity `v`, no wrenches, no
    /// warm start: [`Simulation::set_state`](crate::engine::Simulation::set_state) starts cold there.
    pub fn cold(time: f64, q: Configuration, v: Tangent) -> SimState {
        SimState {
            time,
            q,
            v,
            wrenches: Vec::new(),
            sensors: Sensors::default(),
            health: crate::engine::Health::default(),
            warm: None,
        }
    }

    /// The state as bytes (MessagePack): exact, warm start included, so that
    /// [`Simulation::set_state`](crate::engine::Simulation::set_state) of
    /// [`SimState::from_bytes`] of them continues bit-identically in a simulation of the same
    /// robot and settings.
    pub fn to_bytes(&self) -> Vec<u8> {
        rmp_serde::to_vec_named(self).expect("a simulation state serializes")
    }

    /// The state of bytes from [`SimState::to_bytes`]; anything else is a
    /// [`SimError::StateBytes`] naming what did not read.
    pub fn from_bytes(bytes: &[u8]) -> Result<SimState, SimError> {
        rmp_serde::from_slice(bytes).map_err(|e| SimError::StateBytes(e.to_string()))
    }

    /// Checks that the state can be simulated: finite numbers, a unit quaternion (within
    /// 1e-6), a finite time >= 0, at most [`crate::engine::MAX_WRENCHES`] good wrenches, and faults
    /// that could happen (stuck angles finite, weak fractions in (0, 1)).
    pub fn validate(&self) -> Result<(), SimError> {
        check_configuration(&self.q, &self.v)?;
        self.health.validate()?;
        check_duration("state time", self.time, Interval::NON_NEGATIVE)?;
        if self.wrenches.len() > crate::engine::MAX_WRENCHES {
            return Err(SimError::TooManyWrenches {
                max: crate::engine::MAX_WRENCHES,
            });
        }
        self.wrenches
            .iter()
            .try_for_each(|active| active.wrench.validate())
    }
}

/// Checks a configuration and a velocity (hexapod-dyn's layout): finite, with a unit
/// quaternion (within 1e-6).
pub(crate) fn check_configuration(q: &Configuration, v: &Tangent) -> Result<(), SimError> {
    let bad = |what: &'static str, index: usize, value: f64, allowed: &'static str| {
        Err(SimError::BadState {
            what,
            index,
            value,
            allowed,
        })
    };
    if let Some(i) = q.iter().position(|x| !x.is_finite()) {
        return bad("q", i, q[i], "finite numbers");
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return bad("v", i, v[i], "finite numbers");
    }
    let norm = q.fixed_rows::<4>(3).norm();
    if (norm - 1.0).abs() > 1e-6 {
        return bad(
            "q",
            3,
            norm,
            "a unit quaternion (x y z w) in q[3..7], its norm within 1e-6 of 1",
        );
    }
    Ok(())
}
