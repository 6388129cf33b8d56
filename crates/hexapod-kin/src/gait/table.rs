//! Sampled trajectories: the table of a steady walk (the paper's 41 samples a step time) and
//! of a walk under a schedule of commands, with CSV export.

use std::io::{self, Write};

use super::{
    GaitError, GaitPlanner, GaitSample, GaitState, Interval, LegPhase, StabilityMargin, WalkCommand,
};
use crate::{LegId, LegJoint};

/// A sampled walk: one [`GaitSample`] and its [`StabilityMargin`] per instant, in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GaitTable {
    /// The samples.
    pub samples: Vec<GaitSample>,
    /// The stability margin of each sample.
    pub margins: Vec<StabilityMargin>,
}

impl GaitTable {
    /// Number of instants.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the table has no instant.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The smallest stability margin over the table (m; `inf` when empty).
    pub fn min_margin(&self) -> f64 {
        self.margins
            .iter()
            .map(|m| m.margin)
            .fold(f64::INFINITY, f64::min)
    }

    fn push(&mut self, planner: &GaitPlanner, sample: GaitSample) {
        self.margins.push(planner.stability_margin(&sample));
        self.samples.push(sample);
    }

    /// Writes the table as CSV with a header row: `t` (s), `phase`, body `x`, `y`, `z` (m),
    /// `yaw` (rad); the 18 angles `q_legN_<joint>` (rad), rates `dq_...` (rad/s) and
    /// accelerations `ddq_...` (rad/s^2); feet in the body frame `foot_body_legN_<x|y|z>` and
    /// the world frame `foot_world_legN_<x|y|z>` (m); `stance_legN` (1 stance, 0 swing); and
    /// `margin` (m).
    pub fn write_csv<W: Write>(&self, mut out: W) -> io::Result<()> {
        let mut header = vec!["t".to_owned(), "phase".to_owned()];
        header.extend(["x", "y", "z", "yaw"].map(String::from));
        for prefix in ["q", "dq", "ddq"] {
            for leg in LegId::ALL {
                for joint in LegJoint::ALL {
                    header.push(format!("{prefix}_leg{}_{joint}", leg.number()));
                }
            }
        }
        for frame in ["body", "world"] {
            for leg in LegId::ALL {
                for axis in ["x", "y", "z"] {
                    header.push(format!("foot_{frame}_leg{}_{axis}", leg.number()));
                }
            }
        }
        for leg in LegId::ALL {
            header.push(format!("stance_leg{}", leg.number()));
        }
        header.push("margin".to_owned());
        writeln!(out, "{}", header.join(","))?;
        for (s, m) in self.samples.iter().zip(&self.margins) {
            let p = &s.body_pose;
            let mut row = vec![
                s.time,
                s.cycle_phase,
                p.position.x,
                p.position.y,
                p.position.z,
                p.rpy().2,
            ];
            for v in [&s.q, &s.dq, &s.ddq] {
                row.extend(v.iter());
            }
            for feet in [&s.feet_body, &s.feet_world] {
                row.extend(feet.iter().flat_map(|f| f.iter().copied()));
            }
            row.extend(
                s.phases
                    .iter()
                    .map(|&ph| if ph == LegPhase::Stance { 1.0 } else { 0.0 }),
            );
            row.push(m.margin);
            let text: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
            writeln!(out, "{}", text.join(","))?;
        }
        Ok(())
    }
}

impl GaitPlanner {
    /// One step time of the steady walk under `command`, as the paper samples it:
    /// [`GaitParams::samples`](crate::GaitParams::samples) instants from 0 to the step time,
    /// both included (41 samples of 2 s: every 50 ms).
    pub fn cycle_table(&self, command: WalkCommand) -> Result<GaitTable, GaitError> {
        self.steady_table(command, self.params.step_time)
    }

    /// The steady walk under `command` from `t = 0` to `duration` (s, `>= 0`), sampled every
    /// `step_time / (samples - 1)` s, both ends included when `duration` is a multiple of it.
    /// Errors as for [`GaitPlanner::check_command`], [`GaitError::OutOfRange`] for
    /// `duration`, and as for [`GaitPlanner::evaluate`].
    pub fn steady_table(
        &self,
        command: WalkCommand,
        duration: f64,
    ) -> Result<GaitTable, GaitError> {
        self.check_command(&command)?;
        Interval::closed_open(0.0, f64::INFINITY).check("duration", duration)?;
        let dt = self.params.step_time / (self.params.samples - 1) as f64;
        let n = (duration / dt + 1e-9).floor() as usize;
        let mut table = GaitTable::default();
        let mut sample = GaitSample::default();
        for k in 0..=n {
            self.evaluate_steady(command, k as f64 * dt, &mut sample)?;
            table.push(self, sample);
        }
        Ok(table)
    }

    /// Runs the walk `state` for `duration` s (`>= 0`) in steps of `dt` s (`> 0`), giving it
    /// each command of `commands` (pairs of a time in s from the start, in non-decreasing
    /// order, and a command) at its time, and records a row at the start and after every
    /// step. Everything is checked before the walk starts: `dt`, `duration`, the command
    /// times ([`GaitError::OutOfRange`] naming `commands[i].time`) and the commands
    /// ([`GaitPlanner::check_command`]). On success `state` is left at the end of the walk.
    pub fn simulate(
        &self,
        state: &mut GaitState,
        commands: &[(f64, WalkCommand)],
        duration: f64,
        dt: f64,
    ) -> Result<GaitTable, GaitError> {
        Interval::POSITIVE.check("dt", dt)?;
        Interval::closed_open(0.0, f64::INFINITY).check("duration", duration)?;
        let mut previous = 0.0;
        for (i, (time, command)) in commands.iter().enumerate() {
            Interval::closed_open(previous, f64::INFINITY)
                .check(&format!("commands[{i}].time"), *time)?;
            previous = *time;
            self.check_command(command)?;
        }
        let start = state.time;
        let steps = (duration / dt + 1e-9).floor() as usize;
        let mut table = GaitTable::default();
        let mut sample = GaitSample::default();
        let mut next = 0;
        for k in 0..=steps {
            let elapsed = k as f64 * dt;
            while let Some(&(time, command)) = commands.get(next) {
                if time > elapsed + 1e-12 {
                    break;
                }
                self.advance(state, (start + time - state.time).max(0.0))?;
                self.set_command(state, command)?;
                next += 1;
            }
            self.advance(state, (start + elapsed - state.time).max(0.0))?;
            self.evaluate(state, &mut sample)?;
            table.push(self, sample);
        }
        Ok(table)
    }
}
