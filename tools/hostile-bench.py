#!/usr/bin/python3
"""How fast and how small skelarm refuses hostile input (issue 11), as whole processes.

    tools/hostile-bench.py SKELARM [--runs N]        (default 5)

Each case is a file a pull request could bring (a scenario planning millions of frames, a dt
that would need 10^300 steps, two billion ghosts, /dev/zero as a scenario, a zip bomb of 2 MB
that inflates to 2 GB, TOML nested 10 000 levels deep) run under an address-space limit of 512 MB. For each:
the exit code (must be 2), the median wall time of N runs with min-max, and the largest peak
RSS. Then the time from SIGTERM to exit of a long simulation (must be 143). Writes its inputs to a
temporary folder; runs with the standard library and, for the zip bomb, numpy.
"""

import argparse
import io
import os
import signal
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path

LIMIT_BYTES = 512 << 20
PRLIMIT = "/usr/bin/prlimit"  # util-linux
TIME = "/usr/bin/time"  # GNU time (Debian package time)
SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def run_once(argv):
    """(exit code, wall s, peak RSS MiB) of one run under the limit. GNU time reads the peak:
    a child of this interpreter would count the interpreter's pages in its own peak."""
    bounded = [TIME, "-f", "%x %M", "-o", "rusage.txt", PRLIMIT, f"--as={LIMIT_BYTES}", "--"] + argv
    t0 = time.perf_counter()
    pid = os.posix_spawn(TIME, bounded, os.environ,
                         file_actions=[(os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
                                       (os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0)])
    os.waitpid(pid, 0)
    wall = time.perf_counter() - t0
    code, peak_kib = Path("rusage.txt").read_text().split()[-2:]
    return int(code), wall, int(peak_kib) / 1024


def edited_reach(work, name, find, replace):
    text = (SCENARIOS / "reach.toml").read_text()
    if find not in text:
        sys.exit(f"hostile-bench: reach.toml has no '{find}' any more; update the case")
    (work / name).write_text(text.replace(find, replace, 1))
    return name


def zip_bomb(work):
    """A log whose q.npy declares 250e6 float64 (2 GB) of zeros, 2 MB compressed."""
    import numpy as np
    buf = io.BytesIO()
    np.save(buf, np.zeros(10))
    hdr = b"{'descr': '<f8', 'fortran_order': False, 'shape': (250000000,), }"
    hdr = hdr + b" " * (117 - len(hdr)) + b"\n"
    with zipfile.ZipFile(work / "bomb.sklog.npz", "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("time.npy", buf.getvalue())
        with z.open("q.npy", "w", force_zip64=True) as f:
            f.write(b"\x93NUMPY\x01\x00" + len(hdr).to_bytes(2, "little") + hdr)
            chunk = bytes(1 << 20)
            for _ in range(2000):
                f.write(chunk)
    return "bomb.sklog.npz"


def deep_toml(work):
    (work / "deep.toml").write_text("a = " + "[" * 10000 + "]" * 10000 + "\n")
    return "deep.toml"


def cases(work):
    return [
        ("duration = 1e5 (3e6 frames)", ["run", edited_reach(work, "long.toml", "duration = 2.0",
                                                             "duration = 1e5")]),
        ("dt = 1e-300", ["run", edited_reach(work, "tiny_dt.toml", "dt = 0.002 ", "dt = 1e-300 ")]),
        ("dt = 2e-8 (log memory)", ["run", edited_reach(work, "small_dt.toml", "dt = 0.002 ",
                                                        "dt = 2e-8 ")]),
        ("ghosts = 2e9", ["run", edited_reach(work, "ghosts.toml", "ghosts = 5",
                                              "ghosts = 2000000000")]),
        ("run /dev/zero", ["run", "/dev/zero"]),
        ("zip bomb, 2 GB in 2 MB", ["report", zip_bomb(work)]),
        ("TOML nested 10 000 deep", ["run", deep_toml(work)]),
    ]


def signal_latency(binary, work):
    """Seconds from SIGTERM to exit of a simulation that would take minutes, and its exit code."""
    name = edited_reach(work, "sim_long.toml", "duration = 2.0", "duration = 20000.0")
    argv = [binary, "run", name, "--no-render", "--out", "sig", "--max-steps", "1e9"]
    pid = os.posix_spawn(binary, argv, os.environ,
                         file_actions=[(os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
                                       (os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0)])
    time.sleep(0.5)
    sent = time.perf_counter()
    os.kill(pid, signal.SIGTERM)
    _, status = os.waitpid(pid, 0)
    return time.perf_counter() - sent, os.waitstatus_to_exitcode(status)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("skelarm")
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    binary = str(Path(a.skelarm).resolve())
    with tempfile.TemporaryDirectory(prefix="hostile-bench-") as tmp:
        work = Path(tmp)
        print(f"hostile-bench: {a.runs} runs per case under a 512 MB address space; "
              f"load {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
        os.chdir(work)
        for label, args in cases(work):
            runs = [run_once([binary] + args + ["--out", "o"]) for _ in range(a.runs)]
            codes = sorted({r[0] for r in runs})
            walls = sorted(r[1] for r in runs)
            flag = "" if codes == [2] else "   <-- expected exit 2"
            print(f"  {label:30s} exit {codes}  {statistics.median(walls) * 1000:7.1f} ms "
                  f"[{walls[0] * 1000:.1f}-{walls[-1] * 1000:.1f}]  peak {max(r[2] for r in runs):6.1f} MiB"
                  f"{flag}")
        lat = sorted(signal_latency(binary, work) for _ in range(a.runs))
        print(f"  SIGTERM during simulation -> exit {sorted({c for _, c in lat})}: "
              f"{statistics.median([s for s, _ in lat]) * 1000:.1f} ms "
              f"[{lat[0][0] * 1000:.1f}-{lat[-1][0] * 1000:.1f}]")


if __name__ == "__main__":
    main()
