"""The native vector environment: make_vec, spaces, same-step autoreset, agreement with the single
environment, bad actions."""

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import griplimit
from griplimit import GriplimitEnv


def make(n, **kw):
    return gymnasium.make_vec(
        "griplimit/Oval-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw
    )


def actions(n, k):
    a = np.empty((n, 2))
    a[:, 0] = 0.7
    a[:, 1] = 0.2 * np.sin(0.1 * k + np.arange(n))
    return a


def test_make_vec_gives_the_native_vector_env_with_declared_autoreset():
    envs = make(3, observation="pixels", threads=2)
    assert isinstance(envs, griplimit.GriplimitVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert envs.observation_space.shape == (3, 4, 84, 84)
    assert envs.single_observation_space.dtype == np.uint8
    assert envs.action_space.shape == (3, 2)
    obs, info = envs.reset(seed=1)
    assert obs.shape == (3, 4, 84, 84) and obs.dtype == np.uint8
    assert info["speed_mps"].shape == (3,) and info["_speed_mps"].all()
    assert info["wheel_radps"].shape == (3, 4)
    obs, rew, term, trunc, info = envs.step(actions(3, 0))
    assert rew.shape == (3,) and term.dtype == bool and obs.shape == (3, 4, 84, 84)
    assert obs.std() > 5, "the frames show the track"


@pytest.mark.parametrize("observation", ["state", "pixels"])
def test_instance_i_is_the_single_env_seeded_seed_plus_i(observation):
    n, seed, steps = 3, 11, 25
    envs = make(n, observation=observation, random_start=True, threads=2)
    vobs, _ = envs.reset(seed=seed)
    vtraj = [vobs]
    for k in range(steps):
        vobs, vr, *_ = envs.step(actions(n, k))
        vtraj.append(vobs)
    vtraj = np.stack(vtraj, axis=1)
    for i in range(n):
        env = GriplimitEnv(track="oval", observation=observation, random_start=True)
        obs, _ = env.reset(seed=seed + i)
        traj = [obs]
        for k in range(steps):
            obs, _, term, trunc, _ = env.step(actions(n, k)[i])
            traj.append(obs)
            if term or trunc:
                break
        m = len(traj)
        assert m > 10
        assert np.array_equal(np.stack(traj), vtraj[i, :m]), f"instance {i} differs from the single env"


def test_same_step_autoreset_hands_over_the_final_observation_and_info():
    n = 2
    envs = make(
        n, observation="state", max_steps=20, random_start=False, autoreset_mode=AutoresetMode.SAME_STEP
    )
    obs, info = envs.reset(seed=0)
    start_s = info["s_m"].copy()
    for k in range(19):
        obs, rew, term, trunc, info = envs.step(actions(n, k))
        assert "final_obs" not in info
    last = obs
    obs, rew, term, trunc, info = envs.step(actions(n, 19))
    assert trunc.all() and not term.any()
    assert info["_final_obs"].all() and info["_final_info"].all()
    assert info["final_obs"][0].shape == last[0].shape
    assert not np.array_equal(info["final_obs"][0], obs[0]), "the new episode starts at rest"
    summary = info["final_info"]["episode_summary"]
    assert (summary["steps"] == 20).all() and summary["truncated"].all()
    assert np.allclose(info["s_m"], start_s), "the returned info is the new episode's first"
    assert (info["final_info"]["distance_m"] > 5).all()


def test_next_step_autoreset_resets_in_the_step_after_the_end():
    n = 2
    envs = make(n, observation="pixels", max_steps=10, threads=2, random_start=False)
    first, info0 = envs.reset(seed=5)
    for k in range(10):
        obs, rew, term, trunc, info = envs.step(actions(n, k))
    assert trunc.all() and "final_obs" not in info
    assert info["distance_m"].min() > 1.0, "the ending step reports the episode's last state"
    obs, rew, term, trunc, info = envs.step(np.ones((n, 2)))
    assert (rew == 0).all() and not term.any() and not trunc.any()
    assert np.allclose(info["s_m"], info0["s_m"]), "a line start: back at the start"
    assert (info["distance_m"] == 0).all()
    # the first frame of an episode fills the whole stack, as after reset()
    assert all(np.array_equal(obs[i, 0], obs[i, 3]) for i in range(n))


def test_bad_actions_raise_and_leave_the_env_usable():
    envs = make(2, observation="state")
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected shape \(2, 2\)"):
        envs.step(np.zeros((3, 2)))
    a = np.zeros((2, 2))
    a[1, 0] = np.inf
    with pytest.raises(ValueError, match="instance 1"):
        envs.step(a)
    with pytest.raises(ValueError, match="num_envs"):
        make(0)
    with pytest.raises(ValueError, match="consecutive"):
        envs.reset(seed=[3, 5])
    envs.step(np.zeros((2, 2)))
