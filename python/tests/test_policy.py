"""dtd3.load_policy and dtd3.planner: the C++ forward's actions, front ends, bad input."""
import numpy as np
import pytest

import dtd3


def test_a_loaded_policy_gives_the_cpp_forwards_actions(raw_checkpoint):
    policy = dtd3.load_policy(raw_checkpoint)
    assert not policy.needs_env and policy.state_dim == 72
    obs = np.fromfile(raw_checkpoint + ".probe_obs.f32", np.float32).reshape(-1, 72)
    expected = np.fromfile(raw_checkpoint + ".probe_actions.f32", np.float32).reshape(-1, 2)
    actions = policy(obs)
    assert actions.shape == expected.shape and actions.dtype == np.float32
    np.testing.assert_array_equal(actions, expected)
    assert np.all(np.abs(actions) <= 1) and np.std(actions) > 0  # not a constant
    # Rows are independent: a sub-batch gives the same rows, to rounding (the
    # matrix kernels sum in an order that depends on the batch's size).
    np.testing.assert_allclose(policy(obs[5:9]), expected[5:9], rtol=0, atol=1e-6)


def test_a_front_end_policy_needs_its_env(pag_kf_checkpoint):
    policy = dtd3.load_policy(pag_kf_checkpoint)
    assert policy.needs_env and policy.state_dim == 72 + 15 and policy.name == "TD3"
    env = dtd3.make_env("s3d5", num_envs=2, seed=4)
    obs, _ = env.reset()
    with pytest.raises(ValueError, match="policy\\(obs, env\\)"):
        policy(obs)
    for _ in range(30):
        actions = policy(obs, env)
        assert actions.shape == (2, 2) and np.all(np.abs(actions) <= 1)
        obs, *_ = env.step(actions)


def test_a_contradicting_override_or_a_missing_checkpoint_raises(pag_kf_checkpoint, tmp_path):
    with pytest.raises(ValueError, match="perception.pag_kf"):
        dtd3.load_policy(pag_kf_checkpoint, overrides={"perception.pag_kf": False})
    with pytest.raises(FileNotFoundError, match=str(tmp_path / "none")):
        dtd3.load_policy(str(tmp_path / "none"))
    with pytest.raises(ValueError, match="planner 'rrt'"):
        dtd3.planner("rrt")


def test_a_policy_of_another_layout_is_refused_by_the_env(raw_checkpoint):
    policy = dtd3.load_policy(raw_checkpoint)
    env = dtd3.make_env("s1d1", num_envs=1, overrides={"env.observation": "PAPER"})
    obs, _ = env.reset()
    with pytest.raises(ValueError, match="env.observation"):
        policy(obs, env)


def play(policy, scenario, seed, episodes):
    """The evaluator's episodes, played in Python with the policy bound to the env."""
    env = dtd3.make_env(scenario, num_envs=1)
    out = []
    for e in range(episodes):
        obs, _ = env.reset(options={"episode_seeds": [dtd3.evaluation_seed(seed, e)]})
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs, env))
            if terminated[0] or truncated[0]:
                out.append((dtd3.OUTCOMES[info["episode"]["outcome"][0]], int(info["episode"]["steps"][0]),
                            float(info["episode"]["return"][0])))
                break
    return out


def test_the_mpc_planner_in_a_python_loop_plays_the_evaluators_episodes():
    # A stateful policy: its per-copy state follows the env's episodes.
    mpc = dtd3.planner("mpc")
    mine = play(mpc, "s1d1", 11, 4)
    report = dtd3.evaluate("mpc", "s1d1", episodes=4, seed=11, num_envs=1, return_episodes=True)
    theirs = [(r["outcome"], r["steps"], r["return"]) for r in report["episodes"]]
    assert mine == theirs
    assert sum(o == "goal" for o, _, _ in mine) >= 3  # MPC reaches the goal on s1d1 (0.995 in the README)


def test_a_front_end_policy_in_a_python_loop_plays_the_evaluators_episodes(pag_kf_checkpoint):
    policy = dtd3.load_policy(pag_kf_checkpoint)
    mine = play(policy, "s3d3", 5, 2)
    report = dtd3.evaluate(policy, "s3d3", episodes=2, seed=5, num_envs=1, return_episodes=True)
    assert mine == [(r["outcome"], r["steps"], r["return"]) for r in report["episodes"]]
