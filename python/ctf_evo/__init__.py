"""ctf-evo from Python: the batched Capture-the-Flag evaluator and the game as vectorised environments.

- :class:`Evaluator` plays batches of whole games on the CPU or a GPU backend, bit for bit the games
  ``ctf play`` plays; :func:`play` is the one-call form.
- :class:`CtfVectorEnv` is a gymnasium ``VectorEnv`` of N games (next-step autoreset); a learner
  drives one team, or both (self-play).
- :class:`CtfParallelEnv` is a PettingZoo ``ParallelEnv``: one agent per robot.
- :class:`VecGames` is the stepping core both wrap, writing into arrays allocated once.

Readings are the engine's 150 per robot (5 kinds × 30 sectors, docs/DESIGN.md, "Sensing"), as float32 in [0, 1]
(exactly the Q12 integer / 4096) or, with ``raw_obs=True``, as the int32 Q12 values. Wheel commands
are float32 in [-1, 1] (left, right), rounded to Q12; beyond ±1 they saturate, as a network's do.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from ._ctf_evo import (
    N_READINGS,
    Q_ONE,
    Config,
    Evaluator,
    Genome,
    VecGames,
    World,
    __version__,
    kb,
    start_seeds,
)
from .vector import CtfVectorEnv

__all__ = [
    "N_READINGS",
    "Q_ONE",
    "Config",
    "CtfParallelEnv",
    "CtfVectorEnv",
    "Evaluator",
    "Genome",
    "VecGames",
    "World",
    "__version__",
    "as_world",
    "kb",
    "play",
    "start_seeds",
]

Controller = Union[str, Genome]


def as_world(world: Union[str, "World"]) -> World:
    """A :class:`World` from itself, a built-in world's name or number ("07", "eval-maze"), or a file."""
    return world if isinstance(world, World) else World(str(world))


def play(
    world: Union[str, World],
    red: Union[Controller, Sequence[Controller]],
    green: Union[Controller, Sequence[Controller]],
    *,
    games: Optional[int] = None,
    seeds: Optional[Sequence[int]] = None,
    seed: int = 1,
    backend: str = "cpu",
    config: Optional[Config] = None,
    threads: Optional[int] = None,
) -> dict[str, Any]:
    """Play games to their end and return :meth:`Evaluator.play`'s arrays.

    ``play("06", "kb", "random:3", games=20, seed=11)`` plays ``ctf play --world 06 --red kb --green
    random:3 --games 20 --seed 11``'s games, with the same ``state_hash``. Without ``games`` or
    ``seeds``, ten games, as ``ctf play``.
    """
    ev = Evaluator(backend, threads=threads, config=config)
    red = list(red) if isinstance(red, (list, tuple)) else red
    green = list(green) if isinstance(green, (list, tuple)) else green
    if seeds is not None:
        return ev.play(as_world(world), red, green, seeds=np.asarray(seeds, dtype=np.uint64))
    return ev.play(as_world(world), red, green, seed=seed, games=10 if games is None else games)


def __getattr__(name: str) -> Any:
    # PettingZoo is optional: ctf_evo.CtfParallelEnv imports it on first use
    if name == "CtfParallelEnv":
        from .parallel import CtfParallelEnv

        return CtfParallelEnv
    raise AttributeError(f"module 'ctf_evo' has no attribute {name!r}")


def __dir__() -> list[str]:
    # the API only: not the names this module imports for its own use (np, typing's)
    return sorted(__all__)
