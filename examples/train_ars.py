"""Augmented Random Search (ARS V2-t) trains a walking policy on ``hexapod.gym.WalkVectorEnv``.

Mania, Guy and Recht, "Simple random search provides a competitive approach to reinforcement
learning" (2018), V2-t, in numpy only: a linear policy ``offsets = M [(x - mu) / sigma, 1]``
(the 57 observations normalized by their running mean and standard deviation over every state
the perturbations visited, plus a bias input) whose 18 outputs are the env's action, offsets
(rad) from the gait's joint targets, clipped to ``[-max_offset, max_offset]``. ``M`` starts at
zero, the plain gait. Each iteration draws ``--directions`` Gaussian directions ``delta``,
runs ``M + noise delta`` and ``M - noise delta`` for one episode each, keeps the ``--top``
directions with the largest ``max(r+, r-)`` and steps
``M += step_size / (top sigma_R) sum (r+ - r-) delta`` (``sigma_R`` the standard deviation of
the kept returns).

One ``WalkVectorEnv`` of ``2 directions + 2`` worlds runs an iteration at once: world ``2k``
and ``2k + 1`` the pair of direction ``k``, then the current policy (the learning curve) and
the plain gait (zero offsets, the baseline line). All worlds start together and run one
fixed-length episode: exactly ``steps_per_episode`` steps; a world's return stops at its
episode's end (the termination mask), so the autoreset the vector env does on the next step
never adds to it. The training conditions are domain-randomized: every ``--resample-every``
iterations a new draw of friction, payload (mass, centre), servo gain and stall torque,
latency and sensor noise (``TRAIN_RANDOMIZATION``), the same for every world of the
iteration so that the two sides of a direction meet the same robot and ground.

Then the plain gait and the trained policy walk the same held-out episodes, no exploration
noise: the nominal robot, ``--eval-episodes`` worlds randomized as in training (another
randomization seed: other draws, each world its own) and as many on a rough ground
(``--eval-terrain`` m, never seen in training), and the nominal robot for an episode
longer than training's (``--eval-long`` s, the env's default 10 s). Prints the table
(return, distance along the start heading, m, servo energy, J, per episode; falls), saves
the learning curve as a PNG (``--plot``) and the policy as .npz (``--out``: ``M``,
``obs_mean``, ``obs_std``, ``max_offset``, the settings as JSON and the curve;
``offsets = clip(M @ [(obs - obs_mean) / obs_std, 1], -max_offset, max_offset)``).
The same ``--seed`` gives the same curve, bit for bit (the env's threads change nothing).

    python examples/train_ars.py [--iterations 200] [--directions 8] [--top 4] [--step-size 0.0005]
        [--noise 0.002] [--episode-time 4] [--max-offset 0.1] [--seed 0]
        [--plot docs/ars-learning-curve.png] [--out target/ars-policy.npz]

Result of ``python examples/train_ars.py`` (the defaults, seed 0; 5 min 34 s of training,
5 min 39 s in all, on the shared 2-core machine; 200 iterations of 18 worlds, 640,000
control periods of the perturbations), docs/ars-learning-curve.png: the current policy's
return climbs from the plain gait's 85 to 145 (a 4 s episode; 200 periods, at most 1 each)::

    | condition | policy | episodes | return | distance (m) | energy (J) | falls |
    |---|---|---|---|---|---|---|
    | nominal | plain gait | 1 | 84.7 ± 0.0 | 0.091 | 2.02 | 0 |
    | nominal | ARS policy | 1 | 145.2 ± 0.0 | 0.138 | 2.86 | 0 |
    | randomized | plain gait | 8 | 85.6 ± 1.7 | 0.092 | 2.10 | 0 |
    | randomized | ARS policy | 8 | 144.0 ± 1.8 | 0.138 | 3.02 | 0 |
    | rough 1 cm | plain gait | 8 | 80.6 ± 6.1 | 0.088 | 2.13 | 0 |
    | rough 1 cm | ARS policy | 8 | 125.2 ± 6.4 | 0.136 | 3.13 | 0 |
    | nominal, 10 s | plain gait | 1 | 237.9 ± 0.0 | 0.276 | 5.72 | 0 |
    | nominal, 10 s | ARS policy | 1 | 388.7 ± 0.0 | 0.393 | 7.70 | 0 |

The plain gait makes 0.028 m/s of its 0.04 m/s command over 10 s, the trained policy
0.039 m/s, for 35 % more servo energy, which the env's energy weight (0.02 per W) prices far
below the tracking gained. The step size and noise are far below ARS's MuJoCo ones (0.02,
0.03): with a noise and step of 0.02 (about 0.15 rad of offsets) the perturbed walks shake
(before the tracking term had its floor of -1 a period, their returns fell to -700) and the
policy gets worse; a step size of 0.001 stalled near 115.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from hexapod.gym import OBSERVATION_NAMES, Randomization, WalkVectorEnv

#: The training conditions' ranges (``hexapod.gym.Randomization`` fields); one draw every
#: ``--resample-every`` iterations, shared by the iteration's worlds.
TRAIN_RANDOMIZATION = dict(
    friction=(0.6, 1.0),
    payload_mass=(0.0, 0.3),
    payload_com=((-0.01, -0.01, 0.0), (0.01, 0.01, 0.02)),
    servo_gain=(0.9, 1.1),
    stall_torque=(0.9, 1.1),
    latency=(0, 2),
    angle_noise=0.003,
    rate_noise=0.03,
)
OBSERVATIONS = 57
JOINTS = 18


class Normalizer:
    """Running mean and variance of the observations (Chan et al.'s parallel update), in
    float64; ``std`` floored so that constant entries (the command) stay finite."""

    def __init__(self, size: int):
        self.count = 0.0
        self.mean = np.zeros(size)
        self.m2 = np.zeros(size)

    def update(self, x: np.ndarray) -> None:
        if len(x) == 0:
            return
        x = np.asarray(x, dtype=np.float64)
        n = float(len(x))
        mean = x.mean(axis=0)
        m2 = ((x - mean) ** 2).sum(axis=0)
        total = self.count + n
        delta = mean - self.mean
        self.mean = self.mean + delta * n / total
        self.m2 = self.m2 + m2 + delta**2 * self.count * n / total
        self.count = total

    @property
    def std(self) -> np.ndarray:
        if self.count < 2:
            return np.ones_like(self.mean)
        return np.maximum(np.sqrt(self.m2 / self.count), 1e-2)


def features(observations: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """The policy's inputs of observations (W, 57): normalized, with a bias 1, (W, 58)."""
    z = (observations - mean) / std
    return np.concatenate([z, np.ones((len(z), 1))], axis=1)


def run_episodes(env, policies, mean, std, seed, max_offset, record=None):
    """One episode in each world of ``env`` under ``policies`` (W, 18, 58), all started
    together by ``reset(seed=seed)`` and stepped exactly ``steps_per_episode`` times (or
    until every world's episode ended). A world's figures stop at its episode's end.

    Returns the per-world return, length (control periods), distance along the start
    heading (m), servo energy (J), fell (bool) and, if ``record`` (a world mask), the
    observations those worlds saw before each of their actions (for the normalizer)."""
    n = env.num_envs
    obs, info = env.reset(seed=seed)
    start = info["position"][:, :2].copy()
    first = OBSERVATION_NAMES.index("orientation_x")
    x, y, z, w = obs[:, first : first + 4].astype(np.float64).T
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    heading = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    end = start.copy()
    returns = np.zeros(n)
    energy = np.zeros(n)
    lengths = np.zeros(n, dtype=np.int64)
    fell = np.zeros(n, dtype=bool)
    alive = np.ones(n, dtype=bool)
    seen = []
    for _ in range(env.steps_per_episode):
        if record is not None:
            seen.append(obs[alive & record].astype(np.float64))
        actions = np.einsum("wij,wj->wi", policies, features(obs, mean, std))
        actions = np.clip(actions, -max_offset, max_offset).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(actions)
        returns[alive] += reward[alive]
        energy[alive] += info["energy"][alive]
        lengths[alive] += 1
        end[alive] = info["position"][alive, :2]
        fell |= alive & terminated
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    distance = np.einsum("wi,wi->w", end - start, heading)
    observations = np.concatenate(seen) if seen else np.zeros((0, OBSERVATIONS))
    return returns, lengths, distance, energy, fell, observations


def make_env(worlds, args, episode_time=None, **settings):
    return WalkVectorEnv(
        worlds,
        episode_time=args.episode_time if episode_time is None else episode_time,
        control_rate=args.control_rate,
        max_offset=args.max_offset,
        threads=args.threads,
        **settings,
    )


def train(args, log=print):
    """ARS V2-t; returns the policy and normalizer and the curve's arrays."""
    rng = np.random.default_rng(args.seed)
    randomization = Randomization(**TRAIN_RANDOMIZATION) if args.randomize else None
    n, b = args.directions, min(args.top, args.directions)
    worlds = 2 * n + 2
    M = np.zeros((JOINTS, OBSERVATIONS + 1))
    norm = Normalizer(OBSERVATIONS)
    perturbed = np.zeros(worlds, dtype=bool)
    perturbed[: 2 * n] = True
    curve = {k: [] for k in ("perturbations", "policy", "baseline", "steps", "seconds")}
    env, steps, started = None, 0, time.perf_counter()
    for it in range(args.iterations):
        if env is None or (randomization is not None and it % args.resample_every == 0):
            conditions = {}
            if randomization is not None:
                block = it // args.resample_every
                conditions = randomization.draw(np.random.default_rng((args.seed, 1, block)), {})
            env = make_env(worlds, args, **conditions)
        deltas = rng.standard_normal((n, JOINTS, OBSERVATIONS + 1))
        policies = np.empty((worlds, JOINTS, OBSERVATIONS + 1))
        policies[0 : 2 * n : 2] = M + args.noise * deltas
        policies[1 : 2 * n : 2] = M - args.noise * deltas
        policies[2 * n] = M
        policies[2 * n + 1] = 0.0
        mean, std = norm.mean.copy(), norm.std
        reset_seed = int(rng.integers(2**31))
        returns, lengths, _, _, _, seen = run_episodes(
            env, policies, mean, std, reset_seed, args.max_offset, record=perturbed
        )
        plus, minus = returns[0 : 2 * n : 2], returns[1 : 2 * n : 2]
        top = np.argsort(-np.maximum(plus, minus), kind="stable")[:b]
        sigma = np.concatenate([plus[top], minus[top]]).std()
        if sigma > 1e-12:
            M = M + args.step_size / (b * sigma) * np.einsum("k,kij->ij", plus[top] - minus[top], deltas[top])
        norm.update(seen)
        steps += int(lengths[: 2 * n].sum())
        curve["perturbations"].append(float(returns[: 2 * n].mean()))
        curve["policy"].append(float(returns[2 * n]))
        curve["baseline"].append(float(returns[2 * n + 1]))
        curve["steps"].append(steps)
        curve["seconds"].append(time.perf_counter() - started)
        if args.verbose and (it % 10 == 0 or it == args.iterations - 1):
            log(
                f"iteration {it + 1:4d}  perturbations {curve['perturbations'][-1]:8.2f}  "
                f"policy {curve['policy'][-1]:8.2f}  plain gait {curve['baseline'][-1]:8.2f}  "
                f"|M| {np.abs(M).max():.3f}  {curve['seconds'][-1]:6.1f} s"
            )
    return M, norm, {k: np.asarray(v) for k, v in curve.items()}


def evaluate(M, mean, std, args):
    """The plain gait and the policy on the same episodes: {condition: {policy: figures}}."""
    k = args.eval_episodes
    conditions = {
        "nominal": (1, {}),
        "randomized": (k, dict(randomization=TRAIN_RANDOMIZATION, randomization_seed=10_000 + args.seed)),
        f"rough {args.eval_terrain * 100:g} cm": (
            k,
            dict(randomization={"terrain_amplitude": args.eval_terrain}, randomization_seed=20_000 + args.seed),
        ),
    }
    if args.eval_long > 0:
        conditions[f"nominal, {args.eval_long:g} s"] = (1, dict(episode_time=args.eval_long))
    table = {}
    for name, (worlds, settings) in conditions.items():
        env = make_env(worlds, args, **settings)
        table[name] = {}
        for label, policy in (("plain gait", np.zeros_like(M)), ("ARS policy", M)):
            policies = np.broadcast_to(policy, (worlds,) + policy.shape)
            returns, lengths, distance, energy, fell, _ = run_episodes(
                env, policies, mean, std, 1_000 + args.seed, args.max_offset
            )
            table[name][label] = dict(
                episodes=worlds,
                steps=int(env.steps_per_episode),
                returns=returns,
                distance=distance,
                energy=energy,
                falls=int(fell.sum()),
            )
    return table


def format_table(table) -> str:
    lines = [
        "| condition | policy | episodes | return | distance (m) | energy (J) | falls |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, rows in table.items():
        for label, r in rows.items():
            lines.append(
                f"| {name} | {label} | {r['episodes']} | {r['returns'].mean():.1f} ± {r['returns'].std():.1f} "
                f"| {r['distance'].mean():.3f} | {r['energy'].mean():.2f} | {r['falls']} |"
            )
    return "\n".join(lines)


def plot(curve, baseline, path, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    iterations = np.arange(1, len(curve["policy"]) + 1)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, x, label in (
        (axes[0], iterations, "iteration"),
        (axes[1], curve["steps"], "env steps (control periods of the perturbations' episodes)"),
    ):
        ax.plot(x, curve["baseline"], color="0.6", lw=0.8, label="plain gait, the iteration's conditions")
        ax.plot(x, curve["perturbations"], color="tab:blue", alpha=0.8, label="mean of the perturbations")
        ax.plot(x, curve["policy"], color="tab:orange", lw=1.8, label="current policy")
        ax.axhline(baseline, color="k", ls="--", lw=1.2, label=f"plain gait (zero offsets), mean {baseline:.1f}")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("episode return")
    axes[0].legend(loc="lower right", fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    directory = os.path.dirname(path)
    if directory:
        os.makedirs(directory, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def parse(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=200, help="ARS iterations")
    parser.add_argument("--directions", type=int, default=8, help="directions per iteration (N)")
    parser.add_argument("--top", type=int, default=4, help="directions kept per update (b)")
    parser.add_argument("--step-size", type=float, default=0.0005, help="step size (alpha)")
    parser.add_argument("--noise", type=float, default=0.002, help="exploration noise (nu)")
    parser.add_argument("--episode-time", type=float, default=4.0, help="episode length (s)")
    parser.add_argument("--control-rate", type=float, default=50.0, help="control rate (Hz)")
    parser.add_argument("--max-offset", type=float, default=0.1,
                        help="largest offset (rad; the env's default is 0.3)")
    parser.add_argument("--randomize", action=argparse.BooleanOptionalAction, default=True,
                        help="domain-randomize the training conditions (TRAIN_RANDOMIZATION)")
    parser.add_argument("--resample-every", type=int, default=5,
                        help="iterations between new training conditions")
    parser.add_argument("--eval-episodes", type=int, default=8, help="randomized evaluation episodes")
    parser.add_argument("--eval-terrain", type=float, default=0.01, help="rough ground of the evaluation (m)")
    parser.add_argument("--eval-long", type=float, default=10.0,
                        help="episode length (s) of a longer nominal evaluation episode (0: none)")
    parser.add_argument("--threads", type=int, default=None, help="simulation threads (default: all cores)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the directions, noise and conditions")
    parser.add_argument("--plot", default="docs/ars-learning-curve.png", help="learning curve PNG")
    parser.add_argument("--out", default="target/ars-policy.npz", help="policy file (.npz)")
    parser.add_argument("--quiet", dest="verbose", action="store_false", help="no progress lines")
    args = parser.parse_args(argv)
    if args.iterations < 1 or args.directions < 1 or args.top < 1 or args.resample_every < 1:
        parser.error("--iterations, --directions, --top and --resample-every must be >= 1")
    return args


def main(argv=None) -> dict:
    """Trains, evaluates, writes the PNG and the policy; returns the curve, the table and
    the policy (for tests)."""
    args = parse(argv)
    started = time.perf_counter()
    M, norm, curve = train(args)
    trained = time.perf_counter() - started
    mean, std = norm.mean, norm.std
    table = evaluate(M, mean, std, args)
    baseline = float(curve["baseline"].mean())
    print(f"\nTrained in {trained:.1f} s ({args.iterations} iterations, {curve['steps'][-1]} env steps); "
          f"evaluation, {args.episode_time:g} s episodes at {args.control_rate:g} Hz:\n")
    print(format_table(table))
    plot(curve, baseline, args.plot,
         f"ARS V2-t on hexapod/Walk-v0: {args.directions} directions, top {min(args.top, args.directions)}, "
         f"step {args.step_size:g}, noise {args.noise:g}, {args.episode_time:g} s episodes, seed {args.seed}"
         + (", randomized" if args.randomize else ""))
    directory = os.path.dirname(args.out)
    if directory:
        os.makedirs(directory, exist_ok=True)
    np.savez(
        args.out,
        M=M,
        obs_mean=mean,
        obs_std=std,
        max_offset=args.max_offset,
        settings=json.dumps({k: v for k, v in vars(args).items()}),
        **{f"curve_{k}": v for k, v in curve.items()},
    )
    print(f"\nLearning curve: {args.plot}; policy: {args.out}; total {time.perf_counter() - started:.1f} s")
    return dict(curve=curve, table=table, M=M, obs_mean=mean, obs_std=std, seconds=trained)


if __name__ == "__main__":
    main()
