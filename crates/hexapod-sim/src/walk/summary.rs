//! The figures of merit of a walk ([`WalkSummary`]): what the paper reports and what the
//! cross-checks give.

use hexapod_kin::{JointVector, LegId, NUM_LEGS, support_margin};
use nalgebra::Vector3;

use crate::control::WalkEvent;
use crate::engine::Engine;
use crate::walk::{Push, WalkSeries};

/// The figures of merit of a walk: what the paper reports and what the cross-checks give.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkSummary {
    /// The engine that simulated the walk.
    pub engine: Engine,
    /// Steps summarized.
    pub steps: usize,
    /// Walked time (s).
    pub duration: f64,
    /// Distance the base moved in the ground plane (m), and the planner's distance for the
    /// same time.
    pub distance: f64,
    /// See `distance` (m).
    pub planned_distance: f64,
    /// The robot's weight (N).
    pub weight: f64,
    /// Fraction of the steps where the feet on the ground are exactly the legs the gait has
    /// in stance (the rest are load transfers, with lifting or landing feet still loaded).
    pub matched_fraction: f64,
    /// Mean, over the matched steps, of the sum of the stance legs' normal forces over the
    /// weight.
    pub stance_sum_ratio: f64,
    /// Fraction of the matched steps where that sum is within 5 % of the weight.
    pub stance_sum_within_5_percent: f64,
    /// Mean normal force (N) on the legs the gait has in swing, per step, over all steps.
    pub swing_force: f64,
    /// Each leg's mean normal force (N) while the gait has it in stance, over the matched
    /// steps.
    pub stance_normal_force: [f64; NUM_LEGS],
    /// The largest `|torque|` (N.m) of each joint, leg-major.
    pub peak_torque: JointVector,
    /// The servos' absolute mechanical work (J): `sum |torque * rate| dt` over the joints and
    /// steps, what the walk costs in energy before the motors' losses.
    pub energy: f64,
    /// The least static stability margin (m) over the steps: the distance from the measured
    /// centre of mass's vertical projection to the nearest edge of the support polygon of the
    /// feet in contact ([`hexapod_kin::support_margin`]; negative outside it, `-inf` with no
    /// foot down).
    pub stability_margin: f64,
    /// Each joint's stall torque (N.m, leg-major), what `peak_torque` compares with.
    pub stall_torque: JointVector,
    /// Mean horizontal speed (m/s) of the feet in contact: slip.
    pub slip_speed: f64,
    /// Range of the base height (m): lowest and highest.
    pub height_range: (f64, f64),
    /// Ranges (rad) of the base roll and pitch: lowest and highest.
    pub roll_range: (f64, f64),
    /// See `roll_range`.
    pub pitch_range: (f64, f64),
    /// RMS difference (N) between the distributor's and the measured normal forces of the
    /// stance feet (along each contact's normal: world z on flat ground), over the matched
    /// steps with a prediction (three feet down for a tripod: statically determinate), and the
    /// number of those steps.
    pub distributor_normal_rms: f64,
    /// See `distributor_normal_rms`.
    pub distributor_steps: usize,
    /// RMS (N) of the measured normal forces over the same feet and steps, for scale.
    pub measured_normal_rms: f64,
    /// RMS difference (N.m) between the Newton-Euler and the applied joint torques, and the
    /// RMS of the applied torques, over the steps with the check.
    pub newton_euler_rms: f64,
    /// See `newton_euler_rms`.
    pub applied_torque_rms: f64,
    /// The pushes of the walk.
    pub pushes: Vec<Push>,
    /// What happened during the walk: faults, their detection, re-plans.
    pub events: Vec<WalkEvent>,
}

impl WalkSeries {
    /// The figures of merit of this walk.
    pub fn summary(&self) -> WalkSummary {
        let n = self.samples.len().max(1) as f64;
        let dt = self.config.sim.time_step;
        let end = self.samples.last().map_or(&self.start, |s| &s.sensors);
        let planned_end = self
            .samples
            .last()
            .map_or(Vector3::zeros(), |s| s.planned_position);
        let weight = self.weight;
        let mut stance_sum = 0.0;
        let mut within = 0usize;
        let mut matched = 0usize;
        let mut swing = 0.0;
        let mut leg_sum = [0.0; NUM_LEGS];
        let mut leg_count = [0usize; NUM_LEGS];
        let mut peak = JointVector::zeros();
        let (mut energy, mut margin) = (0.0, f64::INFINITY);
        let (mut slip, mut slip_count) = (0.0, 0usize);
        let mut height = (f64::INFINITY, f64::NEG_INFINITY);
        let mut roll = height;
        let mut pitch = height;
        let (mut dist_sq, mut meas_sq, mut dist_n, mut dist_steps) = (0.0, 0.0, 0usize, 0usize);
        let (mut ne_sq, mut tau_sq, mut ne_n) = (0.0, 0.0, 0usize);
        let widen = |r: &mut (f64, f64), x: f64| *r = (r.0.min(x), r.1.max(x));
        for (k, s) in self.samples.iter().enumerate() {
            let sensors = &s.sensors;
            let previous = k
                .checked_sub(1)
                .map_or(&self.start, |k| &self.samples[k].sensors);
            let is_matched = sensors.contacts() == s.stance;
            let mut sum = 0.0;
            for (i, foot) in sensors.feet.iter().enumerate() {
                let fz = foot.normal_force.norm();
                if s.stance[i] {
                    sum += fz;
                    if is_matched {
                        leg_sum[i] += fz;
                        leg_count[i] += 1;
                    }
                } else {
                    swing += fz;
                }
                if foot.in_contact {
                    let velocity = (foot.position - previous.feet[i].position) / dt;
                    slip += velocity.xy().norm();
                    slip_count += 1;
                }
            }
            if is_matched {
                matched += 1;
                stance_sum += sum / weight;
                if (sum / weight - 1.0).abs() <= 0.05 {
                    within += 1;
                }
            }
            for j in 0..peak.len() {
                peak[j] = peak[j].max(sensors.torque[j].abs());
            }
            energy += sensors.servo_power() * dt;
            let mut feet = [(nalgebra::Vector2::zeros(), LegId::LeftFront); NUM_LEGS];
            let mut down = 0;
            for (leg, foot) in LegId::ALL.into_iter().zip(&sensors.feet) {
                if foot.in_contact {
                    feet[down] = (foot.contact_point.xy(), leg);
                    down += 1;
                }
            }
            margin = margin.min(support_margin(&mut feet[..down], &sensors.com.xy()).0);
            let (r, p, _) = sensors.base_pose().rpy();
            widen(&mut height, sensors.base_position.z);
            widen(&mut roll, r);
            widen(&mut pitch, p);
            if let (true, Some(predicted)) = (is_matched, &s.predicted_forces) {
                dist_steps += 1;
                for (i, foot) in sensors.feet.iter().enumerate() {
                    if foot.in_contact {
                        // Along the contact's normal (world z on flat ground).
                        let measured = foot.normal_force.norm();
                        let normal = foot.normal_force / measured.max(f64::MIN_POSITIVE);
                        dist_sq += (predicted[i].dot(&normal) - measured).powi(2);
                        meas_sq += measured.powi(2);
                        dist_n += 1;
                    }
                }
            }
            if let Some(ne) = &s.newton_euler_torque {
                ne_sq += (ne - sensors.torque).norm_squared();
                tau_sq += sensors.torque.norm_squared();
                ne_n += ne.len();
            }
        }
        let rms = |sq: f64, n: usize| {
            if n > 0 {
                (sq / n as f64).sqrt()
            } else {
                f64::NAN
            }
        };
        WalkSummary {
            engine: self.config.sim.engine,
            steps: self.samples.len(),
            duration: self.samples.len() as f64 * dt,
            distance: (end.base_position - self.start.base_position).xy().norm(),
            planned_distance: planned_end.xy().norm(),
            weight,
            matched_fraction: matched as f64 / n,
            stance_sum_ratio: stance_sum / matched.max(1) as f64,
            stance_sum_within_5_percent: within as f64 / matched.max(1) as f64,
            swing_force: swing / n,
            stance_normal_force: std::array::from_fn(|i| leg_sum[i] / leg_count[i].max(1) as f64),
            peak_torque: peak,
            energy,
            stability_margin: if self.samples.is_empty() {
                f64::NAN
            } else {
                margin
            },
            stall_torque: self.stall_torque,
            slip_speed: if slip_count > 0 {
                slip / slip_count as f64
            } else {
                0.0
            },
            height_range: height,
            roll_range: roll,
            pitch_range: pitch,
            distributor_normal_rms: rms(dist_sq, dist_n),
            distributor_steps: dist_steps,
            measured_normal_rms: rms(meas_sq, dist_n),
            newton_euler_rms: rms(ne_sq, ne_n),
            applied_torque_rms: rms(tau_sq, ne_n),
            pushes: self.config.pushes.clone(),
            events: self.events.clone(),
        }
    }
}

impl WalkSummary {
    /// A plain-text table of this summary, for people: the paper's figures of merit beside
    /// what they are compared with.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let w = &mut out;
        let deg = f64::to_degrees;
        // Writing to a String cannot fail.
        let _ = writeln!(
            w,
            "walk of {:.2} s ({} steps) on the {} engine:",
            self.duration,
            self.steps,
            self.engine.name()
        );
        let _ = writeln!(
            w,
            "  distance                 {:.4} m of {:.4} m planned ({:.0} %)",
            self.distance,
            self.planned_distance,
            100.0 * self.distance / self.planned_distance.max(1e-12)
        );
        let _ = writeln!(
            w,
            "  one tripod down          {:.0} % of the steps; its normal forces sum to {:.3} x the weight ({:.2} N), within 5 % on {:.0} % of them",
            100.0 * self.matched_fraction,
            self.stance_sum_ratio,
            self.weight,
            100.0 * self.stance_sum_within_5_percent
        );
        let _ = writeln!(
            w,
            "  swing feet               {:.2} N on average (load transfers at lift-off and touch-down)",
            self.swing_force
        );
        let _ = write!(w, "  stance normal force (N)  ");
        for (leg, f) in hexapod_kin::LegId::ALL.iter().zip(self.stance_normal_force) {
            let _ = write!(w, "  {}: {f:.2}", leg.number());
        }
        let _ = writeln!(w, "  (mean while one tripod is down)");
        let _ = write!(w, "  peak |torque| (N.m)      coxa/femur/tibia:");
        for leg in hexapod_kin::LegId::ALL {
            let i = 3 * leg.index();
            let _ = write!(
                w,
                "  {}: {:.2}/{:.2}/{:.2}",
                leg.number(),
                self.peak_torque[i],
                self.peak_torque[i + 1],
                self.peak_torque[i + 2]
            );
        }
        let _ = writeln!(w, "  (stall torque {:.2})", self.stall_torque.min());
        let _ = writeln!(
            w,
            "  energy                   {:.2} J servo work; least stability margin {:.1} mm",
            self.energy,
            1e3 * self.stability_margin
        );
        let _ = writeln!(
            w,
            "  foot slip                {:.2} mm/s mean horizontal speed of the feet down",
            1e3 * self.slip_speed
        );
        let _ = writeln!(
            w,
            "  body height              {:.4} .. {:.4} m; roll {:.2} .. {:.2} deg; pitch {:.2} .. {:.2} deg",
            self.height_range.0,
            self.height_range.1,
            deg(self.roll_range.0),
            deg(self.roll_range.1),
            deg(self.pitch_range.0),
            deg(self.pitch_range.1)
        );
        let _ = writeln!(
            w,
            "  distributor - measured   {:.3} N RMS on the tripod's normal forces (RMS of the forces {:.2} N, {} steps)",
            self.distributor_normal_rms, self.measured_normal_rms, self.distributor_steps
        );
        let _ = writeln!(
            w,
            "  Newton-Euler - applied   {:.4} N.m RMS (RMS of the applied torques {:.3} N.m)",
            self.newton_euler_rms, self.applied_torque_rms
        );
        for push in &self.pushes {
            let f = push.force;
            let _ = writeln!(
                w,
                "  push                     [{:.2}, {:.2}, {:.2}] N on {} from {:.3} s for {:.3} s",
                f.x,
                f.y,
                f.z,
                push.body.name(),
                push.time,
                push.duration
            );
        }
        for event in &self.events {
            let _ = writeln!(w, "  event                    {event}");
        }
        out
    }
}
