#!/usr/bin/python3
"""What other feature predictors could give, measured on a real stream
before building them: decodes a 2.x stream with tools/reference_decoder.py,
records at each gate prediction which vertices were already known, and
compares the static per-component entropy of the residuals (integer
histograms, no context modelling) of

  gate      the stream's own prediction (section 10.3, predictor of the header)
  average   the mean of every parallelogram available at that moment (all
            triangles of known vertices across an edge of the apex's fan)
  ls1, ls2  a least-squares affine fit of the features over the base
            positions of the known vertices of the apex's 1-ring (2-ring)
  ls*_avg   the mean of the gate prediction and that fit

usage: bench/predictor_potential.py FILE.glb   (a --base raw file: no Draco decoder here)
"""
import collections, os, sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
import reference_decoder as R  # noqa: E402


def entropy_bytes(res):
    r = np.round(res).astype(np.int64)
    total = 0.0
    for j in range(r.shape[1]):
        _, cnt = np.unique(r[:, j], return_counts=True)
        total += -(cnt * np.log2(cnt / cnt.sum())).sum()
    return total / 8


def main():
    gltf, binc = R.read_glb(sys.argv[1])
    m, p, prim, ext = next(iter(R.compressed_primitives(gltf)))
    mesh = R.base_mesh(gltf, binc, prim)
    if mesh is None:
        sys.exit("the base is Draco-compressed: encode with --base raw")
    base, indices = mesh
    sem, views = next(iter(R.attribute_streams(ext)))
    stream, _ = R.buffer_view_bytes(gltf, binc, views[0])
    V = len(base)
    nbr = [set() for _ in range(V)]
    opposite = collections.defaultdict(list)
    fan = collections.defaultdict(list)
    for i in range(0, len(indices), 3):
        t = indices[i:i + 3]
        for k in range(3):
            a, b, o = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
            nbr[a] |= {b, o}
            opposite[frozenset((a, b))].append(o)
            fan[t[k]].append(t)
    rec = []

    def on_predict(v4, gate, known):
        ring1 = [u for u in nbr[v4] if known[u]]
        ring2 = {w for u in nbr[v4] for w in nbr[u] if w != v4 and known[w] and w not in nbr[v4]}
        others = []
        for t in fan[v4]:
            ab = [x for x in t if x != v4]
            if len(ab) == 2 and known[ab[0]] and known[ab[1]]:
                for c in opposite[frozenset(ab)]:
                    if c != v4 and known[c] and {ab[0], ab[1], c} != set(gate):
                        others.append((ab[0], ab[1], c))
        rec.append((v4, gate, ring1, sorted(ring2), others))

    feats = []
    R.PREDICT_HOOK = on_predict
    R.FEATURES_HOOK = feats.append
    h, _ = R.decode_stream(stream, indices, base)
    C = np.array(feats[0], dtype=np.float64)
    X = np.array(base, dtype=np.float64)

    def gate_pred(v1, v2, v3, v4):
        wa, wb = R.gate_weights(base[v1], base[v2], base[v3], base[v4]) if h["predictor"] == 1 else (64, 64)
        return C[v3] + (wa * (C[v1] - C[v3]) + wb * (C[v2] - C[v3])) / 64.0

    def ls_pred(pts, v4, ridge=1e-3):
        P = X[pts]
        ctr = P.mean(0)
        sc = np.sqrt(((P - ctr) ** 2).sum(1).mean()) + 1e-30
        A = np.hstack([(P - ctr) / sc, np.ones((len(pts), 1))])
        x4 = np.append((X[v4] - ctr) / sc, 1.0)
        alpha = A @ np.linalg.solve(A.T @ A + ridge * np.diag([1, 1, 1, 0]), x4)
        return alpha @ C[pts]

    res = collections.defaultdict(list)
    for v4, g, r1, r2, others in rec:
        pg = gate_pred(*g, v4)
        res["gate"].append(C[v4] - pg)
        allp = [pg] + [gate_pred(*o, v4) for o in others]
        res["average"].append(C[v4] - np.mean(allp, axis=0))
        p1 = sorted(set(r1) | set(g))
        p2 = sorted(set(p1) | set(r2))
        l1 = ls_pred(p1, v4) if len(p1) >= 5 else pg
        l2 = ls_pred(p2, v4) if len(p2) >= 6 else pg
        res["ls1"].append(C[v4] - l1)
        res["ls2"].append(C[v4] - l2)
        res["ls1_avg"].append(C[v4] - (pg + l1) / 2)
        res["ls2_avg"].append(C[v4] - (pg + l2) / 2)
    ref = entropy_bytes(np.array(res["gate"]))
    print(f"{sys.argv[1]}: N {h['N']}, {len(rec)} gate predictions, known 1-ring "
          f"{np.mean([len(r[2]) for r in rec]):.2f}, 2-ring {np.mean([len(r[3]) for r in rec]):.2f}, "
          f"other parallelograms {np.mean([len(r[4]) for r in rec]):.2f}")
    for k, v in res.items():
        e = entropy_bytes(np.array(v))
        print(f"  {k:8s} {e:9.0f} bytes ({e / ref - 1:+.1%}), rms {np.sqrt((np.array(v) ** 2).mean()):.3f}")


if __name__ == "__main__":
    main()
