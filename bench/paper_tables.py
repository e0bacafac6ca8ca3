#!/usr/bin/env python3
"""Regenerates the paper's Tables 1 and 2 with dmc, beside the published figures.

For every shipped dataset and each of the paper's three KG errors E:
  1. `dmc encode --error E` (s2, entropy cost) picks N and k;
  2. with that N and k fixed, every strategy s0..s3 x cost length/entropy is
     encoded, and its section sizes and whole-file bpfv are recorded;
  3. Table 2: bits of flags + residuals, in megabits (the paper's unit, see
     ../shared/reference/README.md), and the s2/entropy gain over s0 against
     0.7 x the paper's residuals_gain_pct;
  4. Table 1: whole-file bpfv of the --error run (everything in the GLB:
     JSON, Draco base, dmc streams) against 1.10 x the paper's K_e/S2 rate,
     and the KG error reported by `dmc compare`;
  5. Table 1, codec bytes: the dmc streams plus the Draco buffer (`dmc info`
     file_sections), the paper's own measure (it has no glTF container),
     against 0.85 x the paper's K_e/S2 rate, the whole-file bpfv beside.

usage: bench/paper_tables.py [--dmc PATH] [--data DIR] [--out DIR] [--quick | --table1]
Writes paper-tables.md and paper-tables.json to --out (default out/bench).
This is a benchmark, not a test: it takes several minutes.
"""
import argparse, json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAMES = {"Chicken": "chicken", "Cow": "cow", "Dance": "dance", "Horse": "horse-gallop"}
COMBOS = [(s, c) for s in ("s0", "s1", "s2", "s3") for c in ("length", "entropy")]


def read_tsv(path):
    rows = []
    header = None
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        cells = line.rstrip("\n").split("\t")
        if header is None:
            header = cells
            continue
        rows.append(dict(zip(header, cells)))
    return rows


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("command failed: " + " ".join(cmd) + "\n" + r.stderr)
    return r.stdout


def encode(dmc, src, out, args):
    j = json.loads(run([dmc, "encode", src, "-o", out, "--json"] + args))
    c = json.loads(run([dmc, "compare", src, out, "--json"]))
    return j, c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dmc", default=os.path.join(ROOT, "build/converter/dmc"))
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--reference", default=os.path.join(ROOT, "../shared/reference"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out/bench"))
    ap.add_argument("--quick", action="store_true", help="s0 and s2/entropy only")
    ap.add_argument("--table1", action="store_true", help="Table 1 only (no strategy/cost combinations)")
    a = ap.parse_args()
    if not os.path.isdir(a.data):
        sys.exit(f"{a.data} not found: the standard datasets are needed")
    t1 = {(r["dataset"], r["kg_error_pct"]): r for r in read_tsv(os.path.join(a.reference, "paper-table1.tsv"))}
    t2 = {(r["dataset"], r["kg_error_pct"]): r for r in read_tsv(os.path.join(a.reference, "paper-table2.tsv"))}
    combos = [("s0", "entropy"), ("s2", "entropy")] if a.quick else COMBOS
    os.makedirs(a.out, exist_ok=True)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "o.glb")
        for (dataset, err), r1 in t1.items():
            if dataset not in NAMES:
                continue
            src = os.path.join(a.data, NAMES[dataset] + ".glb")
            j, c = encode(a.dmc, src, out, ["--error", err])
            p = j["primitives"][0]
            n, k = p["basis_size"], p["quant_bits"]
            row = {"dataset": NAMES[dataset], "E": float(err), "N": n, "k": k, "kg_error_pct": c["kg_error_pct"],
                   "encoder_kg_error_pct": p["kg_error_pct"], "bpfv": c["bpfv"], "bytes": c["bytes"],
                   "draco_bytes": p["draco_bytes"], "stream_bytes": p["stream_bytes"],
                   "paper_t1": float(r1["Ke_S2"]), "paper_t1_s0": float(r1["S0"]), "combos": {}}
            vf = c["vertices"] * c["frames"]
            fs = json.loads(run([a.dmc, "info", out, "--json"]))["file_sections"]
            row["codec_bytes"] = fs["dmc"] + fs["draco"]
            row["codec_bpfv"] = 8 * row["codec_bytes"] / vf
            if a.table1:
                results.append(row)
                print(f"{row['dataset']:13s} E={err:<6} N={n:3d} k={k:5.2f} KG={row['kg_error_pct']:.4f} "
                      f"codec bpfv={row['codec_bpfv']:.3f} ratio={row['codec_bpfv'] / row['paper_t1']:.3f} "
                      f"file bpfv={row['bpfv']:.3f}", flush=True)
                continue
            for s, cost in combos:
                jj, cc = encode(a.dmc, src, out, ["--bits", str(k), "--basis", str(n), "--strategy", s, "--cost", cost])
                pp = jj["primitives"][0]
                sec = pp["section_bytes"]
                row["combos"][f"{s}/{cost}"] = {"sections": sec, "bpfv": cc["bpfv"], "kg_error_pct": cc["kg_error_pct"],
                                                "feature_mbit": 8 * (sec["flags"] + sec["residuals"]) / 1e6}
            r2 = t2[(dataset, err)]
            s0 = row["combos"]["s0/entropy" if a.quick else "s0/length"]["feature_mbit"]
            s2 = row["combos"]["s2/entropy"]["feature_mbit"]
            row["gain_pct"] = 100 * (1 - s2 / s0)
            row["paper_gain_pct"] = float(r2["residuals_gain_pct"])
            row["paper_t2"] = {key: float(r2[key]) for key in ("S0", "Kl_S1", "Kl_S2", "Kl_S3", "Ke_S1", "Ke_S2", "Ke_S3")}
            results.append(row)
            print(f"{row['dataset']:13s} E={err:<6} N={n:3d} k={k:5.2f} KG={row['kg_error_pct']:.4f} "
                  f"bpfv={row['bpfv']:.3f} paper={row['paper_t1']:.3f} ratio={row['bpfv'] / row['paper_t1']:.3f} "
                  f"gain={row['gain_pct']:.1f}% (need {0.7 * row['paper_gain_pct']:.1f}%)", flush=True)
    json.dump(results, open(os.path.join(a.out, "paper-tables.json"), "w"), indent=1)
    with open(os.path.join(a.out, "paper-tables.md"), "w") as f:
        f.write("## Table 1, codec bytes (dmc streams + Draco buffer), `dmc encode --error E`\n\n")
        f.write("| set | E % | KG % (dmc compare) | N | k | codec bytes | codec bpfv | paper Ke/S2 | ratio | <= 0.85 | file bpfv |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in results:
            ratio = r["codec_bpfv"] / r["paper_t1"]
            f.write(f"| {r['dataset']} | {r['E']} | {r['kg_error_pct']:.4f} | {r['N']} | {r['k']:.2f} | {r['codec_bytes']} | "
                    f"{r['codec_bpfv']:.3f} | {r['paper_t1']:.3f} | {ratio:.3f} | "
                    f"{'yes' if ratio <= 0.85 and r['kg_error_pct'] <= r['E'] else 'NO'} | {r['bpfv']:.3f} |\n")
        if a.table1:
            print("wrote", os.path.join(a.out, "paper-tables.md"))
            return
        f.write("\n## Table 2: feature-vector data (flags + residuals), Mbit, at the N and k of the s2/entropy run\n\n")
        f.write("| set | E % | N | k | " + " | ".join(f"{s}/{c}" for s, c in combos) +
                " | paper S0 | paper Ke/S2 | gain s2/entropy vs s0 | 0.7 x paper gain | ok |\n")
        f.write("|" + "---|" * (8 + len(combos)) + "\n")
        for r in results:
            cells = " | ".join(f"{r['combos'][f'{s}/{c}']['feature_mbit']:.3f}" for s, c in combos)
            need = 0.7 * r["paper_gain_pct"]
            f.write(f"| {r['dataset']} | {r['E']} | {r['N']} | {r['k']:.2f} | {cells} | {r['paper_t2']['S0']:.3f} | "
                    f"{r['paper_t2']['Ke_S2']:.3f} | {r['gain_pct']:.1f}% | {need:.1f}% | "
                    f"{'yes' if r['gain_pct'] >= need else 'NO'} |\n")
        f.write("\n## Table 2 detail: section bytes (header, average, basis, flags, residuals) and whole-file bpfv\n\n")
        f.write("| set | E % | combo | header | average | basis | flags | residuals | file bpfv |\n|---|---|---|---|---|---|---|---|---|\n")
        for r in results:
            for s, c in combos:
                x = r["combos"][f"{s}/{c}"]
                sec = x["sections"]
                f.write(f"| {r['dataset']} | {r['E']} | {s}/{c} | {sec['header']} | {sec['average']} | {sec['basis']} | "
                        f"{sec['flags']} | {sec['residuals']} | {x['bpfv']:.3f} |\n")
        f.write("\n## Table 1: whole file (GLB with JSON, Draco base, dmc stream), `dmc encode --error E`\n\n")
        f.write("| set | E % | KG % (dmc compare) | N | k | Draco bytes | dmc bytes | file bytes | bpfv | paper Ke/S2 | ratio | <= 1.10 |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in results:
            ratio = r["bpfv"] / r["paper_t1"]
            f.write(f"| {r['dataset']} | {r['E']} | {r['kg_error_pct']:.4f} | {r['N']} | {r['k']:.2f} | {r['draco_bytes']} | "
                    f"{r['stream_bytes']} | {r['bytes']} | {r['bpfv']:.3f} | {r['paper_t1']:.3f} | {ratio:.3f} | "
                    f"{'yes' if ratio <= 1.10 and r['kg_error_pct'] <= r['E'] else 'NO'} |\n")
    print("wrote", os.path.join(a.out, "paper-tables.md"))


if __name__ == "__main__":
    main()
