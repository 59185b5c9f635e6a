"""Ray RLlib on griplimit: every env runner steps one native vector environment (Rust threads),
so a cluster scales out over env runners on its nodes.

    import ray, griplimit.rllib
    ray.init(address="auto")
    config = griplimit.rllib.ppo_config({"track": "oval", "observation": "state"},
                                        num_env_runners=8, num_envs_per_env_runner=8)
    algo = config.build_algo()
    for _ in range(100):
        print(algo.train()["env_runners"]["episode_return_mean"])

`env_config` takes the keyword arguments of `griplimit.build_shared` (track, observation,
reward, random_start, ...) plus `threads` (worker threads per env runner).
"""

from __future__ import annotations

from typing import Any

from gymnasium.vector import AutoresetMode

from .envs import GriplimitEnv, GriplimitVectorEnv

#: The name the env is registered under with Ray Tune.
ENV_NAME = "griplimit"


def env_creator(config: dict[str, Any]):
    """RLlib's env creator: a `GriplimitVectorEnv` of `num_envs` instances when RLlib asks for a
    vector env (`gym_env_vectorize_mode="vector_entry_point"`), else one `GriplimitEnv`."""
    kwargs = {k: v for k, v in dict(config).items()}
    n = kwargs.pop("num_envs", None)
    if n is None:
        kwargs.pop("threads", None)
        return GriplimitEnv(**kwargs)
    return GriplimitVectorEnv(num_envs=n, autoreset_mode=AutoresetMode.NEXT_STEP, **kwargs)


def register(name: str = ENV_NAME) -> str:
    """Registers the env creator with Ray Tune under `name` (call it before building a config)."""
    from ray import tune

    tune.register_env(name, env_creator)
    return name


def ppo_config(
    env_config: dict[str, Any],
    num_env_runners: int = 2,
    num_envs_per_env_runner: int = 8,
    **training: Any,
):
    """An RLlib `PPOConfig` on griplimit: `num_env_runners` remote env runners (1 CPU each), each
    with one native vector env of `num_envs_per_env_runner` instances; `training` goes to
    `PPOConfig.training` (lr, gamma, train_batch_size_per_learner, ...)."""
    from ray.rllib.algorithms.ppo import PPOConfig

    name = register()
    config = (
        PPOConfig()
        .environment(name, env_config=dict(env_config))
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            num_cpus_per_env_runner=1,
            gym_env_vectorize_mode="vector_entry_point",
        )
    )
    if training:
        config = config.training(**training)
    return config
