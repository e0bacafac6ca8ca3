// kg-error.js - the KG error of a decoded morph animation against its original,
// as `dmc compare` computes it (libdmc/src/gltf/compare.cpp):
//   KG = 100 * ||B - B'|| / ||B - B~||
// Frobenius norms over all frames including the base, in each original
// primitive's POSITION units (the decoded one mapped there through both
// files' rest-pose placements, which viewer.js passes as its matrix), B~ the
// per-frame per-axis means. When the vertex order differs (Draco reorders,
// splits and drops vertices) each decoded vertex is matched to the original
// vertex with the nearest trajectory.

// Frames of one primitive, F x V x 3 (frame 0 the base), mapped by |matrix|.
// base: Float32Array V*3; targets: array of T Float32Array V*3 displacements;
// matrix: column-major 4x4 (Matrix4.elements) or null.
export function makeFrames(base, targets, matrix, triangles) {
  const V = base.length / 3, F = targets.length + 1;
  const m = matrix || [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const pos = new Float64Array(F * V * 3);
  for (let k = 0; k < F; ++k) {
    const t = k ? targets[k - 1] : null;
    for (let v = 0; v < V; ++v) {
      const x = base[3 * v] + (t ? t[3 * v] : 0), y = base[3 * v + 1] + (t ? t[3 * v + 1] : 0), z = base[3 * v + 2] + (t ? t[3 * v + 2] : 0);
      const o = (k * V + v) * 3;
      for (let r = 0; r < 3; ++r) pos[o + r] = m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r];
    }
  }
  return { V, F, pos, triangles: triangles || null };
}

class Grid {
  constructor(fr) {
    const { V, pos } = fr;
    this.fr = fr;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let v = 0; v < V; ++v)
      for (let a = 0; a < 3; ++a) {
        lo[a] = Math.min(lo[a], pos[3 * v + a]);
        hi[a] = Math.max(hi[a], pos[3 * v + a]);
      }
    let diag = 0;
    for (let a = 0; a < 3; ++a) diag = Math.max(diag, hi[a] - lo[a]);
    this.lo = lo;
    this.cell = Math.max(diag / Math.max(1, Math.cbrt(V)), 1e-12);
    this.cells = new Map();
    for (let v = 0; v < V; ++v) {
      const k = this.key(Math.floor((pos[3 * v] - lo[0]) / this.cell), Math.floor((pos[3 * v + 1] - lo[1]) / this.cell),
        Math.floor((pos[3 * v + 2] - lo[2]) / this.cell));
      let list = this.cells.get(k);
      if (!list) this.cells.set(k, (list = []));
      list.push(v);
    }
  }
  key(x, y, z) { return x + ',' + y + ',' + z; }
  dist(v, traj, F, best) {
    const { V, pos } = this.fr;
    let e = 0;
    for (let k = 0; k < F && e < best; ++k) {
      const o = (k * V + v) * 3;
      const dx = pos[o] - traj[3 * k], dy = pos[o + 1] - traj[3 * k + 1], dz = pos[o + 2] - traj[3 * k + 2];
      e += dx * dx + dy * dy + dz * dz;
    }
    return e;
  }
  // [vertex, squared trajectory distance] of the nearest trajectory.
  nearest(traj, F) {
    const c = [0, 1, 2].map((a) => Math.floor((traj[a] - this.lo[a]) / this.cell));
    let best = Infinity, bestV = -1;
    for (let r = 1; r <= 64 && bestV < 0; r *= 2)
      for (let x = c[0] - r; x <= c[0] + r; ++x)
        for (let y = c[1] - r; y <= c[1] + r; ++y)
          for (let z = c[2] - r; z <= c[2] + r; ++z) {
            const list = this.cells.get(this.key(x, y, z));
            if (!list) continue;
            for (const v of list) {
              const e = this.dist(v, traj, F, best);
              if (e < best) { best = e; bestV = v; }
            }
          }
    if (bestV < 0)
      for (let v = 0; v < this.fr.V; ++v) {
        const e = this.dist(v, traj, F, Infinity);
        if (e < best) { best = e; bestV = v; }
      }
    return [bestV, best];
  }
}

function trajectory(fr, v) {
  const t = new Float64Array(fr.F * 3);
  for (let k = 0; k < fr.F; ++k)
    for (let a = 0; a < 3; ++a) t[3 * k + a] = fr.pos[(k * fr.V + v) * 3 + a];
  return t;
}

function energy(fo, err) {
  let den = 0;
  for (let k = 0; k < fo.F; ++k) {
    const mean = [0, 0, 0], sq = [0, 0, 0];
    let n = 0;
    for (let v = 0; v < fo.V; ++v) {
      if (err && err[v] < 0) continue;
      ++n;
      for (let a = 0; a < 3; ++a) {
        const x = fo.pos[(k * fo.V + v) * 3 + a];
        mean[a] += x;
        sq[a] += x * x;
      }
    }
    if (n) for (let a = 0; a < 3; ++a) den += sq[a] - (mean[a] * mean[a]) / n;
  }
  return den;
}

// One primitive: { errSq, energySq, maxError, reordered, candidateError }
// candidateError: per decoded vertex, its RMS distance over the frames to the
// matched original trajectory (for an error colour map).
export function comparePrimitive(fo, fc) {
  if (fo.F !== fc.F) throw new Error('the decoded primitive has ' + (fc.F - 1) + ' targets, the original ' + (fo.F - 1));
  const Vo = fo.V, Vc = fc.V, F = fo.F;
  let err = new Float64Array(Vo).fill(Infinity);
  const candidateError = new Float32Array(Vc);
  const identity = Vo === Vc;
  if (identity) {
    for (let v = 0; v < Vo; ++v) {
      let e = 0;
      for (let i = 0; i < F * 3; i += 3) {
        const o = i * Vo + 3 * v;
        for (let a = 0; a < 3; ++a) {
          const d = fo.pos[o + a] - fc.pos[o + a];
          e += d * d;
        }
      }
      err[v] = e;
      candidateError[v] = Math.sqrt(e / F);
    }
  }
  const kgOf = (e) => {
    let num = 0;
    for (const x of e) num += x;
    const den = energy(fo, null);
    return den > 0 ? 100 * Math.sqrt(num / den) : 0;
  };
  const matched = !identity || kgOf(err) > 1.0;
  let maxSq = 0;
  if (matched) {
    err.fill(Infinity);
    const grid = new Grid(fo);
    const match = new Int32Array(Vc);
    for (let c = 0; c < Vc; ++c) {
      const t = trajectory(fc, c);
      const [o, e] = grid.nearest(t, F);
      match[c] = o;
      candidateError[c] = Math.sqrt(e / F);
      if (o >= 0) err[o] = Math.min(err[o], e);
      for (let k = 0; k < F; ++k) {
        let d2 = 0;
        for (let a = 0; a < 3; ++a) {
          const d = fo.pos[(k * Vo + o) * 3 + a] - t[3 * k + a];
          d2 += d * d;
        }
        maxSq = Math.max(maxSq, d2);
      }
    }
    const referenced = new Uint8Array(Vo).fill(fo.triangles && fo.triangles.length ? 0 : 1);
    if (fo.triangles) for (const i of fo.triangles) referenced[i] = 1;
    let cgrid = null;
    for (let o = 0; o < Vo; ++o) {
      if (Number.isFinite(err[o])) continue;
      if (!referenced[o]) { err[o] = -1; continue; }
      cgrid = cgrid || new Grid(fc);
      err[o] = cgrid.nearest(trajectory(fo, o), F)[1];
    }
  } else {
    for (let k = 0; k < F; ++k)
      for (let v = 0; v < Vo; ++v) {
        let d2 = 0;
        for (let a = 0; a < 3; ++a) {
          const d = fo.pos[(k * Vo + v) * 3 + a] - fc.pos[(k * Vc + v) * 3 + a];
          d2 += d * d;
        }
        maxSq = Math.max(maxSq, d2);
      }
  }
  let errSq = 0;
  for (const e of err) if (e >= 0) errSq += e;
  return { errSq, energySq: energy(fo, err), maxError: Math.sqrt(maxSq), reordered: matched, candidateError };
}

// All primitives: pairs of [originalFrames, decodedFrames].
export function kgError(pairs) {
  let errSq = 0, energySq = 0, maxError = 0;
  const perPrimitive = pairs.map(([fo, fc]) => {
    const r = comparePrimitive(fo, fc);
    errSq += r.errSq;
    energySq += r.energySq;
    maxError = Math.max(maxError, r.maxError);
    return r;
  });
  return { kg: energySq > 0 ? 100 * Math.sqrt(errSq / energySq) : 0, maxError, perPrimitive };
}
