"""Stable-Baselines3's PPO on the SB3 adapter: the MLP policy learns to drive on the oval's state
env within a test's time; the CNN policy runs on pixels."""

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")
import torch  # noqa: E402

from griplimit.sb3 import GriplimitSB3VecEnv, deterministic_episode  # noqa: E402


def test_mlp_policy_on_the_oval_state_env_improves_its_distance():
    torch.set_num_threads(1)
    kw = dict(track="oval", observation="state")
    venv = GriplimitSB3VecEnv(num_envs=8, threads=2, random_start=True, **kw)
    venv.seed(3)
    model = sb3.PPO(
        "MlpPolicy", venv, n_steps=128, batch_size=256, n_epochs=4, learning_rate=3e-4,
        gamma=0.99, ent_coef=0.0, seed=3, device="cpu", verbose=0,
    )
    before = deterministic_episode(model, max_steps=600, **kw)
    model.learn(total_timesteps=49_152)
    after = deterministic_episode(model, max_steps=600, **kw)
    episodes = [e for e in model.ep_info_buffer]
    assert episodes, "SB3 saw finished episodes through the adapter's infos"
    assert {"r", "l", "distance_m", "termination"} <= set(episodes[0])
    assert after["distance_m"] > before["distance_m"] + 50.0, (before, after)


def test_cnn_policy_runs_on_pixels():
    torch.set_num_threads(2)
    venv = GriplimitSB3VecEnv(num_envs=4, threads=2, track="oval", observation="pixels", max_steps=200)
    model = sb3.PPO("CnnPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=2_048)
    assert model.num_timesteps >= 2_048
    obs = venv.reset()
    assert obs.shape == (4, 4, 84, 84) and obs.dtype == np.uint8
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (4, 2) and np.isfinite(action).all()
