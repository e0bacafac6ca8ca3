#!/usr/bin/env python3
"""Makes the golden files of one bitstream version (run once per version;
the files are then frozen: every later decoder must decode them to the same
bits, see tests/robustness/golden_test.cpp).

    make_golden.py --dmc build/converter/dmc --out tests/golden/v1.0

It encodes samples/*.glb (and a copy of wave-sheet with NORMAL targets, made
by add_normals.py) with several option sets, decodes each result with
`dmc decode`, and records in manifest.json, per dmc stream, the SHA-256 of
the stream and of its decoded float32 targets (T x V x 3, target-major, as
dmc_decode writes them). Where the base mesh is stored raw, the independent
tools/reference_decoder.py (numpy) must give the same bits.

From 2.0 on it also encodes the small synthetic inputs of make_inputs.py
(primitive modes, degenerate and non-manifold triangles, isolated vertices,
components sharing a vertex, N = 0, V = 1, NORMAL and TANGENT targets,
chunked streams). A chunked attribute has one manifest entry per chunk
("chunk" k, its targets starting at "first_target"); "decoded_sha256" is
that chunk's T x V x 3 output. Every stream of every file is checked
against the reference decoder: raw-base files alone, Draco-base files with
the base mesh of the `dmc decode` output (the reference decoder has no Draco
decoder; "reference_mesh" says so).
"""
import argparse
import hashlib
import json
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

SETS = [
    ("wave-sheet", "default", []),
    ("wave-sheet", "raw", ["--base", "raw"]),
    ("wave-sheet", "s0", ["--strategy", "s0"]),
    ("wave-sheet", "parallelogram-raw", ["--predictor", "parallelogram", "--base", "raw"]),
    ("wave-sheet", "fixed", ["--bits", "5", "--basis", "6"]),
    ("blob-moon", "default", []),
    ("blob-moon", "s3-length-raw", ["--strategy", "s3", "--cost", "length", "--base", "raw"]),
    ("blob-moon", "parallelogram", ["--predictor", "parallelogram"]),
    ("bending-tube", "default", []),
    ("bending-tube", "s1-fixed", ["--strategy", "s1", "--bits", "4", "--basis", "3"]),
    ("bending-tube", "s0-raw", ["--strategy", "s0", "--base", "raw"]),
    ("wave-sheet-normals", "default", []),
    ("wave-sheet-normals", "raw-fixed", ["--base", "raw", "--bits", "5", "--basis", "4"]),
]

# From 2.0: the inputs of make_inputs.py (raw bases, unless the name says
# draco, so that the mesh the stream sees is the one written).
SYNTHETIC_SETS = [
    ("topology", "raw", ["--base", "raw"]),
    ("topology", "groups-raw", ["--base", "raw", "--bits", "10", "--basis", "12"]),
    ("topology", "s3-length-wide-raw", ["--base", "raw", "--strategy", "s3", "--cost", "length", "--bits", "14",
                                        "--basis", "20"]),
    ("topology", "draco", []),
    ("strip", "raw", ["--base", "raw"]),
    ("strip", "s0-parallelogram-raw", ["--base", "raw", "--strategy", "s0", "--predictor", "parallelogram"]),
    ("fan", "s1-raw", ["--base", "raw", "--strategy", "s1"]),
    ("fan", "draco", []),
    ("points", "raw", ["--base", "raw"]),
    ("points", "wide-parallelogram-raw", ["--base", "raw", "--bits", "16", "--basis", "3", "--predictor",
                                          "parallelogram"]),
    ("lines", "raw", ["--base", "raw"]),
    ("line-loop", "s0-raw", ["--base", "raw", "--strategy", "s0"]),
    ("line-strip", "raw", ["--base", "raw"]),
    ("one-vertex", "raw", ["--base", "raw"]),
    ("one-vertex", "basis2-raw", ["--base", "raw", "--bits", "6", "--basis", "2"]),
    ("one-degenerate", "raw", ["--base", "raw"]),
    ("rigid", "raw", ["--base", "raw"]),
    ("rigid", "basis0-raw", ["--base", "raw", "--bits", "6", "--basis", "0"]),
    ("rigid", "draco", []),
    ("normals", "raw", ["--base", "raw"]),
    ("normals", "s1-parallelogram-draco", ["--strategy", "s1", "--predictor", "parallelogram"]),
    ("long", "raw", ["--base", "raw"]),
    ("long", "draco", []),
    ("shapes", "per-target-raw", ["--base", "raw", "--representation", "per-target"]),
    ("shapes", "pca-raw", ["--base", "raw", "--representation", "pca"]),
]

EXTENSION = "DMC_mesh_morph_compression"


def read_glb(path):
    data = open(path, "rb").read()
    jlen = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20:20 + jlen])
    off = 20 + jlen
    binc = b""
    if off + 8 <= len(data):
        blen = struct.unpack_from("<I", data, off)[0]
        binc = data[off + 8:off + 8 + blen]
    return gltf, binc


def view_bytes(gltf, binc, index):
    v = gltf["bufferViews"][index]
    off = v.get("byteOffset", 0)
    return binc[off:off + v["byteLength"]]


def float_data(gltf, binc, index):
    a = gltf["accessors"][index]
    assert a["componentType"] == 5126 and a["type"] == "VEC3" and "sparse" not in a
    if "bufferView" not in a:
        return bytes(12 * a["count"])       # glTF: an accessor without data is zeros
    v = gltf["bufferViews"][a["bufferView"]]
    assert v.get("byteStride", 12) == 12
    off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    return binc[off:off + 12 * a["count"]]


def varints(b, pos, n):
    out = []
    for _ in range(n):
        v = shift = 0
        while True:
            c = b[pos]
            pos += 1
            v |= (c & 0x7F) << shift
            shift += 7
            if not c & 0x80:
                break
        out.append(v)
    return out


def sha(b):
    return hashlib.sha256(b).hexdigest()


def stream_views(ext):
    """(semantic, chunk, bufferView) of every stream of a primitive: POSITION
    ("bufferView", then "chunks"), then the `attributes` in name order (one
    bufferView, or an array of them when chunked)."""
    out = [("POSITION", k, v) for k, v in enumerate([ext["bufferView"]] + list(ext.get("chunks", [])))]
    for sem, views in sorted(ext.get("attributes", {}).items()):
        views = views if isinstance(views, list) else [views]
        out += [(sem, k, v) for k, v in enumerate(views)]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dmc", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="dmc-golden-")
    inputs = {n: os.path.join(ROOT, "samples", n + ".glb") for n in ("wave-sheet", "blob-moon", "bending-tube")}
    inputs["wave-sheet-normals"] = os.path.join(tmp, "wave-sheet-normals.glb")
    subprocess.check_call([sys.executable, os.path.join(HERE, "add_normals.py"), inputs["wave-sheet"],
                           inputs["wave-sheet-normals"]])
    version = subprocess.check_output([args.dmc, "--version"], text=True).strip()
    bitstream = os.path.basename(os.path.normpath(args.out)).lstrip("v")
    sets = list(SETS)
    if int(bitstream.split(".")[0]) >= 2:
        synthetic = os.path.join(tmp, "synthetic")
        subprocess.check_call([sys.executable, os.path.join(HERE, "make_inputs.py"), synthetic])
        for sample, _, _ in SYNTHETIC_SETS:
            inputs[sample] = os.path.join(synthetic, sample + ".gltf")
        sets += SYNTHETIC_SETS
    manifest = {"bitstream": bitstream, "made_with": version, "files": []}
    for sample, name, opts in sets:
        fname = "%s-%s.glb" % (sample, name)
        path = os.path.join(args.out, fname)
        subprocess.check_call([args.dmc, "encode", inputs[sample], "-o", path, "-q"] + opts)
        decoded = os.path.join(tmp, fname)
        subprocess.check_call([args.dmc, "decode", path, "-o", decoded])
        gltf, binc = read_glb(path)
        dgltf, dbinc = read_glb(decoded)
        entry = {"file": fname, "file_sha256": sha(open(path, "rb").read()),
                 "source": os.path.basename(inputs[sample]),
                 "options": " ".join(opts) or "(defaults)", "streams": []}
        for m, mesh in enumerate(gltf["meshes"]):
            for p, prim in enumerate(mesh["primitives"]):
                ext = prim.get("extensions", {}).get(EXTENSION)
                if ext is None:
                    continue
                first = {}
                for sem, chunk, view in stream_views(ext):
                    s = view_bytes(gltf, binc, view)
                    assert s[:4] == b"DMCF"
                    V, M, T, N = varints(s, 24, 4)
                    dprim = dgltf["meshes"][m]["primitives"][p]
                    t0 = first.get(sem, 0)
                    first[sem] = t0 + T
                    out = b"".join(float_data(dgltf, dbinc, t[sem]) for t in dprim["targets"][t0:t0 + T])
                    assert len(out) == 12 * V * T, (fname, sem)
                    e = {"mesh": m, "primitive": p, "semantic": sem, "chunk": chunk, "first_target": t0}
                    e.update({"stream_bytes": len(s), "version": "%d.%d" % (s[4], s[5]),
                              "stream_sha256": sha(s), "vertices": V, "triangles": M, "targets": T,
                              "basis_size": N, "strategy": s[7], "predictor": s[9],
                              "draco_base": "KHR_draco_mesh_compression" in prim.get("extensions", {}),
                              "decoded_sha256": sha(out)})
                    entry["streams"].append(e)
                for sem, n in first.items():
                    assert n == len(prim["targets"]), (fname, sem, n)
        # The independent decoder must give the same bits for every stream.
        ref = os.path.join(tmp, fname + ".json")
        cmd = ["/usr/bin/python3", os.path.join(ROOT, "tools", "reference_decoder.py"), path, "--json", ref]
        if any(s["draco_base"] for s in entry["streams"]):
            cmd += ["--mesh-from", decoded]
            entry["reference_mesh"] = "the dmc decode output (Draco base)"
        subprocess.check_call(cmd, stdout=subprocess.DEVNULL)
        got = json.load(open(ref))["streams"]
        assert len(got) == len(entry["streams"]), fname
        for s in entry["streams"]:
            r = [g for g in got if (g["mesh"], g["primitive"], g["semantic"], g["chunk"]) ==
                 (s["mesh"], s["primitive"], s["semantic"], s.get("chunk", 0))]
            assert len(r) == 1 and r[0]["decoded_sha256"] == s["decoded_sha256"], (fname, s["semantic"])
        entry["reference_decoder_agrees"] = True
        manifest["files"].append(entry)
        print(fname, os.path.getsize(path), "bytes,", len(entry["streams"]), "stream(s)")
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
