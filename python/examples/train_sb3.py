"""Stable-Baselines3's PPO with a run file's settings (`configs/train/paper.toml`: the paper's
Table 2) on griplimit: `CnnPolicy` on pixels, `MlpPolicy` (the `[ppo] mlp_hidden` layers) on the
state vector (the paper's own tool on this simulator).

    .venv/bin/python python/examples/train_sb3.py --config configs/train/paper.toml \
        --steps 1000000 --out runs/sb3_paper

The `[env]`, `[reward]` and `[ppo]` tables of the run file give the setting, so the same file
trains the burn learner (`griplimit train`) and this one. Every `test_every_steps` a test episode
with the mean action from a standing start; its distance and lap time go to `progress.csv` and
TensorBoard (`--out/tb`), with SB3's own diagnostics.
"""

from __future__ import annotations

import argparse
import csv
import os
import time
import tomllib

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from griplimit.sb3 import GriplimitSB3VecEnv, deterministic_episode


def linear(start: float, end: float):
    """SB3 schedules get the remaining progress (1 at the start, 0 at the end)."""
    return lambda remaining: end + remaining * (start - end)


class TestEpisodes(BaseCallback):
    """The paper's periodic test: one deterministic episode every `every` steps."""

    def __init__(self, every: int, run_file: str, max_steps: int, out: str):
        super().__init__()
        self.every, self.run_file, self.max_steps = every, run_file, max_steps
        self.next, self.t0 = every, time.monotonic()
        os.makedirs(out, exist_ok=True)
        self.path = os.path.join(out, "progress.csv")
        with open(self.path, "w", newline="") as f:
            csv.writer(f).writerow(["steps", "wall_s", "test_distance_m", "test_lap_time_s", "test_end"])

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next:
            self.next += self.every
            s = deterministic_episode(self.model, max_steps=self.max_steps, run_file=self.run_file)
            self.logger.record("test/distance_m", s["distance_m"])
            if s["lap_time_s"] is not None:
                self.logger.record("test/lap_time_s", s["lap_time_s"])
            with open(self.path, "a", newline="") as f:
                csv.writer(f).writerow([self.num_timesteps, round(time.monotonic() - self.t0, 1),
                                        round(s["distance_m"], 1), s["lap_time_s"],
                                        s["termination"] or "truncated"])
            print(f"{self.num_timesteps} steps: test {s['distance_m']:.0f} m, "
                  f"lap {s['lap_time_s']}, {s['termination'] or 'truncated'}", flush=True)
        return True


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default="configs/train/paper.toml")
    p.add_argument("--steps", type=int, default=None, help="default: the run file's total_steps")
    p.add_argument("--out", default="runs/sb3_paper")
    p.add_argument("--torch-threads", type=int, default=None)
    a = p.parse_args()
    with open(a.config, "rb") as f:
        ppo = tomllib.load(f)["ppo"]
    if a.torch_threads:
        torch.set_num_threads(a.torch_threads)
    with open(a.config, "rb") as f:
        pixels = tomllib.load(f)["env"]["observation"] == "pixels"
    venv = GriplimitSB3VecEnv(run_file=a.config)
    venv.seed(ppo["seed"])
    if ppo.get("reward_scaling", "none") == "return_std":
        # the run file's reward scaling is SB3's own VecNormalize on the rewards
        venv = VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=ppo["gamma"],
                            clip_reward=ppo.get("reward_clip", 10.0))
    policy_kwargs = {"log_std_init": ppo["init_log_std"]}
    if not pixels:
        policy_kwargs["net_arch"] = list(ppo["mlp_hidden"])
    model = PPO(
        "CnnPolicy" if pixels else "MlpPolicy",
        venv,
        n_steps=ppo["n_steps"],
        batch_size=ppo["minibatch_size"],
        n_epochs=ppo["epochs"],
        gamma=ppo["gamma"],
        gae_lambda=ppo["gae_lambda"],
        clip_range=ppo["clip_range"],
        clip_range_vf=ppo["vf_clip_range"],
        vf_coef=ppo["vf_coef"],
        ent_coef=ppo["ent_coef"],
        learning_rate=linear(ppo["lr_start"], ppo["lr_end"]),
        max_grad_norm=ppo["max_grad_norm"],
        target_kl=ppo["target_kl"] or None,
        normalize_advantage=ppo["normalize_advantages"],
        policy_kwargs=policy_kwargs,
        seed=ppo["seed"],
        tensorboard_log=os.path.join(a.out, "tb"),
        verbose=1,
    )
    test_max = ppo["test_max_steps"]
    model.learn(
        total_timesteps=a.steps or ppo["total_steps"],
        callback=TestEpisodes(ppo["test_every_steps"], a.config, test_max, a.out),
    )
    model.save(os.path.join(a.out, "model"))


if __name__ == "__main__":
    main()
