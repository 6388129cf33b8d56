//! Criterion benchmarks of the foot-force distributor, on the built-in PhantomX standing with
//! its body 0.15 m up: 3 and 6 stance feet, quasi-static (the closed-form fast path) and
//! accelerating (friction cones active, Clarabel), warm (the distributor built once, each call
//! updates and solves) and cold (set-up plus solve), second-order cones and pyramids.
//!
//! `HEXAPOD_QP_INSTANCES=path cargo bench -p hexapod-dyn --bench distribution` writes the same
//! instances (and this distributor's answers) as JSON to `path` instead of benchmarking:
//! `scripts/bench_qp_reference.py` reads them to time OSQP, proxsuite and quadprog on them.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, criterion_group};
use hexapod_dyn::{
    DistributorSettings, ForceDistributor, ForceRequest, FrictionModel, GRAVITY, Objective,
};
use hexapod_kin::{BodyPose, Robot};
use nalgebra::Vector3;

/// A benchmark instance: its name, stance-foot count, and request.
struct Instance {
    name: &'static str,
    feet: usize,
    request: ForceRequest,
}

/// The instances: the paper's tripod {2, 4, 6} and all six feet, quasi-static and accelerating
/// forward (cones, and pyramids with the same `mu`, active in the optimum).
fn instances() -> Vec<Instance> {
    let robot = Robot::phantomx();
    let pose = BodyPose::from_rpy(Vector3::new(0.0, 0.0, 0.15), 0.0, 0.0, 0.0);
    let q = robot.standing_pose();
    let tripod = [false, true, false, true, false, true];
    let request = |stance, mu, acceleration: Vector3<f64>| {
        let mut r = ForceRequest::from_robot(&robot, &q, &pose, stance, mu);
        r.com_acceleration = acceleration;
        r
    };
    vec![
        Instance {
            name: "tripod_static",
            feet: 3,
            request: request(tripod, 0.6, Vector3::zeros()),
        },
        Instance {
            name: "six_static",
            feet: 6,
            request: request([true; 6], 0.6, Vector3::zeros()),
        },
        Instance {
            name: "tripod_accelerating",
            feet: 3,
            request: request(tripod, 0.6, Vector3::new(4.0, 1.0, 0.0)),
        },
        Instance {
            name: "six_accelerating",
            feet: 6,
            request: request([true; 6], 0.6, Vector3::new(4.0, 1.0, 0.0)),
        },
    ]
}

fn settings(friction: FrictionModel) -> DistributorSettings {
    DistributorSettings {
        friction,
        ..Default::default()
    }
}

/// Clarabel alone: no closed form, no active-set method.
fn clarabel_only(friction: FrictionModel) -> DistributorSettings {
    DistributorSettings {
        friction,
        fast_path: false,
        active_set: false,
        ..Default::default()
    }
}

/// Benchmark ids: `{warm,cold}/{instance}/{cone,pyramid}/{auto,clarabel}/{n}feet`, where
/// `auto` is the distributor as configured by default (closed form, then the active-set
/// method, then Clarabel) and `clarabel` sends every request to Clarabel.
fn bench_distribution(c: &mut Criterion) {
    let mut group = c.benchmark_group("distribution");
    for instance in instances() {
        for (model, friction) in [
            ("cone", FrictionModel::Cone),
            ("pyramid", FrictionModel::Pyramid),
        ] {
            for (path, make) in [
                ("auto", settings as fn(FrictionModel) -> DistributorSettings),
                ("clarabel", clarabel_only),
            ] {
                let r = &instance.request;
                let mut d = ForceDistributor::new(make(friction)).expect("valid settings");
                let s = d.solve(r).expect("valid request");
                assert!(s.is_solved(), "{} {model}: {:?}", instance.name, s.status);
                let id = format!("{}/{model}/{path}/{}feet", instance.name, instance.feet);
                group.bench_function(format!("warm/{id}"), |b| {
                    b.iter(|| d.solve(black_box(r)).unwrap())
                });
                group.bench_function(format!("cold/{id}"), |b| {
                    b.iter(|| {
                        ForceDistributor::new(make(friction))
                            .unwrap()
                            .solve(black_box(r))
                            .unwrap()
                    })
                });
            }
        }
    }
    // The torque objective with the servo limits' rows built.
    let accelerating = instances().pop().unwrap();
    let mut r = accelerating.request.clone();
    r.objective = Objective::joint_torque();
    r.torque_limits = Some(hexapod_dyn::joint_effort_limits(&Robot::phantomx()));
    for (path, fast) in [("auto", true), ("clarabel", false)] {
        let mut d = ForceDistributor::new(DistributorSettings {
            torque_limit_rows: true,
            fast_path: fast,
            active_set: fast,
            ..Default::default()
        })
        .unwrap();
        group.bench_function(
            format!("warm/six_accelerating/cone-torque-objective-limits/{path}/6feet"),
            |b| b.iter(|| d.solve(black_box(&r)).unwrap()),
        );
    }
    group.finish();
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("[{:e}, {:e}, {:e}]", v.x, v.y, v.z)
}

/// The instances and this distributor's answers, as JSON.
fn instances_json() -> String {
    let mut out = String::from("{\n  \"gravity\": ");
    let _ = write!(out, "{GRAVITY:e},\n  \"instances\": [\n");
    let all = instances();
    for (k, instance) in all.iter().enumerate() {
        let r = &instance.request;
        let feet: Vec<String> = r.feet.iter().map(vec3).collect();
        let stance: Vec<&str> = r
            .stance
            .iter()
            .map(|&s| if s { "true" } else { "false" })
            .collect();
        let weights = match r.objective {
            Objective::ForceNorm { weights } => weights,
            Objective::JointTorque { .. } => unreachable!("the instances use the force norm"),
        };
        let _ = write!(
            out,
            "    {{\"name\": \"{}\", \"stance\": [{}], \"feet\": [{}], \"com\": {}, \"mass\": {:e}, \
             \"com_acceleration\": {}, \"angular_momentum_rate\": {}, \"friction\": {:e}, \
             \"min_normal_force\": {:e}, \"weights\": [{}]",
            instance.name,
            stance.join(", "),
            feet.join(", "),
            vec3(&r.com),
            r.mass,
            vec3(&r.com_acceleration),
            vec3(&r.angular_momentum_rate),
            r.friction,
            r.min_normal_force,
            weights.map(|w| format!("{w:e}")).join(", "),
        );
        for (model, friction) in [
            ("cone", FrictionModel::Cone),
            ("pyramid", FrictionModel::Pyramid),
        ] {
            for (path, make) in [
                ("auto", settings as fn(FrictionModel) -> DistributorSettings),
                ("clarabel", clarabel_only),
            ] {
                let s = ForceDistributor::new(make(friction))
                    .unwrap()
                    .solve(r)
                    .unwrap();
                let forces: Vec<String> = s.forces.iter().map(vec3).collect();
                let _ = write!(
                    out,
                    ", \"{model}_{path}\": {{\"status\": \"{:?}\", \"method\": \"{:?}\", \
                     \"iterations\": {}, \"objective\": {:e}, \"forces\": [{}]}}",
                    s.status,
                    s.method,
                    s.iterations,
                    s.objective,
                    forces.join(", ")
                );
            }
        }
        out.push('}');
        out.push_str(if k + 1 < all.len() { ",\n" } else { "\n" });
    }
    out.push_str("  ]\n}\n");
    out
}

criterion_group!(benches, bench_distribution);

fn main() {
    if let Ok(path) = std::env::var("HEXAPOD_QP_INSTANCES") {
        std::fs::write(&path, instances_json()).expect("writable instance file");
        eprintln!("wrote the distributor's benchmark instances to {path}");
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
