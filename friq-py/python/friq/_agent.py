"""``friq.Agent``: FRIQ-learning on a Gymnasium environment, and ``friq.Model``: a saved model."""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

from . import _friq, _profile

Rules = _friq.Rules


def _space_info(observation_space: Any, action_space: Any, settings: Mapping[str, Any]):
    """Bounds of a Box observation space, and the action values and their Gymnasium form."""
    low = getattr(observation_space, "low", None)
    high = getattr(observation_space, "high", None)
    shape = getattr(observation_space, "shape", None)
    if low is None or high is None or shape is None or len(shape) != 1:
        raise _friq.UsageError(
            f"the observation space must be a 1-D Box, not {observation_space!r}"
        )
    if not 1 <= shape[0] <= _friq.HOST_MAX_STATES:
        raise _friq.UsageError(
            f"the observation space has {shape[0]} dimensions; friq's models have 1 to {_friq.HOST_MAX_STATES}"
        )
    n = getattr(action_space, "n", None)
    if n is not None:
        n = int(n)
        if n < 2:
            raise _friq.UsageError(f"a Discrete action space needs at least 2 actions, not {n}")
        start = int(getattr(action_space, "start", 0))
        values = [-1.0 + 2.0 * i / (n - 1) for i in range(n)]
        values[-1] = 1.0
        return list(low), list(high), values, ("discrete", start)
    a_shape = getattr(action_space, "shape", None)
    if a_shape is not None and tuple(a_shape) == (1,):
        given = settings.get("action_values")
        if given is not None:
            values = sorted(float(v) for v in given)
        else:
            lo, hi = float(action_space.low[0]), float(action_space.high[0])
            count = int(settings.get("action_count") or 5)
            values = [lo + (hi - lo) * i / (count - 1) for i in range(count)]
        return list(low), list(high), values, ("box", getattr(action_space, "dtype", None))
    raise _friq.UsageError(
        f"the action space must be Discrete or a 1-D Box, not {action_space!r}"
    )


class Agent:
    """A FRIQ-learning agent: a sparse fuzzy rule base, FIVE's interpolation, and friq's
    step-wise learner, trained on a Gymnasium environment.

    ``Agent(observation_space, action_space, **settings)`` builds one for these spaces;
    ``Agent.for_env(env, **settings)`` takes them from an environment (and its step limit,
    state names and known bounds). The settings and their defaults are ``friq.DEFAULTS``;
    ``profile=`` starts from a friq profile (a built-in name or a TOML file) and the keywords
    override it; ``expert=`` merges expert rules into the initial rule base.
    """

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        *,
        profile: Optional[str] = None,
        expert: Union[None, str, Sequence[Mapping[str, Any]]] = None,
        expert_eta: float = 0.75,
        seed: int = 0,
        env_id: Optional[str] = None,
        **settings: Any,
    ) -> None:
        _profile.unknown_keys(settings)
        self._given = dict(settings)
        s = dict(_profile.DEFAULTS)
        s.update({k: v for k, v in settings.items() if v is not None})
        low, high, actions, kind = _space_info(observation_space, action_space, s)
        self._action_kind = kind
        self._action_values = actions
        base, origin = _profile.load_base(profile)
        k = len(low)
        if s["bounds"] is None and env_id in _profile.KNOWN_BOUNDS:
            s["bounds"] = _profile.KNOWN_BOUNDS[env_id]
        names = s["names"] or _profile.KNOWN_NAMES.get(env_id) or [f"x{i}" for i in range(k)]
        if len(names) != k:
            raise _friq.UsageError(f"`names` gives {len(names)} names for {k} observation dimensions")
        space_given = any(settings.get(key) is not None for key in _profile.SPACE_KEYS)
        base_states = base.get("state")
        if base_states is not None and len(base_states) == k and not space_given:
            states, action = base_states, base["action"]
        else:
            states = _profile.state_dims(low, high, names, s, len(actions))
            action = _profile.action_dim(actions, s)
        max_steps = s["max_steps"] or 1000
        doc: Dict[str, Any] = {
            "name": base.get("name", env_id or "python"),
            "environment": "external",
            "learning": _profile.learning_table(base, s, settings),
            "run": _profile.run_table(base, s, settings, k, max_steps),
            "state": states,
            "action": action,
        }
        plant = _profile.plant_tables(env_id, base)
        if plant:
            doc["run"]["start"] = plant.pop("_start")
            doc.update(plant)
        self._origin = origin if profile is not None else "settings"
        self._toml = _profile.to_toml(doc)
        self._seed = seed
        initial = None
        if expert is not None:
            initial = self._merge_expert(expert, expert_eta)
        self._session = _friq.Session(self._toml, self._origin, seed, initial)
        self.history: List[Dict[str, Any]] = []

    # construction -------------------------------------------------------------------------
    @classmethod
    def for_env(cls, env: Any, **settings: Any) -> "Agent":
        """An agent for ``env``'s observation and action spaces, with its step limit
        (``env.spec.max_episode_steps``), state names and known bounds (``friq.KNOWN_BOUNDS``)."""
        spec = getattr(env, "spec", None)
        env_id = getattr(spec, "id", None)
        if settings.get("max_steps") is None and getattr(spec, "max_episode_steps", None):
            settings["max_steps"] = int(spec.max_episode_steps)
        return cls(env.observation_space, env.action_space, env_id=env_id, **settings)

    @classmethod
    def load(cls, path: str, env: Any = None, **settings: Any) -> "Agent":
        """An agent that resumes training from a saved model: its universes, grids, actions
        and rules; the learning settings (not in a model file) from ``settings``."""
        model = _friq.Model.load(str(path))
        dims = model.dims()
        states = [
            {
                "name": d["name"] or f"x{i}",
                "grid": d["grid"],
                "step": d["grid_step"],
                "steepness": 1.0,
                "scaling": d["scaling"],
                "universe_points": d["universe_points"],
                "universe_step": d["universe_step"],
            }
            for i, d in enumerate(dims[:-1])
        ]
        a = dims[-1]
        action = {
            "name": a["name"] or "action",
            "values": model.actions,
            # A model records no action step: the actions' spacing, as the agent made it.
            "step": (model.actions[-1] - model.actions[0]) / max(len(model.actions) - 1, 1),
            "scaling": a["scaling"],
            "universe_points": a["universe_points"],
            "universe_step": a["universe_step"],
        }
        self = cls.__new__(cls)
        _profile.unknown_keys(settings)
        s = dict(_profile.DEFAULTS)
        s.update({k: v for k, v in settings.items() if v is not None})
        s["shepard_power"] = settings.get("shepard_power", model.shepard_power)
        k = len(states)
        doc = {
            "name": "resumed",
            "environment": "external",
            "learning": _profile.learning_table({}, s, settings),
            "run": _profile.run_table({}, s, settings, k, model.max_steps or 1000),
            "state": states,
            "action": action,
        }
        self._given = dict(settings)
        self._origin = str(path)
        self._toml = _profile.to_toml(doc)
        self._seed = int(settings.get("seed", 0) or 0)
        self._action_values = list(model.actions)
        if env is not None:
            self._action_kind = _space_info(env.observation_space, env.action_space, s)[3]
        elif len(model.actions) >= 2 and model.actions[0] == -1.0 and model.actions[-1] == 1.0:
            self._action_kind = ("discrete", 0)
        else:
            self._action_kind = ("box", None)
        rules = Rules.from_list(model.rules())
        self._session = _friq.Session(self._toml, self._origin, self._seed, rules)
        self.history = []
        return self

    def _merge_expert(self, expert: Any, eta: float) -> Rules:
        if isinstance(expert, str):
            try:
                with open(expert, encoding="utf-8") as f:
                    text = f.read()
            except OSError as e:
                raise _friq.FriqIOError(f"{expert}: {e.strerror}") from None
            origin = expert
        else:
            blocks = []
            for rule in expert:
                rule = dict(rule)
                if "action" in rule and self._action_kind[0] == "discrete":
                    i = int(rule["action"]) - self._action_kind[1]
                    if not 0 <= i < len(self._action_values):
                        raise _friq.UsageError(f"expert rule {rule!r}: no action {rule['action']}")
                    rule["action"] = self._action_values[i]
                blocks.append({k: v for k, v in rule.items()})
            text = _profile.to_toml({"rule": blocks}) if blocks else ""
            origin = "expert rules"
        return _friq.merge_expert(self._toml, self._origin, text, origin, float(eta))

    # properties ---------------------------------------------------------------------------
    @property
    def profile(self) -> str:
        """The friq profile (TOML text) the agent was built from."""
        return self._toml

    @property
    def rule_count(self) -> int:
        """Number of rules in the rule base."""
        return self._session.rule_count

    def rules(self) -> List[tuple]:
        """The rules as ``(antecedents, q, provenance)`` tuples (states, then the action value)."""
        return self._session.rules().to_list()

    def _gym_action(self, index: int) -> Any:
        kind, extra = self._action_kind
        if kind == "discrete":
            return index + extra
        import numpy as np

        return np.array([self._action_values[index]], dtype=extra or np.float32)

    # acting -------------------------------------------------------------------------------
    def act(self, obs: Any) -> Any:
        """The greedy action at ``obs`` (an int for a Discrete space), quantized as in
        training; no learning, no random draw."""
        return self._gym_action(self._session.act(obs))

    # training -----------------------------------------------------------------------------
    def fit(
        self,
        env: Any,
        episodes: int = 100,
        seed: Optional[int] = None,
        callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
        eval_every: int = 0,
        eval_episodes: int = 10,
        eval_env: Any = None,
        eval_seed: int = 10_000,
        reset: Optional[Callable[[Any, Optional[int]], Any]] = None,
    ) -> List[Dict[str, Any]]:
        """Runs ``episodes`` episodes of FRIQ-learning on ``env``; returns one dict per
        episode (``episode``, ``return``, ``length``, ``terminated``, ``truncated``,
        ``rules``, ``steps``: env steps so far, and ``eval_return`` where evaluated).

        Episode ``i`` starts with ``env.reset(seed=seed + i)`` when ``seed`` is given (the
        policy's generator is reseeded with ``seed`` too), else ``env.reset()``. A terminated
        transition learns without bootstrapping; a truncated one bootstraps from the last
        observation. ``callback(row)`` after each episode may return True to stop.

        With ``eval_every = K > 0``, every K-th episode (and the last) the greedy agent runs
        ``eval_episodes`` episodes on ``eval_env`` (default ``env``) from seeds ``eval_seed``
        on, and the rule base with the best mean return is kept at the end (keep-best).

        ``reset(env, seed)`` replaces ``env.reset(seed=seed)[0]`` for the training episodes
        (exploring starts: put the plant into another state, return its observation).
        """
        s = self._session
        if seed is not None:
            s.reseed(int(seed))
        best = None
        history: List[Dict[str, Any]] = []
        total_steps = sum(h["length"] for h in self.history)
        step = s.step
        for i in range(episodes):
            episode_seed = None if seed is None else int(seed) + i
            if reset is None:
                obs, _ = env.reset(seed=episode_seed)
            else:
                obs = reset(env, episode_seed)
            a = s.begin(obs)
            ret, length, term, trunc = 0.0, 0, False, False
            kind, extra = self._action_kind
            while True:
                act = a + extra if kind == "discrete" else self._gym_action(a)
                obs, r, term, trunc, _ = env.step(act)
                ret += float(r)
                length += 1
                a = step(float(r), obs, bool(term))
                if term or trunc:
                    break
            total_steps += length
            row = {
                "episode": len(self.history) + 1,
                "return": ret,
                "length": length,
                "terminated": bool(term),
                "truncated": bool(trunc),
                "rules": s.rule_count,
                "steps": total_steps,
            }
            last = i == episodes - 1
            if eval_every and ((i + 1) % eval_every == 0 or last):
                score = self.evaluate(eval_env or env, eval_episodes, seed=eval_seed)
                row["eval_return"] = score["mean_return"]
                if best is None or score["mean_return"] > best[0]:
                    best = (score["mean_return"], s.rules(), row["episode"])
            self.history.append(row)
            history.append(row)
            if callback is not None and callback(row):
                break
        if best is not None and best[2] != history[-1]["episode"]:
            self._session = _friq.Session(self._toml, self._origin, self._seed, best[1])
            s = self._session
        if best is not None:
            self.best_episode = best[2]
        return history

    def evaluate(self, env: Any, episodes: int = 100, seed: Optional[int] = 0) -> Dict[str, Any]:
        """Runs ``episodes`` greedy episodes on ``env`` (episode ``i`` from
        ``env.reset(seed=seed + i)``); returns ``mean_return``, ``std_return``,
        ``mean_length``, ``success_rate`` (the share of episodes that terminated rather
        than being truncated; for CartPole-v1, where termination is failure, the share that
        reached the step limit), and the per-episode ``returns`` and ``lengths``."""
        returns, lengths, successes = [], [], 0
        act = self._session.act
        kind, extra = self._action_kind
        spec = getattr(env, "spec", None)
        failure_ends = getattr(spec, "id", "") in ("CartPole-v1", "CartPole-v0")
        for i in range(episodes):
            obs, _ = env.reset(seed=None if seed is None else int(seed) + i)
            ret, length = 0.0, 0
            while True:
                a = act(obs)
                obs, r, term, trunc, _ = env.step(a + extra if kind == "discrete" else self._gym_action(a))
                ret += float(r)
                length += 1
                if term or trunc:
                    break
            returns.append(ret)
            lengths.append(length)
            successes += int(trunc and not term) if failure_ends else int(term)
        mean = sum(returns) / len(returns)
        std = math.sqrt(sum((r - mean) ** 2 for r in returns) / len(returns))
        return {
            "mean_return": mean,
            "std_return": std,
            "mean_length": sum(lengths) / len(lengths),
            "success_rate": successes / len(returns),
            "returns": returns,
            "lengths": lengths,
        }

    # files --------------------------------------------------------------------------------
    def save(self, path: str, scalar: str = "f64") -> str:
        """Writes the rule base as a ``.friq`` model computing in ``scalar`` (``f64``,
        ``f32``, ``i16f16``, ``i32f32``), whole or not at all; returns the type alias of the
        smallest device controller that loads it (as ``friq inspect`` prints)."""
        _, alias = self._session.save(str(path), scalar)
        return alias


class Model:
    """A saved ``.friq`` model: ``Model.load(path).act(obs)`` decides as the agent that saved
    it (for the f64 scalar; other scalars compute in their own type, as on a device)."""

    def __init__(self, native: Any, action_kind: Any) -> None:
        self._model = native
        self._action_kind = action_kind

    @classmethod
    def load(cls, path: str, action_space: Any = None) -> "Model":
        """Loads a model file; ``action_space`` (a Gymnasium space) sets what ``act``
        returns: ``start + index`` for a Discrete space (the default: the index), the action
        value for a Box."""
        native = _friq.Model.load(str(path))
        kind: Any = ("discrete", 0)
        if action_space is not None and getattr(action_space, "n", None) is None:
            kind = ("box", getattr(action_space, "dtype", None))
        elif action_space is not None:
            kind = ("discrete", int(getattr(action_space, "start", 0)))
        return cls(native, kind)

    def act(self, obs: Any, in_scalar: bool = False) -> Any:
        """The greedy action at a raw observation (``in_scalar``: converted to the model's
        scalar type first, as a device's sensor hands it over)."""
        i = self._model.act(obs, in_scalar)
        kind, extra = self._action_kind
        if kind == "discrete":
            return i + extra
        import numpy as np

        return np.array([self._model.actions[i]], dtype=extra or np.float32)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._model, name)
