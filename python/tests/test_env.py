"""The Gymnasium environment: ids, spaces, Gymnasium's checker, seeding, info, bad arguments."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import griplimit  # noqa: F401  (registers the ids)

IDS = [
    ("griplimit/Brondehach-v0", {}),
    ("griplimit/Oval-v0", {}),
    ("griplimit/Track-v0", {"track": "tracks/oval.toml"}),
]


@pytest.mark.parametrize("observation", ["pixels", "state"])
@pytest.mark.parametrize("env_id,kwargs", IDS)
def test_check_env_passes(env_id, kwargs, observation, repo_root, monkeypatch):
    monkeypatch.chdir(repo_root)
    env = gymnasium.make(env_id, observation=observation, render_mode="rgb_array", **kwargs)
    check_env(env.unwrapped, skip_render_check=False)
    if observation == "pixels":
        assert env.observation_space.shape == (4, 84, 84)
        assert env.observation_space.dtype == np.uint8
    else:
        assert env.observation_space.dtype == np.float32
        assert env.observation_space.shape == (griplimit._griplimit.STATE_LEN,)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (336, 336, 3) and frame.dtype == np.uint8
    assert frame.std() > 5, "the RGB view shows a scene, not a flat colour"
    env.close()


def test_same_seed_same_trajectory_other_seed_differs():
    def run(seed):
        env = gymnasium.make("griplimit/Oval-v0", observation="pixels", random_start=True)
        obs, info = env.reset(seed=seed)
        frames, xs = [obs], [info["x_m"]]
        for k in range(30):
            obs, r, term, trunc, info = env.step(np.array([0.8, 0.1 * np.sin(k)], np.float32))
            frames.append(obs)
            xs.append(info["x_m"])
        return np.stack(frames), np.array(xs)

    a, xa = run(7)
    b, xb = run(7)
    c, xc = run(8)
    assert np.array_equal(a, b) and np.array_equal(xa, xb)
    assert not np.array_equal(xa, xc), "random starts differ between seeds"


def test_info_carries_the_privileged_state_and_the_episode_summary():
    env = gymnasium.make("griplimit/Oval-v0", observation="state", max_steps=40, random_start=False)
    obs, info = env.reset(seed=0)
    for key in ["speed_mps", "track_pos", "s_m", "distance_m", "wheel_radps", "rpm", "gear"]:
        assert key in info
    assert len(info["wheel_radps"]) == 4
    speed = []
    for _ in range(40):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        speed.append(info["speed_mps"])
        if term or trunc:
            break
    assert trunc and not term, "the episode is truncated by max_steps=40"
    assert speed[-1] > speed[0] + 5, "full throttle accelerates the car"
    s = info["episode_summary"]
    assert s["steps"] == 40 and s["truncated"] and s["termination"] is None
    assert s["distance_m"] > 10


def test_off_track_terminates_with_its_reason():
    env = gymnasium.make("griplimit/Oval-v0", observation="state")
    env.reset(seed=0)
    for _ in range(400):
        _, r, term, trunc, info = env.step(np.array([1.0, 1.0], np.float32))
        if term or trunc:
            break
    assert term and info["termination"] in ("off_track", "turned_back", "damaged")
    assert info["episode_summary"]["termination"] == info["termination"]


def test_bad_arguments_raise_with_the_rust_message(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        gymnasium.make("griplimit/Track-v0", track="tracks/nowhere.toml")
    with pytest.raises(ValueError, match="Track-v0: give track="):
        gymnasium.make("griplimit/Track-v0")
    with pytest.raises(ValueError, match="observation"):
        gymnasium.make("griplimit/Oval-v0", observation="lidar")
    with pytest.raises(ValueError, match="unknown field `max_stepz`"):
        gymnasium.make("griplimit/Oval-v0", env={"max_stepz": 10})
    with pytest.raises(ValueError, match=r"\[env\] with the Python arguments: field `max_steps`: .*u64"):
        gymnasium.make("griplimit/Oval-v0", max_steps=-5)
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[segment]]\nkind = "straight"\nlength_m = "long"\n')
    with pytest.raises(ValueError, match="bad.toml"):
        gymnasium.make("griplimit/Track-v0", track=str(bad))
    with pytest.raises(ValueError, match="tire.pacejka.pdy9"):
        gymnasium.make("griplimit/Oval-v0", car_overrides={"tire.pacejka.pdy9": 1.0})
    env = gymnasium.make("griplimit/Oval-v0", observation="state").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected shape \(2,\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="dtype"):
        env.step(np.array(["a", "b"]))
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0]))
    # the env still works after the refused steps
    env.step(np.zeros(2))


def test_car_overrides_change_the_car():
    def top(final_drive):
        env = gymnasium.make(
            "griplimit/Oval-v0", observation="state", car_overrides={"gearbox.final_drive": final_drive}
        )
        env.reset(seed=0)
        for _ in range(60):
            _, _, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        return info["speed_mps"]

    assert top(6.0) > top(2.0) + 1.0, "a shorter final drive accelerates harder"
