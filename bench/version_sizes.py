#!/usr/bin/env python3
"""Whole-file bytes of two dmc builds at the same settings: the error points
of bench/paper_tables.py (the paper's Table 1 errors) and of
bench/rd_curves.py, for every shipped set, side by side. Used to check that
a bitstream change costs no size (issue 11: at most +1 % at every point).

usage: bench/version_sizes.py --old OLD_DMC --new NEW_DMC [--data DIR] [--out FILE.md]
Both builds must accept `encode --error E --json`; the KG error each file
reaches is read back with the new build's `dmc compare`.
"""
import argparse, json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER = {"dance": [0.498, 0.008, 0.001], "cow": [0.242, 0.068, 0.012],
         "chicken": [0.055, 0.017, 0.006], "horse-gallop": [0.325, 0.138, 0.018]}
RD = [1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("command failed: " + " ".join(cmd) + "\n" + r.stderr)
    return r.stdout


def encode(dmc, src, out, err):
    j = json.loads(run([dmc, "encode", src, "-o", out, "--error", str(err), "--json"]))
    return j["bytes"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--old", required=True)
    ap.add_argument("--new", required=True)
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out/bench/version-sizes.md"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, errs in PAPER.items():
            src = os.path.join(a.data, name + ".glb")
            if not os.path.exists(src):
                print("skipping", name, "(not in", a.data + ")")
                continue
            for err in sorted(set(errs + RD), reverse=True):
                o, n = os.path.join(tmp, "old.glb"), os.path.join(tmp, "new.glb")
                bo, bn = encode(a.old, src, o, err), encode(a.new, src, n, err)
                kg = json.loads(run([a.new, "compare", src, n, "--json"]))["kg_error_pct"]
                src_tag = "paper" if err in errs else "rd"
                rows.append((name, err, src_tag, bo, bn, kg))
                print(f"{name:13s} {err:6.3f} {src_tag:5s} {bo:8d} {bn:8d} {bn / bo:6.4f} kg {kg:.4f}", flush=True)
    lines = ["| set | KG target % | from | old bytes | new bytes | new / old | new KG % |", "|---|---|---|---|---|---|---|"]
    for name, err, tag, bo, bn, kg in rows:
        lines.append(f"| {name} | {err} | {tag} | {bo} | {bn} | {bn / bo:.4f} | {kg:.4f} |")
    worst = max((r[4] / r[3] for r in rows), default=0)
    lines.append("")
    lines.append(f"Largest new / old: {worst:.4f} over {len(rows)} points.")
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    open(a.out, "w").write("\n".join(lines) + "\n")
    print("\n".join(lines[-1:]))
    print("wrote", a.out)


if __name__ == "__main__":
    main()
