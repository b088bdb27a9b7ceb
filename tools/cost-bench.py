#!/usr/bin/python3
"""How a run's cost grows with the work (issue 12, item 7).

    tools/cost-bench.py BINARY [--runs N] [--durations 2,20,200] [--links 2,4,7,12]

Runs `BINARY run S.toml --no-render --quiet` as whole processes on generated scenarios: a
computed-torque joint-space move of an N-link arm (links 1.8/N m long, masses and inertias
scaled with the length) over D simulated seconds at dt = 1 ms (1 kHz), so a 200 s run logs
200 001 samples. For every (D, N) it prints the median wall and CPU time of N runs with the
min-max, the peak RSS (the kernel's ru_maxrss of the child) beyond that of `BINARY --version`
(the process's start), the time per simulated second and per link-second, and the log's size.
Linear cost shows as a constant time per simulated second down the duration column and a
roughly constant time per link-second along the links row. Standard library only.
"""

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path


def scenario_text(links, duration):
    """A joint-space move of `links` links over `duration` s at 1 kHz, computed torque."""
    length = 1.8 / links
    parts = ["[skeleton]", "base_length = 0.0", ""]
    for _ in range(links):
        parts += ["[[skeleton.link]]", f"length = {length!r}", f"mass = {length!r}",
                  f"inertia = {0.1 * length ** 3!r}", f"com = [{length / 2!r}, 0.0]",
                  "limits = [-180.0, 180.0]", ""]
    start = ", ".join(["10.0"] * links)
    goal = ", ".join(["40.0"] + ["-15.0"] * (links - 1))
    parts += ["[initial]", f"q = [{start}]", "", "[task]", 'type = "joint_reaching"',
              f"q_target = [{goal}]", f"duration = {float(duration)!r}",
              'schedule = "minimum_jerk"', "", "[simulator]", "dt = 0.001",
              "enforce_limits = true", "", "[controller]", 'type = "computed_torque"',
              "kp = 200.0", "kd = 30.0", ""]
    return "\n".join(parts)


def run_once(argv):
    """(wall s, cpu s, peak RSS KiB) of one process; stops the benchmark when it fails."""
    with open(os.devnull, "wb") as null:
        t0 = time.perf_counter()
        pid = os.posix_spawn(argv[0], argv, os.environ,
                             file_actions=[(os.POSIX_SPAWN_DUP2, null.fileno(), 1),
                                           (os.POSIX_SPAWN_DUP2, null.fileno(), 2)])
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - t0
    if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
        sys.exit(f"cost-bench: {' '.join(argv)} failed (status {status}); run it by hand")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss


def measure(binary, scenario, out, runs):
    """Medians and ranges of `runs` runs of one scenario (after a warm-up)."""
    argv = [binary, "run", str(scenario), "--no-render", "--quiet", "--out", str(out)]
    run_once(argv)
    samples = [run_once(argv) for _ in range(runs)]
    walls = sorted(s[0] for s in samples)
    cpus = sorted(s[1] for s in samples)
    return {"wall": statistics.median(walls), "wall_range": (walls[0], walls[-1]),
            "cpu": statistics.median(cpus), "rss_kib": max(s[2] for s in samples),
            "log_bytes": (out / "run.sklog.npz").stat().st_size}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("binary")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--durations", default="2,20,200")
    ap.add_argument("--links", default="2,4,7,12")
    a = ap.parse_args()
    binary = os.path.abspath(a.binary)
    start_rss = max(run_once([binary, "--version"])[2] for _ in range(5))
    print(f"cost-bench: {binary}; start-up peak RSS {start_rss / 1024:.1f} MiB; "
          f"median of {a.runs} runs [min-max]; --no-render, dt = 1 ms")
    print(f"{'duration':>9} {'links':>5} {'wall s':>22} {'cpu s':>7} {'µs/sim-s/link':>14} "
          f"{'RSS beyond start':>17} {'log MB':>7}")
    with tempfile.TemporaryDirectory(prefix="skelarm-cost-") as tmp:
        for duration in (float(d) for d in a.durations.split(",")):
            for links in (int(n) for n in a.links.split(",")):
                scenario = Path(tmp) / f"cost_{links}_{duration:g}.toml"
                scenario.write_text(scenario_text(links, duration))
                m = measure(binary, scenario, Path(tmp) / "out", a.runs)
                per = m["cpu"] / duration / links * 1e6
                beyond = (m["rss_kib"] - start_rss) / 1024
                lo, hi = m["wall_range"]
                print(f"{duration:>8g}s {links:>5} {m['wall']:>9.3f} [{lo:.3f}-{hi:.3f}] "
                      f"{m['cpu']:>7.3f} {per:>14.0f} {beyond:>13.1f} MiB "
                      f"{m['log_bytes'] / 1e6:>7.2f}", flush=True)


if __name__ == "__main__":
    main()
