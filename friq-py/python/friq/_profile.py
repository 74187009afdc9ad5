"""Settings to a friq profile (TOML text): Gymnasium spaces to universes, grids and actions.

Every value that reaches friq goes through its profile checks (``friq._friq.check_profile``), so a
bad setting raises ``ConfigError`` with the CLI's message (file, line, column, key).
"""

from __future__ import annotations

import math
import sys
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from . import _friq

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.9 and 3.10
    import tomli as tomllib

#: Defaults of every setting (``friq.DEFAULTS``); each is a keyword of ``Agent`` and ``for_env``.
DEFAULTS: Dict[str, Any] = {
    # [learning]
    "alpha": 0.3,
    "gamma": 0.99,
    "insert_above": 0.0,
    "insert_below": 0.0,
    "weight_threshold": 0.05,
    "exclude_newest": False,
    "update": "paper",
    "policy": "epsilon_greedy",
    "epsilon": 0.05,
    "epsilon_decay": 1.0,
    "epsilon_min": 0.0,
    "heuristic_bias": None,
    "shepard_power": None,
    "power": "multiplied",
    "initial_q": 0.0,
    # [run]
    "capacity": 16384,
    "max_steps": None,
    # the space
    "grid": None,
    "bounds": None,
    "unbounded": (-1.0, 1.0),
    "universe_points": 201,
    "steepness": None,
    "names": None,
    "action_values": None,
    "action_count": 5,
}

LEARNING_KEYS = (
    "alpha", "gamma", "insert_above", "insert_below", "weight_threshold", "exclude_newest",
    "update", "policy", "epsilon", "epsilon_decay", "epsilon_min", "heuristic_bias",
    "shepard_power", "power", "initial_q",
)
RUN_KEYS = ("capacity", "max_steps")
SPACE_KEYS = (
    "grid", "bounds", "unbounded", "universe_points", "steepness", "names", "action_values",
    "action_count",
)

#: Bounds ``for_env`` uses for Gymnasium's environments where the observation space's own are
#: infinite or wider than any episode reaches (CartPole-v1 ends at |x| > 2.4, |angle| > 0.2095).
KNOWN_BOUNDS: Dict[str, Dict[int, Tuple[float, float]]] = {
    "CartPole-v1": {0: (-2.4, 2.4), 1: (-2.0, 2.0), 2: (-0.2095, 0.2095), 3: (-3.0, 3.0)},
    "CartPole-v0": {0: (-2.4, 2.4), 1: (-2.0, 2.0), 2: (-0.2095, 0.2095), 3: (-3.0, 3.0)},
}

#: State names ``for_env`` gives Gymnasium's classic-control environments.
KNOWN_NAMES: Dict[str, List[str]] = {
    "MountainCar-v0": ["position", "velocity"],
    "CartPole-v1": ["cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity"],
    "CartPole-v0": ["cart_position", "cart_velocity", "pole_angle", "pole_angular_velocity"],
    "Acrobot-v1": ["cos1", "sin1", "cos2", "sin2", "velocity1", "velocity2"],
}

#: A bound at or beyond this magnitude counts as unbounded (Gymnasium writes float32's largest).
UNBOUNDED = 1e6


def unknown_keys(settings: Mapping[str, Any]) -> None:
    """Raises ``UsageError`` for a keyword that is no setting."""
    known = set(DEFAULTS)
    bad = sorted(k for k in settings if k not in known)
    if bad:
        raise _friq.UsageError(
            f"unknown setting `{bad[0]}` (settings: {', '.join(sorted(known))})"
        )


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v) or math.isinf(v):
            return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise _friq.UsageError(f"cannot write {v!r} into a profile")


def _key(k: str) -> str:
    ok = k and all(c.isalnum() or c in "_-" for c in k)
    return k if ok else _toml_value(k)


def to_toml(doc: Mapping[str, Any]) -> str:
    """A profile document (scalars, tables, arrays of tables) as TOML text."""
    lines: List[str] = []
    tables = []
    for k, v in doc.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            tables.append((k, v))
        elif v is not None:
            lines.append(f"{_key(k)} = {_toml_value(v)}")
    for k, v in tables:
        for table in v if isinstance(v, list) else [v]:
            lines.append("")
            lines.append(f"[[{k}]]" if isinstance(v, list) else f"[{k}]")
            for kk, vv in table.items():
                if vv is not None:
                    lines.append(f"{_key(kk)} = {_toml_value(vv)}")
    return "\n".join(lines) + "\n"


def load_base(profile: Optional[str]) -> Tuple[Dict[str, Any], str]:
    """The document and origin of ``profile``: a built-in name or a TOML file."""
    if profile is None:
        return {}, "settings"
    if profile in _friq.builtin_profiles():
        return tomllib.loads(_friq.builtin_profile(profile)), f"builtin:{profile}"
    try:
        with open(profile, "rb") as f:
            text = f.read()
    except OSError as e:
        raise _friq.FriqIOError(f"{profile}: {e.strerror}") from None
    origin = str(profile)
    try:
        doc = tomllib.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError):
        # friq's own parser words the error as the CLI does.
        _friq.check_profile(text.decode("utf-8", "replace"), origin)
        raise
    _friq.check_profile(text.decode("utf-8"), origin)
    return doc, origin


def _per_dim(value: Any, k: int, n: int, what: str) -> Any:
    """``value`` for dimension ``k`` of ``n``: one for all, a list, or a dict by index."""
    if isinstance(value, Mapping):
        return value.get(k)
    if isinstance(value, (list, tuple)) and not (
        what == "bounds" and len(value) == 2 and all(isinstance(x, (int, float)) for x in value)
    ):
        if len(value) != n:
            raise _friq.UsageError(
                f"`{what}` gives {len(value)} values for {n} observation dimensions"
            )
        return value[k]
    return value


def default_points(states: int, actions: int, capacity: int) -> int:
    """Grid points per dimension by default: 7, fewer where 7 per dimension times the actions
    would exceed the rule capacity (Acrobot-v1's 6 dimensions get 4)."""
    n = 7
    while n > 2 and n**states * actions > capacity:
        n -= 1
    return n


def state_dims(
    low: Sequence[float],
    high: Sequence[float],
    names: Sequence[str],
    s: Mapping[str, Any],
    actions: int,
) -> List[Dict[str, Any]]:
    """The ``[[state]]`` tables of a Box observation space of bounds ``low``/``high``."""
    n = len(low)
    dims = []
    for k in range(n):
        lo, hi = float(low[k]), float(high[k])
        given = _per_dim(s["bounds"], k, n, "bounds")
        if given is not None:
            lo, hi = float(given[0]), float(given[1])
        else:
            ulo, uhi = s["unbounded"]
            if not (abs(lo) < UNBOUNDED):
                lo = float(ulo)
            if not (abs(hi) < UNBOUNDED):
                hi = float(uhi)
        if not (lo < hi):
            raise _friq.UsageError(f"observation dimension {k} ({names[k]}): bounds [{lo}, {hi}] are empty")
        if lo > 0 or hi < 0:
            raise _friq.UsageError(
                f"observation dimension {k} ({names[k]}): bounds [{lo}, {hi}] must include 0 "
                "(friq's grid quantizer counts from the grid's first value)"
            )
        grid = _per_dim(s["grid"], k, n, "grid")
        if grid is None:
            grid = default_points(n, actions, s["capacity"])
        if isinstance(grid, int):
            if grid < 2:
                raise _friq.UsageError(f"`grid` of dimension {k} ({names[k]}): {grid} points, at least 2")
            step = (hi - lo) / (grid - 1)
            values = [lo + i * step for i in range(grid)]
        else:
            values = [float(x) for x in grid]
            if len(values) < 2:
                raise _friq.UsageError(f"`grid` of dimension {k} ({names[k]}): at least 2 values")
            step = (values[-1] - values[0]) / (len(values) - 1)
        m = max(abs(values[0]), abs(values[-1])) * 1.0001
        points = int(s["universe_points"])
        steepness = _per_dim(s["steepness"], k, n, "steepness")
        dims.append(
            {
                "name": names[k],
                "grid": values,
                "step": step,
                "steepness": float(steepness) if steepness is not None else 1.0 / step,
                "universe_points": points,
                "universe_step": 2.0 * m / (points - 1) if points > 1 else m,
            }
        )
    return dims


def action_dim(values: Sequence[float], s: Mapping[str, Any]) -> Dict[str, Any]:
    """The ``[action]`` table of the action values ``values`` (ascending)."""
    values = [float(v) for v in values]
    if len(values) < 2:
        raise _friq.UsageError("an agent needs at least 2 actions")
    step = (values[-1] - values[0]) / (len(values) - 1)
    m = max(abs(values[0]), abs(values[-1])) * 1.0001
    points = int(s["universe_points"])
    return {
        "name": "action",
        "values": values,
        "step": step,
        "scaling": [[v, 1.0 / step, 1.0 / step] for v in values],
        "universe_points": points,
        "universe_step": 2.0 * m / (points - 1) if points > 1 else m,
    }


def learning_table(base: Mapping[str, Any], s: Mapping[str, Any], given: Mapping[str, Any]) -> Dict[str, Any]:
    """``[learning]``: the defaults, then the base profile's, then the keywords given."""
    table = {k: s[k] for k in LEARNING_KEYS}
    table.update(base.get("learning", {}))
    table.update({k: v for k, v in given.items() if k in LEARNING_KEYS})
    table.pop("replay_sweeps", None)
    return {k: v for k, v in table.items() if v is not None}


def run_table(base: Mapping[str, Any], s: Mapping[str, Any], given: Mapping[str, Any], states: int, max_steps: int) -> Dict[str, Any]:
    """``[run]``: what a profile must hold; a step-wise session uses the capacity, a model
    records the start and step limit."""
    run = {
        "max_steps": max_steps,
        "max_episodes": 1,
        "capacity": s["capacity"],
        "stop_reward_above": 0.0,
        "stop_q_tolerance": 1.0,
        "start": [0.0] * states,
    }
    for k in ("capacity", "max_steps"):
        if k in base.get("run", {}):
            run[k] = base["run"][k]
    for k in RUN_KEYS:
        if given.get(k) is not None:
            run[k] = given[k]
    return run


#: Gymnasium environments whose dynamics friq simulates itself: their models record that plant
#: (not `external`), so that `friq run` and `friq eval` replay them.
SIMULATED = {"MountainCar-v0": "gym_mountain_car"}


def plant_tables(env_id: Optional[str], base: Mapping[str, Any]) -> Dict[str, Any]:
    """``environment`` and the plant's table for an environment friq simulates (from the
    built-in profile of that plant), else nothing (the plant stays ``external``)."""
    plant = SIMULATED.get(env_id or "")
    if plant is None or plant not in _friq.builtin_profiles():
        return {}
    builtin = tomllib.loads(_friq.builtin_profile(plant))
    out: Dict[str, Any] = {"environment": plant, plant: base.get(plant, builtin[plant])}
    if "trig" in builtin:
        out["trig"] = base.get("trig", builtin["trig"])
    out["_start"] = builtin["run"]["start"]
    return out
