#!/usr/bin/python3
"""Error control, checked independently: for each of the paper's 12 KG
errors E on the shipped sets, `dmc encode --error E`, then `dmc decode` to a
plain GLB, and the KG error (Eq. 16) of that plain file computed here with
numpy, from the GLB bytes, without dmc's code. Prints the encoder's figure,
`dmc compare`'s and this one side by side.

Vertices: Draco reorders and may split them, so each original vertex is
paired with the decoded vertex whose whole trajectory is nearest (exact
search with one matrix product per block).

usage: bench/error_control.py [--dmc PATH] [--data DIR]
"""
import argparse, json, os, struct, subprocess, sys, tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAMES = {"Chicken": "chicken", "Cow": "cow", "Dance": "dance", "Horse": "horse-gallop"}
TYPES = {5126: np.float32}


def read_glb(path):
    b = open(path, "rb").read()
    if b[:4] != b"glTF":
        raise ValueError(path + ": not a GLB")
    jl = struct.unpack_from("<I", b, 12)[0]
    doc = json.loads(b[20:20 + jl])
    bl = struct.unpack_from("<I", b, 20 + jl)[0]
    return doc, b[28 + jl:28 + jl + bl]


def accessor(doc, binary, i):
    a = doc["accessors"][i]
    if "sparse" in a or a["componentType"] != 5126 or a["type"] != "VEC3":
        raise ValueError("accessor %d: only plain float32 VEC3 is read here" % i)
    if "bufferView" not in a:  # glTF: an accessor without data is all zeros
        return np.zeros((a["count"], 3), dtype=np.float64)
    v = doc["bufferViews"][a["bufferView"]]
    off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = v.get("byteStride", 12)
    raw = np.frombuffer(binary, dtype=np.uint8, count=stride * (a["count"] - 1) + 12, offset=off)
    rows = np.lib.stride_tricks.as_strided(raw, shape=(a["count"], 12), strides=(stride, 1))
    return np.ascontiguousarray(rows).view(np.float32).reshape(a["count"], 3).astype(np.float64)


def node_matrix(n):
    if "matrix" in n:
        return np.array(n["matrix"], dtype=np.float64).reshape(4, 4).T
    t = np.array(n.get("translation", [0, 0, 0]), dtype=np.float64)
    x, y, z, w = n.get("rotation", [0, 0, 0, 1])
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    s = np.diag(n.get("scale", [1, 1, 1]))
    m = np.eye(4)
    m[:3, :3] = r @ s
    m[:3, 3] = t
    return m


def world(doc):
    """Per mesh index, the world matrix of the first node that uses it."""
    out = {}
    def walk(i, parent):
        n = doc["nodes"][i]
        m = parent @ node_matrix(n)
        if "mesh" in n and n["mesh"] not in out:
            out[n["mesh"]] = m
        for c in n.get("children", []):
            walk(c, m)
    for s in doc.get("scenes", []):
        for i in s.get("nodes", []):
            walk(i, np.eye(4))
    return out


def frames(path):
    """F x V x 3 world-space frames of mesh 0, primitive 0 (frame 0 the base)."""
    doc, binary = read_glb(path)
    prim = doc["meshes"][0]["primitives"][0]
    base = accessor(doc, binary, prim["attributes"]["POSITION"])
    f = [base] + [base + accessor(doc, binary, t["POSITION"]) for t in prim["targets"]]
    f = np.stack(f)
    m = world(doc).get(0, np.eye(4))
    return f @ m[:3, :3].T + m[:3, 3]


def kg_error_pct(orig, cand):
    F, Vo, _ = orig.shape
    a = orig.transpose(1, 0, 2).reshape(Vo, -1)   # Vo x 3F trajectories
    b = cand.transpose(1, 0, 2).reshape(cand.shape[1], -1)
    bn = (b * b).sum(1)
    err = np.empty(Vo)
    for i in range(0, Vo, 1024):
        blk = a[i:i + 1024]
        d = (blk * blk).sum(1)[:, None] + bn[None, :] - 2 * blk @ b.T
        j = d.argmin(1)
        err[i:i + 1024] = ((blk - b[j]) ** 2).sum(1)  # exact distance of the nearest
    den = sum(((orig[k] - orig[k].mean(0)) ** 2).sum() for k in range(F))
    return 100 * np.sqrt(err.sum() / den)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dmc", default=os.path.join(ROOT, "build/converter/dmc"))
    ap.add_argument("--data", default=os.path.join(ROOT, "../shared/data"))
    ap.add_argument("--reference", default=os.path.join(ROOT, "../shared/reference"))
    a = ap.parse_args()
    print("| set | E % | encoder KG % | dmc compare KG % | independent KG % (dmc decode + numpy) | <= E |")
    print("|---|---|---|---|---|---|")
    bad = 0
    for line in open(os.path.join(a.reference, "paper-table1.tsv")):
        c = line.rstrip("\n").split("\t")
        if line.startswith("#") or c[0] not in NAMES:
            continue
        name, e = NAMES[c[0]], float(c[1])
        src = os.path.join(a.data, name + ".glb")
        if not os.path.exists(src):
            continue
        with tempfile.TemporaryDirectory() as tmp:
            enc, dec = os.path.join(tmp, "e.glb"), os.path.join(tmp, "d.glb")
            j = json.loads(subprocess.run([a.dmc, "encode", src, "-o", enc, "--error", str(e), "--json"],
                                          capture_output=True, text=True, check=True).stdout)
            j = j["files"][0] if "files" in j else j
            cmp = json.loads(subprocess.run([a.dmc, "compare", src, enc, "--json"],
                                            capture_output=True, text=True, check=True).stdout)
            subprocess.run([a.dmc, "decode", enc, "-o", dec], check=True, capture_output=True)
            ind = kg_error_pct(frames(src), frames(dec))
        k_enc = j["primitives"][0]["kg_error_pct"]
        ok = max(k_enc, cmp["kg_error_pct"], ind) <= e
        bad += not ok
        print(f"| {name} | {e} | {k_enc:.5f} | {cmp['kg_error_pct']:.5f} | {ind:.5f} | {'yes' if ok else 'NO'} |")
        sys.stdout.flush()
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
