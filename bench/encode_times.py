#!/usr/bin/env python3
"""Encode time of each shipped set at the paper's middle error level (rate
search included), and dance at one fixed N and k: the median wall time of
several runs, with the encoder's own split by stage.

usage: bench/encode_times.py [--dmc PATH] [--data DIR] [--runs N]
"""
import argparse, json, os, statistics, subprocess, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SETS = [("horse-gallop", 0.138), ("dance", 0.008), ("cow", 0.068), ("chicken", 0.017)]


def encode(dmc, src, args):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        out = subprocess.run([dmc, "encode", src, "-o", os.path.join(tmp, "o.glb"), "--json"] + args,
                             capture_output=True, text=True, check=True).stdout
        wall = time.perf_counter() - t0
    j = json.loads(out)
    j = j["files"][0] if "files" in j else j
    return wall, j["primitives"][0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dmc", default=os.path.join(ROOT, "build/converter/dmc"))
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    rows = [(n, e, ["--error", str(e)]) for n, e in SETS]
    rows.append(("dance", "fixed N=45 k=5.94", ["--basis", "45", "--bits", "5.94"]))
    print("| set | setting | wall s (median of %d) | plan: PCA s | plan: search s | Draco s | final: PCA s | "
          "final: search s | final: exact encodes s | exact encodes |" % a.runs)
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, label, args in rows:
        src = os.path.join(a.data, name + ".glb")
        if not os.path.exists(src):
            continue
        runs = [encode(a.dmc, src, args) for _ in range(a.runs)]
        walls = [w for w, _ in runs]
        mid = sorted(runs, key=lambda r: r[0])[len(runs) // 2][1]
        s = mid["seconds"]
        print(f"| {name} | {label} | {statistics.median(walls):.2f} | {s['plan_pca']:.2f} | {s['plan_search']:.2f} | "
              f"{s['draco']:.2f} | {s['pca']:.2f} | {s['search']:.2f} | {s['final']:.2f} | {mid['exact_encodes']} |")


if __name__ == "__main__":
    main()
