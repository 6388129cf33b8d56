#!/usr/bin/env python3
"""Batch throughput in one sitting: ``hexapod.Batch`` (N native worlds on a rayon pool of T
threads) against MuJoCo 4.0.1's batch (``mujoco.rollout`` on its thread pool) on the same
robot, servos, walk and 1 ms step, and the Gymnasium vector env against ``SyncVectorEnv``.

Reproduce (after ``bash scripts/test.sh``, which creates .venv, and
``.venv/bin/pip install mujoco==4.0.1``, which ``scripts/bench.sh`` does too)::

    .venv/bin/python scripts/bench_batch.py [--repeats 5] [--json PATH]
    .venv/bin/python scripts/bench_batch.py --quick        # a smoke run: small, about 30 s

Every contender runs once per round, the rounds interleaving them (the order of the two
simulators flips from round to round); each figure is the median over ``--repeats`` rounds.
Only the stepping is timed: the worlds, pools, initial states and control arrays are built
before the first round, and every round starts from the same settled state (checked: every
round and every world ends in the same state, bit for bit).

1. ``hexapod.Batch(N, engine="native", substeps=S, threads=T)`` walking the paper's gait
   (zero offsets: the gait's own targets; the default settings, with feed-forward and
   cross-checks off as a batch has them) for N = 1, 8, 64, 512 and T = 1, 2: ``--steps``
   simulation steps per world (default 2000: the first 2 s of the walk from standing, the
   gait's ramp) in calls of S = ``--substeps`` steps (default 100), so that the Python call
   (the GIL released, the observation arrays refilled) is a small share. steps/s = N x
   steps / wall time. The worlds start from one settled state (1 s standing holding the
   gait's first targets, as ``bench_mujoco.py`` settles MuJoCo; ``initial_state`` of one
   world built with ``settle_time=1``: the same state that building every world settled
   gives). Memory per world: in a fresh interpreter (a child process, so that nothing
   freed before is reused), after importing and building and dropping a one-world batch,
   the growth of the resident set (``/proc/self/statm``, resident pages x page size) from
   building ``Batch(512, engine="native")`` (default settings, each world settling
   itself) and then stepping it once, divided by 512; and the peak over the start while
   building (``VmHWM`` of /proc/self/status, reset just before by writing 5 to
   /proc/self/clear_refs), which includes what the parallel build held at once. For
   comparison, the same growth from 512 ``MjData`` of the MuJoCo model each stepped 10 times
   (``mujoco.rollout`` keeps one per thread; per world it holds only the inputs: the initial
   state, warm start and controls).
2. MuJoCo: the model of ``bench_mujoco.py`` (``build_model``: the URDF, the AX-12 servo as
   a clamped position actuator with the joint damping, foot-sphere and body contacts,
   implicitfast, elliptic cones, solref 2 ms) settled as there (1 s holding the standing
   pose); N copies of that settled state (``mjSTATE_FULLPHYSICS``, and its
   ``qacc_warmstart``) rolled out for the same steps by ``mujoco.rollout.Rollout(nthread=T)
   .rollout`` with N copies of the paper walk's joint targets as control, exactly those of
   ``bench_mujoco.py`` (``GaitPlanner.simulate`` at ``max_forward_speed``, step k holding
   the targets of t = k + 1 ms). T = 1 is ``nthread=0`` with one ``MjData``, the calling
   thread (as ``mujoco.rollout.rollout(model, data, ...)`` runs with one data); T = 2 a
   persistent pool of two threads with one ``MjData`` each. ``skip_checks=True`` with no
   ``state`` or ``sensordata`` output: MuJoCo's loop steps and writes nothing, as the Batch
   keeps only its last observation.
3. Per core: steps/s per thread for both, and the 1 -> 2 thread scaling of each.
4. ``hexapod.gym.WalkVectorEnv(64)`` against ``gymnasium.vector.SyncVectorEnv([lambda:
   WalkEnv()] * 64)``, both with the default settings, at the default control_rate 50 Hz
   (20 simulation steps per env step) and at 1000 Hz (1 step), the same actions for both:
   samples of the vector env's ``action_space`` seeded with 0 (drawn before timing).
   ``--env-time`` s of walking per run (default 1 s: 50 and 1000 env steps), after a
   ``reset(seed=0)``. The references, timed in the same rounds with the same actions (as
   float64, clipped to the action space, as the envs pass them on): one
   ``hexapod.Batch(64, engine="native", substeps=...)`` stepped alone (the vector env's own
   batch), and 64 ``Batch(1)`` stepped one after another from Python (what SyncVectorEnv's
   envs each hold). Overhead per world-step = (time of the env's step - the reference's) /
   64, the median over the rounds of the difference within each round. The runs are
   checked to walk the same (the vector env's final observations equal SyncVectorEnv's, and
   the references end where the envs' batches end: no episode ended during the run).

Prints the machine (CPU model, SIMD level, cores), the date, the versions, a Markdown table
per part and one final JSON line with every number (``--json PATH`` writes it too).
"""

from __future__ import annotations

import argparse
import datetime
import gc
import json
import os
import pathlib
import platform
import resource
import statistics
import subprocess
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import gymnasium  # noqa: E402
import mujoco  # noqa: E402
import mujoco.rollout  # noqa: E402
import numpy as np  # noqa: E402

import bench_mujoco as bm  # noqa: E402
import hexapod  # noqa: E402
import hexapod.gym  # noqa: E402
from bench_machine import cpu_model  # noqa: E402

FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTACT_TIMECONST = 2 * bm.TIMESTEP  # bench_mujoco.py's default: the stiffest MuJoCo allows
ENV_WORLDS = 64
ENV_RATES = (50.0, 1000.0)
ACTION_SEED = 0
MEMORY_MUJOCO_STEPS = 10  # steps each MjData takes in the memory measurement


# ----------------------------------------------------------------------------------------
# The machine


def machine() -> dict:
    """CPU model, SIMD level from the flags, cores, versions, date."""
    flags: set[str] = set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    break
    except OSError:
        pass
    if "avx512f" in flags:
        simd = "avx512 (" + ", ".join(sorted(f for f in flags if f.startswith("avx512"))) + ")"
    elif "avx2" in flags:
        simd = "avx2" + (" + fma" if "fma" in flags else "")
    elif "sse4_2" in flags:
        simd = "sse4.2"
    else:
        simd = "unknown"
    return {
        "cpu": cpu_model(),
        "simd": simd,
        "cores": os.cpu_count(),
        "cores_usable": len(os.sched_getaffinity(0)),
        "kernel": platform.release(),
        "python": platform.python_version(),
        "hexapod": hexapod.__version__,
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "gymnasium": gymnasium.__version__,
    }


def now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")


def rss_bytes() -> int:
    """The resident set size now (/proc/self/statm: resident pages x page size)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def reset_peak_rss() -> bool:
    """Resets the peak resident set size (VmHWM) to the current one (Linux >= 4.0: "5" to
    /proc/self/clear_refs); whether it could."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def peak_rss_bytes() -> int:
    """The peak resident set size (VmHWM of /proc/self/status; else getrusage ru_maxrss)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


# ----------------------------------------------------------------------------------------
# The two simulators' setups


def mujoco_walk(robot: hexapod.Robot, steps: int) -> dict:
    """bench_mujoco.py's model, settled as there, and the paper walk's targets for `steps`
    steps (step k holds row k + 1 of the planner's trajectory, as bench_mujoco.py)."""
    planner = hexapod.GaitPlanner(robot)
    m, _ = bm.build_model(robot, CONTACT_TIMECONST, rough=False)
    ix = bm.Indices(m, robot)
    check = bm.check_model(m, ix, robot)
    errors = [check[k] for k in ("mass_matrix_error", "feet_error", "servo_error")]
    if abs(check["mass"] - robot.total_mass) > 1e-9 or max(errors) > 1e-9:
        raise SystemExit(f"the MuJoCo model does not match hexapod.Robot(): {check}")
    duration = max(bm.WALK_TIME, steps * bm.TIMESTEP)
    traj, _ = planner.simulate(
        [(0.0, planner.max_forward_speed, 0.0, 0.0)], duration, dt=bm.TIMESTEP
    )
    targets = np.ascontiguousarray(traj["q"][1 : steps + 1])
    q_stand = robot.standing_pose()
    assert np.allclose(traj["q"][0], q_stand)
    # The start of bench_mujoco.py: the foot sphere bottoms on the floor, 1 s holding the pose.
    foot_radius = float(m.geom_size[ix.feet, 0].max())
    d = mujoco.MjData(m)
    d.qpos[:7] = [0.0, 0.0, planner.body_height + foot_radius, 1.0, 0.0, 0.0, 0.0]
    d.qpos[ix.qpos] = q_stand
    mujoco.mj_forward(m, d)
    d.ctrl[:] = q_stand
    for _ in range(round(bm.SETTLE_TIME / bm.TIMESTEP)):
        mujoco.mj_step(m, d)
    state = np.zeros(mujoco.mj_stateSize(m, FULL))
    mujoco.mj_getState(m, d, state, FULL)
    return {
        "model": m,
        "state": state,
        "warmstart": d.qacc_warmstart.copy(),
        "targets": targets,
        "check": check,
    }


def hexapod_start(robot: hexapod.Robot) -> hexapod.SimState:
    """The settled start of the Batch's worlds: one world settled 1 s (bench_mujoco.py's
    settling time) holding the gait's first targets."""
    one = hexapod.Batch(1, robot, engine="native", settle_time=bm.SETTLE_TIME)
    return one.state(0)


def check_hexapod_targets(robot, start, targets: np.ndarray) -> dict:
    """The joint targets that drove each step of a one-world Batch (substeps 1, zero
    offsets) against MuJoCo's control rows, the time step, and whether a world started from
    `start` walks bit for bit as one that settled itself."""
    b = hexapod.Batch([{"initial_state": start}], robot, engine="native", substeps=1)
    settled = hexapod.Batch(
        1, robot, engine="native", substeps=1, settle_time=bm.SETTLE_TIME
    )
    zero = np.zeros((1, 18))
    worst, same = 0.0, True
    for row in targets:
        o = b.step(zero)
        worst = max(worst, float(np.abs(o["targets"][0] - row).max()))
        p = settled.step(zero)
        same = same and all(np.array_equal(o[k], p[k]) for k in ("q", "dq", "position"))
    return {
        "targets_max_abs_diff_rad": worst,
        "time_step": float(b.time_steps[0]),
        "initial_state_walks_as_settled": same,
    }


# ----------------------------------------------------------------------------------------
# Parts 1-3: the batches


class HexapodCell:
    """hexapod.Batch of n worlds on t threads, walking `steps` steps per run."""

    def __init__(self, robot, start, n, threads, steps, substeps):
        self.n, self.calls = n, steps // substeps
        self.batch = hexapod.Batch(
            [{"initial_state": start}] * n,
            robot,
            engine="native",
            substeps=substeps,
            threads=threads,
        )
        self.zero = np.zeros((n, 18))
        self.final = None
        self.start_x = None

    def run(self) -> float:
        b, zero = self.batch, self.zero
        self.start_x = float(b.reset()["position"][0, 0])
        gc.collect()
        start = time.perf_counter()
        for _ in range(self.calls):
            b.step(zero)
        elapsed = time.perf_counter() - start
        self.check()
        return elapsed

    def check(self) -> None:
        o = self.batch.observation()
        if o["failed"].any():
            raise SystemExit(f"hexapod.Batch: a world failed: {self.batch.errors()}")
        final = np.concatenate([o["position"], o["orientation"], o["q"]], axis=1)
        if not (final == final[0]).all():
            raise SystemExit("hexapod.Batch: the worlds did not walk alike")
        if self.final is not None and not np.array_equal(final[0], self.final):
            raise SystemExit("hexapod.Batch: a run did not repeat the first one")
        self.final = final[0].copy()


class MujocoCell:
    """mujoco.rollout of n copies of the settled state on t threads, `steps` steps each."""

    def __init__(self, walk, n, threads, control):
        m = walk["model"]
        self.n, self.steps = n, control.shape[1]
        self.models = [m] * n
        # T = 1: the calling thread with one MjData (nthread 0); T > 1: a persistent pool.
        self.pool = mujoco.rollout.Rollout(nthread=0 if threads == 1 else threads)
        self.datas = [mujoco.MjData(m) for _ in range(threads)]
        self.initial = np.ascontiguousarray(np.tile(walk["state"], (n, 1)))
        self.warmstart = np.ascontiguousarray(np.tile(walk["warmstart"], (n, 1)))
        self.control = control
        self.final = None

    def run(self) -> float:
        for d in self.datas:
            mujoco.mj_resetData(self.models[0], d)
        gc.collect()
        start = time.perf_counter()
        self.pool.rollout(
            self.models,
            self.datas,
            self.initial,
            self.control,
            skip_checks=True,
            nstep=self.steps,
            initial_warmstart=self.warmstart,
            state=None,
            sensordata=None,
            chunk_size=None,
        )
        elapsed = time.perf_counter() - start
        self.check()
        return elapsed

    def check(self) -> None:
        # Each MjData holds the end of the last world its thread rolled out (reset before the
        # run: a thread that got no world keeps time 0).
        used = [d for d in self.datas if d.time != 0.0]
        if not used:
            raise SystemExit("mujoco.rollout: no MjData was used")
        for d in used:
            if any(w.number for w in d.warning):
                raise SystemExit("mujoco.rollout: a rollout raised a MuJoCo warning")
        finals = [np.concatenate([d.qpos, d.qvel]) for d in used]
        if self.final is None:
            self.final = finals[0].copy()
        if not all(np.array_equal(f, self.final) for f in finals):
            raise SystemExit("mujoco.rollout: the worlds or runs did not walk alike")


def memory_child(which: str, n: int) -> None:
    """Run in a fresh interpreter: the resident set growth from building n worlds."""
    if which == "hexapod":
        hexapod.Batch(1, engine="native", threads=2).step(np.zeros((1, 18)))
        gc.collect()
        peak_reset = reset_peak_rss()
        rss0 = rss_bytes()
        b = hexapod.Batch(n, engine="native", threads=2)
        peak1 = peak_rss_bytes()  # the peak while building (since the reset)
        gc.collect()
        rss1 = rss_bytes()
        b.step(np.zeros((n, 18)))
        rss2 = rss_bytes()
        out = {
            "built": rss1 - rss0,
            "stepped": rss2 - rss0,
            "peak": peak1 - rss0,
            "peak_reset": peak_reset,
        }
    else:
        robot = hexapod.Robot()
        walk = mujoco_walk(robot, MEMORY_MUJOCO_STEPS)
        m = walk["model"]
        gc.collect()
        rss0 = rss_bytes()
        datas = [mujoco.MjData(m) for _ in range(n)]
        rss1 = rss_bytes()
        for d in datas:
            mujoco.mj_setState(m, d, walk["state"], FULL)
            d.qacc_warmstart[:] = walk["warmstart"]
            for row in walk["targets"]:
                d.ctrl[:] = row
                mujoco.mj_step(m, d)
        rss2 = rss_bytes()
        out = {
            "built": rss1 - rss0,
            "stepped": rss2 - rss0,
            "nbuffer": int(datas[0].nbuffer),
            "narena": int(m.narena),
            "maxuse_arena": int(max(d.maxuse_arena for d in datas)),
        }
    per_world = ("built", "stepped", "peak")
    print(json.dumps({k: v / n if k in per_world else v for k, v in out.items()}))


def memory(which: str, n: int) -> dict:
    """memory_child in a child process."""
    cmd = [sys.executable, __file__, "--memory-child", which, str(n)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


# ----------------------------------------------------------------------------------------
# Part 4: the vector env


class EnvCell:
    """At one control rate: WalkVectorEnv(64), SyncVectorEnv of 64 WalkEnv, and the two
    references, with the same actions."""

    def __init__(self, rate: float, env_time: float):
        self.rate = rate
        self.vector = hexapod.gym.WalkVectorEnv(ENV_WORLDS, control_rate=rate)
        self.sync = gymnasium.vector.SyncVectorEnv(
            [lambda: hexapod.gym.WalkEnv(control_rate=rate)] * ENV_WORLDS
        )
        task = self.vector._task
        self.substeps = task.batch.substeps
        self.env_steps = max(1, round(env_time * rate))
        space = self.vector.action_space
        assert space == self.sync.action_space, (space, self.sync.action_space)
        space.seed(ACTION_SEED)
        self.actions = [space.sample() for _ in range(self.env_steps)]
        # What the envs give their batches: float64, clipped to the action space.
        self.actions64 = [task.action_array(a).copy() for a in self.actions]
        self.alone = hexapod.Batch(ENV_WORLDS, engine="native", substeps=self.substeps)
        self.singles = [
            hexapod.Batch(1, engine="native", substeps=self.substeps) for _ in range(ENV_WORLDS)
        ]
        self.last = {}

    def run_vector(self) -> float:
        env, actions = self.vector, self.actions
        env.reset(seed=ACTION_SEED)
        gc.collect()
        start = time.perf_counter()
        for a in actions:
            out = env.step(a)
        elapsed = time.perf_counter() - start
        self.last["vector"] = out[0]
        return elapsed

    def run_sync(self) -> float:
        env, actions = self.sync, self.actions
        env.reset(seed=ACTION_SEED)
        gc.collect()
        start = time.perf_counter()
        for a in actions:
            out = env.step(a)
        elapsed = time.perf_counter() - start
        self.last["sync"] = out[0]
        return elapsed

    def run_alone(self) -> float:
        b, actions = self.alone, self.actions64
        b.reset()
        gc.collect()
        start = time.perf_counter()
        for a in actions:
            b.step(a)
        return time.perf_counter() - start

    def run_singles(self) -> float:
        singles, actions = self.singles, self.actions64
        for b in singles:
            b.reset()
        gc.collect()
        start = time.perf_counter()
        for a in actions:
            for i, b in enumerate(singles):
                b.step(a[i : i + 1])
        return time.perf_counter() - start

    def agreement(self) -> dict:
        """Whether the four walked the same (run after a round)."""
        vec_pos = self.vector._task.batch.observation()["position"]
        sync_pos = np.concatenate([e._task.batch.observation()["position"] for e in self.sync.envs])
        alone_pos = self.alone.observation()["position"]
        singles_pos = np.concatenate([b.observation()["position"] for b in self.singles])
        return {
            "vector_equals_sync": bool(np.array_equal(self.last["vector"], self.last["sync"])),
            "vector_equals_alone": bool(np.array_equal(vec_pos, alone_pos)),
            "sync_equals_singles": bool(np.array_equal(sync_pos, singles_pos)),
        }


# ----------------------------------------------------------------------------------------
# Reporting


def num(x: float, digits: int = 0) -> str:
    """A number with spaces between thousands, as BENCHMARKS.md writes them."""
    return f"{x:,.{digits}f}".replace(",", " ")


def report(r: dict) -> None:
    mc, p = r["machine"], r["parameters"]
    print(
        f"## Batch throughput: hexapod.Batch (native) against mujoco.rollout, and the vector env\n"
        f"{r['started']} .. {r['finished']}; {mc['cpu']} ({mc['simd']}), {mc['cores']} cores "
        f"({mc['cores_usable']} usable), Linux {mc['kernel']}; Python {mc['python']}, hexapod "
        f"{mc['hexapod']}, MuJoCo {mc['mujoco']}, numpy {mc['numpy']}, gymnasium "
        f"{mc['gymnasium']}\n"
        f"`{r['command']}`: medians of {p['repeats']} interleaved rounds; {p['steps']} steps "
        f"of 1 ms per world per run (the paper's walk from standing), hexapod in calls of "
        f"{p['substeps']} steps"
    )
    s = r["setup"]
    print(
        f"same walk: hexapod's per-step targets - MuJoCo's control rows "
        f"{s['targets_max_abs_diff_rad']:.1e} rad over {p['steps']} steps; time step "
        f"{s['hexapod_time_step']} s / {s['mujoco_time_step']} s; hexapod's worlds from the "
        f"settled state walk as a world settling itself: {s['initial_state_walks_as_settled']}; "
        f"walked along x in "
        f"{p['steps']} steps: hexapod {s['hexapod_distance_x_m'] * 1e3:.1f} mm, MuJoCo "
        f"{s['mujoco_distance_x_m'] * 1e3:.1f} mm\n"
    )

    print(
        "| N worlds | threads | hexapod.Batch steps/s | mujoco.rollout steps/s | "
        "hexapod / MuJoCo |"
    )
    print("|---:|---:|---:|---:|---:|")
    for c in r["batch"]:
        print(
            f"| {c['worlds']} | {c['threads']} | {num(c['hexapod_steps_per_s'])} | "
            f"{num(c['mujoco_steps_per_s'])} | {c['ratio']:.2f} |"
        )
    print()

    print(
        "| N worlds | hexapod steps/s per thread, 1 / 2 threads | hexapod 1 -> 2 | "
        "MuJoCo steps/s per thread, 1 / 2 threads | MuJoCo 1 -> 2 |"
    )
    print("|---:|---:|---:|---:|---:|")
    for c in r["per_core"]:  # empty unless two thread counts were given
        h, m = c["hexapod_per_thread"], c["mujoco_per_thread"]
        print(
            f"| {c['worlds']} | {num(h[0])} / {num(h[1])} | {c['hexapod_scaling']:.2f} | "
            f"{num(m[0])} / {num(m[1])} | {c['mujoco_scaling']:.2f} |"
        )
    print()

    mem = r["memory"]
    print(f"| memory ({mem['worlds']} worlds, a fresh process each) | per world |")
    print("|---|---:|")
    h, m = mem["hexapod"], mem["mujoco"]
    kib = lambda x: f"{num(x / 1024, 1)} KiB"  # noqa: E731
    print(f"| hexapod.Batch: resident set growth, built (settled) | {kib(h['built'])} |")
    print(f"| hexapod.Batch: the same, built and stepped once | {kib(h['stepped'])} |")
    print(f"| hexapod.Batch: peak while building, over the start | {kib(h['peak'])} |")
    print(
        f"| MuJoCo: one MjData, resident set growth after {p['memory_mujoco_steps']} steps | "
        f"{num(m['stepped'] / 1024, 1)} KiB (buffer {num(m['nbuffer'] / 1024, 1)} KiB, "
        f"arena {num(m['narena'] / 2**20, 1)} MiB reserved, {kib(m['maxuse_arena'])} used) |"
    )
    print(
        f"| mujoco.rollout: inputs per world (state, warm start, controls for {p['steps']} "
        f"steps; one MjData per thread) | {num(mem['mujoco_rollout_inputs'] / 1024, 1)} KiB |"
    )
    print()

    print(
        f"| {ENV_WORLDS} worlds, random actions | control rate | sim steps / env step | "
        f"vector steps/s | env steps/s | sim steps/s | per vector step | overhead per "
        f"world-step |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for e in r["envs"]:
        rows = [
            ("hexapod.Batch(64) alone", "alone", None),
            ("WalkVectorEnv(64)", "vector", "vector_over_alone_us"),
            ("64 x Batch(1), a Python loop", "singles", None),
            ("SyncVectorEnv(64 x WalkEnv)", "sync", "sync_over_singles_us"),
        ]
        for name, key, over in rows:
            v = e[key]
            extra = f"{e[over]:+.2f} us" if over else "reference"
            print(
                f"| {name} | {e['control_rate']:g} Hz | {e['substeps']} | "
                f"{num(v['vector_steps_per_s'])} | {num(v['env_steps_per_s'])} | "
                f"{num(v['sim_steps_per_s'])} | {num(v['ms_per_step'], 3)} ms | {extra} |"
            )
    for e in r["envs"]:
        a = e["agreement"]
        print(
            f"\n{e['control_rate']:g} Hz: WalkVectorEnv {e['ratio']:.2f}x as fast as SyncVectorEnv "
            f"({e['env_steps']} env steps a run); SyncVectorEnv over one Batch(64) "
            f"{e['sync_over_alone_us']:+.2f} us per world-step; same walks: {a}"
        )
    print()


# ----------------------------------------------------------------------------------------


def median_of(values: list[float]) -> float:
    return statistics.median(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, help="rounds (default 5; 2 with --quick)")
    parser.add_argument("--quick", action="store_true", help="a smoke run: small and short")
    parser.add_argument("--steps", type=int, help="steps per world per run (default 2000)")
    parser.add_argument("--substeps", type=int, default=100, help="hexapod steps per call (100)")
    parser.add_argument("--worlds", type=str, help="N values (default 1,8,64,512)")
    parser.add_argument("--threads", type=str, default="1,2", help="T values (default 1,2)")
    parser.add_argument("--env-time", type=float, help="s of walking per env run (default 1)")
    parser.add_argument("--json", type=pathlib.Path, help="write the results here as JSON")
    parser.add_argument("--memory-child", nargs=2, metavar=("WHICH", "N"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.memory_child:
        memory_child(args.memory_child[0], int(args.memory_child[1]))
        return

    quick = args.quick
    repeats = args.repeats or (2 if quick else 5)
    steps = args.steps or (200 if quick else 2000)
    substeps = args.substeps
    worlds = [int(x) for x in (args.worlds or ("1,8,64" if quick else "1,8,64,512")).split(",")]
    threads = [int(x) for x in args.threads.split(",")]
    env_time = args.env_time or (0.1 if quick else 1.0)
    memory_worlds = 64 if quick else 512
    if repeats < 1 or substeps < 1 or steps < substeps or steps % substeps:
        parser.error("need --repeats >= 1 and --steps a multiple of --substeps")
    command = " ".join([".venv/bin/python", "scripts/bench_batch.py", *sys.argv[1:]])

    started = now()
    info = machine()
    robot = hexapod.Robot()
    print(f"setting up ({started}) ...", file=sys.stderr)

    # The two setups, and the checks that they walk the same targets at the same step.
    walk = mujoco_walk(robot, steps)
    start = hexapod_start(robot)
    setup = check_hexapod_targets(robot, start, walk["targets"])
    setup["hexapod_time_step"] = setup.pop("time_step")
    setup["mujoco_time_step"] = float(walk["model"].opt.timestep)
    setup["mujoco_contact_timeconst"] = CONTACT_TIMECONST
    setup["mujoco_model_check"] = walk["check"]

    # Memory, in fresh processes, before this one has grown.
    mem_hexapod = memory("hexapod", memory_worlds)
    mem_mujoco = memory("mujoco", memory_worlds)
    m = walk["model"]
    inputs = 8 * (mujoco.mj_stateSize(m, FULL) + m.nv + steps * m.nu)

    # Parts 1-3: every cell built before the first round.
    controls = {
        n: np.ascontiguousarray(np.broadcast_to(walk["targets"], (n, steps, m.nu)))
        for n in worlds
    }
    cells = []
    for n in worlds:
        for t in threads:
            cells.append(
                (
                    n,
                    t,
                    HexapodCell(robot, start, n, t, steps, substeps),
                    MujocoCell(walk, n, t, controls[n]),
                )
            )
    # Part 4.
    envs = [EnvCell(rate, env_time) for rate in ENV_RATES]

    # Warm-up: one short run of each (untimed), to fault in memory and start the pools.
    for n, t, h, mj in cells:
        h.batch.reset()
        h.batch.step(h.zero)
        warm = np.ascontiguousarray(mj.control[:, :substeps])
        mj.pool.rollout(mj.models, mj.datas, mj.initial, warm, initial_warmstart=mj.warmstart)
    for e in envs:
        for run in (e.run_vector, e.run_sync, e.run_alone, e.run_singles):
            run()

    times = {(n, t): {"hexapod": [], "mujoco": []} for n, t, _, _ in cells}
    env_times = {e.rate: {k: [] for k in ("vector", "sync", "alone", "singles")} for e in envs}
    agreement = {}
    for r in range(repeats):
        print(f"round {r + 1}/{repeats} ({now()})", file=sys.stderr)
        for n, t, h, mj in cells:
            pair = [("hexapod", h), ("mujoco", mj)]
            for name, cell in pair if r % 2 == 0 else pair[::-1]:
                times[(n, t)][name].append(cell.run())
        for e in envs:
            order = [
                ("vector", e.run_vector),
                ("sync", e.run_sync),
                ("alone", e.run_alone),
                ("singles", e.run_singles),
            ]
            for name, run in order if r % 2 == 0 else order[::-1]:
                env_times[e.rate][name].append(run())
            agreement[e.rate] = e.agreement()
    finished = now()

    # The distance walked in the timed runs (the same in every run and world).
    first = cells[0]
    setup["hexapod_distance_x_m"] = float(first[2].final[0] - first[2].start_x)
    setup["mujoco_distance_x_m"] = float(first[3].final[0] - walk["state"][1])

    batch_rows, per_core = [], []
    for n, t, _, _ in cells:
        hx = [n * steps / x for x in times[(n, t)]["hexapod"]]
        mj = [n * steps / x for x in times[(n, t)]["mujoco"]]
        batch_rows.append(
            {
                "worlds": n,
                "threads": t,
                "hexapod_steps_per_s": median_of(hx),
                "mujoco_steps_per_s": median_of(mj),
                "ratio": median_of(hx) / median_of(mj),
                "hexapod_wall_s": times[(n, t)]["hexapod"],
                "mujoco_wall_s": times[(n, t)]["mujoco"],
            }
        )
    by = {(c["worlds"], c["threads"]): c for c in batch_rows}
    if len(threads) >= 2:
        t1, t2 = threads[0], threads[1]
        for n in worlds:
            a, b = by[(n, t1)], by[(n, t2)]
            per_core.append(
                {
                    "worlds": n,
                    "threads": [t1, t2],
                    "hexapod_per_thread": [
                        a["hexapod_steps_per_s"] / t1,
                        b["hexapod_steps_per_s"] / t2,
                    ],
                    "mujoco_per_thread": [
                        a["mujoco_steps_per_s"] / t1,
                        b["mujoco_steps_per_s"] / t2,
                    ],
                    "hexapod_scaling": b["hexapod_steps_per_s"] / a["hexapod_steps_per_s"],
                    "mujoco_scaling": b["mujoco_steps_per_s"] / a["mujoco_steps_per_s"],
                }
            )

    env_rows = []
    for e in envs:
        et = env_times[e.rate]
        row = {
            "control_rate": e.rate,
            "substeps": e.substeps,
            "env_steps": e.env_steps,
            "agreement": agreement[e.rate],
        }
        for key, values in et.items():
            wall = median_of(values)
            row[key] = {
                "wall_s": values,
                "ms_per_step": wall / e.env_steps * 1e3,
                "vector_steps_per_s": e.env_steps / wall,
                "env_steps_per_s": e.env_steps * ENV_WORLDS / wall,
                "sim_steps_per_s": e.env_steps * ENV_WORLDS * e.substeps / wall,
            }
        per_world_step = e.env_steps * ENV_WORLDS / 1e6  # us

        def over(a: str, b: str) -> float:
            return median_of([x - y for x, y in zip(et[a], et[b], strict=True)]) / per_world_step

        row["vector_over_alone_us"] = over("vector", "alone")
        row["sync_over_singles_us"] = over("sync", "singles")
        row["sync_over_alone_us"] = over("sync", "alone")
        row["ratio"] = median_of(et["sync"]) / median_of(et["vector"])
        env_rows.append(row)

    result = {
        "started": started,
        "finished": finished,
        "command": command,
        "machine": info,
        "parameters": {
            "repeats": repeats,
            "steps": steps,
            "substeps": substeps,
            "worlds": worlds,
            "threads": threads,
            "env_worlds": ENV_WORLDS,
            "env_time_s": env_time,
            "memory_mujoco_steps": MEMORY_MUJOCO_STEPS,
            "quick": quick,
        },
        "setup": setup,
        "batch": batch_rows,
        "per_core": per_core,
        "memory": {
            "worlds": memory_worlds,
            "hexapod": mem_hexapod,
            "mujoco": mem_mujoco,
            "mujoco_rollout_inputs": inputs,
        },
        "envs": env_rows,
    }
    report(result)
    if args.json:
        args.json.write_text(json.dumps(result))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
