#!/usr/bin/python3
"""Whole-process start-up of two skelarm binaries side by side (issue 12, item 1).

    tools/startup-bench.py OLD_BINARY NEW_BINARY [--runs N]      (N >= 20, default 30)

Times `--version`, `run scenarios/reach.toml --no-render`, `inspect` and `ik` as whole
processes: N paired runs per command after one warm-up each, old and new alternating which goes
first. Each run is posix_spawn + wait4, so wall time covers exec to exit and the CPU time
(user + system, from the kernel's rusage of the child) is the process's own; on a loaded
machine the CPU time is the steadier figure. Prints per command and binary the median with the
25-75 % range and min-max, the median of the per-pair wall ratios old/new, the goal, and for
the reach run the ratio to the Python implementation's 0.93 s (issue 12); first, as a floor,
the wall time of /bin/true. Standard library only.
"""

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

PYTHON_REACH_S = 0.93  # the Python implementation's `run reach --no-render` (issue 12)


def run_once(binary, args):
    """(wall s, cpu s) of one run; stops the benchmark when the command fails."""
    argv = [binary] + args
    with open(os.devnull, "wb") as null:
        t0 = time.perf_counter()
        pid = os.posix_spawn(binary, argv, os.environ,
                             file_actions=[(os.POSIX_SPAWN_DUP2, null.fileno(), 1),
                                           (os.POSIX_SPAWN_DUP2, null.fileno(), 2)])
        _, status, usage = os.wait4(pid, 0)
        wall = time.perf_counter() - t0
    if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
        sys.exit(f"startup-bench: {' '.join(argv)} failed (status {status}); run it by hand")
    return wall, usage.ru_utime + usage.ru_stime


def spread(values_s):
    """'median [p25-p75, min-max]' in ms."""
    ms = sorted(v * 1000 for v in values_s)
    q1, median, q3 = statistics.quantiles(ms, n=4, method="inclusive")
    return f"{median:7.2f} [{q1:.2f}-{q3:.2f}, {ms[0]:.2f}-{ms[-1]:.2f}]"


def bench(old, new, label, goal_ms, args_for, runs):
    """Paired runs of one command; args_for(tag) gives the arguments ('old'/'new' out dirs)."""
    samples = {"old": [], "new": []}
    binaries = {"old": old, "new": new}
    for tag in ("old", "new"):
        run_once(binaries[tag], args_for(tag))
    for i in range(runs):
        order = ("old", "new") if i % 2 == 0 else ("new", "old")
        for tag in order:
            samples[tag].append(run_once(binaries[tag], args_for(tag)))
    wall = {tag: [w for w, _ in s] for tag, s in samples.items()}
    cpu = {tag: [c for _, c in s] for tag, s in samples.items()}
    ratio = statistics.median(o / n for o, n in zip(wall["old"], wall["new"]))
    new_median_ms = statistics.median(wall["new"]) * 1000
    verdict = "met" if new_median_ms <= goal_ms else "MISSED"
    print(f"{label}")
    for tag in ("old", "new"):
        print(f"  {tag}  wall {spread(wall[tag])} ms   cpu {spread(cpu[tag])} ms")
    print(f"  old/new wall {ratio:.1f}x (median of pairs); goal new <= {goal_ms} ms: {verdict}")
    return {tag: statistics.median(wall[tag]) for tag in wall}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--runs", type=int, default=30)
    opts = parser.parse_args()
    if opts.runs < 20:
        parser.error(f"--runs must be at least 20, got {opts.runs}")
    old, new = (os.path.abspath(b) for b in (opts.old, opts.new))
    for b in (old, new):
        if not os.access(b, os.X_OK):
            parser.error(f"{b} is not an executable")
    scenario = str(Path(__file__).resolve().parent.parent / "scenarios" / "reach.toml")
    load = open("/proc/loadavg").read().split()[:3]
    print(f"startup-bench: {opts.runs} paired runs; median [25-75 %, min-max] per run")
    print(f"  old: {old}\n  new: {new}\n  machine: {os.cpu_count()} cores, load {' '.join(load)}")
    with tempfile.TemporaryDirectory(prefix="startup-bench-") as work:
        commands = [
            ("--version", 3, lambda tag: ["--version"]),
            ("run reach.toml --no-render", 5,
             lambda tag: ["run", scenario, "--no-render", "--out", f"{work}/{tag}"]),
            ("inspect", 3,
             lambda tag: ["inspect", scenario, "--q=0.3,0.5", "--dq=0.1,0.2", "--tau=1,1"]),
            ("ik", 3, lambda tag: ["ik", scenario, "--target=0.55,1.21"]),
        ]
        floor = [run_once("/bin/true", [])[0] for _ in range(opts.runs)]
        print(f"floor: /bin/true wall {spread(floor)} ms (what any process costs here now)")
        for label, goal_ms, args_for in commands:
            medians = bench(old, new, label, goal_ms, args_for, opts.runs)
            if label.startswith("run reach"):
                print(f"  Python implementation {PYTHON_REACH_S * 1000:.0f} ms: "
                      f"old {PYTHON_REACH_S / medians['old']:.0f}x, "
                      f"new {PYTHON_REACH_S / medians['new']:.0f}x faster (goal >= 180x)")


if __name__ == "__main__":
    main()
