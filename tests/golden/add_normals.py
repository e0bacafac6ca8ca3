#!/usr/bin/env python3
"""Adds vertex normals and NORMAL morph targets to a GLB whose first
primitive has POSITION targets (area-weighted face normals of the base and of
every frame; a target's NORMAL is the frame's normal minus the base's), so
that the converter has target normals to compress.

    add_normals.py IN.glb OUT.glb
"""
import json
import math
import struct
import sys


def read_glb(path):
    data = open(path, "rb").read()
    assert data[:4] == b"glTF"
    jlen = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20:20 + jlen])
    off = 20 + jlen
    blen = struct.unpack_from("<I", data, off)[0]
    return gltf, bytearray(data[off + 8:off + 8 + blen])


def accessor_floats(gltf, bin_chunk, index):
    a = gltf["accessors"][index]
    v = gltf["bufferViews"][a["bufferView"]]
    n = {"SCALAR": 1, "VEC3": 3}[a["type"]]
    off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = v.get("byteStride", 4 * n)
    assert a["componentType"] == 5126
    return [struct.unpack_from("<%df" % n, bin_chunk, off + i * stride) for i in range(a["count"])]


def accessor_ints(gltf, bin_chunk, index):
    a = gltf["accessors"][index]
    v = gltf["bufferViews"][a["bufferView"]]
    fmt = {5121: "B", 5123: "H", 5125: "I"}[a["componentType"]]
    off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    return list(struct.unpack_from("<%d%s" % (a["count"], fmt), bin_chunk, off))


def normals(pos, tris):
    acc = [[0.0, 0.0, 0.0] for _ in pos]
    for i in range(0, len(tris), 3):
        a, b, c = pos[tris[i]], pos[tris[i + 1]], pos[tris[i + 2]]
        u = [b[k] - a[k] for k in range(3)]
        w = [c[k] - a[k] for k in range(3)]
        f = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        for j in tris[i:i + 3]:
            for k in range(3):
                acc[j][k] += f[k]
    out = []
    for v in acc:
        l = math.sqrt(sum(x * x for x in v)) or 1.0
        out.append([x / l for x in v])
    return out


def main():
    gltf, bin_chunk = read_glb(sys.argv[1])
    prim = gltf["meshes"][0]["primitives"][0]
    pos = accessor_floats(gltf, bin_chunk, prim["attributes"]["POSITION"])
    tris = accessor_ints(gltf, bin_chunk, prim["indices"])
    n0 = normals(pos, tris)

    def add_vec3(values):
        while len(bin_chunk) % 4:
            bin_chunk.append(0)
        off = len(bin_chunk)
        for v in values:
            bin_chunk.extend(struct.pack("<3f", *v))
        gltf["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": 12 * len(values)})
        gltf["accessors"].append({"bufferView": len(gltf["bufferViews"]) - 1, "componentType": 5126,
                                  "count": len(values), "type": "VEC3"})
        return len(gltf["accessors"]) - 1

    prim["attributes"]["NORMAL"] = add_vec3(n0)
    for t in prim["targets"]:
        d = accessor_floats(gltf, bin_chunk, t["POSITION"])
        moved = [[p[k] + q[k] for k in range(3)] for p, q in zip(pos, d)]
        n1 = normals(moved, tris)
        t["NORMAL"] = add_vec3([[n1[i][k] - n0[i][k] for k in range(3)] for i in range(len(pos))])
    gltf["buffers"][0]["byteLength"] = len(bin_chunk)
    text = json.dumps(gltf, separators=(",", ":")).encode()
    while len(text) % 4:
        text += b" "
    while len(bin_chunk) % 4:
        bin_chunk.append(0)
    total = 12 + 8 + len(text) + 8 + len(bin_chunk)
    with open(sys.argv[2], "wb") as f:
        f.write(b"glTF" + struct.pack("<II", 2, total) + struct.pack("<I", len(text)) + b"JSON" + text)
        f.write(struct.pack("<I", len(bin_chunk)) + b"BIN\0" + bytes(bin_chunk))


if __name__ == "__main__":
    main()
