#!/usr/bin/env python3
"""Real web assets: dmc's default output against gltfpack's, whole file.

For every file in ../shared/data/realworld/ (and samples/skinned-face.glb):
dmc with default settings, gltfpack -cc -af 0 -kn at -vp 14, and gltfpack at
the coarsest -vp whose max error is at or below dmc's ("equal max error").
Each output is measured by `dmc compare` against the input (max error in
POSITION units over every target at weight 1, KG, and the worst target's
error relative to its own largest displacement), and its size taken after
`brotli -q 11`. Images pass through both tools unchanged; "geometry" is the
file after brotli with its image bytes zeroed. The goal (issue 10): dmc's geometry at
most 0.7x gltfpack's at equal or lower max error and worst-target error, and
the whole file never larger. Also: gltfpack's -vp 14 output run through dmc.

usage: bench/realworld.py [--out DIR]   (writes realworld.md and realworld.json)
Needs: the dmc build, npm packages in viewer-sample/ (gltfpack), brotli.
"""
import argparse, json, os, shutil, struct, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = ["avatar-visemes.glb", "robot-expressive.glb", "flamingo.glb", "parrot.glb", "horse.glb",
         "MorphStressTest/MorphStressTest.gltf", "AnimatedMorphCube/AnimatedMorphCube.gltf"]
BITS = list(range(16, 7, -1))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(" ".join(cmd) + ": " + r.stderr.strip())
    return r.stdout


def brotli_size(path):
    return len(subprocess.run(["brotli", "-q", "11", "-c", path], capture_output=True, check=True).stdout)


def image_bytes(path):
    """Bytes of the images embedded in a GLB (bufferViews of images)."""
    b = open(path, "rb").read()
    jl = struct.unpack("<I", b[12:16])[0]
    j = json.loads(b[20:20 + jl])
    views = j.get("bufferViews", [])
    return sum(views[im["bufferView"]]["byteLength"] for im in j.get("images", []) if "bufferView" in im)


def geometry_brotli(path):
    """Brotli size of the GLB with its image bytes zeroed: what is not texture.
    (Brotli shrinks some PNGs a little, so "file minus images" would not do.)"""
    b = bytearray(open(path, "rb").read())
    jl = struct.unpack("<I", b[12:16])[0]
    j = json.loads(bytes(b[20:20 + jl]))
    bin_start = 20 + jl + 8
    views = j.get("bufferViews", [])
    for im in j.get("images", []):
        if "bufferView" in im:
            v = views[im["bufferView"]]
            o = bin_start + v.get("byteOffset", 0)
            b[o:o + v["byteLength"]] = bytes(v["byteLength"])
    return len(subprocess.run(["brotli", "-q", "11", "-c"], input=bytes(b), capture_output=True, check=True).stdout)


def measure(dmc, orig, cand):
    c = json.loads(run([dmc, "compare", orig, cand, "--json"]))
    w = c.get("worst_target") or {}
    return {"bytes": os.path.getsize(cand), "brotli": brotli_size(cand), "images": image_bytes(cand),
            "geometry": geometry_brotli(cand),
            "max_error": c["max_error"], "kg": c["kg_error_pct"], "worst": w.get("max_relative") or 0.0,
            "worst_name": w.get("name", "")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dmc", default=os.path.join(ROOT, "build/converter/dmc"))
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data/realworld"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out/bench"))
    ap.add_argument("--gltfpack", default=os.path.join(ROOT, "viewer-sample/node_modules/.bin/gltfpack"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if not shutil.which("brotli"):
        sys.exit("brotli not found (apt-get install brotli)")
    inputs = [os.path.join(a.data, f) for f in FILES if os.path.exists(os.path.join(a.data, f))]
    inputs.append(os.path.join(ROOT, "samples/skinned-face.glb"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for src in inputs:
            name = os.path.splitext(os.path.basename(src))[0]
            out = os.path.join(tmp, name + ".dmc.glb")
            run([a.dmc, "encode", src, "-o", out, "-q"])
            d = measure(a.dmc, src, out)
            # gltfpack cannot read Draco: it gets the file with Draco expanded.
            gp_src = src
            if "KHR_draco_mesh_compression" in open(src, "rb").read(65536).decode("latin-1"):
                gp_src = os.path.join(tmp, name + ".plain.glb")
                run([a.dmc, "decode", src, "-o", gp_src, "-q"])
            gp = {}
            for bits in BITS:
                g = os.path.join(tmp, "%s.gp%d.glb" % (name, bits))
                run([a.gltfpack, "-i", gp_src, "-o", g, "-cc", "-af", "0", "-kn", "-vp", str(bits)])
                gp[bits] = measure(a.dmc, src, g)
            # The coarsest setting at or below dmc's max error, and the
            # coarsest that also keeps the worst target as well as dmc does.
            equal = [b for b in BITS if gp[b]["max_error"] <= d["max_error"]]
            eq_bits = equal[-1] if equal else BITS[0]
            fair = [b for b in equal if gp[b]["worst"] <= d["worst"]]
            fair_bits = fair[-1] if fair else None
            again = os.path.join(tmp, name + ".gp14.dmc.glb")
            run([a.dmc, "encode", os.path.join(tmp, "%s.gp14.glb" % name), "-o", again, "-q"])
            rows.append({"file": name, "input_bytes": sum(os.path.getsize(os.path.join(os.path.dirname(src), f))
                                                          for f in os.listdir(os.path.dirname(src))
                                                          if not f.endswith(".md")) if src.endswith(".gltf")
                         else os.path.getsize(src),
                         "dmc": d, "gp14": gp[14], "gp_equal_bits": eq_bits, "gp_equal": gp[eq_bits],
                         "gp_fair_bits": fair_bits, "gp_fair": gp[fair_bits] if fair_bits else None,
                         "gp14_through_dmc": {"bytes": os.path.getsize(again), "brotli": brotli_size(again)}})
            print(name, "done", file=sys.stderr)
    json.dump(rows, open(os.path.join(a.out, "realworld.json"), "w"), indent=1)
    lines = ["| file | tool | bytes | brotli | images | geometry (brotli) | dmc / gltfpack geometry | max error | KG % | worst target |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = r["dmc"]
        variants = [("dmc (default)", d), ("gltfpack -vp 14", r["gp14"]),
                    ("gltfpack -vp %d (equal max error)" % r["gp_equal_bits"], r["gp_equal"])]
        if r["gp_fair_bits"] is None:
            variants.append(("gltfpack: no -vp reaches dmc's max error and worst target", None))
        elif r["gp_fair_bits"] != r["gp_equal_bits"]:
            variants.append(("gltfpack -vp %d (equal max error and worst target)" % r["gp_fair_bits"], r["gp_fair"]))
        for label, m in variants:
            if m is None:
                lines.append("| %s | %s | | | | | | | | |" % (r["file"], label))
                continue
            geo = m["geometry"]
            ratio = "" if m is d else "%.2f" % (d["geometry"] / max(1, geo))
            lines.append("| %s | %s | %d | %d | %d | %d | %s | %.3g | %.4f | %.2f%% %s |" % (
                r["file"], label, m["bytes"], m["brotli"], m["images"], geo, ratio, m["max_error"], m["kg"],
                100 * m["worst"], m["worst_name"]))
    lines.append("")
    lines.append("| file | gltfpack -vp 14 bytes (brotli) | through dmc bytes (brotli) |")
    lines.append("|---|---|---|")
    for r in rows:
        lines.append("| %s | %d (%d) | %d (%d) |" % (r["file"], r["gp14"]["bytes"], r["gp14"]["brotli"],
                                                    r["gp14_through_dmc"]["bytes"], r["gp14_through_dmc"]["brotli"]))
    text = "\n".join(lines) + "\n"
    open(os.path.join(a.out, "realworld.md"), "w").write(text)
    print(text)


if __name__ == "__main__":
    main()
