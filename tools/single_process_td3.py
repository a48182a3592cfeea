#!/usr/bin/env python3
"""A minimal single-process TD3 in PyTorch over dtd3.make_env: the reference a
researcher would write instead of the distributed C++ system (issue: the
side-by-side in docs/PYTHON.md, "Against a single-process PyTorch TD3").
A reference, not a product.

Same as the defaults (idl/config.proto): MLP actor and twin critics of
agent.hidden (256) units, batch 64, actor lr 1e-4, critic lr 3e-4, gamma 0.99,
tau 0.005, target noise 0.2 clipped at 0.5, policy delay 2, reward scale 0.1,
a running observation normaliser clipped at 5, Gaussian exploration 0.2,
10,000 warm-up steps, and the defaults' update-to-data ratio,
replay.samples_per_insert / batch = 50 / 64 updates per environment step.
Plain TD3 otherwise: one-step targets, uniform replay, uniform random
warm-up, no teacher, no cost critic.

  single_process_td3.py --scenario s1d1 --seconds 300 --seed 1 --out DIR

Writes DIR/metrics.jsonl (every 2 s of wall time: t_s, env_steps, updates,
episodes, success_rate over the last 100 training episodes, the learner's
window) and DIR/eval.json (dtd3.evaluate of the final actor: 200 episodes,
--eval-seed, the Table I report). Threads: torch 1 and OPENBLAS_NUM_THREADS=1
unless set, as the C++ learner's defaults."""
import argparse
import collections
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn as nn  # noqa: E402

import dtd3  # noqa: E402


def mlp(inputs, hidden, outputs):
    return nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                         nn.Linear(hidden, outputs))


class Normaliser:
    """Running mean and std of the observations (Chan's batch update), clipped at +-5."""

    def __init__(self, dim):
        self.n, self.mean, self.m2 = 0, np.zeros(dim), np.zeros(dim)

    def update(self, x):
        n, mean, var = len(x), x.mean(0), x.var(0)
        total = self.n + n
        delta = mean - self.mean
        self.mean = self.mean + delta * n / total
        self.m2 = self.m2 + var * n + delta ** 2 * self.n * n / total
        self.n = total

    def __call__(self, x):
        std = np.sqrt(self.m2 / max(self.n, 1)) + 1e-6
        return np.clip((x - self.mean) / std, -5, 5).astype(np.float32)


class Replay:
    def __init__(self, capacity, obs_dim, rng):
        self.obs = np.zeros((capacity, obs_dim), np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), np.float32)
        self.act = np.zeros((capacity, 2), np.float32)
        self.rew = np.zeros(capacity, np.float32)
        self.done = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.head, self.rng = capacity, 0, 0, rng

    def add(self, obs, act, rew, next_obs, terminated):
        for i in range(len(obs)):
            j = self.head
            self.obs[j], self.act[j], self.rew[j], self.next_obs[j], self.done[j] = (
                obs[i], act[i], rew[i], next_obs[i], terminated[i])
            self.head = (j + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)

    def sample(self, n):
        k = self.rng.integers(0, self.size, n)
        return self.obs[k], self.act[k], self.rew[k], self.next_obs[k], self.done[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="s1d1")
    ap.add_argument("--seconds", type=float, default=300, help="wall-clock training budget")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--num-envs", type=int, default=8, help="actor.num_envs of the defaults")
    ap.add_argument("--eval-seed", type=int, default=1)
    ap.add_argument("--eval-episodes", type=int, default=200)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if a.seconds <= 0 or a.num_envs <= 0:
        print("single_process_td3: --seconds and --num-envs must be > 0", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    torch.set_num_threads(1)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    hidden, batch, gamma, tau, reward_scale = 256, 64, 0.99, 0.005, 0.1
    updates_per_step = 50.0 / batch
    env = dtd3.make_env(a.scenario, num_envs=a.num_envs, seed=1000 + a.seed)
    d = env.obs_dim
    actor, critic1, critic2 = mlp(d, hidden, 2), mlp(d + 2, hidden, 1), mlp(d + 2, hidden, 1)
    actor_t, critic1_t, critic2_t = mlp(d, hidden, 2), mlp(d + 2, hidden, 1), mlp(d + 2, hidden, 1)
    for net, target in ((actor, actor_t), (critic1, critic1_t), (critic2, critic2_t)):
        target.load_state_dict(net.state_dict())
    actor_opt = torch.optim.Adam(actor.parameters(), lr=1e-4)
    critic_opt = torch.optim.Adam(list(critic1.parameters()) + list(critic2.parameters()), lr=3e-4)
    norm = Normaliser(d)
    replay = Replay(1_000_000, d, rng)
    window = collections.deque(maxlen=100)
    metrics = open(os.path.join(a.out, "metrics.jsonl"), "w")
    obs, _ = env.reset()
    env_steps = updates = episodes = 0
    owed = 0.0
    start = last_log = time.monotonic()
    while time.monotonic() - start < a.seconds:
        if env_steps < 10_000:
            act = rng.uniform(-1, 1, (a.num_envs, 2)).astype(np.float32)
        else:
            with torch.no_grad():
                act = torch.tanh(actor(torch.from_numpy(norm(obs)))).numpy()
            act = np.clip(act + rng.normal(0, 0.2, act.shape), -1, 1).astype(np.float32)
        next_obs, rew, terminated, truncated, info = env.step(act)
        done = terminated | truncated
        final = np.where(done[:, None], info["final_observation"], next_obs)
        norm.update(obs)
        replay.add(obs, act, rew * reward_scale, final, terminated.astype(np.float32))
        for i in np.flatnonzero(done):
            window.append(info["episode"]["outcome"][i] == dtd3.OUTCOMES.index("goal"))
            episodes += 1
        obs = next_obs
        env_steps += a.num_envs
        if replay.size >= 2000:  # replay.min_size_to_sample
            owed += updates_per_step * a.num_envs
            while owed >= 1:
                owed -= 1
                o, ac, r, o2, dn = replay.sample(batch)
                o, o2 = torch.from_numpy(norm(o)), torch.from_numpy(norm(o2))
                ac, r, dn = torch.from_numpy(ac), torch.from_numpy(r)[:, None], torch.from_numpy(dn)[:, None]
                with torch.no_grad():
                    noise = (torch.randn_like(ac) * 0.2).clamp(-0.5, 0.5)
                    a2 = (torch.tanh(actor_t(o2)) + noise).clamp(-1, 1)
                    x2 = torch.cat([o2, a2], 1)
                    y = r + gamma * (1 - dn) * torch.min(critic1_t(x2), critic2_t(x2))
                x = torch.cat([o, ac], 1)
                loss = ((critic1(x) - y) ** 2).mean() + ((critic2(x) - y) ** 2).mean()
                critic_opt.zero_grad()
                loss.backward()
                critic_opt.step()
                updates += 1
                if updates % 2 == 0:
                    actor_loss = -critic1(torch.cat([o, torch.tanh(actor(o))], 1)).mean()
                    actor_opt.zero_grad()
                    actor_loss.backward()
                    actor_opt.step()
                    with torch.no_grad():
                        for net, target in ((actor, actor_t), (critic1, critic1_t), (critic2, critic2_t)):
                            for p, pt in zip(net.parameters(), target.parameters()):
                                pt.mul_(1 - tau).add_(p, alpha=tau)
        now = time.monotonic()
        if now - last_log >= 2:
            last_log = now
            metrics.write(json.dumps({"t_s": round(now - start, 3), "env_steps": env_steps, "updates": updates,
                                      "episodes": episodes,
                                      "success_rate": sum(window) / len(window) if window else 0.0}) + "\n")
            metrics.flush()
    train_s = time.monotonic() - start

    def policy(o):
        with torch.no_grad():
            return torch.tanh(actor(torch.from_numpy(norm(o)))).numpy()

    report = dtd3.evaluate(policy, a.scenario, episodes=a.eval_episodes, seed=a.eval_seed)
    report.update({"train_s": train_s, "env_steps": env_steps, "updates": updates, "seed": a.seed})
    with open(os.path.join(a.out, "eval.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(json.dumps({"scenario": a.scenario, "seed": a.seed, "train_s": round(train_s, 1), "env_steps": env_steps,
                      "updates": updates, "success_rate": report["success_rate"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
