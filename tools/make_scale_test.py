#!/usr/bin/python3
"""Writes a large generated morph animation for the scale benchmark.

A square grid of VERTICES vertices (two triangles per cell) with FRAMES
frames: the base and FRAMES-1 POSITION targets of travelling waves whose
shape changes over time, plus per-vertex detail, so the trajectory PCA needs
tens of components. One-hot weights animation, as the paper's datasets.

usage: make_scale_test.py VERTICES FRAMES OUT.glb
"""
import json
import math
import struct
import sys

import numpy as np


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    want, frames, path = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    side = max(2, int(round(math.sqrt(want))))
    V, T = side * side, frames - 1
    u, w = np.meshgrid(np.linspace(-1, 1, side, dtype=np.float64), np.linspace(-1, 1, side, dtype=np.float64))
    u, w = u.ravel(), w.ravel()
    base = np.stack([u, np.zeros_like(u), w], axis=1).astype(np.float32)

    i = np.arange(side - 1)
    a = (i[None, :] + side * i[:, None]).ravel()
    quads = np.stack([a, a + 1, a + side, a + 1, a + side + 1, a + side], axis=1)
    indices = quads.astype(np.uint32).ravel()

    rng = np.random.default_rng(7)
    detail = rng.standard_normal(V).astype(np.float64)

    chunks = []  # (bytes) in buffer order
    views, accessors = [], []

    def add_view(data, target=None):
        off = sum(len(c) for c in chunks)
        chunks.append(data)
        pad = (-len(data)) % 4
        if pad:
            chunks.append(b"\0" * pad)
        v = {"buffer": 0, "byteOffset": off, "byteLength": len(data)}
        if target:
            v["target"] = target
        views.append(v)
        return len(views) - 1

    def add_vec3(arr):
        view = add_view(arr.astype("<f4").tobytes(), 34962)
        accessors.append({"bufferView": view, "componentType": 5126, "count": int(arr.shape[0]), "type": "VEC3",
                          "min": [float(x) for x in arr.min(axis=0)], "max": [float(x) for x in arr.max(axis=0)]})
        return len(accessors) - 1

    pos = add_vec3(base)
    iview = add_view(indices.astype("<u4").tobytes(), 34963)
    accessors.append({"bufferView": iview, "componentType": 5125, "count": int(indices.size), "type": "SCALAR"})
    idx = len(accessors) - 1

    targets = []
    for t in range(1, frames):
        ph = 2 * math.pi * t / 37.0
        amp = 0.5 + 0.5 * math.sin(2 * math.pi * t / frames)
        d = np.empty((V, 3), dtype=np.float64)
        d[:, 0] = 0.02 * np.sin(ph + 3 * w)
        d[:, 1] = (0.1 * amp * np.sin(ph + 4 * u) * np.cos(2 * w - 0.5 * ph) + 0.03 * np.sin(7 * u * w + ph)
                   + 0.002 * math.sin(3 * ph) * detail)
        d[:, 2] = 0.01 * np.cos(2 * ph + u)
        targets.append({"POSITION": add_vec3(d.astype(np.float32))})

    times = np.arange(frames, dtype=np.float32) / 24.0
    weights = np.zeros((frames, T), dtype=np.float32)
    for f in range(1, frames):
        weights[f, f - 1] = 1.0
    tview = add_view(times.astype("<f4").tobytes())
    accessors.append({"bufferView": tview, "componentType": 5126, "count": frames, "type": "SCALAR",
                      "min": [float(times[0])], "max": [float(times[-1])]})
    tacc = len(accessors) - 1
    wview = add_view(weights.astype("<f4").tobytes())
    accessors.append({"bufferView": wview, "componentType": 5126, "count": frames * T, "type": "SCALAR"})
    wacc = len(accessors) - 1

    binary = b"".join(chunks)
    doc = {
        "asset": {"version": "2.0", "generator": "dmc tools/make_scale_test.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "grid"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}, "indices": idx, "targets": targets}],
                    "weights": [0.0] * T}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
                        "samplers": [{"input": tacc, "output": wacc, "interpolation": "STEP"}]}],
        "accessors": accessors, "bufferViews": views, "buffers": [{"byteLength": len(binary)}],
    }
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * ((-len(text)) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    with open(path + ".tmp", "wb") as f:
        f.write(b"glTF" + struct.pack("<II", 2, total))
        f.write(struct.pack("<II", len(text), 0x4E4F534A) + text)
        f.write(struct.pack("<II", len(binary), 0x004E4942))
        f.write(binary)
    import os
    os.replace(path + ".tmp", path)
    print(f"{path}: {V} vertices, {frames} frames, {total} bytes")


if __name__ == "__main__":
    main()
