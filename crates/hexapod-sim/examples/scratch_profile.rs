//! scratch profile
use hexapod_kin::{Robot, GaitPlanner, GaitParams, GaitSample, WalkCommand};
use hexapod_sim::{Engine, SimConfig, Terrain, Simulation};
fn main() {
    let robot = Robot::phantomx();
    let rough = std::env::var("ROUGH").is_ok();
    let terrain = if rough { Terrain::Rough { amplitude: 0.005, cell: 0.05, size: 4.0, seed: 0 } } else { Terrain::Flat };
    for _ in 0..3 {
        let mut sim = Simulation::new(&robot, SimConfig { engine: Engine::Native, terrain, ..SimConfig::default() }).unwrap();
        let planner = GaitPlanner::new(&robot, GaitParams::paper()).unwrap();
        let mut state = planner.standing();
        let mut plan = GaitSample::default();
        planner.evaluate(&state, &mut plan).unwrap();
        planner.set_command(&mut state, WalkCommand::forward(planner.max_forward_speed())).unwrap();
        let mut hist = [0usize; 60];
        let t = std::time::Instant::now();
        for step in 1..=10000 {
            let lag = step as f64 * 1e-3 - state.time();
            planner.advance(&mut state, lag).unwrap();
            planner.evaluate(&state, &mut plan).unwrap();
            sim.step(&plan.q, None).unwrap();
            hist[sim.contact_iterations().unwrap().min(59)] += 1;
        }
        let el = t.elapsed();
        println!("{:?} per step; iterations histogram {:?}", el / 10000, &hist[..12]);
    }
}
