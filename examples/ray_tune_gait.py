"""A Ray Tune search for the gait that walks farthest per joule within the servos' stall torque.

Random search (Tune's basic generator, seeded) over the gait (tripod, ripple, wave,
tetrapod), step length (20-60 mm), step height (20-40 mm) and step time (0.6-3 s), each
trial a short walk (4 s by default) on the native engine carrying a payload (1 kg by
default, so that the stall constraint bites), scored by ``hexapod.ray.gait_objective``:
distance per joule of servo work (m/J) for a feasible walk. Infeasible trials are kept with
a penalty score, not filtered: a walk with a joint over its stall torque scores
-peak/stall (below -1, under every feasible walk); a plan the gait planner rejects (a joint
over its speed limit: too short a step time for the gait and step height) scores -10.
Prints the best config and the best trials; ``--address`` (or ``RAY_ADDRESS``) joins a
cluster, a local Ray instance runs otherwise. About 20 s on 2 cores; Tune keeps the trials
in ``~/ray_results/ray_tune_gait``. Needs ``pip install "hexapod[ray]"``.

    python examples/ray_tune_gait.py [--samples 20] [--duration 4] [--payload 1.0] [--seed 0] [--address ADDRESS]
"""

import argparse
import os

import ray
from ray import tune
from ray.tune.search.basic_variant import BasicVariantGenerator

import hexapod
from hexapod.ray import gait_objective


REJECTED = -10.0
"""Score of a plan the gait planner rejects: below every walk under ten times its stall."""


def trial(config):
    """One trial: ``gait_objective``'s figures, or ``score`` ``REJECTED`` (and the planner's
    message under ``rejected``) for a plan the gait planner rejects."""
    try:
        return gait_objective(config)
    except hexapod.ConfigError as error:
        return {"score": REJECTED, "feasible": False, "rejected": str(error)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20, help="number of trials")
    parser.add_argument("--duration", type=float, default=4.0, help="walk time of a trial (s)")
    parser.add_argument("--payload", type=float, default=1.0, help="payload mass (kg)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random search")
    parser.add_argument("--address", default=os.environ.get("RAY_ADDRESS"),
                        help="Ray cluster to join (default $RAY_ADDRESS, else a local instance)")
    args = parser.parse_args()
    ray.init(address=args.address)
    robot = hexapod.Robot()
    space = {
        "robot": robot.with_payload(args.payload) if args.payload > 0 else robot,
        "duration": args.duration,
        "engine": "native",
        "gait": tune.choice(["tripod", "ripple", "wave", "tetrapod"]),
        "step_length": tune.uniform(0.02, 0.06),
        "step_height": tune.uniform(0.02, 0.04),
        "step_time": tune.uniform(0.6, 3.0),
    }
    tuner = tune.Tuner(
        trial,
        param_space=space,
        tune_config=tune.TuneConfig(
            metric="score", mode="max", num_samples=args.samples, reuse_actors=True,
            search_alg=BasicVariantGenerator(random_state=args.seed),
        ),
        run_config=tune.RunConfig(name="ray_tune_gait", verbose=0),
    )
    results = tuner.fit()
    best = results.get_best_result()
    keys = ("gait", "step_length", "step_height", "step_time")
    print("\nBest config:", {k: best.config[k] for k in keys},
          f"score {best.metrics['score']:.5f} (feasible: {best.metrics['feasible']})")
    ranked = sorted(results, key=lambda r: r.metrics["score"], reverse=True)
    rejected = sum("rejected" in r.metrics for r in ranked)
    over = sum(not r.metrics["feasible"] and "rejected" not in r.metrics for r in ranked)
    print(f"\n{len(ranked)} trials: {len(ranked) - rejected - over} feasible, {over} over stall, "
          f"{rejected} rejected by the planner. The best ten:")
    print("| gait | step length (mm) | step height (mm) | step time (s) | distance (m) "
          "| energy (J) | m/J | peak / stall | margin (mm) | score |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in ranked[:10]:
        c, m = r.config, r.metrics
        walk = ("rejected | | | | |" if "rejected" in m else
                f"{m['distance']:.3f} | {m['energy']:.2f} | {m['distance_per_joule']:.5f} "
                f"| {m['torque_ratio']:.3f} | {1e3 * m['stability_margin']:.1f} |")
        print(f"| {c['gait']} | {1e3 * c['step_length']:.1f} | {1e3 * c['step_height']:.1f} "
              f"| {c['step_time']:.2f} | {walk} {m['score']:.5f} |")
    ray.shutdown()


if __name__ == "__main__":
    main()
