"""Figures of `skelarm sweep` (issue 15), each the median of REPEAT runs with its min and max:

1. expanding and listing a 100 000-run sweep (a 100 x 1000 gain grid on reach.toml), as text and as --json;
2. a shard's overhead per run beyond the run itself: `sweep --shard 0/1 --jobs 1 --no-render` of K runs of a tiny
   scenario (reach.toml cut to 0.05 s) minus the process start and expansion (`sweep --list` of the same sweep)
   minus the runs' own load + simulate wall times (each run's metrics.json), over K. What is left is everything
   the sweep does per run besides loading and simulating: writing its log, metrics.json, junit.xml,
   report.html and scenario.toml, and the manifest and merge. Also the same K runs as K `skelarm run`
   processes, for comparison;
3. `sweep --jobs 1` against `--jobs 2` (the speed-up on this machine's cores), rendered (reach.toml, frames and
   pictures) and --no-render (reach.toml stretched to 20 s).

The shard overhead is also given as CPU time (user + sys) per run of the whole shard, the runs included: on a busy
machine the wall times include waiting for a core, and the CPU time bounds the overhead regardless.

Usage: [SWEEP_BENCH_ONLY=list|overhead|speedup] sweep-bench.py SKELARM [REPEAT=5] [K=40] [RENDERED_RUNS=4]
[PLAIN_RUNS=8]"""
import json
import os
import pathlib
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

BASE = pathlib.Path(__file__).resolve().parent.parent / "scenarios" / "reach.toml"


def scenario(work, name, sweep, duration=None):
    """reach.toml with `sweep` lines under [sweep] and, when given, another task duration."""
    text = BASE.read_text()
    if duration is not None:
        text = re.sub(r"(?m)^duration = [0-9.]+", f"duration = {duration}", text, count=1)
    path = work / f"{name}.toml"
    path.write_text(text + "\n[sweep]\n" + sweep + "\n")
    return path


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(args, cpu=None, **kw):
    """Wall time of one command; its CPU time (user + sys) is appended to `cpu` when given."""
    c0, t0 = children_cpu(), time.perf_counter()
    r = subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kw)
    elapsed = time.perf_counter() - t0
    if cpu is not None:
        cpu.append(children_cpu() - c0)
    if r.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(map(str, args))}: exit {r.returncode}")
    return elapsed


def spread(values, unit="s", scale=1.0, digits=2):
    v = [x * scale for x in values]
    return (f"median {statistics.median(v):.{digits}f} {unit} (min {min(v):.{digits}f}, "
            f"max {max(v):.{digits}f}, {len(v)} runs)")


def listing(skelarm, work, repeat):
    s = scenario(work, "big", '"controller.kp" = { from = 100, to = 400, count = 100 }\n'
                              '"controller.kd" = { from = 10, to = 50, count = 1000 }')
    text = [timed([skelarm, "sweep", s, "--list"]) for _ in range(repeat)]
    js = [timed([skelarm, "sweep", s, "--list", "--json"]) for _ in range(repeat)]
    print(f"list 100 000 runs: {spread(text)}; --json: {spread(js)}")


def run_wall(folder):
    w = json.loads((folder / "metrics.json").read_text())["context"]["wall_time_s"]
    return w.get("load", 0.0) + w.get("simulate", 0.0)


def overhead(skelarm, work, repeat, k):
    s = scenario(work, "tiny", f'"controller.kp" = {{ from = 100, to = 400, count = {k} }}', duration=0.05)
    per_run, per_process, cpu_per_run = [], [], []
    for i in range(repeat):
        out = work / f"tiny-{i}"
        start_cpu, total_cpu = [], []
        start = timed([skelarm, "sweep", s, "--list"], start_cpu)
        total = timed([skelarm, "sweep", s, "--shard", "0/1", "--jobs", "1", "--no-render", "--quiet",
                       "--out", out], total_cpu)
        runs = sum(run_wall(p) for p in out.iterdir() if (p / "metrics.json").exists())
        per_run.append((total - start - runs) / k)
        # CPU time of everything per run, the runs themselves included: a bound on the overhead
        # that a busy machine does not inflate (wall time there includes waiting for a core).
        cpu_per_run.append((total_cpu[0] - start_cpu[0]) / k)
        single = BASE.read_text().replace("duration = 2.0", "duration = 0.05", 1)
        one = work / "one.toml"
        one.write_text(single)
        t = sum(timed([skelarm, "run", one, "--no-render", "--quiet", "--out", work / f"one-{i}-{j}"])
                for j in range(k))
        per_process.append(t / k)
        shutil.rmtree(out)
    print(f"shard overhead per run beyond load + simulate (K = {k}, 0.05 s runs): "
          f"{spread(per_run, 'ms', 1e3, 1)}; CPU time (user + sys) per run, the run included: "
          f"{spread(cpu_per_run, 'ms', 1e3, 2)}; one `skelarm run` process per run instead: "
          f"{spread(per_process, 'ms', 1e3, 1)} per run")


def speedup(skelarm, work, repeat, runs, render):
    name = "rendered" if render else "plain"
    s = scenario(work, name, f'"controller.kp" = {{ from = 100, to = 400, count = {runs} }}',
                 duration=None if render else 20.0)
    flags = [] if render else ["--no-render"]
    one, two = [], []
    for i in range(repeat):
        for jobs, into in ((1, one), (2, two)):
            out = work / f"{name}-{jobs}-{i}"
            into.append(timed([skelarm, "sweep", s, "--jobs", str(jobs), "--quiet", "--out", out, *flags]))
            shutil.rmtree(out)
    ratios = [a / b for a, b in zip(one, two)]
    what = f"{runs} runs of reach.toml" + (" rendered" if render else ", 20 s, --no-render")
    print(f"{what}: --jobs 1 {spread(one)}, --jobs 2 {spread(two)}; speed-up {spread(ratios, 'x', 1.0)}")


def main(skelarm, repeat=5, k=40, rendered_runs=4, plain_runs=8):
    """SWEEP_BENCH_ONLY=list|overhead|speedup runs one of the figures."""
    only = os.environ.get("SWEEP_BENCH_ONLY", "")
    work = pathlib.Path(tempfile.mkdtemp(prefix="skelarm-sweep-bench."))
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start")
    try:
        if only in ("", "list"):
            listing(skelarm, work, repeat)
        if only in ("", "overhead"):
            overhead(skelarm, work, repeat, k)
        if only in ("", "speedup"):
            speedup(skelarm, work, repeat, plain_runs, render=False)
            speedup(skelarm, work, repeat, rendered_runs, render=True)
    finally:
        shutil.rmtree(work)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


main(sys.argv[1], *(int(a) for a in sys.argv[2:]))
