"""Type stubs of the Python package `friq`."""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ._friq import (
    HOST_MAX_STATES as HOST_MAX_STATES,
    RULE_CAPACITY as RULE_CAPACITY,
    ConfigError as ConfigError,
    FriqError as FriqError,
    FriqIOError as FriqIOError,
    ModelError as ModelError,
    Observation,
    Rules as Rules,
    RuleTuple,
    RunError as RunError,
    UsageError as UsageError,
    builtin_profiles as builtin_profiles,
)

DEFAULTS: Dict[str, Any]
KNOWN_BOUNDS: Dict[str, Dict[int, Tuple[float, float]]]
KNOWN_NAMES: Dict[str, List[str]]
__version__: str

ExpertRules = Union[str, Sequence[Mapping[str, Any]]]
HistoryRow = Dict[str, Any]

class Agent:
    history: List[HistoryRow]
    best_episode: int
    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        *,
        profile: Optional[str] = None,
        expert: Optional[ExpertRules] = None,
        expert_eta: float = 0.75,
        seed: int = 0,
        env_id: Optional[str] = None,
        **settings: Any,
    ) -> None: ...
    @classmethod
    def for_env(cls, env: Any, **settings: Any) -> "Agent": ...
    @classmethod
    def load(cls, path: str, env: Any = None, **settings: Any) -> "Agent": ...
    @property
    def profile(self) -> str: ...
    @property
    def rule_count(self) -> int: ...
    def rules(self) -> List[RuleTuple]: ...
    def act(self, obs: Observation) -> Any: ...
    def fit(
        self,
        env: Any,
        episodes: int = 100,
        seed: Optional[int] = None,
        callback: Optional[Callable[[HistoryRow], Optional[bool]]] = None,
        eval_every: int = 0,
        eval_episodes: int = 10,
        eval_env: Any = None,
        eval_seed: int = 10000,
        reset: Optional[Callable[[Any, Optional[int]], Any]] = None,
    ) -> List[HistoryRow]: ...
    def evaluate(self, env: Any, episodes: int = 100, seed: Optional[int] = 0) -> Dict[str, Any]: ...
    def save(self, path: str, scalar: str = "f64") -> str: ...

class Model:
    @classmethod
    def load(cls, path: str, action_space: Any = None) -> "Model": ...
    def act(self, obs: Observation, in_scalar: bool = False) -> Any: ...
    scalar: str
    states: int
    rule_count: int
    actions: List[float]
    plant: Optional[str]
    max_steps: Optional[int]
    shepard_power: int
    crc: int
    controller_alias: str
    def dims(self) -> List[Dict[str, Any]]: ...
    def rules(self) -> List[RuleTuple]: ...
