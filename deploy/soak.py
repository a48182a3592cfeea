#!/usr/bin/env python3
"""A chaos soak of a real cluster (docs/SOAK.md): `dtd3 launch` (replay,
learner, --actors actors) trains while a seeded schedule SIGKILLs and
SIGSTOPs/SIGCONTs its role processes at random moments and, as root, fills
the run directory's filesystem (a small tmpfs) for a minute so checkpoints
and snapshots fail to write. With --link-cut (root) the cluster runs in a
network namespace of its own over UDP, and two-thirds of the way in its link
goes down for 20 s. At the end it checks that every role is back,
the learner's updates advance, the checkpoint and the snapshot load, the
replay lost no more than its bound, resident memory grew by no more than a
stated slope, and /dev/shm holds no segment of a dead process; it prints
one table and exits 0 only if every check holds.

    deploy/soak.sh --minutes M [--seed S] [--actors 4] [--dtd3 build/app/dtd3] [--link-cut]
"""
import argparse
import fcntl
import glob
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROLES_FIXED = ["replay", "learner"]
# Resident-memory growth allowed per role after the first third of the run
# (the replay table fills, allocators warm up), MB per minute.
RSS_SLOPE_LIMIT_MB_PER_MIN = 5.0
# How long the link cut lasts, and how long training has to come back after it.
LINK_CUT_S = 20
LINK_BACK_S = 60
LINK_CUT = f"link cut {LINK_CUT_S} s"


def ip(*argv):
    """Runs `ip argv...`; True if it succeeded."""
    return subprocess.run(["ip", *argv], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0


def make_netns(name):
    """A network namespace whose only link is a loopback that carries
    multicast (Fast DDS's UDP discovery); True if it is ready."""
    return (ip("netns", "add", name) and ip("-n", name, "link", "set", "lo", "up") and
            ip("-n", name, "link", "set", "lo", "multicast", "on") and
            ip("-n", name, "route", "replace", "224.0.0.0/4", "dev", "lo"))


def set_link(name, up):
    if up:
        # Taking the link down removed its routes; the multicast one comes back by hand.
        return ip("-n", name, "link", "set", "lo", "up") and ip("-n", name, "route", "replace", "224.0.0.0/4",
                                                                 "dev", "lo")
    return ip("-n", name, "link", "set", "lo", "down")


def role_pids(run_dir):
    """{role name: pid} of the live role processes of this run (from /proc)."""
    out = {}
    config = os.path.join(run_dir, "config.textproto")
    for p in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            argv = open(p, "rb").read().split(b"\0")
        except OSError:
            continue
        args = [a.decode(errors="replace") for a in argv if a]
        if len(args) < 3 or config not in args:
            continue
        pid = int(p.split("/")[2])
        try:
            state = open(f"/proc/{pid}/stat").read().split(")")[-1].split()[0]
        except OSError:
            continue
        if state == "Z":
            continue
        role = args[1]
        if role == "actor" and "--actor-id" in args:
            role = "actor" + args[args.index("--actor-id") + 1]
        if role in ("replay", "learner") or role.startswith("actor"):
            out[role] = pid
    return out


def rss_mb(pid):
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def statuses(run_dir, role):
    """Every status of `role` in metrics.jsonl: [(time_s, incarnation, status)]."""
    out = []
    try:
        with open(os.path.join(run_dir, "metrics.jsonl")) as f:
            for line in f:
                if f'"role":"{role}"' not in line:
                    continue
                try:
                    m = json.loads(line)
                    out.append((m["time_ns"] / 1e9, m.get("incarnation"), m["status"]))
                except (ValueError, KeyError):
                    pass
    except OSError:
        pass
    return out


class LatestStatus:
    """The newest status of one role in metrics.jsonl, read incrementally:
    each call parses only the lines written since the last (the soak asks
    every second; the file grows to megabytes). A line not yet complete is
    left for the next call."""

    def __init__(self, run_dir, role):
        self.path = os.path.join(run_dir, "metrics.jsonl")
        self.key = f'"role":"{role}"'
        self.offset = 0
        self.latest = None  # (time_s, incarnation, status)

    def __call__(self):
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                chunk = f.read()
        except OSError:
            return self.latest
        end = chunk.rfind(b"\n") + 1
        self.offset += end
        for line in chunk[:end].decode(errors="replace").splitlines():
            if self.key not in line:
                continue
            try:
                m = json.loads(line)
                self.latest = (m["time_ns"] / 1e9, m.get("incarnation"), m["status"])
            except (ValueError, KeyError):
                pass
        return self.latest


def resume_stopped(stopped):
    """SIGCONT every stopped role process (a stopped one would never see
    launch's SIGINT) and forget them."""
    for pid, _ in stopped:
        try:
            os.kill(pid, signal.SIGCONT)
        except ProcessLookupError:
            pass
    stopped.clear()


def replay_losses(run_dir, kill_times):
    """For each replay kill at wall time T: the items it had stored by its
    last status before T that its successor did not restore (its `inserts`
    counter is part of the snapshot), and the bound: what arrived between
    its last successful snapshot and that status, plus 1 s of slack at the
    insert rate. [(lost, bound)], None for a kill not followed by a start."""
    hist = statuses(run_dir, "replay")
    out = []
    for t in kill_times:
        before = [h for h in hist if h[0] <= t]
        if not before:
            out.append(None)
            continue
        bt, binc, bst = before[-1]
        after = [h for h in hist if h[0] > t and h[1] != binc]
        if not after:
            out.append(None)
            continue
        ast = after[0][2]
        lost = max(0, bst.get("inserts", 0) - ast.get("inserts", 0))
        snap_s = bst.get("last_snapshot_unix_ns", 0) / 1e9
        since = bt - snap_s if snap_s > 0 else bt - before[0][0]
        ips = bst.get("inserts_per_s", 0.0)
        out.append((lost, ips * (max(0.0, since) + 1.0) + 1))
    return out


def dump_backtraces(run_dir, pids, path):
    """Every role's thread backtraces (gdb, if installed) and the /dev/shm
    listing, appended to `path`: what a stalled cluster was waiting on."""
    with open(path, "a") as out:
        out.write(subprocess.run(["ls", "-la", "/dev/shm"], capture_output=True, text=True).stdout)
        if not shutil.which("gdb"):
            out.write("gdb is not installed: no backtraces\n")
            return
        for role, pid in sorted(pids.items()):
            out.write(f"=== {role} pid {pid}\n")
            try:
                bt = subprocess.run(["gdb", "-p", str(pid), "-batch", "-ex", "thread apply all bt 16"],
                                    capture_output=True, text=True, timeout=120)
                out.write(bt.stdout + bt.stderr)
            except subprocess.TimeoutExpired:
                out.write("gdb took more than 120 s\n")


def slope_mb_per_min(samples):
    """Least-squares slope of [(t_s, mb)], MB per minute (0 if too few)."""
    if len(samples) < 3:
        return 0.0
    n = len(samples)
    mt = sum(t for t, _ in samples) / n
    mm = sum(m for _, m in samples) / n
    var = sum((t - mt) ** 2 for t, _ in samples)
    if var == 0:
        return 0.0
    return 60.0 * sum((t - mt) * (m - mm) for t, m in samples) / var


def stale_shm_segments(since):
    """Fast DDS participant segments (/dev/shm/fastrtps_<16 hex>) created
    since `since` (wall time) whose owner is gone: their lock file
    (`<segment>_el`) can be locked by us, which a live owner prevents."""
    stale = []
    for lock in glob.glob("/dev/shm/fastrtps_" + "[0-9a-f]" * 16 + "_el"):
        try:
            if os.stat(lock).st_mtime < since:
                continue
            fd = os.open(lock, os.O_RDWR)
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            stale.append(lock[: -len("_el")])
            fcntl.flock(fd, fcntl.LOCK_UN)
        except OSError:
            pass
        finally:
            os.close(fd)
    return stale


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, required=True, help="how long the chaos runs (> 0)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the fault schedule")
    ap.add_argument("--actors", type=int, default=4)
    ap.add_argument("--dtd3", default="build/app/dtd3", help="the dtd3 binary")
    ap.add_argument("--config", default="deploy/configs/easy.textproto")
    ap.add_argument("--run-dir", default="", help="default: a new temporary directory (a tmpfs as root)")
    ap.add_argument("--no-disk-full", action="store_true", help="skip the full-filesystem fault")
    ap.add_argument("--link-cut", action="store_true",
                    help=f"as root: run the cluster in a network namespace of its own over the UDP profile and "
                         f"take its link down for {LINK_CUT_S} s two-thirds of the way in (every role loses every "
                         f"peer at once)")
    ap.add_argument("--keep", default="", help="where the run's record is kept (faults.csv, rss.csv, the roles' "
                    "logs, metrics.jsonl); default /tmp/dtd3_soak_<pid>")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                    help="a further setting for the cluster (e.g. transport.participant_profile=udp); repeatable")
    args = ap.parse_args()
    if args.minutes <= 0:
        print(f"soak: --minutes ({args.minutes}) must be > 0", file=sys.stderr)
        return 2
    if not os.access(args.dtd3, os.X_OK):
        print(f"soak: --dtd3 {args.dtd3} is not an executable (build it first)", file=sys.stderr)
        return 2
    netns = ""
    if args.link_cut:
        if os.geteuid() != 0 or shutil.which("ip") is None:
            print("soak: --link-cut needs root and ip (iproute2)", file=sys.stderr)
            return 2
        netns = f"dtd3soak{os.getpid()}"
        if not make_netns(netns):
            print(f"soak: --link-cut: cannot make the network namespace {netns}", file=sys.stderr)
            ip("netns", "del", netns)
            return 2
    rng = random.Random(args.seed)
    keep = args.keep or f"/tmp/dtd3_soak_{os.getpid()}"
    os.makedirs(keep, exist_ok=True)
    fault_log = []  # (seconds into the run, kind, role, pid)
    rss_log = []  # (seconds into the run, role, pid, MB)
    run_dir = args.run_dir or tempfile.mkdtemp(prefix="dtd3_soak_")
    os.makedirs(run_dir, exist_ok=True)
    tmpfs = False
    if os.geteuid() == 0 and not args.no_disk_full and not args.run_dir:
        # A small filesystem of its own, so filling it hurts nothing else.
        tmpfs = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256m", "tmpfs", run_dir]).returncode == 0
    disk_full = tmpfs
    domain = 200 + args.seed % 30
    namespace = f"soak{os.getpid()}"
    sets = [
        f"transport.domain_id={domain}", f"transport.run_namespace={namespace}",
        "run.budget_updates=0", "run.status_period_s=1",
        "replay.capacity=50000", "replay.snapshot_every_s=10", "learner.checkpoint_every_s=10",
    ]
    if netns:
        sets.append("transport.participant_profile=udp")  # the link to cut
    cmd = [args.dtd3, "launch", "--actors", str(args.actors), "--config", args.config, "--run-dir", run_dir]
    for s in sets + args.set:
        cmd += ["--set", s]
    if netns:
        cmd = ["ip", "netns", "exec", netns] + cmd
    log = open(os.path.join(keep, "launch.log"), "w")
    launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    roles = ROLES_FIXED + [f"actor{i}" for i in range(args.actors)]
    start = time.time()
    end = start + 60 * args.minutes
    faults = {"SIGKILL": 0, "SIGSTOP+SIGCONT": 0, "disk full 60 s": 0}
    if netns:
        faults[LINK_CUT] = 0
    survived = {k: 0 for k in faults}
    checks = []
    slopes = {}
    windows = {}  # role -> seconds its slope is taken over
    last_kill = {r: -1e9 for r in roles}
    replay_kills = []  # wall times of the replay's SIGKILLs
    stopped = []  # (pid, resume_at)
    # Faults waiting to be judged: [kind, role, pid, deadline]; a SIGKILL
    # is survived when the role runs again as another process within 30 s,
    # a SIGSTOP when its process (or a replacement) runs 10 s after SIGCONT.
    judging = []
    # Stalls: the learner's updates standing still for STALL_S while its
    # statuses keep coming. The first one is dumped (backtraces) to a file
    # outside the run directory.
    STALL_S = 45
    last_advance = [start, -1]  # (when the updates last grew, their value)
    stalls = []
    stall_dump = f"/tmp/dtd3_soak_stall_{os.getpid()}.txt"
    learner_status = LatestStatus(run_dir, "learner")
    filler = None
    disk_full_at = start + (60 * args.minutes) / 3 if disk_full else None
    link_cut_at = start + 2 * (60 * args.minutes) / 3 if netns else None
    link_up_at = None  # while the link is down
    next_fault = start + 20 + rng.uniform(0, 10)  # let it start first
    try:
        while time.time() < end:
            now = time.time()
            if launch.poll() is not None:
                print(f"soak: launch exited with status {launch.returncode}", file=sys.stderr)
                break
            pids = role_pids(run_dir)
            for j in list(judging):
                kind, r, pid, deadline = j
                if kind == "SIGKILL" and r in pids and pids[r] != pid:
                    survived[kind] += 1
                    judging.remove(j)
                elif kind == "SIGSTOP+SIGCONT" and now >= deadline and r in pids:
                    survived[kind] += 1
                    judging.remove(j)
                elif kind in (LINK_CUT, "disk full 60 s") and now >= deadline and pid >= 0:
                    # Survived if every role runs and the learner's updates
                    # (in the pid slot: their count when the link went down,
                    # or when the filesystem had room again) have grown: their
                    # growth, not the rate at one instant, which a stopped
                    # replay server can hold at 0 for a few seconds.
                    st = (learner_status() or (0, None, {}))[2]
                    if all(x in pids for x in roles) and st.get("updates", 0) > pid:
                        survived[kind] += 1
                    judging.remove(j)
                elif now >= deadline + 30:
                    judging.remove(j)  # not back: not survived
            if link_up_at is not None:
                last_advance[0] = now  # the stall clock starts when the link is back
            newest = learner_status()
            if newest:
                t_st, _, st = newest
                u = st.get("updates", 0)
                if u != last_advance[1]:
                    last_advance[:] = [now, u]
                elif now - t_st < 5 and now - last_advance[0] > STALL_S and (
                        not stalls or stalls[-1][1] is not None):
                    stalls.append([now - start, None, u])
                    if len(stalls) == 1:
                        with open(stall_dump, "w") as out:
                            out.write(f"stall at {now - start:.0f} s (updates {u} since "
                                      f"{last_advance[0] - start:.0f} s); the faults before it:\n")
                            for f in fault_log[-12:]:
                                out.write("  %.0f s %s %s pid %d\n" % f)
                        dump_backtraces(run_dir, pids, stall_dump)
                if stalls and stalls[-1][1] is None and u != stalls[-1][2]:
                    stalls[-1][1] = now - start  # trains again
            for r, pid in pids.items():
                m = rss_mb(pid)
                if m is not None:
                    rss_log.append((now - start, r, pid, m))
            for pid, at in list(stopped):
                if now >= at:
                    try:
                        os.kill(pid, signal.SIGCONT)
                    except ProcessLookupError:
                        pass
                    stopped.remove((pid, at))
            if disk_full_at is not None and now >= disk_full_at and filler is None:
                filler = os.path.join(run_dir, "soak_filler")
                subprocess.run(["dd", "if=/dev/zero", f"of={filler}", "bs=1M"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
                faults["disk full 60 s"] += 1
                fault_log.append((now - start, "disk full", "all", 0))
                disk_until = now + 60
                judging.append(["disk full 60 s", "learner", -1, now + 90])  # its updates when freed, below
            if filler is not None and disk_full_at is not None and now >= disk_until:
                os.remove(filler)
                for j in judging:
                    if j[0] == "disk full 60 s":
                        j[2] = (learner_status() or (0, None, {}))[2].get("updates", 0)
                disk_full_at = None  # once
            if link_cut_at is not None and now >= link_cut_at and link_up_at is None:
                before = (learner_status() or (0, None, {}))[2].get("updates", 0)
                set_link(netns, False)
                faults[LINK_CUT] += 1
                fault_log.append((now - start, "link cut", "all", 0))
                link_up_at = now + LINK_CUT_S
                judging.append([LINK_CUT, "learner", before, link_up_at + LINK_BACK_S])
            if link_up_at is not None and now >= link_up_at:
                set_link(netns, True)
                link_cut_at = link_up_at = None  # once
            if now >= next_fault and pids:
                # A role not killed in the last 15 s (launch restarts a
                # process at most 5 times within 60 s).
                candidates = [r for r in roles if r in pids and now - last_kill[r] >= 15]
                if candidates:
                    r = rng.choice(candidates)
                    if rng.random() < 0.5:
                        if r == "replay":
                            replay_kills.append(now)
                        os.kill(pids[r], signal.SIGKILL)
                        faults["SIGKILL"] += 1
                        fault_log.append((now - start, "SIGKILL", r, pids[r]))
                        judging.append(["SIGKILL", r, pids[r], now])
                        last_kill[r] = now
                    else:
                        os.kill(pids[r], signal.SIGSTOP)
                        resume = now + rng.uniform(1, 5)
                        stopped.append((pids[r], resume))
                        faults["SIGSTOP+SIGCONT"] += 1
                        fault_log.append((now - start, "SIGSTOP", r, pids[r]))
                        judging.append(["SIGSTOP+SIGCONT", r, pids[r], resume + 10])
                next_fault = now + rng.uniform(5, 15)
            time.sleep(1)
        # Let the last faults heal, then look.
        resume_stopped(stopped)
        if link_up_at is not None:
            set_link(netns, True)
        if filler is not None and os.path.exists(filler):
            os.remove(filler)
        time.sleep(25)
        pids = role_pids(run_dir)
        for kind, r, pid, _ in judging:  # the faults of the last seconds
            if kind == LINK_CUT:
                survived[kind] += (learner_status() or (0, None, {}))[2].get("updates", 0) > pid
            elif r in pids and (kind != "SIGKILL" or pids[r] != pid):
                survived[kind] += 1
        back = [r for r in roles if r in pids]
        checks.append(("every role is back", len(back) == len(roles), f"{len(back)} of {len(roles)}"))
        u0 = (learner_status() or (0, None, {}))[2].get("updates", 0)
        time.sleep(10)
        u1 = (learner_status() or (0, None, {}))[2].get("updates", 0)
        checks.append(("learner updates advance", u1 > u0, f"{u0} -> {u1} in 10 s"))
        checks.append((f"the learner never stood still > {STALL_S} s", not stalls,
                       "never" if not stalls else
                       "; ".join(f"from {a:.0f} s " + (f"to {b:.0f} s" if b is not None else "to the end")
                                 for a, b, _ in stalls) + f" (backtraces: {stall_dump})"))
        # Restores: each replay start after the first logs what it restored.
        logs = "".join(open(p, errors="replace").read() for p in glob.glob(os.path.join(run_dir, "logs", "replay-*.log")))
        restored = logs.count("replay: restored")
        bad_restore = logs.count("cannot be restored")
        kills = len(replay_kills)
        checks.append(("every replay restart restored its snapshot", bad_restore == 0 and restored >= min(kills, 1),
                       f"{restored} restores, {bad_restore} refused, {kills} replay kills"))
        ckpt = subprocess.run([args.dtd3, "eval", "--config", os.path.join(run_dir, "config.textproto"),
                               "--checkpoint", os.path.join(run_dir, "checkpoint"), "--episodes", "2"],
                              capture_output=True, text=True)
        checks.append(("the checkpoint loads (dtd3 eval)", ckpt.returncode == 0, f"exit {ckpt.returncode}"))
        losses = [x for x in replay_losses(run_dir, replay_kills) if x is not None]
        lost = sum(x[0] for x in losses)
        over = [x for x in losses if x[0] > x[1]]
        checks.append(("each replay kill lost at most what arrived after its last snapshot", not over,
                       f"{lost} items lost over {len(losses)} kills"
                       + (f"; over the bound: {over}" if over else "")))
        # A slope over a short window is mostly a new process's start-up
        # growth: only windows of at least min_window_s are judged. With a
        # kill every 5-15 s among six roles a role's last process seldom
        # lives that long, so each role is judged by its longest-lived
        # process of the run, past that process's first minute (libraries
        # load, peers' segments are mapped, the replay table and the
        # allocators warm up).
        min_window_s = min(240.0, 0.4 * 60 * args.minutes)
        by_process = {}
        for t, r, pid, m in rss_log:
            by_process.setdefault((r, pid), []).append((t, m))
        for r in roles:
            windows[r], slopes[r] = 0.0, 0.0
            for (role, _), curve in by_process.items():
                if role != r:
                    continue
                samples = [(t, m) for t, m in curve if t >= curve[0][0] + 60]
                w = samples[-1][0] - samples[0][0] if len(samples) >= 2 else 0.0
                if w > windows[r]:
                    windows[r], slopes[r] = w, slope_mb_per_min(samples)
        judged = {r: v for r, v in slopes.items() if windows[r] >= min_window_s}
        worst = max(judged, key=lambda k: judged[k]) if judged else ""
        checks.append((f"resident memory grows <= {RSS_SLOPE_LIMIT_MB_PER_MIN} MB/min per role",
                       bool(judged) and all(v <= RSS_SLOPE_LIMIT_MB_PER_MIN for v in judged.values()),
                       (f"worst {worst} {judged[worst]:.2f} MB/min" if judged else "no window long enough") +
                       f" ({len(judged)} of {len(roles)} roles over >= {min_window_s / 60:.1f} min)"))
    finally:
        resume_stopped(stopped)
        launch.send_signal(signal.SIGINT)
        try:
            launch.wait(timeout=60)
        except subprocess.TimeoutExpired:
            launch.kill()
        if netns:
            ip("netns", "del", netns)
    stale = stale_shm_segments(start)
    checks.append(("/dev/shm holds no segment of a dead process", not stale, f"{len(stale)} stale"))

    minutes = (time.time() - start) / 60
    print(f"\nsoak: {args.minutes:g} min of faults (seed {args.seed}), {args.actors} actors, run dir {run_dir}"
          f"{' (tmpfs 256 MB)' if tmpfs else ''}{f', network namespace {netns} over UDP' if netns else ''}, "
          f"{minutes:.1f} min in all")
    print("\n| fault | injected | survived |")
    print("|---|---|---|")
    for k in faults:
        print(f"| {k} | {faults[k]} | {survived[k]} |")
    checks.append(("every fault survived", survived == faults, f"{sum(survived.values())} of {sum(faults.values())}"))
    print("\n| check | holds | measured |")
    print("|---|---|---|")
    for name, ok, what in checks:
        print(f"| {name} | {'yes' if ok else '**no**'} | {what} |")
    print("\n| role | resident MB at the end | slope of its longest-lived process, after its first minute, MB/min | over, min |")
    print("|---|---|---|---|")
    last_mb = {r: m for _, r, _, m in rss_log}  # each role's newest sample
    for r in roles:
        last = last_mb.get(r, float("nan"))
        print(f"| {r} | {last:.0f} | {slopes.get(r, 0):.2f} | {windows.get(r, 0) / 60:.1f} |")
    # The run's record, outside the run directory (a tmpfs that goes away).
    with open(os.path.join(keep, "faults.csv"), "w") as out:
        out.write("t_s,kind,role,pid\n")
        out.writelines("%.1f,%s,%s,%d\n" % f for f in fault_log)
    with open(os.path.join(keep, "rss.csv"), "w") as out:
        out.write("t_s,role,pid,rss_mb\n")
        out.writelines("%.1f,%s,%d,%.1f\n" % x for x in rss_log)
    shutil.copytree(os.path.join(run_dir, "logs"), os.path.join(keep, "logs"), dirs_exist_ok=True)
    for name in ("metrics.jsonl", "config.textproto"):
        if os.path.exists(os.path.join(run_dir, name)):
            shutil.copy(os.path.join(run_dir, name), keep)
    log.close()
    print(f"\nsoak: the run's record (faults.csv, rss.csv, logs, launch.log) is in {keep}")
    if tmpfs:
        subprocess.run(["umount", run_dir])
    elif not args.run_dir:
        shutil.rmtree(run_dir, ignore_errors=True)
    return 0 if all(ok for _, ok, _ in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
