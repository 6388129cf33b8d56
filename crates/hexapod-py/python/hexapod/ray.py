"""Helpers for running walks with Ray (``pip install "hexapod[ray]"``): ``map_rollouts`` runs
``hexapod.rollout`` for many configs as Ray tasks, on the cluster ``ray.init`` joined (a local
one started on first use otherwise); ``gait_objective`` is one walk's figures of merit for a
Ray Tune search (a function trainable as it is).

Configs are dicts of ``rollout``'s keywords (a ``Robot`` under ``"robot"``), as
``rollout_batch`` takes them; they and the results pickle.
"""

from typing import Any, Literal, Sequence

import numpy as np

import hexapod

try:
    import ray
except ImportError as error:
    raise ImportError('hexapod.ray needs Ray: pip install "hexapod[ray]"') from error

__all__ = ["gait_objective", "map_rollouts"]


@ray.remote
def _rollout(index: int, config: dict[str, Any], keep: str) -> Any:
    """One walk of ``map_rollouts``: its result, or its exception prefixed as
    ``rollout_batch`` prefixes it."""
    try:
        result = hexapod.rollout(**config)
    except Exception as error:
        error.args = (f"configs[{index}]: {error}", *error.args[1:])
        return error
    return result["summary"] if keep == "summary" else result


def map_rollouts(
    configs: Sequence[dict[str, Any]],
    *,
    keep: Literal["all", "summary"] = "summary",
    num_cpus: float = 1,
) -> list[Any]:
    """Runs ``hexapod.rollout(**config)`` for each config as a Ray task of ``num_cpus`` CPUs
    and returns the results in order: with ``keep="summary"`` (the default) the walks'
    ``summary`` dicts, with ``keep="all"`` the whole ``rollout`` dicts. A failing config's
    item is its exception (not raised), its message prefixed by ``"configs[i]: "``, as
    ``rollout_batch(..., errors="return")`` gives it. ``ValueError`` for another ``keep``."""
    if keep not in ("all", "summary"):
        raise ValueError(f'keep = {keep!r}: expected "all" or "summary"')
    task = _rollout.options(num_cpus=num_cpus)
    return ray.get([task.remote(i, dict(config), keep) for i, config in enumerate(configs)])


def gait_objective(config: dict[str, Any]) -> dict[str, Any]:
    """Walks ``hexapod.rollout(**config)`` (on the ``"native"`` engine unless ``config``
    says otherwise) and returns the figures a gait search optimizes:

    * ``distance`` (m): how far the base moved in the ground plane;
    * ``energy`` (J): the servos' absolute mechanical work;
    * ``distance_per_joule`` (m/J): ``distance / energy``;
    * ``torque_ratio``: the largest peak joint torque over that joint's stall torque;
    * ``stability_margin`` (m): the least static stability margin over the walk;
    * ``feasible``: whether the stall constraint holds, every joint's peak torque at most its
      stall torque (``torque_ratio <= 1``);
    * ``score`` (m/J): the metric to maximize, ``distance_per_joule`` for a feasible walk,
      the penalty ``-torque_ratio`` (below -1) for one over stall.

    A Tune function trainable as it is (``tune.Tuner(gait_objective, ...)``): the dict is the
    trial's one result. Raises what ``rollout`` raises."""
    summary = hexapod.rollout(**{"engine": "native", **config})["summary"]
    peak, stall = summary["peak_torque"], summary["stall_torque"]
    distance, energy = float(summary["distance"]), float(summary["energy"])
    per_joule, torque_ratio = distance / energy, float(np.max(peak / stall))
    feasible = bool(np.all(peak <= stall))
    return {
        "distance": distance,
        "energy": energy,
        "distance_per_joule": per_joule,
        "torque_ratio": torque_ratio,
        "stability_margin": float(summary["stability_margin"]),
        "feasible": feasible,
        "score": per_joule if feasible else -torque_ratio,
    }
