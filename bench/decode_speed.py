#!/usr/bin/env python3
"""Decoder speed of bitstream 1.0 against the current one, beside meshopt,
in one process per set: the README's "Decoder speed" table.

For each shipped set, at the paper's middle error level and at the default
0.05 %: a 1.0 file (made by --old-dmc, a converter of bitstream 1.0), the
current build's file, and gltfpack's file (`-cc -af 0 -vp B`); then
`dmc bench OLD NEW --meshopt GLTFPACK --runs R --json` is run --repeats
times and the median of the medians is reported, with the stage split.

usage: bench/decode_speed.py --old-dmc PATH [--dmc PATH] [--runs 21] [--repeats 3] [--out FILE.md]
"""
import argparse, json, os, statistics, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Middle level of the paper's Table 1, and gltfpack's position bits as in the README.
SETS = {"horse-gallop": (0.138, 12), "dance": (0.008, 16), "cow": (0.068, 14), "chicken": (0.017, 16)}
STAGES = ["basis", "traversal", "entropy", "prediction", "reconstruction"]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("command failed: " + " ".join(cmd) + "\n" + r.stderr)
    return r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--old-dmc", required=True)
    ap.add_argument("--dmc", default=os.path.join(ROOT, "build/converter/dmc"))
    ap.add_argument("--gltfpack", default=os.path.join(ROOT, "viewer-sample/node_modules/.bin/gltfpack"))
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--runs", type=int, default=21)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(ROOT, "out/bench/decode-speed.md"))
    a = ap.parse_args()
    head = "| set | level | N | 1.0 ms | 1.0 MB/s | 2.0 ms | 2.0 MB/s | 2.0 / 1.0 time | meshopt ms | 2.0 / meshopt time |"
    split = "| set | level | version | " + " | ".join(STAGES) + " |"
    rows, srows = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name, (mid, bits) in SETS.items():
            src = os.path.join(a.data, name + ".glb")
            if not os.path.exists(src):
                print("skipping", name)
                continue
            gp = os.path.join(tmp, name + "-gp.glb")
            run([a.gltfpack, "-i", src, "-o", gp, "-cc", "-af", "0", "-vp", str(bits)])
            for level in (mid, 0.05):
                old, new = os.path.join(tmp, "old.glb"), os.path.join(tmp, "new.glb")
                run([a.old_dmc, "encode", src, "-o", old, "--error", str(level), "-q"])
                run([a.dmc, "encode", src, "-o", new, "--error", str(level), "-q"])
                reps = [json.loads(run([a.dmc, "bench", old, new, "--meshopt", gp, "--runs", str(a.runs), "--json"]))
                        for _ in range(a.repeats)]
                med = lambda f: statistics.median(f(r) for r in reps)
                o_ms = med(lambda r: r["files"][0]["decode_ms"])
                n_ms = med(lambda r: r["files"][1]["decode_ms"])
                m_ms = med(lambda r: r["meshopt"]["decode_ms"])
                out_bytes = reps[0]["files"][1]["output_bytes"]
                info = json.loads(run([a.dmc, "info", new, "--json"]))
                n = info["primitives"][0]["basis_size"]
                rows.append(f"| {name} | {level} | {n} | {o_ms:.2f} | {out_bytes / o_ms / 1e3:.0f} | {n_ms:.2f} | "
                            f"{out_bytes / n_ms / 1e3:.0f} | {n_ms / o_ms:.2f} | {m_ms:.2f} | {n_ms / m_ms:.1f} |")
                for k, label in ((0, "1.0"), (1, "2.0")):
                    st = [med(lambda r, s=s: r["files"][k]["stages_ms"][s]) for s in STAGES]
                    srows.append(f"| {name} | {level} | {label} | " + " | ".join(f"{x:.2f}" for x in st) + " |")
                print(rows[-1], flush=True)
    text = "\n".join([head, "|" + "---|" * 10] + rows + ["", split, "|" + "---|" * (3 + len(STAGES))] + srows) + "\n"
    text += f"\n`dmc bench OLD NEW --meshopt GLTFPACK --runs {a.runs}`, median of {a.repeats} runs' medians, one core.\n"
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    open(a.out, "w").write(text)
    print(text)


if __name__ == "__main__":
    main()
