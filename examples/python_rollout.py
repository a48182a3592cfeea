#!/usr/bin/env python3
"""A Gymnasium-style loop over the dtd3 simulator from Python (docs/PYTHON.md).

  PYTHONPATH=build/python /usr/bin/python3 examples/python_rollout.py [--checkpoint DIR] [--scenario s3d5]

Drives 8 copies with the MPC planner (or a trained checkpoint) for --steps
steps, counts how the episodes ended and their mean cost, then evaluates the
same policy with dtd3 eval's evaluator."""
import argparse
import collections

import numpy as np

import dtd3


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="s3d5")
    ap.add_argument("--checkpoint", help="a learner checkpoint (default: the MPC planner)")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--episodes", type=int, default=20, help="for the evaluation")
    a = ap.parse_args()
    env = dtd3.make_env(a.scenario, num_envs=8, seed=1)
    policy = dtd3.load_policy(a.checkpoint) if a.checkpoint else dtd3.planner("mpc")
    obs, _ = env.reset()
    outcomes, costs = collections.Counter(), []
    episode_cost = np.zeros(env.num_envs)
    for _ in range(a.steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs, env))
        episode_cost += info["cost"]
        for i in np.flatnonzero(terminated | truncated):
            outcomes[dtd3.OUTCOMES[info["episode"]["outcome"][i]]] += 1
            costs.append(episode_cost[i])
            episode_cost[i] = 0
    print(f"{policy.name} on {a.scenario}: {sum(outcomes.values())} episodes ended in {a.steps} steps x "
          f"{env.num_envs} copies: {dict(outcomes)}, mean cost {np.mean(costs) if costs else 0:.2f}")
    report = dtd3.evaluate(policy, a.scenario, episodes=a.episodes, seed=1)
    print(f"evaluation ({a.episodes} episodes, seed 1): success {report['success_rate']:.3f}, "
          f"collision {report['collision_rate']:.3f}, mean cost {report['mean_cost']:.2f}")


if __name__ == "__main__":
    main()
