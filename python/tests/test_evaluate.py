"""dtd3.evaluate: dtd3 eval's report for the same arguments."""
import json
import os
import subprocess

import pytest

import dtd3


def cli_report(tmp_path, *args):
    path = tmp_path / "report.json"
    cmd = [os.environ["DTD3_BIN"], "eval", *args, "--report", str(path)]
    subprocess.run(cmd, check=True, timeout=180, stdout=subprocess.DEVNULL, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    return json.loads(path.read_text())


def same_report(ours, theirs):
    for key in ("decision_ms", "checkpoint"):  # the wall clock; the path as each was given
        ours.pop(key, None)
        theirs.pop(key, None)
    assert ours == theirs


SCENARIOS = os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "configs")


def test_a_checkpoint_is_evaluated_as_dtd3_eval_does(raw_checkpoint, tmp_path):
    ours = dtd3.evaluate(dtd3.load_policy(raw_checkpoint), "s3d5", episodes=12, seed=3)
    theirs = cli_report(tmp_path, "--checkpoint", raw_checkpoint, "--config", f"{SCENARIOS}/s3d5.textproto",
                        "--episodes", "12", "--seed", "3")
    assert ours["episodes"] == 12 and ours["policy"] == theirs["policy"]
    same_report(ours, theirs)


def test_a_front_end_checkpoint_is_evaluated_as_dtd3_eval_does(pag_kf_checkpoint, tmp_path):
    ours = dtd3.evaluate(dtd3.load_policy(pag_kf_checkpoint), "s3d4", episodes=6, seed=2)
    theirs = cli_report(tmp_path, "--checkpoint", pag_kf_checkpoint, "--config", f"{SCENARIOS}/s3d4.textproto",
                        "--episodes", "6", "--seed", "2")
    same_report(ours, theirs)


def test_the_planners_are_evaluated_as_dtd3_eval_does(tmp_path):
    for planner in ("apf", "mpc"):
        ours = dtd3.evaluate(planner, "s3d2", episodes=8, seed=4)
        theirs = cli_report(tmp_path, "--policy", planner, "--config", f"{SCENARIOS}/s3d2.textproto",
                            "--episodes", "8", "--seed", "4")
        same_report(ours, theirs)
        if planner == "mpc":
            assert ours["success_rate"] >= 0.75, ours  # MPC reaches the goal on s3d2 (0.97 in the README)


def test_episodes_and_rates_agree():
    report = dtd3.evaluate("apf", "s1d1", episodes=10, seed=1, return_episodes=True)
    outcomes = [e["outcome"] for e in report["episodes"]]
    assert len(outcomes) == 10
    assert report["success_rate"] == pytest.approx(outcomes.count("goal") / 10)
    assert report["collision_rate"] == pytest.approx(outcomes.count("collision") / 10)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match=r"episodes \(0\) must be > 0"):
        dtd3.evaluate("apf", "s1d1", episodes=0)
    with pytest.raises(ValueError, match="'mixture'"):
        dtd3.evaluate("apf", "mixture")
    with pytest.raises(TypeError, match="policy"):
        dtd3.evaluate(3, "s1d1")
    with pytest.raises(ValueError, match="returned 3 values"):
        dtd3.evaluate(lambda obs: [0.0, 0.0, 0.0], "s1d1", episodes=1, num_envs=1)
