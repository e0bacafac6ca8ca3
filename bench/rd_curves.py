#!/usr/bin/env python3
"""Rate-distortion curves of dmc against gltfpack (and brotli on its output),
with the paper's points, like the paper's Figs. 4 to 6.

For each dataset: dmc at several KG errors (`dmc encode --error E`), and
gltfpack with meshopt compression at several position precisions
(`gltfpack -cc -af 0 -vp B`; without -af 0 it resamples the frame
animation), both measured by `dmc compare` (world space, vertices matched
by trajectory), and gltfpack's output also after `brotli -q 11`. For every
dmc point the smallest gltfpack file with equal or lower KG error is found,
and the ratio of sizes reported (the goal: at most 1/5). Each dmc point
also gets its codec bytes (dmc streams + Draco buffer, from `dmc info`),
the paper's measure; `--before OLD_DMC` adds an older build's curves (whole
file and codec bytes) to every plot, to show what a change moved.

usage: bench/rd_curves.py [--out DIR] [--before OLD_DMC]
       (writes rd-curves.md, rd-curves.json and rd-<set>.png)
Needs: the dmc build, npm packages in viewer-sample/ (gltfpack), brotli, python3-matplotlib.
"""
import argparse, json, os, shutil, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SETS = {"horse-gallop": "Horse", "dance": "Dance", "cow": "Cow", "chicken": "Chicken"}
DMC_ERRORS = [1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002]
GLTFPACK_BITS = [6, 8, 10, 11, 12, 13, 14, 15, 16]


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(" ".join(cmd) + ": " + r.stderr.strip())
    return r.stdout


def compare(dmc, orig, cand):
    return json.loads(run([dmc, "compare", orig, cand, "--json"]))


def codec_bytes(dmc, path):
    fs = json.loads(run([dmc, "info", path, "--json"]))["file_sections"]
    return fs["dmc"] + fs["draco"]


def dmc_curve(dmc, src, errors, tmp, name, label):
    pts = []
    for e in errors:
        out = os.path.join(tmp, "d.glb")
        run([dmc, "encode", src, "-o", out, "--error", str(e), "-q"])
        c = compare(dmc, src, out)
        vf = c["vertices"] * c["frames"]
        codec = codec_bytes(dmc, out)
        pts.append({"target": e, "kg": c["kg_error_pct"], "bytes": c["bytes"], "bpfv": c["bpfv"],
                    "codec_bytes": codec, "codec_bpfv": 8 * codec / vf})
        print(f"{name} {label} E={e}: KG {c['kg_error_pct']:.4f}% {c['bytes']} bytes {c['bpfv']:.3f} bpfv, "
              f"codec {codec} bytes", flush=True)
    return pts


def paper_marks(ax, r):
    ax.plot([e for e, _ in r["paper"]], [b for _, b in r["paper"]], "k*", markersize=11, label="Vasa 2011, K_e/S2")
    ax.plot([e for e, _ in r["paper"]], [0.85 * b for _, b in r["paper"]], "k_", markersize=14, mew=2,
            label="0.85 x Vasa 2011")


def finish_axes(ax, ylabel, title, legend_size):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=legend_size)


def plot_before_after(plt, name, r, path):
    """dmc's codec bytes only, before and after, against the paper's points:
    the scale at which a change of a few per cent shows."""
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    ax.plot([p["kg"] for p in r["before"]], [p["codec_bpfv"] for p in r["before"]], "o:", color="C7", label="before")
    ax.plot([p["kg"] for p in r["dmc"]], [p["codec_bpfv"] for p in r["dmc"]], "o-", color="C3", label="after")
    paper_marks(ax, r)
    finish_axes(ax, "codec bits per frame and vertex", f"{name}: dmc streams + Draco buffer, before and after", 8)
    ax2.plot([p["kg"] for p in r["dmc"]],
             [p["codec_bytes"] / q["codec_bytes"] for p, q in zip(r["dmc"], r["before"])], "o-", color="C3")
    ax2.axhline(1.0, color="k", lw=0.8)
    ax2.set_xscale("log")
    ax2.set_xlabel("KG error (%) (target of each encode)")
    ax2.set_ylabel("after / before")
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def paper_points(reference, dataset):
    pts = []
    for line in open(os.path.join(reference, "paper-table1.tsv")):
        if line.startswith("#") or line.startswith("dataset"):
            continue
        c = line.split("\t")
        if c[0] == dataset:
            pts.append((float(c[1]), float(c[7])))
    return pts


def plot_all(results, out):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        for name, r in results.items():
            fig, ax = plt.subplots(figsize=(6.4, 4.4))
            ax.plot([p["kg"] for p in r["dmc"]], [p["bpfv"] for p in r["dmc"]], "o-", color="C0", label="dmc (whole GLB)")
            ax.plot([p["kg"] for p in r["dmc"]], [p["codec_bpfv"] for p in r["dmc"]], "o-", color="C3",
                    label="dmc codec bytes (streams + Draco)")
            if r["before"]:
                ax.plot([p["kg"] for p in r["before"]], [p["bpfv"] for p in r["before"]], "o:", color="C0", alpha=0.5,
                        label="before (whole GLB)")
                ax.plot([p["kg"] for p in r["before"]], [p["codec_bpfv"] for p in r["before"]], "o:", color="C3",
                        alpha=0.5, label="before (codec bytes)")
            ax.plot([g["kg"] for g in r["gltfpack"]], [g["bpfv"] for g in r["gltfpack"]], "s--", label="gltfpack -cc")
            ax.plot([g["kg"] for g in r["gltfpack"]], [g["brotli_bpfv"] for g in r["gltfpack"]], "^--",
                    label="gltfpack -cc + brotli -q 11")
            paper_marks(ax, r)
            ax.set_xlabel("KG error (%)")
            finish_axes(ax, "rate (bits per frame and vertex)", f"{name}: rate-distortion", 7)
            fig.tight_layout()
            fig.savefig(os.path.join(out, f"rd-{name}.png"), dpi=110)
            plt.close(fig)
            if r["before"]:
                plot_before_after(plt, name, r, os.path.join(out, f"rd-{name}-codec.png"))
    except ImportError:
        print("matplotlib not available: no plots")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dmc", default=os.path.join(ROOT, "build/converter/dmc"))
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--reference", default=os.path.join(ROOT, "../shared/reference"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out/bench"))
    ap.add_argument("--gltfpack", default=os.path.join(ROOT, "viewer-sample/node_modules/.bin/gltfpack"))
    ap.add_argument("--before", help="an older dmc build whose curves are drawn beside")
    ap.add_argument("--plot", metavar="RD_CURVES_JSON", help="only redraw the plots of an earlier run")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if a.plot:
        return plot_all(json.load(open(a.plot)), a.out)
    if not shutil.which("brotli"):
        sys.exit("brotli not found (apt-get install brotli)")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, paper_name in SETS.items():
            src = os.path.join(a.data, name + ".glb")
            if not os.path.exists(src):
                print("skip", name, "(not present)")
                continue
            errors = sorted(set(DMC_ERRORS + [e for e, _ in paper_points(a.reference, paper_name)]), reverse=True)
            gp_pts = []
            dmc_pts = dmc_curve(a.dmc, src, errors, tmp, name, "dmc")
            before = dmc_curve(a.before, src, errors, tmp, name, "before") if a.before else []
            vf = None
            for b in GLTFPACK_BITS:
                out = os.path.join(tmp, "g.glb")
                run([a.gltfpack, "-i", src, "-o", out, "-cc", "-af", "0", "-vp", str(b)])
                c = compare(a.dmc, src, out)
                vf = c["vertices"] * c["frames"]
                br = out + ".br"
                run(["brotli", "-q", "11", "-f", "-o", br, out])
                nb = os.path.getsize(br)
                gp_pts.append({"bits": b, "kg": c["kg_error_pct"], "bytes": c["bytes"], "brotli_bytes": nb,
                               "bpfv": c["bpfv"], "brotli_bpfv": 8 * nb / vf})
                print(f"{name} gltfpack -vp {b}: KG {c['kg_error_pct']:.4f}% {c['bytes']} bytes, brotli {nb}", flush=True)
            for p in dmc_pts:
                ok = [g for g in gp_pts if g["kg"] <= p["kg"]]
                if ok:
                    best = min(ok, key=lambda g: g["brotli_bytes"])
                    p["gltfpack_bits"] = best["bits"]
                    p["gltfpack_kg"] = best["kg"]
                    p["gltfpack_brotli_bytes"] = best["brotli_bytes"]
                    p["gltfpack_bytes"] = min(g["bytes"] for g in ok)
                    p["ratio_vs_brotli"] = p["bytes"] / best["brotli_bytes"]
            results[name] = {"dmc": dmc_pts, "before": before, "gltfpack": gp_pts,
                             "paper": paper_points(a.reference, paper_name)}
    json.dump(results, open(os.path.join(a.out, "rd-curves.json"), "w"), indent=1)
    with open(os.path.join(a.out, "rd-curves.md"), "w") as f:
        f.write("| set | dmc target E % | dmc KG % | dmc bytes | dmc bpfv | codec bytes | before: codec bytes | gltfpack -vp (KG <= dmc) | its KG % | gltfpack bytes | +brotli bytes | dmc / (gltfpack+brotli) | <= 1/5 |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for name, r in results.items():
            for i, p in enumerate(r["dmc"]):
                old = str(r["before"][i]["codec_bytes"]) if r["before"] else ""
                head = f"| {name} | {p['target']} | {p['kg']:.4f} | {p['bytes']} | {p['bpfv']:.3f} | {p['codec_bytes']} | {old} "
                if "ratio_vs_brotli" in p:
                    f.write(head + f"| {p['gltfpack_bits']} | "
                            f"{p['gltfpack_kg']:.4f} | {p['gltfpack_bytes']} | {p['gltfpack_brotli_bytes']} | "
                            f"{p['ratio_vs_brotli']:.3f} | {'yes' if p['ratio_vs_brotli'] <= 0.2 else 'NO'} |\n")
                else:
                    f.write(head + "| none reaches it | | | | | |\n")
    plot_all(results, a.out)
    print("wrote", os.path.join(a.out, "rd-curves.md"))


if __name__ == "__main__":
    main()
