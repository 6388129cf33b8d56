"""Gymnasium environments of the hexapod's walk: ``WalkEnv`` (registered as
``hexapod/Walk-v0``) and ``WalkVectorEnv``, a ``gymnasium.vector.VectorEnv`` over one
``hexapod.Batch`` (every world stepped in Rust on every core, not a Python loop over envs).

::

    import gymnasium, hexapod.gym
    env = gymnasium.make("hexapod/Walk-v0")
    envs = gymnasium.make_vec("hexapod/Walk-v0", num_envs=64, vectorization_mode="vector_entry_point")

**Task.** The robot walks the gait of its settings (by default the paper's tripod on the
native engine, straight ahead at the gait's largest speed) and the policy corrects it:

* *action* (float32, (18,), rad, leg-major): with ``action="offsets"`` (default) offsets in
  ``[-max_offset, max_offset]`` added to the gait's joint targets of every simulation step;
  with ``action="absolute"`` the joint targets themselves, within the joints' limits. Held
  for one control period, ``1 / control_rate`` s (default 50 Hz: 20 steps of 1 ms), and
  clamped to the joints' limits.
* *observation* (float32, (57,)): joint angles (18, rad) and rates (18, rad/s), with the
  world's sensor noise; base orientation (4, quaternion x y z w, base to world); base linear
  (3, m/s) and angular (3, rad/s) velocity in the base frame; foot contacts (6, 0 or 1); the
  gait phase as ``sin, cos(2 pi phase)`` (2); the command (3: forward, sideways m/s, yaw rate
  rad/s, body frame). ``OBSERVATION_NAMES`` names each entry; each is clipped to the
  observation space's bounds (joint angles within pi, rates 50 rad/s, base speed 20 m/s...).
* *reward* per control period of ``T`` s: ``max(1 - |v - c| / max(|c|, 0.01 m/s), -1)``
  (velocity tracking: 1 walking the command, 0 standing still, at least -1; ``v`` the base's
  horizontal displacement over the period divided by ``T``, in the heading frame, ``c`` the
  command's forward and sideways speeds) ``- yaw_weight |w_z - c_yaw|`` (rad/s) ``- energy_weight P`` (``P`` the
  servos' absolute mechanical power, W) ``- torque_weight mean((tau / tau_stall)^2)``.
* *termination*: a fall (the base tilted more than ``max_tilt`` rad from level, or its
  origin lower than ``min_height`` times its height at the start) or a simulation that
  diverged; *truncation*: ``episode_time`` s of walking (``steps_per_episode`` periods of
  ``period`` s).
* *info*: ``position`` (3, m, world frame: the base's origin) and ``energy`` (J, the servos'
  absolute work over the period; 0 after a reset), in the vector env as (N, ...) arrays with
  Gymnasium's ``_position``, ``_energy`` masks.

**Randomization** (``randomization=``, a ``Randomization`` or a dict of its fields): each
world's friction, payload (mass and centre), servo gain and stall torque, control latency,
terrain (a rough ground from a seed of its own) and sensor noise, drawn once per world when
the environment is made, from ``randomization_seed`` and the world's index (so that world i
of ``WalkVectorEnv`` is ``WalkEnv(world_index=i)``). ``reset(seed=)`` seeds the sensor noise:
the same seeds give the same episodes, bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

import hexapod

__all__ = ["OBSERVATION_NAMES", "Randomization", "WalkEnv", "WalkVectorEnv"]

_JOINTS = [f"leg{leg}_{joint}" for leg in range(1, 7) for joint in ("coxa", "femur", "tibia")]
#: The name of each entry of the observation vector.
OBSERVATION_NAMES: tuple[str, ...] = tuple(
    [f"q_{j}" for j in _JOINTS]
    + [f"dq_{j}" for j in _JOINTS]
    + [f"orientation_{c}" for c in "xyzw"]
    + [f"linear_velocity_{c}" for c in "xyz"]
    + [f"angular_velocity_{c}" for c in "xyz"]
    + [f"contact_leg{leg}" for leg in range(1, 7)]
    + ["phase_sin", "phase_cos", "command_forward", "command_sideways", "command_yaw_rate"]
)
_NOISE_SEEDS = 2**63


@dataclasses.dataclass(frozen=True)
class Randomization:
    """Per-world domain randomization, drawn uniformly once per world when an environment
    is made; a field left ``None`` keeps the environment's setting.

    Ranges are ``(low, high)``: ``friction`` (Coulomb coefficient), ``payload_mass`` (kg),
    ``payload_com`` (``((x, y, z), (x, y, z))``, m, body frame), ``servo_gain`` (factor on the
    servos' proportional gain), ``stall_torque`` (factor on the stall torque, with the gain and
    damping that follow it), ``latency`` (control latency, simulation steps, ints inclusive).
    ``terrain_amplitude`` (m, in [0, 0.05]): a rough ground of that amplitude from a seed drawn
    per world. ``angle_noise`` (rad) and ``rate_noise`` (rad/s): the standard deviations of
    the sensor noise, the same for every world.
    """

    friction: Optional[tuple[float, float]] = None
    payload_mass: Optional[tuple[float, float]] = None
    payload_com: Optional[tuple[Sequence[float], Sequence[float]]] = None
    servo_gain: Optional[tuple[float, float]] = None
    stall_torque: Optional[tuple[float, float]] = None
    latency: Optional[tuple[int, int]] = None
    terrain_amplitude: Optional[float] = None
    angle_noise: float = 0.0
    rate_noise: float = 0.0

    def draw(self, rng: np.random.Generator, settings: dict) -> dict:
        """One world's settings: ``settings`` (``hexapod.Batch``'s keywords) with this
        randomization's draws from ``rng`` over them."""
        world = dict(settings)
        uniform = lambda r: float(rng.uniform(r[0], r[1]))  # noqa: E731
        if self.friction is not None:
            world["friction"] = uniform(self.friction)
        if self.payload_mass is not None:
            world["payload_mass"] = uniform(self.payload_mass)
        if self.payload_com is not None:
            low, high = (np.asarray(b, dtype=float) for b in self.payload_com)
            world["payload_com"] = rng.uniform(low, high)
        slope = settings.get("compliance_slope", _DEFAULT_SLOPE)
        if self.servo_gain is not None:
            # The gain is stall torque / compliance slope.
            world["compliance_slope"] = slope / uniform(self.servo_gain)
        if self.stall_torque is not None:
            scale = uniform(self.stall_torque)
            world["stall_torque_scale"] = scale
            # The gain follows the stall torque unless it is drawn itself.
            if self.servo_gain is not None:
                world["compliance_slope"] *= scale
        if self.latency is not None:
            world["latency"] = int(rng.integers(self.latency[0], self.latency[1] + 1))
        if self.terrain_amplitude is not None:
            world["terrain"] = {
                "kind": "rough",
                "amplitude": float(self.terrain_amplitude),
                "cell": 0.05,
                "size": 4.0,
                "seed": int(rng.integers(2**31)),
            }
        world["angle_noise"] = self.angle_noise
        world["rate_noise"] = self.rate_noise
        return world


# The AX-12's default compliance slope (rad): 32 position units of 300 deg / 1023.
_DEFAULT_SLOPE = 32.0 * 300.0 / 1023.0 * math.pi / 180.0


class _Task:
    """The walk of N worlds in one ``hexapod.Batch``: observations, rewards and ends as
    arrays (shared by ``WalkEnv``, N = 1, and ``WalkVectorEnv``)."""

    def __init__(
        self,
        num_worlds: int,
        *,
        first_world: int,
        action: str,
        max_offset: float,
        control_rate: float,
        episode_time: float,
        yaw_weight: float,
        energy_weight: float,
        torque_weight: float,
        max_tilt: float,
        min_height: float,
        randomization: Union[Randomization, dict, None],
        randomization_seed: int,
        threads: Optional[int],
        settings: dict,
    ):
        if action not in ("offsets", "absolute"):
            raise ValueError(f"action must be 'offsets' or 'absolute', got {action!r}")
        for name, value, low, high in [
            ("max_offset", max_offset, 0.0, math.pi),
            ("control_rate", control_rate, 1e-3, 1e4),
            ("episode_time", episode_time, 1e-3, 1e6),
            ("max_tilt", max_tilt, 0.0, math.pi),
            ("min_height", min_height, 0.0, 1.0),
        ]:
            if not low <= value <= high:
                raise ValueError(f"{name} = {value} is outside the allowed range [{low}, {high}]")
        if isinstance(randomization, dict):
            randomization = Randomization(**randomization)
        base = {"engine": "native", **settings}
        worlds = []
        for i in range(first_world, first_world + num_worlds):
            world = dict(base)
            if randomization is not None:
                world = randomization.draw(np.random.default_rng((randomization_seed, i)), base)
            worlds.append(world)
        time_step = float(base.get("time_step", 1e-3))
        substeps = round(1.0 / (control_rate * time_step))
        if substeps < 1:
            raise ValueError(
                f"control_rate = {control_rate} Hz is faster than the simulation's "
                f"{1.0 / time_step:g} Hz"
            )
        self.batch = hexapod.Batch(worlds, action=action, substeps=substeps, threads=threads)
        self.n = num_worlds
        self.period = substeps * time_step
        self.steps_per_episode = max(1, round(episode_time / self.period))
        self.action = action
        self.weights = (yaw_weight, energy_weight, torque_weight)
        self.cos_tilt = math.cos(max_tilt)
        self.min_height = min_height
        lower, upper = self.batch.joint_limits
        self.stall = self.batch.stall_torques
        if action == "offsets":
            self.low = np.full(18, -max_offset, dtype=np.float32)
            self.high = np.full(18, max_offset, dtype=np.float32)
        else:
            self.low = lower.max(axis=0).astype(np.float32)
            self.high = upper.min(axis=0).astype(np.float32)
        self.observation = np.zeros((num_worlds, len(OBSERVATION_NAMES)), dtype=np.float32)
        self.previous_xy = np.zeros((num_worlds, 2))
        self.start_height = np.zeros(num_worlds)
        self.periods = np.zeros(num_worlds, dtype=np.int64)

    def fill_observation(self, o: dict) -> np.ndarray:
        """The observation vectors of the batch's observation dict ``o``, (N, 57) float32."""
        out = self.observation
        out[:, 0:18] = o["q"]
        out[:, 18:36] = o["dq"]
        out[:, 36:40] = o["orientation"]
        out[:, 40:43] = o["linear_velocity"]
        out[:, 43:46] = o["angular_velocity"]
        out[:, 46:52] = o["contacts"]
        phase = 2.0 * math.pi * o["cycle_phase"]
        out[:, 52] = np.sin(phase)
        out[:, 53] = np.cos(phase)
        out[:, 54:57] = o["command"]
        return np.clip(out, _OBSERVATION_LOW, _OBSERVATION_HIGH, out=out)

    def started(self, o: dict, which: np.ndarray) -> None:
        """Notes the start of the worlds ``which`` (a mask) from the observation dict."""
        self.previous_xy[which] = o["position"][which, :2]
        self.start_height[which] = o["position"][which, 2]
        self.periods[which] = 0

    def outcome(self, o: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rewards, terminations and truncations of the period just stepped (every world)."""
        xy = o["position"][:, :2]
        displacement = xy - self.previous_xy
        self.previous_xy[:] = xy
        x, y, z, w = o["orientation"].T
        yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        c, s = np.cos(yaw), np.sin(yaw)
        velocity = np.stack(
            [c * displacement[:, 0] + s * displacement[:, 1], -s * displacement[:, 0] + c * displacement[:, 1]],
            axis=1,
        ) / self.period
        command = o["command"]
        speed = np.maximum(np.linalg.norm(command[:, :2], axis=1), 0.01)
        tracking = np.maximum(1.0 - np.linalg.norm(velocity - command[:, :2], axis=1) / speed, -1.0)
        yaw_weight, energy_weight, torque_weight = self.weights
        yaw_rate = o["angular_velocity"][:, 2]
        power = o["energy"] / self.period
        torque = np.mean((o["torque"] / self.stall) ** 2, axis=1)
        reward = (
            tracking
            - yaw_weight * np.abs(yaw_rate - command[:, 2])
            - energy_weight * power
            - torque_weight * torque
        )
        # The base's z axis in the world: its z component is the cosine of the tilt.
        up_z = 1.0 - 2.0 * (x * x + y * y)
        fallen = (up_z < self.cos_tilt) | (o["position"][:, 2] < self.min_height * self.start_height)
        terminated = fallen | o["failed"]
        self.periods += 1
        truncated = ~terminated & (self.periods >= self.steps_per_episode)
        return reward, terminated, truncated

    def action_array(self, actions: np.ndarray) -> np.ndarray:
        """The actions as float64 (N, 18), clipped to the action space."""
        actions = np.asarray(actions, dtype=np.float64).reshape(self.n, 18)
        return np.clip(actions, self.low, self.high)


def _observation_bounds() -> tuple[np.ndarray, np.ndarray]:
    """The bounds of the observation vector; observations are clipped to them (a robot
    within them unless thrown: the base leaves the scene at 20 m/s)."""
    low = np.empty(len(OBSERVATION_NAMES), dtype=np.float32)
    high = np.empty_like(low)
    for part, bound in [
        (slice(0, 18), math.pi),  # joint angles, rad
        (slice(18, 36), 50.0),  # joint rates, rad/s (the AX-12's no-load speed is 6.2)
        (slice(36, 40), 1.0),  # quaternion
        (slice(40, 43), 20.0),  # base velocity, m/s
        (slice(43, 46), 50.0),  # base angular velocity, rad/s
        (slice(52, 54), 1.0),  # phase sin, cos
        (slice(54, 57), 10.0),  # command, m/s and rad/s
    ]:
        low[part], high[part] = -bound, bound
    low[46:52], high[46:52] = 0.0, 1.0  # contacts
    return low, high


_OBSERVATION_LOW, _OBSERVATION_HIGH = _observation_bounds()


def _space(task: _Task) -> tuple[spaces.Box, spaces.Box]:
    """The single action and observation spaces of ``task``."""
    action_space = spaces.Box(task.low, task.high, dtype=np.float32)
    return action_space, spaces.Box(_OBSERVATION_LOW, _OBSERVATION_HIGH, dtype=np.float32)


_DOC_PARAMETERS = """
    Parameters (all keyword): ``action`` ("offsets" or "absolute"), ``max_offset`` (rad,
    default 0.3), ``control_rate`` (Hz, 50), ``episode_time`` (s, 10), ``yaw_weight`` (per
    rad/s, 0.5), ``energy_weight`` (per W, 0.02), ``torque_weight`` (0.1), ``max_tilt`` (rad,
    0.6), ``min_height`` (fraction of the start height, 0.5), ``randomization``
    (``Randomization`` or dict), ``randomization_seed`` (int, 0), ``threads`` (None: every
    core), and any ``hexapod.Batch`` setting (``engine`` default "native", ``gait``,
    ``step_length``, ``command``, ``friction``, ``terrain``, ``time_step``...).
"""


def _task_arguments(
    action: str = "offsets",
    max_offset: float = 0.3,
    control_rate: float = 50.0,
    episode_time: float = 10.0,
    yaw_weight: float = 0.5,
    energy_weight: float = 0.02,
    torque_weight: float = 0.1,
    max_tilt: float = 0.6,
    min_height: float = 0.5,
    randomization: Union[Randomization, dict, None] = None,
    randomization_seed: int = 0,
    threads: Optional[int] = None,
    **settings: Any,
) -> dict:
    return dict(
        action=action,
        max_offset=max_offset,
        control_rate=control_rate,
        episode_time=episode_time,
        yaw_weight=yaw_weight,
        energy_weight=energy_weight,
        torque_weight=torque_weight,
        max_tilt=max_tilt,
        min_height=min_height,
        randomization=randomization,
        randomization_seed=randomization_seed,
        threads=threads,
        settings=settings,
    )


def _info(o: dict, i: int) -> dict:
    """The info of world ``i`` from the batch's observation dict: its base position (m, world
    frame) and the servos' work (J) over the last period."""
    return {"position": o["position"][i].copy(), "energy": float(o["energy"][i])}


class _Timing:
    """The control period and episode length of an environment over a ``_Task``."""

    _task: _Task

    @property
    def period(self) -> float:
        """The control period (s): simulation steps per action times the time step."""
        return self._task.period

    @property
    def steps_per_episode(self) -> int:
        """Control periods in an episode before it is truncated."""
        return self._task.steps_per_episode


class WalkEnv(_Timing, gymnasium.Env):
    """The hexapod's walk as one Gymnasium environment (``hexapod/Walk-v0``; the module's
    docstring defines the task). ``world_index`` (int, 0) picks the randomization draw, so
    that ``WalkEnv(world_index=i)`` is world i of ``WalkVectorEnv``.
    """

    metadata = {"render_modes": []}

    def __init__(self, *, world_index: int = 0, **kwargs: Any):
        self._task = _Task(1, first_world=world_index, **_task_arguments(**kwargs))
        self.action_space, self.observation_space = _space(self._task)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Back to the settled start; ``seed`` seeds the sensor noise (through
        ``self.np_random``)."""
        super().reset(seed=seed)
        noise_seed = int(self.np_random.integers(_NOISE_SEEDS))
        o = self._task.batch.reset(seed=[noise_seed])
        self._task.started(o, np.ones(1, dtype=bool))
        return self._task.fill_observation(o)[0].copy(), _info(o, 0)


    def step(self, action):
        """One control period under ``action``: observation, reward, terminated, truncated,
        info (``position``, ``energy``)."""
        o = self._task.batch.step(self._task.action_array(action))
        reward, terminated, truncated = self._task.outcome(o)
        observation = self._task.fill_observation(o)[0].copy()
        return observation, float(reward[0]), bool(terminated[0]), bool(truncated[0]), _info(o, 0)


WalkEnv.__doc__ += _DOC_PARAMETERS


class WalkVectorEnv(_Timing, VectorEnv):
    """``num_envs`` walks of ``hexapod/Walk-v0`` in one ``hexapod.Batch``, stepped together
    in Rust on every core. Autoreset "next step" (Gymnasium's default): the step after a
    world's episode ends resets it (its action is not used) and returns its first
    observation with reward 0. ``reset(seed=s)`` seeds world i with ``s + i``, as
    ``SyncVectorEnv`` seeds its envs; ``options={"reset_mask": mask}`` resets only those.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, **kwargs: Any):
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        self._task = _Task(num_envs, first_world=0, **_task_arguments(**kwargs))
        self.num_envs = num_envs
        self.single_action_space, self.single_observation_space = _space(self._task)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self._generators = [seeding.np_random(None)[0] for _ in range(num_envs)]
        self._autoreset = np.zeros(num_envs, dtype=bool)

    def _reset_worlds(self, mask: np.ndarray) -> dict:
        seeds = [int(g.integers(_NOISE_SEEDS)) if m else None for g, m in zip(self._generators, mask)]
        o = self._task.batch.reset(mask, seed=seeds)
        self._task.started(o, mask)
        return o

    def reset(self, *, seed: Union[int, Sequence[Optional[int]], None] = None, options: Optional[dict] = None):
        """Resets every world (or those of ``options["reset_mask"]``): observations (N, 57)
        and an empty info dict."""
        mask = np.ones(self.num_envs, dtype=bool)
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool).reshape(self.num_envs)
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed has {len(seeds)} values for {self.num_envs} envs")
            for i, s in enumerate(seeds):
                if mask[i] and s is not None:
                    self._generators[i] = seeding.np_random(s)[0]
        o = self._reset_worlds(mask)
        self._autoreset[mask] = False
        return self._task.fill_observation(o).copy(), self._infos(o, mask)

    def _infos(self, o: dict, mask: np.ndarray) -> dict:
        """The infos of the worlds of ``mask`` (their ``position`` and ``energy``, with
        Gymnasium's masks)."""
        energy = np.where(mask, o["energy"], 0.0)
        position = np.where(mask[:, None], o["position"], 0.0)
        return {"position": position, "_position": mask.copy(), "energy": energy, "_energy": mask.copy()}


    def step(self, actions):
        """One control period of every world: observations (N, 57), rewards (N,),
        terminations, truncations (N,) bools, infos (``position``, ``energy``)."""
        resetting = self._autoreset.copy()
        if resetting.any():
            self._reset_worlds(resetting)
        o = self._task.batch.step(self._task.action_array(actions), mask=~resetting)
        reward, terminated, truncated = self._task.outcome(o)
        reward[resetting] = 0.0
        terminated[resetting] = False
        truncated[resetting] = False
        self._task.periods[resetting] = 0
        self._autoreset = terminated | truncated
        infos = self._infos(o, np.ones(self.num_envs, dtype=bool))
        return self._task.fill_observation(o).copy(), reward, terminated, truncated, infos


WalkVectorEnv.__doc__ += _DOC_PARAMETERS

gymnasium.register(
    id="hexapod/Walk-v0",
    entry_point="hexapod.gym:WalkEnv",
    vector_entry_point="hexapod.gym:WalkVectorEnv",
)
