#!/usr/bin/env python3
"""Stream bytes at the paper's error levels (a fast loop for codec tuning).

usage: bench/quick_rate.py [extra dmc encode args...]
Prints, per point, N, k, section bytes and stream bpfv beside the paper's
whole-file K_e/S2 rate, and the geometric mean of ours / paper."""
import json, math, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DMC = os.path.join(ROOT, "build/converter/dmc")
DATA = os.path.join(ROOT, "../shared/data")
POINTS = [("horse-gallop", 0.325, 1.070), ("horse-gallop", 0.138, 1.737), ("horse-gallop", 0.018, 4.063),
          ("dance", 0.498, 0.266), ("dance", 0.008, 1.118), ("cow", 0.242, 1.912), ("cow", 0.068, 4.206),
          ("chicken", 0.055, 1.319), ("chicken", 0.017, 1.900)]
extra = sys.argv[1:]
ratios = []
with tempfile.TemporaryDirectory() as tmp:
    for name, err, paper in POINTS:
        out = os.path.join(tmp, "o.glb")
        r = subprocess.run([DMC, "encode", os.path.join(DATA, name + ".glb"), "-o", out, "--error", str(err), "--json"] + extra,
                           capture_output=True, text=True, check=True)
        p = json.loads(r.stdout)["primitives"][0]
        s = p["section_bytes"]
        vf = p["vertices"] * p["frames"]
        bpfv = 8 * p["stream_bytes"] / vf
        ratios.append(bpfv / paper)
        print(f"{name:13s} E={err:<6} N={p['basis_size']:3d} k={p['quant_bits']:5.2f} kg={p['kg_error_pct']:.4f} "
              f"basis={s['basis']:6d} avg={s['average']:5d} flags={s['flags']:5d} res={s['residuals']:7d} "
              f"stream={p['stream_bytes']:7d} {bpfv:.3f} bpfv  paper {paper:.3f}  ratio {bpfv/paper:.3f}  "
              f"t={p['seconds']['pca']+p['seconds']['search']+p['seconds']['final']:.2f}s")
print("geomean ratio %.4f" % math.exp(sum(map(math.log, ratios)) / len(ratios)))
