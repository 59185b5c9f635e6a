"""Ray on a local cluster of two nodes: RLlib's PPO with one env runner on each node, each
stepping a native vector env; and a car-parameter sweep whose tasks run on both nodes."""

import time

import pytest

ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")
from ray.cluster_utils import Cluster  # noqa: E402

import griplimit.rllib  # noqa: E402
from griplimit.sweep import sweep  # noqa: E402


@pytest.fixture(scope="module")
def two_nodes():
    cluster = Cluster(
        initialize_head=True,
        head_node_args={"num_cpus": 1, "include_dashboard": False},
    )
    cluster.add_node(num_cpus=1)
    cluster.wait_for_nodes()
    ray.init(address=cluster.address, log_to_driver=False)
    yield cluster
    ray.shutdown()
    cluster.shutdown()


def test_rllib_ppo_steps_on_both_nodes_and_improves(two_nodes):
    assert len([n for n in ray.nodes() if n["Alive"]]) == 2
    config = griplimit.rllib.ppo_config(
        {"track": "oval", "observation": "state", "random_start": True, "threads": 1},
        num_env_runners=2,
        num_envs_per_env_runner=4,
        train_batch_size_per_learner=2000,
        minibatch_size=250,
        num_epochs=6,
        lr=5e-4,
        gamma=0.99,
    ).debugging(seed=1)
    algo = config.build_algo()
    t0 = time.monotonic()
    returns = []
    try:
        for _ in range(8):
            result = algo.train()
            returns.append(result["env_runners"]["episode_return_mean"])
        wall = time.monotonic() - t0
        runners = algo.env_runner_group.foreach_env_runner(
            lambda er: (ray.get_runtime_context().get_node_id(), er.env.unwrapped.steps_taken),
            local_env_runner=False,
        )
    finally:
        algo.stop()
    nodes = {node for node, _ in runners}
    assert len(nodes) == 2, f"env runners on both nodes: {runners}"
    assert all(steps > 0 for _, steps in runners), runners
    for node, steps in runners:
        print(f"node {node[:8]}: {steps} env steps, {steps / wall:.0f} steps/s over the run")
    print("episode_return_mean per iteration:", [round(r, 1) for r in returns])
    first = sum(returns[:2]) / 2
    assert max(returns[-4:]) > first + 10.0, f"a late iteration's mean return beats the first two's: {returns}"


def test_sweep_runs_its_tasks_on_both_nodes(two_nodes):
    rows = sweep("tire.pacejka.pdy1", [1.3, 1.6, 1.9, 2.1], track="oval", drivers=["baseline"])
    assert [r["value"] for r in rows] == [1.3, 1.6, 1.9, 2.1]
    qss = [r["summary"]["qss_centreline_s"] for r in rows]
    assert qss == sorted(qss, reverse=True), f"more grip, a faster QSS lap: {qss}"
    assert len({r["node"] for r in rows}) == 2, "the tasks ran on both nodes"
