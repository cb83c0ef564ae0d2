"""``CtfParallelEnv``: Capture the Flag as a PettingZoo ``ParallelEnv``, one agent per robot.

Agents ``red_0 … red_{k-1}`` and ``green_0 …`` (only the teams Python drives); with ``games=N`` > 1,
N games side by side, agents ``g{j}_red_{i}``. All robots of all games move at once in one engine
step. A game that ends removes its agents; ``reset`` begins every game again.
"""

from __future__ import annotations

from typing import Any, Optional, Union

import gymnasium as gym
import numpy as np
from pettingzoo import ParallelEnv

from . import _ctf_evo as core
from .vector import RESULT_KEYS

TEAMS = ("red", "green")


class CtfParallelEnv(ParallelEnv):
    """Capture the Flag, every driven robot an agent.

    Args:
        world: a :class:`ctf_evo.World`, a built-in world's name or number, or a file.
        opponent: "python" (default: both teams are agents), or the green team's engine
            controller ("kb", "idle", "oracle", "random:SEED", a genome file, a :class:`ctf_evo.Genome`), red's
            robots then the only agents.
        games: games side by side (agents ``g{j}_…`` when more than one).
        team_size, max_steps, config, seed, shaping, raw_obs, threads, simd: as for
            :class:`ctf_evo.CtfVectorEnv`.

    An agent's reward is its team's (the default reward of :class:`ctf_evo.CtfVectorEnv`). When its game ends,
    every agent of the game is terminated (a capture) or truncated (the step limit), and its info
    holds the game's ``outcome``, ``capture_step``, ``steps`` and its team's ``distance``,
    ``approach``, ``stuck``, ``saturated`` and ``mode1``.
    """

    metadata = {"name": "ctf_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(
        self,
        world: Union[str, core.World] = "07",
        opponent: Union[str, core.Genome] = "python",
        *,
        games: int = 1,
        team_size: Optional[int] = None,
        max_steps: Optional[int] = None,
        config: Optional[core.Config] = None,
        seed: int = 0,
        shaping: float = 0.0,
        raw_obs: bool = False,
        threads: Optional[int] = None,
        simd: Optional[str] = None,
    ):
        from . import as_world

        config = (config or core.Config()).replace(team_size=team_size, max_steps=max_steps)
        self.world = as_world(world)
        self.vec = core.VecGames(
            self.world,
            "python",
            opponent,
            games,
            seed=seed,
            threads=threads,
            config=config,
            autoreset=False,
            simd=simd,
            shaping=shaping,
        )
        self.render_mode = None
        self._seed, self._resets = seed, 0
        k = self.vec.team_size
        teams = TEAMS if self.vec.driven == (True, True) else TEAMS[:1]
        # (game, team, robot-in-team, row in the game's block of observations) per agent
        self._where: dict[str, tuple[int, int, int]] = {}
        for j in range(games):
            for t, team in enumerate(teams):
                for i in range(k):
                    name = f"{team}_{i}" if games == 1 else f"g{j}_{team}_{i}"
                    self._where[name] = (j, t, t * k + i)
        self.possible_agents = list(self._where)
        self.agents: list[str] = []
        r = self.vec.driven_robots
        low, high, dtype = (0, core.Q_ONE, np.int32) if raw_obs else (0.0, 1.0, np.float32)
        self._obs_space = {a: gym.spaces.Box(low, high, (core.N_READINGS,), dtype) for a in self.possible_agents}
        self._act_space = {a: gym.spaces.Box(-1.0, 1.0, (2,), np.float32) for a in self.possible_agents}
        self._obs = np.zeros((games, r, core.N_READINGS), dtype)
        self._actions = np.zeros((games, r, 2), np.float32)
        self._outcome = np.zeros(games, np.uint8)
        self._terminated = np.zeros(games, bool)
        self._truncated = np.zeros(games, bool)
        self._restarted = np.zeros(games, bool)
        self._goal_dist = np.zeros((games, 2), np.float32)
        self._reward = np.zeros((games, 2), np.float32)

    def observation_space(self, agent: str) -> gym.spaces.Box:
        return self._obs_space[agent]

    def action_space(self, agent: str) -> gym.spaces.Box:
        return self._act_space[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None):
        """Every game begun again; ``seed`` as for :meth:`ctf_evo.CtfVectorEnv.reset`."""
        if seed is None:
            seed = self._seed if self._resets == 0 else self._seed + 1
        self._resets += 1
        self._seed = int(seed)
        self.vec.reset(self._seed, self._obs)
        self.agents = list(self.possible_agents)
        return self._observations(self.agents), {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("every game has ended: call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing[:4])}{' …' if len(missing) > 4 else ''}")
        self._actions.fill(0.0)
        for a, act in actions.items():
            if a not in self._where:
                raise ValueError(f"unknown agent {a!r}")
            v = np.asarray(act, dtype=np.float32)
            if v.shape != (2,):
                raise ValueError(f"{a}: an action is 2 wheel commands (left, right), got shape {v.shape}")
            j, _, row = self._where[a]
            self._actions[j, row] = v
        self.vec.step(
            self._actions,
            self._obs,
            self._outcome,
            self._terminated,
            self._truncated,
            self._restarted,
            self._goal_dist,
            self._reward,
        )
        team_rewards = self._reward
        live = self.agents
        ended = self._terminated | self._truncated
        res = self.vec.results() if ended.any() else None
        obs = self._observations(live)
        rewards, terms, truncs, infos = {}, {}, {}, {}
        for a in live:
            j, t, _ = self._where[a]
            rewards[a] = float(team_rewards[j, t])
            terms[a] = bool(self._terminated[j])
            truncs[a] = bool(self._truncated[j])
            infos[a] = {}
            if res is not None and ended[j]:
                info = {k: res[k][j] for k in ("outcome", "capture_step", "steps")}
                info.update({k: res[k][j, t] for k in RESULT_KEYS if res[k].ndim == 2})
                infos[a] = {k: v.item() for k, v in info.items()}
        self.agents = [a for a in live if not ended[self._where[a][0]]]
        return obs, rewards, terms, truncs, infos

    def _observations(self, agents: list[str]) -> dict[str, np.ndarray]:
        return {a: self._obs[self._where[a][0], self._where[a][2]].copy() for a in agents}

    def state_hash(self) -> str:
        """FNV-1a of the games' whole state: equal hashes, equal games."""
        return self.vec.state_hash()

    def render(self):
        """Nothing: the environment has no render modes (``ctf play --replay`` writes a game's replay)."""
        return None

    def close(self):
        pass
