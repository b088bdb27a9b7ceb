"""Compare two folders of sweep runs: the merged summary.json byte for byte (it holds no wall or creation times),
same run folders (COUNT of them), every metric equal except creation and wall times, every log array equal bit
for bit. Usage: compare_sweep_runs.py WHOLE SHARDED COUNT"""
import json
import pathlib
import sys

import numpy


def without_wall_times(node):
    if isinstance(node, dict):
        return {k: without_wall_times(v) for k, v in node.items() if k not in ("wall_time_s", "created_at")}
    if isinstance(node, list):
        return [without_wall_times(v) for v in node]
    return node


def runs(folder):
    return sorted(p.name for p in pathlib.Path(folder).iterdir() if (p / "run.sklog.npz").exists())


def compare_summaries(whole, sharded, count):
    a = (pathlib.Path(whole) / "summary.json").read_bytes()
    b = (pathlib.Path(sharded) / "summary.json").read_bytes()
    if a != b:
        lines = zip(a.decode().splitlines(), b.decode().splitlines())
        first = next((i for i, (x, y) in enumerate(lines) if x != y), None)
        sys.exit(f"summary.json differs (first at line {first + 1 if first is not None else 'end'})")
    doc = json.loads(a)
    if doc["runs_total"] != count or len(doc["runs"]) != count or doc["counts"]["missing"] != 0:
        sys.exit(f"summary.json: {len(doc['runs'])} of {doc['runs_total']} runs, expected {count}")


def main(whole, sharded, count):
    compare_summaries(whole, sharded, count)
    a, b = runs(whole), runs(sharded)
    if len(a) != count or a != b:
        sys.exit(f"run folders differ: {len(a)} unsharded, {len(b)} sharded, expected {count}")
    for name in a:
        ma = without_wall_times(json.loads((pathlib.Path(whole) / name / "metrics.json").read_text()))
        mb = without_wall_times(json.loads((pathlib.Path(sharded) / name / "metrics.json").read_text()))
        if ma != mb:
            sys.exit(f"{name}: metrics.json differs beyond wall times")
        la = numpy.load(pathlib.Path(whole) / name / "run.sklog.npz")
        lb = numpy.load(pathlib.Path(sharded) / name / "run.sklog.npz")
        if sorted(la.files) != sorted(lb.files):
            sys.exit(f"{name}: the logs have different members")
        for member in la.files:
            x, y = la[member], lb[member]
            if x.dtype.kind == "f" and not numpy.array_equal(x, y):
                sys.exit(f"{name}: {member} differs")
    print(f"{len(a)} runs: summary.json byte-identical, metrics and log arrays equal")


main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
