#!/usr/bin/env python3
"""Ablation over the paper's 12 Table 1 points: codec bytes (dmc streams +
Draco buffer, from `dmc info`) of each variant against the paper's K_e/S2
rate, one column per variant, with the KG error of every file checked by
`dmc compare`.

A variant is NAME=DMC[,ARG...]: a dmc build and extra `dmc encode`
arguments, for example
  before=/tmp/old/dmc  now=build/converter/dmc  kl=build/converter/dmc,--cost,length

usage: bench/ablation.py VARIANT... [--data DIR] [--out FILE.md]
Prints the table and writes it as markdown (default out/bench/ablation.md).
"""
import argparse, json, os, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paper_tables import NAMES, read_tsv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("command failed: " + " ".join(cmd) + "\n" + r.stderr)
    return r.stdout


def points(reference):
    return [(NAMES[r["dataset"]], r["kg_error_pct"], float(r["Ke_S2"]))
            for r in read_tsv(os.path.join(reference, "paper-table1.tsv")) if r["dataset"] in NAMES]


def measure(dmc, args, src, err, tmp):
    out = os.path.join(tmp, "a.glb")
    run([dmc, "encode", src, "-o", out, "--error", err, "-q"] + args)
    c = json.loads(run([dmc, "compare", src, out, "--json"]))
    fs = json.loads(run([dmc, "info", out, "--json"]))["file_sections"]
    codec = fs["dmc"] + fs["draco"]
    return {"codec_bytes": codec, "codec_bpfv": 8 * codec / (c["vertices"] * c["frames"]),
            "kg_error_pct": c["kg_error_pct"], "file_bytes": c["bytes"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("variants", nargs="+")
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--reference", default=os.path.join(ROOT, "../shared/reference"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out/bench/ablation.md"))
    a = ap.parse_args()
    if not os.path.isdir(a.data):
        sys.exit(f"{a.data} not found: the standard datasets are needed")
    variants = []
    for v in a.variants:
        name, _, rest = v.partition("=")
        parts = rest.split(",")
        variants.append((name, parts[0], parts[1:]))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, err, paper in points(a.reference):
            src = os.path.join(a.data, name + ".glb")
            cells = []
            for vname, dmc, args in variants:
                m = measure(dmc, args, src, err, tmp)
                if m["kg_error_pct"] > float(err):
                    sys.exit(f"{vname}: {name} at {err}: KG {m['kg_error_pct']} above the target")
                cells.append(m)
            rows.append((name, err, paper, cells))
            print(name, err, " ".join(f"{v[0]}={c['codec_bytes']}({c['codec_bpfv'] / paper:.4f})"
                                      for v, c in zip(variants, cells)), flush=True)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        f.write("Codec bytes (dmc streams + Draco) and, in brackets, the ratio to the paper's K_e/S2 rate.\n\n")
        f.write("| set | E % | paper bpfv | " + " | ".join(v[0] for v in variants) + " |\n")
        f.write("|---|---|---|" + "---|" * len(variants) + "\n")
        for name, err, paper, cells in rows:
            f.write(f"| {name} | {err} | {paper:.3f} | " +
                    " | ".join(f"{c['codec_bytes']} ({c['codec_bpfv'] / paper:.3f})" for c in cells) + " |\n")
        f.write("| mean ratio | | | " + " | ".join(
            f"{sum(r[3][i]['codec_bpfv'] / r[2] for r in rows) / len(rows):.3f}" for i in range(len(variants))) + " |\n")
    print("wrote", a.out)


if __name__ == "__main__":
    main()
