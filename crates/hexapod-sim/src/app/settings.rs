//! Every walk and simulation setting in one table ([`SETTINGS`]): its key in the TOML run
//! configuration, its `walk` flag, its Python keyword (`rollout`, `Simulation`, `Batch`), its
//! name in `walk sweep`, its kind, unit and meaning. The exposures are checked against the
//! table by tests (the TOML keys against [`RunConfig`], the flags against `walk --help`, the
//! sweep's [`PARAMS`](crate::app::sweep::PARAMS) against the rows with a sweep name, the
//! Python keywords against the bindings' keyword lists), so a setting added to one exposure
//! and not to the table fails a test; a `None` in a column is a setting that exposure does
//! not offer, on purpose or yet.
//!
//! [`RunConfig`]: crate::app::run::RunConfig

/// What values a setting takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number, in the setting's unit.
    Real,
    /// A whole number.
    Integer,
    /// `true` or `false`.
    Bool,
    /// A name among the setting's choices (`tripod`, `ripple`...).
    Choice,
    /// A file or directory path.
    Path,
    /// Three real numbers (a vector, m or m/s...).
    Vector,
    /// Two real numbers, lower < upper (a range).
    Range,
    /// A list of tables (pushes, faults) or a table (the contact model, the recovery).
    Table,
}

/// One setting and where each exposure has it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Setting {
    /// Its key in the TOML run configuration (`gait.step_height`); `None` where the file has
    /// none.
    pub toml: Option<&'static str>,
    /// Its `walk` flag without the dashes (`step-height`).
    pub flag: Option<&'static str>,
    /// Its keyword in Python's `rollout` (and `Simulation` for the world's settings).
    pub python: Option<&'static str>,
    /// Its name in `walk sweep --param` and the sweep's CSV.
    pub sweep: Option<&'static str>,
    /// The values it takes.
    pub kind: Kind,
    /// Its unit (empty for none).
    pub unit: &'static str,
    /// What it sets.
    pub help: &'static str,
}

/// A row of [`SETTINGS`].
const fn row(
    toml: Option<&'static str>,
    flag: Option<&'static str>,
    python: Option<&'static str>,
    sweep: Option<&'static str>,
    kind: Kind,
    unit: &'static str,
    help: &'static str,
) -> Setting {
    Setting {
        toml,
        flag,
        python,
        sweep,
        kind,
        unit,
        help,
    }
}

use Kind::{Bool, Choice, Integer, Path, Range, Real, Table, Vector};

/// Every setting of a walk and its world, in the TOML file's order.
#[rustfmt::skip]
pub const SETTINGS: &[Setting] = &[
    row(Some("duration"), Some("duration"), Some("duration"), Some("duration"), Real, "s", "walking time"),
    row(Some("settle_time"), Some("settle-time"), Some("settle_time"), Some("settle_time"), Real, "s", "standing time before the walk"),
    row(Some("feedforward"), None, Some("feedforward"), Some("feedforward"), Bool, "", "Newton-Euler feed-forward on the servos"),
    row(Some("feedforward_feet"), Some("feedforward-feet"), Some("feedforward_feet"), Some("feedforward_feet"), Choice, "", "the feet whose forces the feed-forward plans"),
    row(Some("cross_checks"), None, Some("cross_checks"), None, Bool, "", "the distributor's and Newton-Euler cross-checks every step"),
    row(Some("seed"), Some("seed"), None, Some("seed"), Integer, "", "seed of the rough terrain"),
    row(Some("urdf"), Some("urdf"), None, None, Path, "", "a URDF instead of the built-in PhantomX"),
    row(Some("pushes"), Some("push"), Some("pushes"), None, Table, "", "pushes during the walk"),
    row(Some("faults"), Some("fault"), Some("faults"), None, Table, "", "faults during the walk"),
    row(Some("robot.payload_mass"), Some("payload"), None, Some("payload"), Real, "kg", "a payload fixed to the body"),
    row(Some("robot.payload_com"), None, None, None, Vector, "m", "the payload's centre of mass in the body frame"),
    row(Some("robot.foot_offset"), Some("foot-offset"), None, None, Vector, "m", "every leg's foot point, in its last link's URDF frame"),
    row(Some("robot.feet"), None, None, None, Table, "m", "single legs' foot points, by their last link's name"),
    row(Some("robot.continuous_limits"), Some("continuous-limits"), None, None, Range, "rad", "the limits continuous leg joints are read with"),
    row(Some("robot.repair.balance"), Some("balance-inertia"), None, None, Bool, "", "raise a body's smallest principal moment to meet the triangle inequality"),
    row(Some("robot.repair.bound_mass"), Some("bound-mass"), None, None, Real, "kg", "the least mass of a body"),
    row(Some("robot.repair.bound_inertia"), Some("bound-inertia"), None, None, Real, "kg.m^2", "the least principal moment of a body"),
    row(Some("robot.repair.density"), Some("inertia-from-geometry"), None, None, Real, "kg/m^3", "mass properties from the collision primitives at this density"),
    row(Some("recovery.replan"), Some("no-replan"), None, None, Bool, "", "re-plan the gait for the working legs after a fault"),
    row(Some("recovery.detection"), Some("detection"), None, None, Choice, "", "how a failed leg becomes known"),
    row(Some("recovery.delay"), None, None, None, Real, "s", "delay of the detection"),
    row(Some("recovery.tracking_error"), None, None, None, Real, "rad", "tracking error of a failed servo"),
    row(Some("recovery.tracking_time"), None, None, None, Real, "s", "time beyond the tracking error"),
    row(Some("recovery.transition_time"), None, None, None, Real, "s", "blend of the joints into a new plan"),
    row(None, None, Some("recovery"), None, Table, "", "the recovery, as one table"),
    row(Some("gait.gait"), Some("gait"), Some("gait"), Some("gait"), Choice, "", "tripod, ripple, wave or tetrapod"),
    row(Some("gait.step_length"), Some("step-length"), Some("step_length"), Some("step_length"), Real, "m", "step length"),
    row(Some("gait.step_height"), Some("step-height"), Some("step_height"), Some("step_height"), Real, "m", "step height"),
    row(Some("gait.step_time"), Some("step-time"), Some("step_time"), Some("step_time"), Real, "s", "one gait cycle"),
    row(Some("gait.samples"), Some("samples"), Some("samples"), Some("samples"), Integer, "", "samples per step time of the gait tables"),
    row(Some("gait.support"), Some("support"), Some("support"), Some("support"), Choice, "", "stance support: paper or straight"),
    row(Some("gait.ramp_time"), None, Some("ramp_time"), Some("ramp_time"), Real, "s", "blend of a new command"),
    row(None, None, Some("neutral_feet"), None, Table, "m", "the feet's neutral positions"),
    row(Some("command.forward"), Some("forward"), None, Some("forward"), Real, "m/s", "forward speed"),
    row(Some("command.sideways"), Some("sideways"), None, Some("sideways"), Real, "m/s", "sideways speed, left positive"),
    row(Some("command.yaw_rate"), Some("yaw-rate"), None, Some("yaw_rate"), Real, "rad/s", "yaw rate, counter-clockwise positive"),
    row(None, None, Some("command"), None, Vector, "m/s, m/s, rad/s", "the command as one vector"),
    row(Some("sim.time_step"), Some("time-step"), Some("time_step"), Some("time_step"), Real, "s", "time step"),
    row(None, None, Some("gravity"), None, Real, "m/s^2", "gravity along world -z"),
    row(Some("sim.friction"), Some("friction"), Some("friction"), Some("friction"), Real, "", "friction coefficient of foot and ground"),
    row(Some("sim.restitution"), None, Some("restitution"), None, Real, "", "restitution of foot and ground"),
    row(Some("sim.solver_iterations"), None, Some("solver_iterations"), None, Integer, "", "Rapier's solver iterations per step"),
    row(Some("sim.articulation"), Some("articulation"), Some("articulation"), Some("articulation"), Choice, "", "Rapier's joints: multibody or leg-multibodies"),
    row(Some("sim.engine"), Some("engine"), Some("engine"), Some("engine"), Choice, "", "rapier or native"),
    row(Some("sim.terrain"), Some("terrain"), Some("terrain"), Some("terrain"), Choice, "", "flat, slope or rough"),
    row(Some("sim.slope"), Some("slope"), None, Some("slope"), Real, "rad", "slope angle of the slope terrain"),
    row(Some("sim.rough_amplitude"), None, None, Some("rough_amplitude"), Real, "m", "largest height of the rough terrain"),
    row(Some("sim.rough_cell"), None, None, None, Real, "m", "grid spacing of the rough terrain"),
    row(Some("sim.rough_size"), None, None, None, Real, "m", "side of the rough terrain"),
    row(Some("sim.contact.time_constant"), None, None, None, Real, "s", "native contact's time constant"),
    row(Some("sim.contact.damping_ratio"), None, None, None, Real, "", "native contact's damping ratio"),
    row(Some("sim.contact.friction_regularization"), None, None, None, Real, "m/s", "native contact's friction regularization"),
    row(Some("sim.contact.margin"), None, None, None, Real, "m", "native contact's margin"),
    row(Some("sim.contact.tolerance"), None, None, None, Real, "", "native contact solve's tolerance"),
    row(Some("sim.contact.max_iterations"), None, None, None, Integer, "", "native contact solve's most Newton iterations"),
    row(None, None, Some("contact"), None, Table, "", "the native contact model, as one table"),
    row(None, None, Some("compliance_slope"), None, Real, "", "the AX-12's compliance slope"),
    row(None, None, Some("armature"), None, Real, "kg.m^2", "the servos' reflected rotor inertia"),
    row(None, None, Some("stall_torque_scale"), None, Real, "", "the servos' stall torque over their URDF effort"),
    row(Some("output.log"), Some("output"), None, None, Path, "", "the MCAP log"),
    row(Some("output.report"), Some("report"), None, None, Path, "", "directory of the report"),
    row(Some("output.plots"), Some("plots"), None, None, Path, "", "directory of the figures"),
    row(Some("output.log_rate"), Some("log-rate"), None, None, Real, "Hz", "rate of the log's numeric topics"),
    row(Some("output.scene_rate"), None, None, None, Real, "Hz", "rate of /tf and the scene in the log"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::run::RunConfig;
    use crate::app::sweep::PARAMS;

    /// A value of `kind` as TOML, of the type the configuration's field takes.
    fn sample(kind: Kind) -> &'static str {
        match kind {
            Real => "1.5",
            Integer => "3",
            Bool => "true",
            Choice | Path => "\"x\"",
            Vector => "[0.0, 0.0, 0.0]",
            Range => "[0.0, 1.0]",
            Table => "[]",
        }
    }

    /// The keys of every value (not table) in `table`, dotted from `prefix`.
    fn leaves(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
        for (key, value) in table {
            let key = format!("{prefix}{key}");
            match value {
                toml::Value::Table(inner) => leaves(inner, &format!("{key}."), out),
                _ => out.push(key),
            }
        }
    }

    #[test]
    fn every_toml_key_of_the_table_is_one_the_run_config_takes() {
        for setting in SETTINGS {
            let Some(key) = setting.toml else { continue };
            // A value of the key's kind: taken, or refused for its value (a choice's name),
            // never for its key.
            let text = format!("{key} = {}", sample(setting.kind));
            if let Err(e) = RunConfig::from_toml(&text) {
                assert!(!e.to_string().contains("unknown field"), "{text}: {e}");
            }
        }
        // The check can fail: a key the configuration does not have is refused as such.
        let error = RunConfig::from_toml("gait.stride = 1.5").unwrap_err();
        assert!(error.to_string().contains("unknown field"), "{error}");
    }

    #[test]
    fn every_key_of_the_run_config_is_in_the_table() {
        let table: toml::Table = toml::from_str(&RunConfig::default().to_toml()).unwrap();
        let mut keys = Vec::new();
        leaves(&table, "", &mut keys);
        assert!(keys.len() > 40, "{keys:?}");
        let missing: Vec<&String> = keys
            .iter()
            .filter(|k| !SETTINGS.iter().any(|s| s.toml == Some(k.as_str())))
            .collect();
        assert!(
            missing.is_empty(),
            "keys missing from SETTINGS: {missing:?}"
        );
    }

    #[test]
    fn the_sweep_varies_the_rows_with_a_sweep_name() {
        let named: Vec<&Setting> = SETTINGS.iter().filter(|s| s.sweep.is_some()).collect();
        assert_eq!(
            PARAMS.len(),
            named.len(),
            "a swept row without a TOML key or sweepable kind"
        );
        for (param, setting) in PARAMS.iter().zip(named) {
            assert!(
                matches!(param.kind, Real | Integer | Bool | Choice),
                "{setting:?} cannot be swept"
            );
            assert_eq!(Some(param.name), setting.sweep);
            assert_eq!(Some(param.key), setting.toml);
            assert_eq!(param.unit, setting.unit);
        }
    }

    #[test]
    fn names_are_unique_in_each_column() {
        let columns: [fn(&Setting) -> Option<&'static str>; 4] =
            [|s| s.toml, |s| s.flag, |s| s.python, |s| s.sweep];
        for column in columns {
            let mut names: Vec<&str> = SETTINGS.iter().filter_map(column).collect();
            let all = names.len();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), all, "{names:?}");
        }
        for setting in SETTINGS {
            assert!(!setting.help.is_empty(), "{setting:?}");
        }
    }
}
