#!/usr/bin/env python3
"""Writes small glTF/GLB files for fuzz_gltf's seed corpus (and the inputs of
tests/malformed-gltf/): a 3x3 grid with three POSITION targets in the layouts
the converter meets (GLB and .gltf with an embedded buffer; TRIANGLES with
8/16/32-bit indices, TRIANGLE_STRIP, TRIANGLE_FAN, POINTS; NORMAL targets;
sparse and data-less target accessors; two primitives sharing accessors).

    make_gltf_seeds.py OUTDIR
"""
import base64
import json
import math
import os
import struct
import sys


def grid(n=2):
    pos = []
    for y in range(n + 1):
        for x in range(n + 1):
            pos.append((0.5 * x, 0.0, 0.5 * y))
    tris = []
    for y in range(n):
        for x in range(n):
            a = y * (n + 1) + x
            b, c = a + 1, a + n + 1
            tris += [a, c, b, b, c, c + 1]
    return pos, tris


def targets_for(pos, count=3):
    out = []
    for t in range(count):
        ph = (t + 1) / (count + 1)
        out.append([(0.1 * math.sin(6.28 * ph + p[2]), 0.2 * math.sin(6.28 * ph + 2 * p[0]),
                     0.05 * math.cos(6.28 * ph)) for p in pos])
    return out


def normals_for(pos, tris):
    n = [[0.0, 0.0, 0.0] for _ in pos]
    for i in range(0, len(tris), 3):
        a, b, c = (pos[tris[i]], pos[tris[i + 1]], pos[tris[i + 2]])
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        f = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        for j in tris[i:i + 3]:
            for k in range(3):
                n[j][k] += f[k]
    out = []
    for v in n:
        l = math.sqrt(sum(x * x for x in v)) or 1.0
        out.append(tuple(x / l for x in v))
    return out


class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.j = {"asset": {"version": "2.0", "generator": "dmc make_gltf_seeds"},
                  "buffers": [], "bufferViews": [], "accessors": [], "meshes": [],
                  "nodes": [], "scenes": [{"nodes": []}], "scene": 0}

    def view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.j["bufferViews"].append(v)
        return len(self.j["bufferViews"]) - 1

    def accessor(self, a):
        self.j["accessors"].append(a)
        return len(self.j["accessors"]) - 1

    def vec3(self, values, bounds=True):
        data = b"".join(struct.pack("<3f", *v) for v in values)
        a = {"bufferView": self.view(data, 34962), "componentType": 5126, "count": len(values), "type": "VEC3"}
        if bounds:
            a["min"] = [min(v[k] for v in values) for k in range(3)]
            a["max"] = [max(v[k] for v in values) for k in range(3)]
        return self.accessor(a)

    def indices(self, idx, ctype=5123):
        fmt = {5121: "B", 5123: "H", 5125: "I"}[ctype]
        data = struct.pack("<%d%s" % (len(idx), fmt), *idx)
        return self.accessor({"bufferView": self.view(data, 34963), "componentType": ctype,
                              "count": len(idx), "type": "SCALAR"})

    def scalars(self, values):
        data = struct.pack("<%df" % len(values), *values)
        return self.accessor({"bufferView": self.view(data), "componentType": 5126, "count": len(values),
                              "type": "SCALAR", "min": [min(values)], "max": [max(values)]})

    def mesh(self, prims, weights=None):
        m = {"primitives": prims}
        if weights is not None:
            m["weights"] = weights
        self.j["meshes"].append(m)
        mi = len(self.j["meshes"]) - 1
        self.j["nodes"].append({"mesh": mi})
        self.j["scenes"][0]["nodes"].append(len(self.j["nodes"]) - 1)
        return mi

    def weight_animation(self, targets):
        frames = targets + 1
        times = self.scalars([i / frames for i in range(frames)])
        w = []
        for f in range(frames):
            w += [1.0 if f > 0 and k == f - 1 else 0.0 for k in range(targets)]
        out = self.scalars(w)
        self.j.setdefault("animations", []).append({
            "samplers": [{"input": times, "output": out, "interpolation": "LINEAR"}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]})

    def glb(self):
        j = dict(self.j)
        j["buffers"] = [{"byteLength": len(self.bin)}]
        text = json.dumps(j, separators=(",", ":")).encode()
        while len(text) % 4:
            text += b" "
        binc = bytes(self.bin)
        while len(binc) % 4:
            binc += b"\0"
        total = 12 + 8 + len(text) + 8 + len(binc)
        return (b"glTF" + struct.pack("<II", 2, total) + struct.pack("<I", len(text)) + b"JSON" + text +
                struct.pack("<I", len(binc)) + b"BIN\0" + binc)

    def gltf(self):
        j = dict(self.j)
        j["buffers"] = [{"byteLength": len(self.bin),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()}]
        return json.dumps(j, indent=1).encode()


def morph_primitive(b, pos, tris, ntargets=3, ctype=5123, mode=None, with_indices=True, normals=False):
    prim = {"attributes": {"POSITION": b.vec3(pos)}}
    if normals:
        prim["attributes"]["NORMAL"] = b.vec3(normals_for(pos, tris), bounds=False)
    if with_indices:
        prim["indices"] = b.indices(tris, ctype)
    if mode is not None:
        prim["mode"] = mode
    prim["targets"] = []
    for t in targets_for(pos, ntargets):
        tgt = {"POSITION": b.vec3(t)}
        if normals:
            moved = [tuple(p[k] + d[k] for k in range(3)) for p, d in zip(pos, t)]
            n0, n1 = normals_for(pos, tris), normals_for(moved, tris)
            tgt["NORMAL"] = b.vec3([tuple(n1[i][k] - n0[i][k] for k in range(3)) for i in range(len(pos))],
                                   bounds=False)
        prim["targets"].append(tgt)
    return prim


def build(kind):
    b = Builder()
    pos, tris = grid(2)
    if kind == "tiny":
        b.mesh([morph_primitive(b, pos, tris)], [0, 0, 0])
        b.weight_animation(3)
    elif kind == "u8":
        b.mesh([morph_primitive(b, pos, tris, ctype=5121)])
    elif kind == "u32":
        b.mesh([morph_primitive(b, pos, tris, ctype=5125, ntargets=1)])
    elif kind == "strip":
        order = [0, 3, 1, 4, 2, 5]
        strip_pos = [pos[i] for i in order]
        b.mesh([morph_primitive(b, strip_pos, [], mode=5, with_indices=False)])
    elif kind == "fan":
        b.mesh([morph_primitive(b, pos, [4, 0, 1, 2, 5, 8, 7, 6, 3, 0], mode=6, ctype=5121)])
    elif kind == "points":
        b.mesh([morph_primitive(b, pos, [], mode=0, with_indices=False, ntargets=2)])
    elif kind == "normals":
        b.mesh([morph_primitive(b, pos, tris, normals=True)])
    elif kind == "sparse":
        prim = morph_primitive(b, pos, tris, ntargets=2)
        # Target 1 as a sparse accessor over zeros; a third target without data.
        t = targets_for(pos, 2)[1]
        idx = struct.pack("<3H", 1, 4, 7)
        val = b"".join(struct.pack("<3f", *t[i]) for i in (1, 4, 7))
        prim["targets"][1]["POSITION"] = b.accessor({
            "componentType": 5126, "count": len(pos), "type": "VEC3", "min": [-1, -1, -1], "max": [1, 1, 1],
            "sparse": {"count": 3, "indices": {"bufferView": b.view(idx), "componentType": 5123},
                       "values": {"bufferView": b.view(val)}}})
        prim["targets"].append({"POSITION": b.accessor({"componentType": 5126, "count": len(pos), "type": "VEC3",
                                                        "min": [0, 0, 0], "max": [0, 0, 0]})})
        b.mesh([prim])
    elif kind == "two":
        p0 = morph_primitive(b, pos, tris)
        p1 = {"attributes": {"POSITION": p0["attributes"]["POSITION"]}, "indices": p0["indices"]}
        b.mesh([p0, p1])
        b.mesh([{"attributes": {"POSITION": b.vec3([(p[0], 1.0, p[2]) for p in pos])},
                 "indices": b.indices(tris)}])
    else:
        raise ValueError(kind)
    return b


KINDS = ["tiny", "u8", "u32", "strip", "fan", "points", "normals", "sparse", "two"]


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for k in KINDS:
        b = build(k)
        with open(os.path.join(out, k + ".glb"), "wb") as f:
            f.write(b.glb())
    for k in ("tiny", "normals"):
        with open(os.path.join(out, k + ".gltf"), "wb") as f:
            f.write(build(k).gltf())


if __name__ == "__main__":
    main()
