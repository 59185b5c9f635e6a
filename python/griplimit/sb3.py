"""Stable-Baselines3 on griplimit: `GriplimitSB3VecEnv` is an SB3 `VecEnv` over the native vector
environment (SB3 does not take Gymnasium vector envs).

    from stable_baselines3 import PPO
    from griplimit.sb3 import GriplimitSB3VecEnv
    venv = GriplimitSB3VecEnv(num_envs=24, track="brondehach", observation="pixels")
    PPO("CnnPolicy", venv).learn(1_000_000)

Per SB3's conventions the infos are one dict per instance; an instance whose episode ended has
`terminal_observation` (its last observation; the returned one is the next episode's first),
`TimeLimit.truncated`, and `episode` with SB3's `r` (return), `l` (steps) and `t` (seconds since
the adapter was made) beside griplimit's summary (`distance_m`, `lap_time_s`, `termination`, ...).
"""

from __future__ import annotations

import time
from typing import Any, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .envs import GriplimitVectorEnv

#: The privileged-state fields copied into every instance's info dict (all are in the native
#: vector env's info columns).
INFO_KEYS = ("distance_m", "lap", "s_m", "speed_mps", "track_pos", "time_s", "progress_m")


class GriplimitSB3VecEnv(VecEnv):
    """`num_envs` griplimit instances as one SB3 `VecEnv`; keyword arguments as for
    `griplimit.build_shared` (track, observation, reward, ...), plus `threads`."""

    def __init__(self, num_envs: int | None = None, threads: int | None = None, **kwargs: Any):
        self.venv = GriplimitVectorEnv(
            num_envs=num_envs, threads=threads, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs
        )
        self.render_mode = None
        super().__init__(
            self.venv.num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        self._actions: np.ndarray | None = None
        self._t0 = time.monotonic()

    def reset(self):
        seed = self._seeds[0]
        if seed is not None and any(s != seed + i for i, s in enumerate(self._seeds)):
            raise ValueError(f"seeds {self._seeds}: expected consecutive seeds (seed + i)")
        obs, info = self.venv.reset(seed=seed)
        self.reset_infos = self._infos(info, None)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos = self._infos(info, truncated & ~terminated)
        for i in np.flatnonzero(dones):
            final_obs = info["final_obs"][i]
            summary = {k: v[i] for k, v in info["final_info"]["episode_summary"].items()
                       if not k.startswith("_")}
            infos[i]["terminal_observation"] = final_obs
            infos[i]["episode"] = {
                "r": float(summary["episode_return"]),
                "l": int(summary["steps"]),
                "t": round(time.monotonic() - self._t0, 6),
                **summary,
            }
        return obs, rewards.astype(np.float32), dones, infos

    def _infos(self, info: dict[str, Any], time_limit: np.ndarray | None) -> list[dict[str, Any]]:
        out = []
        for i in range(self.num_envs):
            d = {k: info[k][i] for k in INFO_KEYS if k in info}
            if time_limit is not None:
                d["TimeLimit.truncated"] = bool(time_limit[i])
            out.append(d)
        return out

    def close(self) -> None:
        self.venv.close()

    def _indices(self, indices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        value = getattr(self, attr_name) if attr_name == "render_mode" else getattr(self.venv, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the instances share one native environment")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"env_method({method_name!r}): the instances are not Python objects")

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]


def deterministic_episode(model, max_steps: int | None = None, **kwargs: Any) -> dict[str, Any]:
    """One test episode with the policy's mean action (`model.predict(..., deterministic=True)`),
    as the paper's periodic tests: a line start on a single `GriplimitEnv` made from `kwargs`;
    returns the episode's summary (distance_m, lap_time_s, termination, ...)."""
    from .envs import GriplimitEnv

    kwargs.setdefault("random_start", False)
    env = GriplimitEnv(max_steps=max_steps, **kwargs)
    obs, _ = env.reset(seed=0)
    while True:
        action, _ = model.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            env.close()
            return info["episode_summary"]
