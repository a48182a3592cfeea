"""dtd3.make_env: the Gymnasium vector contract, seeding, and bad input."""
import numpy as np
import pytest

import dtd3


def test_shapes_dtypes_and_info():
    env = dtd3.make_env("s3d5", num_envs=3, seed=1)
    obs, info = env.reset()
    assert obs.shape == (3, env.obs_dim) and obs.dtype == np.float32
    assert env.observation_shape == (72,) and env.act_dim == 2
    names = env.observation_names
    assert len(names) == 72 and names[6] == "goal_dist" and names[-1] == "ego_threat4_rel_vel_y"
    assert isinstance(info, dict)
    obs, reward, terminated, truncated, info = env.step(np.zeros((3, 2), np.float32))
    assert obs.shape == (3, 72) and obs.dtype == np.float32
    assert reward.shape == (3,) and reward.dtype == np.float32
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    assert info["cost"].shape == (3,) and info["cost"].dtype == np.float32
    assert info["outcome"].dtype == np.int8
    assert info["final_observation"].shape == (3, 72)
    assert set(info["episode"]) >= {"outcome", "steps", "cost", "return", "flight_time_s", "trajectory_m", "energy"}


def test_autoreset_terminated_and_truncated():
    # A 40-step limit: every episode ends within 40 steps, by a terminal
    # outcome or by the limit, and the copy goes on with a new episode.
    env = dtd3.make_env("s3d5", num_envs=4, seed=2, overrides={"env.max_steps": 40})
    obs, _ = env.reset()
    rng = np.random.default_rng(0)
    steps = np.zeros(4, int)
    ended = {"terminated": 0, "truncated": 0}
    for _ in range(200):
        prev = obs
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, (4, 2)).astype(np.float32))
        steps += 1
        assert not np.any(terminated & truncated)
        done = terminated | truncated
        np.testing.assert_array_equal(done, info["_final_observation"])
        np.testing.assert_array_equal(done, info["_episode"])
        for i in np.flatnonzero(done):
            outcome = dtd3.OUTCOMES[info["outcome"][i]]
            assert outcome == ("timeout" if truncated[i] else outcome)
            assert (outcome == "timeout") == bool(truncated[i])
            assert outcome in ("goal", "collision", "out_of_bounds", "timeout")
            assert info["episode"]["steps"][i] == steps[i] <= 40
            # The row returned is the next episode's first observation, not the final one.
            assert not np.array_equal(obs[i], info["final_observation"][i])
            ended["truncated" if truncated[i] else "terminated"] += 1
            steps[i] = 0
        assert not np.any(info["final_observation"][~done])  # unset rows are zero
        del prev
    assert ended["truncated"] > 0 and ended["terminated"] > 0, ended


def rollout(env, ticks, seed=None):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    actions = np.tile(np.array([[0.6, 0.2]], np.float32), (env.num_envs, 1))
    for _ in range(ticks):
        obs, reward, *_ = env.step(actions)
        out += [obs, reward]
    return out


def test_the_same_seed_gives_the_same_trajectories():
    a = rollout(dtd3.make_env("s3d3", num_envs=2, seed=9), 300)
    b = rollout(dtd3.make_env("s3d3", num_envs=2, seed=9), 300)
    c = rollout(dtd3.make_env("s3d3", num_envs=2, seed=10), 300)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))
    # reset(seed=...) reseeds like a new env of that seed.
    env = dtd3.make_env("s3d3", num_envs=2, seed=10)
    d = rollout(env, 300, seed=9)
    assert all(np.array_equal(x, y) for x, y in zip(a, d))


def steer(obs):
    """A deterministic controller of the egocentric observation: toward the goal."""
    goal_dir = obs[:, 34:36]
    turn = np.clip(2.0 * np.arctan2(goal_dir[:, 1], goal_dir[:, 0]) / np.pi, -1, 1)
    return np.stack([np.full(len(obs), 0.5), turn], axis=1).astype(np.float32)


def test_episodes_equal_the_cpp_evaluators_bit_for_bit():
    seen = []

    def recorder(obs):
        seen.append(obs.copy())
        return steer(obs)

    report = dtd3.evaluate(recorder, "s3d2", episodes=3, seed=7, num_envs=1, return_episodes=True)
    env = dtd3.make_env("s3d2", num_envs=1)
    mine, metrics = [], []
    for e in range(3):
        obs, _ = env.reset(options={"episode_seeds": [dtd3.evaluation_seed(7, e)]})
        while True:
            mine.append(obs.copy())
            obs, _, terminated, truncated, info = env.step(steer(obs))
            if terminated[0] or truncated[0]:
                metrics.append({k: v[0] for k, v in info["episode"].items()})
                break
    assert len(mine) == len(seen)
    assert all(np.array_equal(x, y) for x, y in zip(mine, seen))
    for m, r in zip(metrics, report["episodes"]):
        assert dtd3.OUTCOMES[m["outcome"]] == r["outcome"]
        assert m["steps"] == r["steps"] and m["return"] == r["return"] and m["cost"] == r["cost"]


def test_bad_input_raises_naming_the_field():
    with pytest.raises(dtd3.ConfigError, match=r"env\.dt_s \(-1\) must be > 0"):
        dtd3.make_env("s1d1", overrides={"env.dt_s": -1})
    with pytest.raises(ValueError, match="env.no_such_field"):
        dtd3.make_env("s1d1", overrides=["env.no_such_field=3"])
    with pytest.raises(ValueError, match="s9d9"):
        dtd3.make_env("s9d9")
    with pytest.raises(ValueError, match="num_envs"):
        dtd3.make_env("s1d1", num_envs=0)
    env = dtd3.make_env("s1d1", num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((2, 2), np.float32))
    env.reset()
    with pytest.raises(ValueError, match=r"shape \(3, 2\), expected \(2, 2\)"):
        env.step(np.zeros((3, 2), np.float32))
    with pytest.raises(ValueError, match=r"actions\[1\]\[0\] \(nan\) must be finite"):
        env.step(np.array([[0, 0], [np.nan, 0]], np.float32))
    with pytest.raises(ValueError, match="episode_seeds"):
        env.reset(options={"episode_seeds": [1]})


def test_plot_lines_writes_a_png_and_refuses_ragged_series(tmp_path):
    path = tmp_path / "chart.png"
    dtd3.plot_lines(str(path), [{"label": "a", "x": [0, 1, 2], "y": [0.1, 0.5, 0.9],
                                 "band_low": [0, 0.4, 0.8], "band_high": [0.2, 0.6, 1.0]}],
                    title="t", x_label="s", y_label="success", y_range=(0, 1))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="differ in length"):
        dtd3.plot_lines(str(path), [{"label": "b", "x": [0, 1], "y": [0.5]}])
