"""Time `skelarm merge` over N synthetic run folders (default 10 000): a 100 x 100 gain grid on reach.toml, every
run folder holding a copy of one real metrics.json, split into 4 shard manifests. Prints the median and spread of
REPEAT merges and the peak RSS of one (GNU time). Usage: merge-bench.py SKELARM [N_SIDE=100] [REPEAT=5]"""
import json
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def make(skelarm, work, side):
    scenario = work / "grid.toml"
    kps = ", ".join(str(100 + i) for i in range(side))
    kds = ", ".join(str(20 + i) for i in range(side))
    base = pathlib.Path(__file__).resolve().parent.parent / "scenarios" / "reach.toml"
    scenario.write_text(base.read_text() + f'\n[sweep]\n"controller.kp" = [{kps}]\n"controller.kd" = [{kds}]\n')
    subprocess.run([skelarm, "run", str(base), "--no-render", "--quiet", "--out", str(work / "one")], check=False)
    metrics = (work / "one" / "metrics.json").read_bytes()
    listing = json.loads(subprocess.run([skelarm, "sweep", str(scenario), "--list", "--json"], check=True,
                                        capture_output=True).stdout)
    out = work / "runs"
    out.mkdir()
    (out / ".skelarm-batch").write_text("")
    shards = 4
    for s in range(shards):
        doc = {k: v for k, v in listing.items() if k != "runs"}
        doc["shard"] = {"index": s, "count": shards}
        doc["runs"] = []
        for r in listing["runs"][s::shards]:
            (out / r["name"]).mkdir()
            (out / r["name"] / "metrics.json").write_bytes(metrics)
            doc["runs"].append(dict(r, folder=r["name"], exit_code=0, passed=True))
        doc["expansion"] = {"source_name": str(scenario), "scenario_text": scenario.read_text(),
                            "sweep_source_name": "", "sweep_text": None}
        (out / f"shard-{s}-of-{shards}.json").write_text(json.dumps(doc, indent=1))
    return out, len(listing["runs"])


def main(skelarm, side=100, repeat=5):
    work = pathlib.Path(tempfile.mkdtemp(prefix="skelarm-merge-bench."))
    try:
        runs, n = make(skelarm, work, side)
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([skelarm, "merge", str(runs), "--out", str(work / "merged"), "--quiet"], check=True)
            times.append(time.perf_counter() - t0)
        peak = subprocess.run(["/usr/bin/time", "-f", "%M", skelarm, "merge", str(runs), "--out", str(work / "merged"),
                               "--quiet"], check=True, capture_output=True, text=True).stderr.split()[-1]
        size = (work / "merged" / "summary.json").stat().st_size
        print(f"merge of {n} run folders: median {statistics.median(times):.2f} s "
              f"(min {min(times):.2f}, max {max(times):.2f}, {repeat} runs); summary.json {size / 1e6:.1f} MB, "
              f"peak RSS {int(peak) / 1024:.0f} MiB")
    finally:
        shutil.rmtree(work)


main(sys.argv[1], *(int(a) for a in sys.argv[2:]))
