"""Ray RLlib's PPO on griplimit across a Ray cluster: each env runner (one CPU) steps a native
vector env of `--envs-per-runner` instances.

    ray start --head                     # on the first machine; `ray start --address=HEAD:6379` on the others
    .venv/bin/python python/examples/rllib_train.py --address auto --runners 8 --observation state

Without `--address` it starts a local Ray on this machine.
"""

from __future__ import annotations

import argparse
import time

import ray

import griplimit.rllib


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--address", default=None)
    p.add_argument("--track", default="brondehach")
    p.add_argument("--observation", default="state", choices=["pixels", "state"])
    p.add_argument("--runners", type=int, default=2)
    p.add_argument("--envs-per-runner", type=int, default=8)
    p.add_argument("--iterations", type=int, default=100)
    p.add_argument("--batch", type=int, default=4096, help="train_batch_size_per_learner")
    a = p.parse_args()
    ray.init(address=a.address)
    config = griplimit.rllib.ppo_config(
        {"track": a.track, "observation": a.observation, "random_start": True, "threads": 1},
        num_env_runners=a.runners,
        num_envs_per_env_runner=a.envs_per_runner,
        train_batch_size_per_learner=a.batch,
        minibatch_size=512,
        num_epochs=4,
        lr=2.5e-4,
        gamma=0.995,
    )
    algo = config.build_algo()
    t0 = time.monotonic()
    for i in range(a.iterations):
        r = algo.train()["env_runners"]
        print(f"iteration {i + 1}: {r.get('num_env_steps_sampled_lifetime')} env steps, "
              f"episode return {r.get('episode_return_mean', float('nan')):.1f}, "
              f"{time.monotonic() - t0:.0f} s",
              flush=True)
    algo.stop()


if __name__ == "__main__":
    main()
