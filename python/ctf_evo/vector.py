"""``CtfVectorEnv``: N Capture-the-Flag games as one gymnasium ``VectorEnv``.

The learner drives one team of every game (red by default) against an engine opponent (kb, idle, oracle, a
genome), or both teams (``opponent="python"``, self-play). Observations are the driven robots' 150
readings, actions their wheel commands; the engine steps all games in parallel, in Rust, writing
into arrays allocated once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from . import _ctf_evo as core

# what each ended game reports in `info` (with a `_key` mask): the arrays of `Evaluator.play`
RESULT_KEYS = ("outcome", "capture_step", "steps", "distance", "approach", "stuck", "saturated", "mode1")


@dataclass
class StepData:
    """What a ``reward_fn`` is given after each step; arrays, one row per game.

    ``outcome``: 0 running, 1 red won, 2 green won, 3 draw. ``goal_dist`` and ``prev_goal_dist``
    (games × 2, red then green): each team's nearest robot's distance in units to the centre of the goal
    it attacks, after and before the step. A game with ``restarted`` set made no move (it began a new
    episode); its ``prev_goal_dist`` is then its new start's. ``reward``: the default reward (games ×
    2) with the environment's ``shaping``.
    """

    outcome: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    restarted: np.ndarray
    goal_dist: np.ndarray
    prev_goal_dist: np.ndarray
    reward: np.ndarray
    learner: int  # 0 red, 1 green, -1 both (self-play)


class CtfVectorEnv(VectorEnv):
    """N games of one world, stepped together (gymnasium's next-step autoreset).

    Args:
        num_envs: games.
        world: a :class:`ctf_evo.World`, a built-in world's name or number ("07", "eval-maze"), or a file.
        opponent: the other team's controller: "kb", "idle", "oracle", "random:SEED", a genome file, a
            :class:`ctf_evo.Genome`; or "python": the learner drives both teams (self-play).
        side: the learner's team, "red" or "green" (not with self-play).
        team_size, max_steps: override the config's values.
        config: a :class:`ctf_evo.Config` (game, sensing, fitness penalties); the defaults otherwise.
        seed: the starts' seed until ``reset(seed=...)``: episode e of game i starts from
            ``derive(seed, e·num_envs + i)``, so episode 0 is ``ctf play --seed SEED``'s games.
        shaping: the weight of the approach term of the default reward.
        reward_fn: ``f(StepData) -> array``, in place of the default reward; its result is returned
            as the rewards (by convention shape (num_envs,), or (num_envs, 2) for self-play).
        raw_obs: observations as int32 Q12 (0 … 4096) instead of float32 in [0, 1].
        copy: return fresh arrays at each step (the engine writes the observations into a new array,
            so nothing is copied); with False, the environment's own observation, termination and
            truncation buffers (and, in self-play, rewards), overwritten by the next step.
        threads: CPU threads for the games (default: all cores); the results do not depend on it.
        simd: the CPU path, "scalar", "avx2" or "avx512" (default: ``CTF_SIMD``, else the widest).

    Rewards, the default (computed in the engine): +1 for the capture that won the game, −1 for the
    capture that lost it (0 to both when both teams capture at once: a draw), plus ``shaping`` × how
    much nearer (in units) the team's nearest robot came to the centre of the goal it attacks; 0 at a
    step that began a new episode. Shape (num_envs,) for the learner's team; in self-play
    (num_envs, 2), red's and green's. ``info`` holds, for the games that ended at this step (mask ``info["_outcome"]`` etc.),
    the arrays of :meth:`ctf_evo.Evaluator.play` and ``mode1``, mode 1 of the bimodal fitness.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 64,
        world: Union[str, core.World] = "07",
        opponent: Union[str, core.Genome] = "kb",
        *,
        side: str = "red",
        team_size: Optional[int] = None,
        max_steps: Optional[int] = None,
        config: Optional[core.Config] = None,
        seed: int = 0,
        shaping: float = 0.0,
        reward_fn: Optional[Callable[[StepData], np.ndarray]] = None,
        raw_obs: bool = False,
        copy: bool = True,
        threads: Optional[int] = None,
        simd: Optional[str] = None,
    ):
        from . import as_world

        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 0:
            raise ValueError(f"num_envs must be a whole number of games, not {num_envs!r}")
        if side not in ("red", "green"):
            raise ValueError(f"side must be 'red' or 'green', not {side!r}")
        self_play = isinstance(opponent, str) and opponent == "python"
        if self_play and side != "red":
            raise ValueError("self-play drives both teams: leave side at 'red'")
        config = (config or core.Config()).replace(team_size=team_size, max_steps=max_steps)
        self.world = as_world(world)
        red, green = ("python", opponent) if side == "red" else (opponent, "python")
        self.games = core.VecGames(
            self.world,
            red,
            green,
            num_envs,
            seed=seed,
            threads=threads,
            config=config,
            autoreset=True,
            simd=simd,
            shaping=shaping,
        )
        self.num_envs = num_envs
        self.config = config
        self.learner = -1 if self_play else (0 if side == "red" else 1)
        self.shaping = float(shaping)
        self.reward_fn = reward_fn
        self.copy = copy
        self._seed = seed
        r = self.games.driven_robots
        self.driven_robots = r
        low, high, dtype = (0, core.Q_ONE, np.int32) if raw_obs else (0.0, 1.0, np.float32)
        self.single_observation_space = gym.spaces.Box(low, high, (r, core.N_READINGS), dtype)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (r, 2), np.float32)
        self.observation_space = gym.spaces.Box(low, high, (num_envs, r, core.N_READINGS), dtype)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (num_envs, r, 2), np.float32)
        self._obs = np.zeros((num_envs, r, core.N_READINGS), dtype)
        self._outcome = np.zeros(num_envs, np.uint8)
        self._terminated = np.zeros(num_envs, bool)
        self._truncated = np.zeros(num_envs, bool)
        self._restarted = np.zeros(num_envs, bool)
        self._goal_dist = np.zeros((num_envs, 2), np.float32)
        self._prev_goal_dist = np.zeros((num_envs, 2), np.float32)
        self._reward = np.zeros((num_envs, 2), np.float32)
        self._resets = 0

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None):
        """Every game begun again as episode 0. ``seed``: the starts' seed (an int); without it, the
        constructor's seed at the first reset and one more than the last at each later one."""
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError(f"seed must be one int (episode e of game i starts from derive(seed, e·N + i)), not {seed!r}")
        if seed is None:
            seed = self._seed if self._resets == 0 else self._seed + 1
        self._resets += 1
        self._seed = int(seed)
        self._fresh_obs()
        self.games.reset(self._seed, self._obs)
        self._prev_goal_dist[:] = self.games.goal_dist()
        return self._obs, {}

    def step(self, actions):
        if self._resets == 0:
            raise RuntimeError("call reset() before step()")
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise ValueError(f"actions: shape {a.shape}, expected {self.action_space.shape} (games, driven robots, 2)")
        g = self.games
        self._fresh_obs()
        g.step(a, self._obs, self._outcome, self._terminated, self._truncated, self._restarted, self._goal_dist, self._reward)
        if self.reward_fn is not None:
            prev = self._prev_goal_dist.copy()
            prev[self._restarted] = self._goal_dist[self._restarted]
            self._prev_goal_dist[:] = self._goal_dist
            d = StepData(
                self._outcome.copy(),
                self._terminated.copy(),
                self._truncated.copy(),
                self._restarted.copy(),
                self._goal_dist.copy(),
                prev,
                self._reward.copy(),
                self.learner,
            )
            rewards = np.asarray(self.reward_fn(d))
        elif self.learner < 0:
            rewards = self._reward.copy() if self.copy else self._reward
        else:
            rewards = self._reward[:, self.learner].copy()
        term, trunc = self._terminated, self._truncated
        info: dict[str, Any] = {}
        if term.any() or trunc.any():
            ended = term | trunc
            res = g.results()
            for k in RESULT_KEYS:
                v = res[k]
                masked = np.zeros_like(v)
                masked[ended] = v[ended]
                info[k] = masked
                info["_" + k] = ended
        if self.copy:
            return self._obs, rewards, term.copy(), trunc.copy(), info
        return self._obs, rewards, term, trunc, info

    def _fresh_obs(self):
        # with copy, each step's observations go straight into a new array (the engine writes every
        # value): the caller keeps what it was given, and nothing is copied
        if self.copy:
            self._obs = np.empty_like(self._obs)

    def state_hash(self) -> str:
        """FNV-1a of the games' whole state: equal hashes, equal games."""
        return self.games.state_hash()

    def results(self) -> dict[str, np.ndarray]:
        """Every game's record now (:meth:`ctf_evo.VecGames.results`)."""
        return self.games.results()

    def close(self, **kwargs):
        self.closed = True

