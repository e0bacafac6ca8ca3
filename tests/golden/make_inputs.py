#!/usr/bin/env python3
"""Writes the small synthetic inputs of the golden files (a few KB each, as
.gltf with the buffer embedded as a base64 data URI), each made to reach a
path of spec/bitstream.md that the sample animations do not:

    make_inputs.py OUT_DIR        # writes OUT_DIR/<name>.gltf

  topology      TRIANGLES: a grid with triangles that repeat an index (7.3:
                dropped), an edge shared by four triangles (7.3: a run of
                more than two slots), two unreferenced vertices (8: isolated
                vertices), a second component that shares one vertex with
                the grid, a triangle on two known but non-adjacent vertices
                and one on three known vertices (8: seed_triangle with known
                vertices, 10.1 with one and two rows)
  strip         TRIANGLE_STRIP without indices (7: 0..count-1, unrolled)
  fan           TRIANGLE_FAN with indices
  points        POINTS: no triangles, every vertex isolated
  lines         LINES; line-loop: LINE_LOOP; line-strip: LINE_STRIP
  one-vertex    V = 1 (POINTS); one-degenerate: V = 1, TRIANGLES (0, 0, 0)
  rigid         every vertex moves by the same displacement: N = 0 (2)
  normals       NORMAL and TANGENT targets beside POSITION
  long          520 frames on 9 vertices: more than 500, so chunked (README
                validity rule 3)
  shapes        4 blendshapes (no clip): one stream per target on request

Every file but `shapes` has a weights clip that steps through the targets
one at a time (a frame sequence, README "Frame sequences and blendshapes").
Deterministic: the same bytes on every run.
"""
import base64
import json
import math
import os
import struct
import sys


class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.views = []
        self.accessors = []

    def _view(self, data):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)})
        self.bin.extend(data)
        return len(self.views) - 1

    def vec(self, values, n=3, minmax=False):
        data = b"".join(struct.pack("<%df" % n, *v) for v in values)
        a = {"bufferView": self._view(data), "componentType": 5126, "count": len(values),
             "type": {1: "SCALAR", 3: "VEC3", 4: "VEC4"}[n]}
        if minmax:
            a["min"] = [min(v[k] for v in values) for k in range(n)]
            a["max"] = [max(v[k] for v in values) for k in range(n)]
        self.accessors.append(a)
        return len(self.accessors) - 1

    def scalars(self, values, minmax=False):
        return self.vec([(v,) for v in values], 1, minmax)

    def indices(self, idx):
        data = struct.pack("<%dH" % len(idx), *idx)
        self.accessors.append({"bufferView": self._view(data), "componentType": 5123,
                               "count": len(idx), "type": "SCALAR"})
        return len(self.accessors) - 1

    def one_hot_weights(self, T):
        """Keys at t = k / 25 s, key k showing target k only (LINEAR): a
        sparse output accessor, so that 520 frames stay small."""
        times = self.scalars([k / 25.0 for k in range(T)], minmax=True)
        idx = [k * T + k for k in range(T)]
        sparse = {"count": T,
                  "indices": {"bufferView": self._view(struct.pack("<%dI" % T, *idx)), "componentType": 5125},
                  "values": {"bufferView": self._view(struct.pack("<%df" % T, *([1.0] * T)))}}
        self.accessors.append({"componentType": 5126, "count": T * T, "type": "SCALAR", "sparse": sparse})
        return times, len(self.accessors) - 1


def write(path, positions, frames, mode=4, indices=None, normals=None, tangents=None,
          normal_frames=None, tangent_frames=None, clip=True):
    """frames: per target, per vertex displacement (x, y, z)."""
    b = Builder()
    attrs = {"POSITION": b.vec(positions, minmax=True)}
    if normals is not None:
        attrs["NORMAL"] = b.vec(normals)
    if tangents is not None:
        attrs["TANGENT"] = b.vec(tangents, 4)
    prim = {"attributes": attrs, "mode": mode}
    if indices is not None:
        prim["indices"] = b.indices(indices)
    targets = []
    for t, f in enumerate(frames):
        target = {"POSITION": b.vec(f, minmax=True)}
        if normal_frames is not None:
            target["NORMAL"] = b.vec(normal_frames[t])
        if tangent_frames is not None:
            target["TANGENT"] = b.vec(tangent_frames[t])
        targets.append(target)
    prim["targets"] = targets
    T = len(frames)
    gltf = {"asset": {"version": "2.0", "generator": "dmc tests/golden/make_inputs.py"},
            "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [prim], "weights": [0.0] * T}]}
    if clip:
        times, weights = b.one_hot_weights(T)
        gltf["animations"] = [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
                               "samplers": [{"input": times, "output": weights, "interpolation": "LINEAR"}]}]
    gltf["accessors"] = b.accessors
    gltf["bufferViews"] = b.views
    gltf["buffers"] = [{"byteLength": len(b.bin),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(b.bin)).decode()}]
    with open(path, "w") as f:
        json.dump(gltf, f, separators=(",", ":"))
        f.write("\n")


def wave(p, t, amp=0.15):
    """A smooth, non-rigid motion: frame t's displacement of position p."""
    x, y, z = p
    return (0.03 * math.sin(0.9 * y + 0.31 * t),
            0.02 * math.cos(0.7 * x - 0.23 * t),
            amp * math.sin(1.3 * x + 0.41 * t) + 0.5 * amp * math.cos(0.8 * y - 0.37 * t))


def grid(nx, ny, z=0.0):
    return [(float(i), float(j), z) for j in range(ny) for i in range(nx)]


def grid_triangles(nx, ny, offset=0):
    out = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a = offset + j * nx + i
            out += [a, a + 1, a + nx + 1, a, a + nx + 1, a + nx]
    return out


def topology():
    nx, ny = 5, 4
    pos = grid(nx, ny)                                 # vertices 0..19
    tris = grid_triangles(nx, ny)
    tris += [0, 0, 6, 7, 7, 7, 3, 8, 3]                # repeated indices: dropped
    # four triangles on the edge (20, 21): apexes 22..25
    pos += [(6.0, 0.0, 0.0), (6.0, 3.0, 0.0), (7.0, 1.5, 0.5), (7.0, 1.5, -0.5), (8.0, 1.0, 0.0), (8.0, 2.0, 0.3)]
    tris += [20, 21, 22, 21, 20, 23, 20, 21, 24, 20, 25, 21]
    # a second component sharing vertex 19 (the grid's corner) only
    pos += [(5.0, 4.0, 0.2), (4.0, 5.0, 0.1), (5.0, 5.0, 0.4)]   # 26, 27, 28
    tris += [19, 26, 28, 19, 28, 27]
    # seeds on known vertices: two known, non-adjacent (0 and 4), and three
    # known vertices joined by no common edge (0, 14, 26)
    pos += [(2.0, -1.5, 0.3)]                          # 29
    tris += [0, 29, 4, 14, 0, 26]
    pos += [(9.0, 9.0, 1.0), (-3.0, 2.0, -1.0)]        # 30, 31: isolated
    frames = [[wave(p, t) for p in pos] for t in range(14)]
    return pos, tris, frames


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)

    pos, tris, frames = topology()
    write(os.path.join(out, "topology.gltf"), pos, frames, 4, tris)

    # strip: two rows zigzag, v(2i) = (i, 0), v(2i+1) = (i, 1); no indices
    sp = []
    for i in range(10):
        sp += [(float(i), 0.0, 0.0), (float(i), 1.0, 0.1 * i)]
    write(os.path.join(out, "strip.gltf"), sp, [[wave(p, t) for p in sp] for t in range(12)], 5)

    # fan: centre 0 and a ring of 12 (closed: the last index repeats 1)
    fp = [(0.0, 0.0, 0.0)] + [(2.0 * math.cos(k * math.pi / 6), 2.0 * math.sin(k * math.pi / 6), 0.0)
                              for k in range(12)]
    write(os.path.join(out, "fan.gltf"), fp, [[wave(p, t) for p in fp] for t in range(12)], 6,
          list(range(13)) + [1])

    pp = [(float(i % 4), float(i // 4), 0.25 * (i % 3)) for i in range(14)]
    write(os.path.join(out, "points.gltf"), pp, [[wave(p, t) for p in pp] for t in range(10)], 0)
    write(os.path.join(out, "lines.gltf"), pp[:8], [[wave(p, t) for p in pp[:8]] for t in range(10)], 1,
          [0, 1, 2, 3, 4, 5, 6, 7, 1, 2])
    write(os.path.join(out, "line-loop.gltf"), pp[:6], [[wave(p, t) for p in pp[:6]] for t in range(10)], 2,
          [5, 4, 3, 2, 1, 0])
    write(os.path.join(out, "line-strip.gltf"), pp[:9], [[wave(p, t) for p in pp[:9]] for t in range(10)], 3)

    one = [(0.5, 0.25, 1.0)]
    write(os.path.join(out, "one-vertex.gltf"), one, [[wave(one[0], t)] for t in range(6)], 0)
    write(os.path.join(out, "one-degenerate.gltf"), one, [[wave(one[0], t)] for t in range(6)], 4, [0, 0, 0])

    rp = grid(4, 3)
    write(os.path.join(out, "rigid.gltf"), rp,
          [[(0.1 * t, -0.05 * t, 0.02 * t * t) for _ in rp] for t in range(8)], 4, grid_triangles(4, 3))

    # normals: a grid with NORMAL and TANGENT, both with targets
    nx, ny = 5, 5
    np_ = grid(nx, ny)
    nt = grid_triangles(nx, ny)
    frames, nframes, tframes = [], [], []
    for t in range(10):
        frames.append([wave(p, t) for p in np_])
        # slopes of the moving sheet: the normal tilts, the tangent follows
        nframes.append([(-0.2 * math.cos(1.3 * p[0] + 0.41 * t), 0.05 * math.sin(0.8 * p[1] - 0.37 * t),
                         -0.02 * math.sin(0.3 * t) ** 2) for p in np_])
        tframes.append([(-0.02 * math.sin(0.3 * t) ** 2, 0.01 * math.cos(p[0] + t),
                         0.2 * math.cos(1.3 * p[0] + 0.41 * t)) for p in np_])
    write(os.path.join(out, "normals.gltf"), np_, frames, 4, nt, normals=[(0.0, 0.0, 1.0)] * len(np_),
          tangents=[(1.0, 0.0, 0.0, 1.0)] * len(np_), normal_frames=nframes, tangent_frames=tframes)

    lp = grid(3, 3)
    write(os.path.join(out, "long.gltf"), lp, [[wave(p, 0.05 * t) for p in lp] for t in range(520)], 4,
          grid_triangles(3, 3))

    # blendshapes: four local shapes, no clip
    sp2 = grid(4, 4)
    shapes = []
    for k in range(4):
        cx, cy = k % 2 * 2 + 0.5, k // 2 * 2 + 0.5
        shapes.append([(0.0, 0.0, 0.3 * math.exp(-((p[0] - cx) ** 2 + (p[1] - cy) ** 2))) for p in sp2])
    write(os.path.join(out, "shapes.gltf"), sp2, shapes, 4, grid_triangles(4, 4), clip=False)


if __name__ == "__main__":
    main()
