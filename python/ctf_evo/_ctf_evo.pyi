"""Type stubs of the extension module (python/src/): see the docstrings there and in ctf_evo."""

from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

N_READINGS: int
Q_ONE: int
__version__: str

class World:
    def __init__(self, name_or_path: Union[str, PathLike[str]]) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def to_text(self) -> str: ...

class Config:
    def __init__(
        self, path: Optional[Union[str, PathLike[str]]] = None, *, team_size: Optional[int] = None, max_steps: Optional[int] = None
    ) -> None: ...
    def replace(self, *, team_size: Optional[int] = None, max_steps: Optional[int] = None) -> Config: ...
    @property
    def team_size(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    def to_toml(self) -> str: ...

class Genome:
    @staticmethod
    def load(path: Union[str, PathLike[str]], config: Optional[Config] = None) -> Genome: ...
    @staticmethod
    def from_json(text: str, config: Optional[Config] = None) -> Genome: ...
    @staticmethod
    def from_arrays(
        hidden: int,
        sources: npt.NDArray[np.int64],
        targets: npt.NDArray[np.int64],
        weights: npt.NDArray[np.float64],
        config: Optional[Config] = None,
    ) -> Genome: ...
    @staticmethod
    def random(seed: int) -> Genome: ...
    @property
    def hidden(self) -> int: ...
    def arrays(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.float64]]: ...
    def to_json(self) -> str: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    def __len__(self) -> int: ...

Controller = Union[str, PathLike[str], Genome]

class Evaluator:
    def __init__(self, backend: str = "cpu", *, threads: Optional[int] = None, config: Optional[Config] = None) -> None: ...
    @property
    def backend_name(self) -> str: ...
    @property
    def config(self) -> Config: ...
    def play(
        self,
        world: World,
        red: Union[Controller, Sequence[Controller]],
        green: Union[Controller, Sequence[Controller]],
        *,
        seeds: Optional[npt.NDArray[np.uint64]] = None,
        seed: int = 1,
        games: Optional[int] = None,
    ) -> dict[str, Any]: ...

class VecGames:
    def __init__(
        self,
        world: World,
        red: Controller,
        green: Controller,
        games: int,
        *,
        seed: int = 0,
        threads: Optional[int] = None,
        config: Optional[Config] = None,
        autoreset: bool = True,
        simd: Optional[str] = None,
        shaping: float = 0.0,
    ) -> None: ...
    @property
    def games(self) -> int: ...
    @property
    def team_size(self) -> int: ...
    @property
    def driven_robots(self) -> int: ...
    @property
    def driven(self) -> tuple[bool, bool]: ...
    @property
    def max_steps(self) -> int: ...
    def episodes(self) -> npt.NDArray[np.uint64]: ...
    def steps(self) -> npt.NDArray[np.uint32]: ...
    def goal_dist(self) -> npt.NDArray[np.float32]: ...
    def state_hash(self) -> str: ...
    def reset(self, seed: int, obs: npt.NDArray[Any]) -> None: ...
    def step(
        self,
        actions: npt.NDArray[np.float32],
        obs: npt.NDArray[Any],
        outcome: npt.NDArray[np.uint8],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        restarted: npt.NDArray[np.bool_],
        goal_dist: npt.NDArray[np.float32],
        reward: npt.NDArray[np.float32],
    ) -> None: ...
    def results(self) -> dict[str, Any]: ...
    def run_steps(
        self,
        steps: int,
        actions: npt.NDArray[np.float32],
        obs: npt.NDArray[Any],
        outcome: npt.NDArray[np.uint8],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        restarted: npt.NDArray[np.bool_],
        goal_dist: npt.NDArray[np.float32],
        reward: npt.NDArray[np.float32],
    ) -> None: ...

def start_seeds(seed: int, games: int) -> npt.NDArray[np.uint64]: ...
def kb(readings: npt.NDArray[Any]) -> npt.NDArray[np.float32]: ...
