#!/usr/bin/python3
"""Eager-PyTorch reference of the learner's TD3 update, for `dtd3 bench learner`.

What is timed is one TD3 gradient step written the way a PyTorch user would
write it, doing the same work as the C++ agent (learner/td3_agent.cc):

  * actor obs -> 256 -> 256 -> act (tanh outside), twin critics
    obs+act -> 256 -> 256 -> 1, each with a target copy;
  * running observation statistics folded in from every batch and the
    clipped (x - mean) / std map applied to s and s';
  * target a~ = clip(pi'(s') + clip(N(0, 0.2), -0.5, 0.5), -1, 1),
    y = k r + gamma^n (1 - d) min(Q1'(s', a~), Q2'(s', a~));
  * critic loss mean(w (Q1 - y)^2) + mean(w (Q2 - y)^2) with prioritized
    importance weights w (or none), one Adam step over both critics, the
    loss and the per-item |TD error| read back (priorities);
  * every policy_delay updates: actor loss -mean Q1(s, pi(s)) with critic1's
    weights frozen, one Adam step, Polyak tau on all three targets.

With --jit 1 the networks are TorchScript modules and Adam runs its
foreach implementation: the second reference (PyTorch 1.13 has no
torch.compile), run by deploy/experiments/jit_reference_s20.sh.

One fixed random batch is reused, as in the C++ bench. `warmup` untimed
updates, then `updates` timed ones; prints one JSON line on stdout:

  {"reference": "pytorch_eager_td3", "updates_per_s": ..., "cpu_updates_per_s": ..., ...}

(cpu_updates_per_s: per CPU second of this process, time.process_time).

If torch cannot be imported it prints a JSON line with "status": "not_run"
and the reason instead, and exits with status 3.
"""

import argparse
import json
import sys
import time


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--obs", type=int, default=44, help="state size")
    p.add_argument("--act", type=int, default=2, help="action size")
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--hidden", type=int, default=256)
    p.add_argument("--updates", type=int, default=500, help="timed updates")
    p.add_argument("--warmup", type=int, default=50, help="untimed updates first")
    p.add_argument("--threads", type=int, default=1, help="torch.set_num_threads")
    p.add_argument("--is-weights", type=int, choices=(0, 1), default=1,
                   help="1: prioritized importance weights in the critic loss")
    p.add_argument("--policy-delay", type=int, default=2)
    p.add_argument("--tau", type=float, default=0.005)
    p.add_argument("--actor-lr", type=float, default=1e-4)
    p.add_argument("--critic-lr", type=float, default=1e-4)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--n-step", type=int, default=3)
    p.add_argument("--reward-scale", type=float, default=0.1)
    p.add_argument("--target-noise", type=float, default=0.2)
    p.add_argument("--target-noise-clip", type=float, default=0.5)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jit", type=int, choices=(0, 1), default=0,
                   help="1: the six networks as TorchScript modules (torch.jit.script) and Adam's foreach "
                        "implementation, the faster PyTorch a user can reach without torch.compile (PyTorch 2)")
    a = p.parse_args()
    for name in ("obs", "act", "batch", "hidden", "updates", "threads", "policy_delay"):
        if getattr(a, name) < 1:
            p.error("--%s (%d) must be >= 1" % (name.replace("_", "-"), getattr(a, name)))
    if a.warmup < 0:
        p.error("--warmup (%d) must be >= 0" % a.warmup)
    return a


def main():
    args = parse_args()
    try:
        import torch
        from torch import nn
    except Exception as e:  # ImportError, or a broken install
        print(json.dumps({"reference": "pytorch_eager_td3", "status": "not_run",
                          "reason": "cannot import torch: %s" % e}), flush=True)
        return 3

    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)

    def mlp(n_in, n_out):
        return nn.Sequential(nn.Linear(n_in, args.hidden), nn.ReLU(),
                             nn.Linear(args.hidden, args.hidden), nn.ReLU(),
                             nn.Linear(args.hidden, n_out))

    obs_dim, act_dim, b = args.obs, args.act, args.batch
    build = (lambda n_in, n_out: torch.jit.script(mlp(n_in, n_out))) if args.jit else mlp
    actor = build(obs_dim, act_dim)
    critic1 = build(obs_dim + act_dim, 1)
    critic2 = build(obs_dim + act_dim, 1)
    actor_t = build(obs_dim, act_dim)
    critic1_t = build(obs_dim + act_dim, 1)
    critic2_t = build(obs_dim + act_dim, 1)
    for online, target in ((actor, actor_t), (critic1, critic1_t), (critic2, critic2_t)):
        target.load_state_dict(online.state_dict())
        for p in target.parameters():
            p.requires_grad_(False)
    fast = {"foreach": True} if args.jit else {}
    actor_opt = torch.optim.Adam(actor.parameters(), lr=args.actor_lr, **fast)
    critic_opt = torch.optim.Adam(list(critic1.parameters()) + list(critic2.parameters()), lr=args.critic_lr,
                                  **fast)
    online_params = list(actor.parameters()) + list(critic1.parameters()) + list(critic2.parameters())
    target_params = list(actor_t.parameters()) + list(critic1_t.parameters()) + list(critic2_t.parameters())

    # Running observation statistics (Chan et al.'s batch combination, float64).
    count = torch.zeros((), dtype=torch.float64)
    mean = torch.zeros(obs_dim, dtype=torch.float64)
    m2 = torch.zeros(obs_dim, dtype=torch.float64)

    obs = torch.randn(b, obs_dim)
    next_obs = torch.randn(b, obs_dim)
    act = torch.rand(b, act_dim) * 2 - 1
    reward = torch.randn(b)
    terminated = torch.zeros(b)
    weights = torch.rand(b) * 0.9 + 0.1 if args.is_weights else None
    gamma_n = args.gamma ** args.n_step
    step = [0]

    def update():
        nonlocal count, mean, m2
        # Observation normalisation.
        x = obs.double()
        batch_mean = x.mean(0)
        batch_m2 = ((x - batch_mean) ** 2).sum(0)
        total = count + b
        delta = batch_mean - mean
        mean = mean + delta * b / total
        m2 = m2 + batch_m2 + delta * delta * count * b / total
        count = total
        var = m2 / count if count > 1 else torch.ones(obs_dim, dtype=torch.float64)
        mu = mean.float()
        inv_std = 1.0 / var.sqrt().clamp_min(1e-2).float()
        s = ((obs - mu) * inv_std).clamp(-5.0, 5.0)
        s2 = ((next_obs - mu) * inv_std).clamp(-5.0, 5.0)

        # Targets.
        with torch.no_grad():
            noise = (torch.randn(b, act_dim) * args.target_noise).clamp(-args.target_noise_clip,
                                                                         args.target_noise_clip)
            a2 = (torch.tanh(actor_t(s2)) + noise).clamp(-1.0, 1.0)
            sa2 = torch.cat([s2, a2], 1)
            q_next = torch.min(critic1_t(sa2), critic2_t(sa2)).view(-1)
            y = args.reward_scale * reward + gamma_n * (1.0 - terminated) * q_next

        # Critics.
        sa = torch.cat([s, act], 1)
        q1 = critic1(sa).view(-1)
        q2 = critic2(sa).view(-1)
        d1, d2 = q1 - y, q2 - y
        if weights is not None:
            loss = (weights * d1 ** 2).mean() + (weights * d2 ** 2).mean()
        else:
            loss = (d1 ** 2).mean() + (d2 ** 2).mean()
        critic_opt.zero_grad()
        loss.backward()
        critic_opt.step()
        with torch.no_grad():
            _ = loss.item(), q1.mean().item()
            td_errors = ((d1.abs() + d2.abs()) * 0.5).numpy()  # priorities for the replay server
        del td_errors

        # Delayed actor step and targets.
        if step[0] % args.policy_delay == 0:
            for p in critic1.parameters():
                p.requires_grad_(False)
            actor_loss = -critic1(torch.cat([s, torch.tanh(actor(s))], 1)).mean()
            actor_opt.zero_grad()
            actor_loss.backward()
            actor_opt.step()
            for p in critic1.parameters():
                p.requires_grad_(True)
            _ = actor_loss.item()
            with torch.no_grad():
                for tp, op in zip(target_params, online_params):
                    tp.mul_(1.0 - args.tau).add_(op, alpha=args.tau)
        step[0] += 1

    for _ in range(args.warmup):
        update()
    cpu_start = time.process_time()
    start = time.perf_counter()
    for _ in range(args.updates):
        update()
    seconds = time.perf_counter() - start
    cpu_seconds = time.process_time() - cpu_start
    print(json.dumps({"reference": "pytorch_jit_td3" if args.jit else "pytorch_eager_td3",
                      "updates_per_s": args.updates / seconds,
                      "cpu_updates_per_s": args.updates / cpu_seconds,
                      "updates": args.updates, "seconds": seconds, "batch": b, "obs": obs_dim,
                      "threads": args.threads, "is_weights": bool(args.is_weights),
                      "torch": torch.__version__}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
