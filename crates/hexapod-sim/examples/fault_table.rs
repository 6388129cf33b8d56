//! The fault table of the README: the paper's walk with one fault of each kind on a corner
//! leg (1) and a middle leg (2), and the two middle legs lost, with and without the
//! fault-tolerant re-planning; for each, whether the robot stays up, how far it walks after
//! the fault, and the peak torque of the joints of the legs that still work against stall.
//!
//! `cargo run --release -p hexapod-sim --example fault_table [-- --engine native|rapier]`

use std::sync::atomic::AtomicBool;

use hexapod_kin::{NUM_LEGS, Robot};
use hexapod_sim::control::{WalkEventKind, leg_numbers};
use hexapod_sim::walk::ScheduledFault;
use hexapod_sim::walk::{WalkConfig, WalkSeries, rollout_batch_map};
use hexapod_sim::{Engine, SimError};

/// Walk time (s) of the faults.
const FAULT_TIME: f64 = 2.0;
/// Walking time (s).
const DURATION: f64 = 14.0;
/// Lowest body height (m) and largest roll or pitch (rad) of a robot that stays up.
const MIN_HEIGHT: f64 = 0.10;
const MAX_TILT: f64 = 0.35;

/// One row of the table.
struct Row {
    case: String,
    replan: bool,
    result: Result<Figures, String>,
}

/// What a walk shows after its faults.
struct Figures {
    lowest: f64,
    tilt: f64,
    distance: f64,
    before: f64,
    peak_ratio: f64,
    replanned: Option<String>,
}

fn figures(series: &WalkSeries, faulty: &[bool; NUM_LEGS]) -> Figures {
    let dt = series.config.sim.time_step;
    let at = ((FAULT_TIME / dt).round() as usize).min(series.samples.len().saturating_sub(1));
    let (before, after) = series.samples.split_at(at);
    let start = before.last().map_or(&series.start, |s| &s.sensors);
    let end = after.last().map_or(start, |s| &s.sensors);
    let mut lowest = f64::INFINITY;
    let mut tilt: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for s in after {
        let (roll, pitch, _) = s.sensors.base_pose().rpy();
        lowest = lowest.min(s.sensors.base_position.z);
        tilt = tilt.max(roll.abs()).max(pitch.abs());
        for j in (0..18).filter(|j| !faulty[j / 3]) {
            peak = peak.max(s.sensors.torque[j].abs() / series.stall_torque[j]);
        }
    }
    let replanned = series.events.iter().find_map(|e| match &e.kind {
        WalkEventKind::Replanned { working, .. } => Some(format!("legs {}", leg_numbers(working))),
        WalkEventKind::ReplanFailed(reason) => Some(format!("failed: {reason}")),
        _ => None,
    });
    Figures {
        lowest,
        tilt,
        distance: (end.base_position - start.base_position).x,
        before: (start.base_position - series.start.base_position).x,
        peak_ratio: peak,
        replanned,
    }
}

fn main() -> Result<(), SimError> {
    let engine = match std::env::args().skip_while(|a| a != "--engine").nth(1) {
        Some(name) => Engine::from_name(&name).ok_or_else(|| SimError::UnknownChoice {
            name: "--engine",
            value: name,
            allowed: "native, rapier".into(),
        })?,
        None => Engine::Native,
    };
    let robot = Robot::phantomx();
    let mut cases: Vec<(String, Vec<ScheduledFault>)> = Vec::new();
    for (kind, joint, name) in [
        ("limp", "femur", "limp femur"),
        ("stuck", "femur", "stuck femur"),
        ("weak:0.3", "femur", "weak femur (30 % of stall)"),
        ("lost", "all", "lost leg"),
    ] {
        for (leg, place) in [(1, "corner"), (2, "middle")] {
            let text = format!("{FAULT_TIME},{leg},{joint},{kind}");
            cases.push((
                format!("{name}, leg {leg} ({place})"),
                vec![ScheduledFault::parse(&text)?],
            ));
        }
    }
    for (legs, name) in [((2, 5), "both middles"), ((1, 4), "a diagonal pair")] {
        cases.push((
            format!("lost legs {} and {} ({name})", legs.0, legs.1),
            vec![
                ScheduledFault::parse(&format!("{FAULT_TIME},{},all,lost", legs.0))?,
                ScheduledFault::parse(&format!("{FAULT_TIME},{},all,lost", legs.1))?,
            ],
        ));
    }
    let mut configs = Vec::new();
    for (case, faults) in &cases {
        for replan in [false, true] {
            let mut config = WalkConfig::paper();
            config.sim.engine = engine;
            config.duration = DURATION;
            config.faults = faults.clone();
            config.recovery.replan = replan;
            configs.push((case.clone(), replan, config));
        }
    }
    let walks: Vec<(&Robot, &WalkConfig)> = configs.iter().map(|(_, _, c)| (&robot, c)).collect();
    eprintln!(
        "{} walks of {DURATION} s on the {} engine...",
        walks.len(),
        engine.name()
    );
    let results = rollout_batch_map(&walks, &AtomicBool::new(false), |result| {
        result.map(|series| {
            let mut faulty = [false; NUM_LEGS];
            for fault in &series.config.faults {
                faulty[fault.fault.leg.index()] = true;
            }
            figures(&series, &faulty)
        })
    });
    let rows: Vec<Row> = configs
        .iter()
        .zip(results)
        .map(|((case, replan, _), result)| Row {
            case: case.clone(),
            replan: *replan,
            result: result.map_err(|e| e.to_string()),
        })
        .collect();
    println!(
        "Paper's walk on the {} engine, fault at {FAULT_TIME} s, {DURATION} s in all (stays up: \
         body above {MIN_HEIGHT} m, roll and pitch within {:.0} deg, after the fault):\n",
        engine.name(),
        MAX_TILT.to_degrees()
    );
    println!(
        "| fault | re-planned | stays up | lowest body (m) | largest tilt (deg) | walked after the fault (m) | peak torque of the working legs / stall |"
    );
    println!("|---|---|---|---|---|---|---|");
    for row in &rows {
        match &row.result {
            Ok(f) => println!(
                "| {} | {} | {} | {:.3} | {:.1} | {:.3} (before: {:.3}) | {:.2} |",
                row.case,
                if row.replan {
                    f.replanned.as_deref().unwrap_or("not detected")
                } else {
                    "no"
                },
                if f.lowest > MIN_HEIGHT && f.tilt < MAX_TILT {
                    "yes"
                } else {
                    "**no**"
                },
                f.lowest,
                f.tilt.to_degrees(),
                f.distance,
                f.before,
                f.peak_ratio
            ),
            Err(e) => println!(
                "| {} | {} | **stopped**: {e} | | | | |",
                row.case,
                if row.replan { "yes" } else { "no" }
            ),
        }
    }
    Ok(())
}
