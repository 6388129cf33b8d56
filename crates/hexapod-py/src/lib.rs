//! Python bindings of the hexapod workspace: the module `hexapod`, built by maturin
//! (`pip install ./crates/hexapod-py`).
//!
//! The module holds, in layers that mirror the crates beneath (each imports only those before
//! it; the workspace's `tests/layers.rs` checks it):
//!
//! 1. [`common`]: conversions and the exception tree, numpy arrays, keyword options and the
//!    simulation settings' parsers, the sensors' and walks' columns;
//! 2. [`kinematics`]: `Robot`, a read-only wrapper of [`hexapod_kin::Robot`], with its
//!    kinematics;
//! 3. [`dynamics`] (`Dynamics`, the Newton-Euler dynamics of [`hexapod_dyn`]) and
//!    [`distribution`] (`ForceDistributor`, [`hexapod_dyn::ForceDistributor`]);
//! 4. [`gait`]: `Gait`, `GaitPlanner` and `GaitState`, the walking trajectories of
//!    [`hexapod_kin::GaitPlanner`];
//! 5. [`sim`]: `Simulation` and `SimState`, Python controllers and open-loop sequences
//!    (`rollout(controller=)`, `rollout_sequence`), `rollout` and `rollout_batch` (walks run
//!    natively), `Batch` (many worlds stepped together on every core), and `LogWriter` and
//!    `read_log` (the MCAP log of the `walk` program, written and read back).
//!
//! Their methods take and return float64 numpy arrays (SI units,
//! the frames and layouts of the Rust crates). Each kinematics and dynamics method has a
//! single form (one configuration) and a batch form (a leading axis of N configurations) that
//! runs in Rust without the GIL; the gait planner gives one instant or a whole trajectory
//! (rows of instants, computed without the GIL); long simulations run without the GIL too.
//! Every [`hexapod_kin::KinError`], [`hexapod_dyn::DynError`], [`hexapod_kin::GaitError`],
//! [`hexapod_dyn::DistributionError`] and [`hexapod_sim::SimError`] becomes a `ValueError`
//! with the Rust message; wrong shapes, dtypes, legs and frames are `ValueError`s too. The
//! extension is the module `hexapod._hexapod`, re-exported by the package `hexapod`
//! (`python/hexapod/__init__.py`, with the type stubs in `__init__.pyi` beside it).

mod common;
mod distribution;
mod dynamics;
mod gait;
mod kinematics;
mod sim;

use hexapod_kin::{NUM_JOINTS, NUM_LEGS, SINGULARITY_TOLERANCE};
use pyo3::prelude::*;

/// Kinematics, dynamics and simulation of the PhantomX AX-12 hexapod (Rust, hexapod-kin,
/// hexapod-dyn and hexapod-sim), with numpy arrays.
#[pymodule]
#[pyo3(name = "_hexapod")]
fn hexapod(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy and its C API are loaded here, with the import (an error is the import's), not on
    // the first array made: loaded lazily they could meet a pending Ctrl-C inside a call and
    // fail as a panic.
    m.py().import("numpy")?;
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    common::convert::register_errors(m)?;
    m.add_class::<kinematics::Robot>()?;
    m.add_class::<dynamics::Dynamics>()?;
    m.add_class::<distribution::ForceDistributor>()?;
    m.add_class::<gait::Gait>()?;
    m.add_class::<gait::GaitPlanner>()?;
    m.add_class::<gait::GaitState>()?;
    m.add_class::<sim::simulation::Simulation>()?;
    m.add_class::<sim::batch::Batch>()?;
    m.add_class::<sim::state::SimState>()?;
    m.add_function(wrap_pyfunction!(sim::state::sensors_to_state, m)?)?;
    m.add_function(wrap_pyfunction!(sim::state::rpy_to_quaternion, m)?)?;
    m.add_function(wrap_pyfunction!(sim::state::quaternion_to_rpy, m)?)?;
    m.add_function(wrap_pyfunction!(sim::rollout::rollout, m)?)?;
    m.add_function(wrap_pyfunction!(sim::rollout::rollout_batch, m)?)?;
    m.add_function(wrap_pyfunction!(sim::control::rollout_sequence, m)?)?;
    m.add_function(wrap_pyfunction!(sim::log::read_log, m)?)?;
    m.add_class::<sim::log::LogWriter>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("NUM_LEGS", NUM_LEGS)?;
    m.add("NUM_JOINTS", NUM_JOINTS)?;
    m.add("SINGULARITY_TOLERANCE", SINGULARITY_TOLERANCE)?;
    m.add(
        "__all__",
        [
            "NUM_JOINTS",
            "NUM_LEGS",
            "SINGULARITY_TOLERANCE",
            "Batch",
            "ConfigError",
            "DivergenceError",
            "Dynamics",
            "ForceDistributor",
            "Gait",
            "GaitPlanner",
            "GaitState",
            "HexapodError",
            "JointLimitError",
            "LogWriter",
            "Robot",
            "SimState",
            "Simulation",
            "UnreachableError",
            "quaternion_to_rpy",
            "read_log",
            "rollout",
            "rollout_batch",
            "rollout_sequence",
            "rpy_to_quaternion",
            "sensors_to_state",
            "__version__",
        ],
    )?;
    Ok(())
}
