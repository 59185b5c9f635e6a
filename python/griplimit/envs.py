"""griplimit's racing environment for Gymnasium: one instance (`GriplimitEnv`) and the native vector
environment (`GriplimitVectorEnv`, every instance stepped on Rust threads with the GIL released).

Observations are the paper's stacked 84x84 grayscale frames (uint8, frame_stack x 84 x 84, oldest
first) or the TORCS/SCR-like state vector (float32); actions are two reals in [-1, 1]: throttle
(+) / brake (-) and steering (+ left), clipped before they reach the car and penalised beyond the
reward's bound. `info` carries the privileged state: every field of the car's sample (SI units,
the unit in each name), the step's progress and action penalty, the termination's name, and at an
episode's end its summary (`episode_summary`).
"""

from __future__ import annotations

import json
import os
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _griplimit

#: The bundled tracks, by name (`track="oval"`); any other value is a track file's path.
TRACKS = ("brondehach", "oval", "skidpad", "dragstrip")
#: The bundled cars, by name.
CARS = {"155-dtm": "configs/cars/155-dtm.toml"}
OBSERVATIONS = ("pixels", "state")


def _source(value: str | os.PathLike, names: dict[str, str], what: str) -> str:
    """A bundled file's `bundled:` name, or a path that must exist."""
    value = os.fspath(value)
    if value in names:
        return "bundled:" + names[value]
    if not os.path.isfile(value):
        raise ValueError(
            f"{what}={value!r}: no such file, and not a bundled {what} "
            f"(bundled: {', '.join(sorted(names))})"
        )
    return value


def _run_file(track: str | None, observation: str) -> str:
    """The bundled run file whose [env] and [reward] tables are an id's defaults."""
    base = "oval" if track == "oval" else "brondehach"
    return f"bundled:configs/train/{base}_{observation}.toml"


def build_shared(
    track: str | os.PathLike | None = None,
    *,
    run_file: str | os.PathLike | None = None,
    car: str | os.PathLike | None = None,
    sim: str | os.PathLike | None = None,
    observation: str | None = None,
    reward: str | dict[str, Any] | None = None,
    random_start: bool | None = None,
    max_steps: int | None = None,
    env: dict[str, Any] | None = None,
    car_overrides: dict[str, Any] | None = None,
) -> _griplimit.Shared:
    """Builds an environment configuration.

    `run_file` (a `configs/train/*.toml`; its `[ppo]` table is ignored) or, without one, the bundled
    run file for the track (the oval's, or Brondehach's for any other track) gives the `[env]` and
    `[reward]` tables; the other arguments set their fields: `track` and `car` (a bundled name or a
    file's path), `sim` (a stepping file), `observation` ("pixels" or "state"), `reward` (the kind,
    "progress" or "time_difference", or a dict of `[reward]` fields), `random_start` (`start =
    "random"` or `"line"`), `max_steps`, `env` (a dict of any other `[env]` fields) and
    `car_overrides` (dotted keys of the car file, e.g. `{"tire.pacejka.pdy1": 1.5}`).
    """
    if observation is not None and observation not in OBSERVATIONS:
        raise ValueError(f"observation={observation!r}: expected 'pixels' or 'state'")
    env_fields: dict[str, Any] = dict(env or {})
    track_names = {t: f"tracks/{t}.toml" for t in TRACKS}
    if track is not None:
        env_fields["track"] = _source(track, track_names, "track")
    if car is not None:
        env_fields["car"] = _source(car, CARS, "car")
    if sim is not None:
        env_fields["sim"] = _source(sim, {}, "sim")
    if observation is not None:
        env_fields["observation"] = observation
    if random_start is not None:
        if not isinstance(random_start, bool):
            raise ValueError(f"random_start={random_start!r}: expected True or False")
        env_fields["start"] = "random" if random_start else "line"
    if max_steps is not None:
        env_fields["max_steps"] = max_steps
    if isinstance(reward, str):
        reward_fields: dict[str, Any] = {"kind": reward}
    elif reward is None:
        reward_fields = {}
    elif isinstance(reward, dict):
        reward_fields = dict(reward)
    else:
        raise ValueError(f"reward={reward!r}: expected a kind name or a dict of [reward] fields")
    if run_file is not None:
        run = _source(run_file, {}, "run_file")
    else:
        name = os.fspath(track) if track is not None else None
        run = _run_file(name, observation or "pixels")
    return _griplimit.Shared(
        run,
        json.dumps(env_fields),
        json.dumps(reward_fields),
        json.dumps(dict(car_overrides or {})),
    )


def _checked(kwargs: dict[str, Any]) -> dict[str, Any]:
    """`griplimit/Track-v0` names its track (or a run file that does)."""
    if kwargs.pop("require_track", False) and kwargs.get("track") is None and kwargs.get("run_file") is None:
        raise ValueError("griplimit/Track-v0: give track='tracks/NAME.toml' (or a bundled name) or run_file=...")
    return kwargs


def _observation_space(shared: _griplimit.Shared) -> spaces.Box:
    low, high = shared.observation_bounds
    dtype = np.dtype(shared.observation_dtype)
    return spaces.Box(low=low, high=high, shape=tuple(shared.observation_shape), dtype=dtype)


ACTION_SPACE = spaces.Box(low=-1.0, high=1.0, shape=(2,), dtype=np.float32)


def _first_seed(rng: np.random.Generator) -> int:
    """A seed for the Rust generator drawn from Gymnasium's `np_random`."""
    return int(rng.integers(0, 2**63 - 1))


class GriplimitEnv(gymnasium.Env):
    """One griplimit racing environment (`gymnasium.make("griplimit/Brondehach-v0")`).

    Episodes end as in the Rust env: terminated by the paper's rules (finished lap, off track,
    turned back, damage, backwards, low progress), truncated after `max_steps` control steps (20 Hz).
    `render_mode="rgb_array"`: `render()` returns the camera's view in colour (336 x 336 x 3), the
    same renderer the agent's gray frames come from.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")
        self.render_mode = render_mode
        self.shared = build_shared(**_checked(kwargs))
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self.shared.control_dt_s))
        self.observation_space = _observation_space(self.shared)
        self.action_space = ACTION_SPACE
        self._env = _griplimit.Env(self.shared)
        self._rust_seeded = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"options={options!r}: this environment takes no reset options")
        if seed is not None:
            rust_seed = int(seed)
        elif not self._rust_seeded:
            rust_seed = _first_seed(self.np_random)
        else:
            rust_seed = None
        self._rust_seeded = True
        return self._env.reset(rust_seed)

    def step(self, action):
        a = _action(action, (2,), "action")
        return self._env.step((float(a[0]), float(a[1])))

    def render(self):
        if self.render_mode == "rgb_array":
            return self._env.render_rgb(336, 336)
        return None

    def close(self):
        self._env = None


def _action(action, shape: tuple[int, ...], what: str) -> np.ndarray:
    """`action` as float64 of `shape`; a clear error for any other shape or a non-real dtype."""
    a = np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"{what}: expected real numbers (float or int), got dtype {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"{what}: expected shape {shape}, got {a.shape}")
    return a.astype(np.float64, copy=False)


class GriplimitVectorEnv(VectorEnv):
    """`num_envs` griplimit environments stepped in Rust threads, the GIL released
    (`gymnasium.make_vec("griplimit/Brondehach-v0", num_envs=24,
    vectorization_mode="vector_entry_point")`).

    `autoreset_mode` (declared in `metadata["autoreset_mode"]`): `NEXT_STEP` (Gymnasium's default,
    what RLlib expects): the step that ends an episode returns its last observation, and the
    instance's next step ignores its action and returns the new episode's first observation with
    reward 0. `SAME_STEP`: that step already returns the new episode's first observation and
    reset info, and `info["final_obs"]` / `info["final_info"]` (masked by `_final_obs` /
    `_final_info`) hold the ended episode's last. Instance i is seeded `seed + i`. `threads`:
    worker threads (default: the run file's `[env] threads`, 0 = one per core).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int | None = None,
        threads: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ):
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"autoreset_mode={autoreset_mode!r}: expected AutoresetMode.NEXT_STEP or SAME_STEP"
            ) from None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode={mode}: expected NEXT_STEP or SAME_STEP")
        if kwargs.pop("render_mode", None) is not None:
            raise ValueError("render_mode: the vector environment does not render; use GriplimitEnv")
        kwargs.pop("max_episode_steps", None)
        self.shared = build_shared(**_checked(kwargs))
        n = self.shared.instances if num_envs is None else num_envs
        if not isinstance(n, int) or n < 1:
            raise ValueError(f"num_envs={num_envs!r}: expected an integer >= 1")
        if threads is not None and (not isinstance(threads, int) or threads < 1):
            raise ValueError(f"threads={threads!r}: expected an integer >= 1")
        rust_mode = "next_step" if mode == AutoresetMode.NEXT_STEP else "same_step"
        self._venv = _griplimit.VecEnv(self.shared, n, threads, rust_mode)
        self.metadata = dict(self.metadata, autoreset_mode=mode)
        self.num_envs = n
        self.render_mode = None
        self.single_observation_space = _observation_space(self.shared)
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self._mask = np.ones(n, dtype=bool)
        #: Instance-steps taken so far (every instance's step counts one).
        self.steps_taken = 0

    @property
    def workers(self) -> int:
        """Worker threads the instances are stepped on."""
        return self._venv.workers

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        if options:
            raise ValueError(f"options={options!r}: this environment takes no reset options")
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs or any(s != seed[0] + i for i, s in enumerate(seed)):
                raise ValueError(
                    f"seed={seed!r}: a list of seeds must be consecutive (seed + i), "
                    f"one per instance ({self.num_envs})"
                )
            seed = seed[0]
        super().reset(seed=seed)
        # without a seed: one drawn from np_random (seeded by the last seed, or from entropy)
        rust_seed = int(seed) if seed is not None else _first_seed(self.np_random)
        obs, columns = self._venv.reset(rust_seed)
        return obs, self._info(columns)

    def step(self, actions):
        a = _action(actions, (self.num_envs, 2), "actions")
        obs, rewards, terminated, truncated, columns, finals = self._venv.step(a)
        self.steps_taken += self.num_envs
        info = self._info(columns)
        if finals:
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info: dict[str, Any] = {}
            mask = np.zeros(self.num_envs, dtype=bool)
            for i, last_obs, last_info in finals:
                final_obs[i] = last_obs
                final_info = self._add_info(final_info, last_info, i)
                mask[i] = True
            info["final_obs"], info["_final_obs"] = final_obs, mask
            info["final_info"], info["_final_info"] = final_info, mask.copy()
        return obs, rewards, terminated, truncated, info

    def _info(self, columns: dict[str, np.ndarray]) -> dict[str, Any]:
        info: dict[str, Any] = {}
        for k, v in columns.items():
            info[k] = v
            info["_" + k] = self._mask
        return info

    def close_extras(self, **kwargs: Any):
        self._venv = None
