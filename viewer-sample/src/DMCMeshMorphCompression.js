// DMCMeshMorphCompression.js - three.js GLTFLoader plugin for
// DMC_mesh_morph_compression (compressed POSITION / NORMAL morph targets).
//
//   import { DMCDecoder } from './dmc-decoder.js';
//   import { DMCMeshMorphCompression } from './DMCMeshMorphCompression.js';
//   loader.setDRACOLoader(dracoLoader);   // the base meshes are Draco by default
//   loader.register((parser) => new DMCMeshMorphCompression(parser, DMCDecoder));
//
// GLTFLoader has no per-primitive hook, so the plugin implements loadMesh: it
// lets the parser build the mesh (Draco base, attributes, and one zero-filled
// attribute shared by all targets, as the file's targets share one accessor
// without data), then decodes each primitive's streams against the triangle
// list and base positions of that geometry and gives every target its own
// Float32BufferAttribute.
//
// Bounding volumes: the geometry's hold the base and every target at full
// weight. A SkinnedMesh has its own, which three.js computes through the
// skeleton; the skeleton is bound after loadMesh, so the plugin computes
// them in afterRoot (all skins bound, every node's matrix known) and leaves
// them unset until then.
import { Box3, Float32BufferAttribute, Matrix4, Sphere, Vector3 } from 'three';

const NAME = 'DMC_mesh_morph_compression';

export class DMCMeshMorphCompression {
  /**
   * @param parser GLTFParser
   * @param decoder DMCDecoder (or createDMCDecoder()); may be omitted when
   *   the file lists the extension in extensionsUsed only (fallback data).
   * @param options { decodeFallback: false } decode streams even when the
   *   targets also carry float data (fallback files); { tangents: false }
   *   also decode TANGENT streams, into geometry.morphAttributes.tangent
   *   (three.js's shaders do not morph tangents, so by default they are
   *   not decoded).
   */
  constructor(parser, decoder, options = {}) {
    this.name = NAME;
    this.parser = parser;
    this.decoder = decoder || null;
    this.options = options;
    const json = parser.json;
    this.required = (json.extensionsRequired || []).includes(NAME);
    this.used = (json.extensionsUsed || []).includes(NAME);
    this.stats = [];      // one entry per decoded stream
    this._done = new Map();  // BufferGeometry -> Promise, for geometries shared by primitives
    this._decoded = new Set();  // geometries whose targets the plugin wrote
    this.skinnedBounds = { meshes: 0, ms: 0 };  // afterRoot's work
  }

  _hasData(accessorIndex) {
    const acc = this.parser.json.accessors[accessorIndex];
    return acc !== undefined && (acc.bufferView !== undefined || acc.sparse !== undefined);
  }

  // Whether a primitive's targets need the streams: their POSITION data is
  // absent (the default), or the caller asked to decode fallback files too.
  _needsDecode(prim) {
    const ext = prim.extensions && prim.extensions[NAME];
    if (!ext || !prim.targets) return false;
    if (this.options.decodeFallback) return true;
    return prim.targets.some((t) => t.POSITION !== undefined && !this._hasData(t.POSITION));
  }

  loadMesh(meshIndex) {
    if (!this.used) return null;
    const parser = this.parser;
    const meshDef = parser.json.meshes[meshIndex];
    const prims = meshDef.primitives.map((p) => this._needsDecode(p));
    if (!prims.some(Boolean)) return null;

    const decoder = this.decoder;
    if (!decoder || !decoder.supported) {
      // The targets have no data of their own (a fallback file would have):
      // without a decoder they would load as zeros.
      return Promise.reject(new Error('THREE.GLTFLoader: ' + NAME + (this.required ? ' is required' : ' is used') +
        ' by mesh ' + meshIndex + ' but no decoder is available: register the plugin with a DMCDecoder (' +
        (decoder ? 'WebAssembly is not supported here' : 'none was given') + ').'));
    }

    return Promise.all([decoder.ready, parser.loadMesh(meshIndex)]).then(async ([, object]) => {
      const meshes = object.isGroup ? object.children : [object];
      const jobs = [];
      meshes.forEach((mesh, i) => {
        const assoc = parser.associations.get(mesh);
        const p = assoc && assoc.primitives !== undefined ? assoc.primitives : i;
        if (!prims[p] || !mesh.geometry) return;
        jobs.push(this._decodeGeometry(mesh, meshDef.primitives[p], meshIndex, p).then(() => this._updateMesh(mesh, meshDef)));
      });
      await Promise.all(jobs);
      return object;
    });
  }

  _decodeGeometry(mesh, prim, meshIndex, primIndex) {
    let geometry = mesh.geometry;
    const ext = prim.extensions[NAME];
    const key = JSON.stringify(ext);
    const done = this._done.get(geometry);
    if (done) {
      if (done.key === key) return done.promise;
      // The parser's geometry cache merged two primitives whose streams
      // differ: give this mesh its own copy.
      geometry = mesh.geometry = geometry.clone();
    }
    const promise = this._decodePrimitive(geometry, prim, ext, meshIndex, primIndex);
    this._done.set(geometry, { key, promise });
    return promise;
  }

  async _triangles(geometry, prim) {
    const draco = prim.extensions && prim.extensions.KHR_draco_mesh_compression;
    const count = geometry.attributes.position.count;
    const mode = prim.mode === undefined ? 4 : prim.mode;
    if (draco || mode === 4) {
      if (geometry.index) return geometry.index.array;
      const all = new Uint32Array(count);
      for (let i = 0; i < count; ++i) all[i] = i;
      return all;
    }
    if (mode < 4) return new Uint32Array(0);
    // Strips and fans: unrolled from the file's list as glTF defines them
    // (three.js rotates the odd triangles of strips differently).
    let idx;
    if (prim.indices !== undefined) idx = (await this.parser.getDependency('accessor', prim.indices)).array;
    else idx = Uint32Array.from({ length: count }, (_, i) => i);
    const n = Math.max(0, idx.length - 2), out = new Uint32Array(3 * n);
    for (let i = 0; i < n; ++i) {
      if (mode === 5) { out[3 * i] = idx[i]; out[3 * i + 1] = idx[i + 1 + (i % 2)]; out[3 * i + 2] = idx[i + 2 - (i % 2)]; }
      else { out[3 * i] = idx[i + 1]; out[3 * i + 1] = idx[i + 2]; out[3 * i + 2] = idx[0]; }
    }
    return out;
  }

  async _decodePrimitive(geometry, prim, ext, meshIndex, primIndex) {
    const parser = this.parser;
    const decoder = this.decoder;
    const T = prim.targets.length;
    const positionAttr = geometry.attributes.position;
    const V = positionAttr.count;
    const base = floatsOf(positionAttr);
    const triangles = await this._triangles(geometry, prim);

    // Each attribute's streams, in target order: a long animation is split
    // into chunks of consecutive targets ("chunks", or arrays in "attributes").
    const list = (v) => (Array.isArray(v) ? v : [v]);
    const streams = [['position', 'POSITION', [ext.bufferView, ...(ext.chunks || [])]]];
    if (ext.attributes && ext.attributes.NORMAL !== undefined) streams.push(['normal', 'NORMAL', list(ext.attributes.NORMAL)]);
    if (this.options.tangents && ext.attributes && ext.attributes.TANGENT !== undefined)
      streams.push(['tangent', 'TANGENT', list(ext.attributes.TANGENT)]);

    const decoded = await Promise.all(streams.map(async ([name, semantic, views]) => {
      const where = NAME + ': mesh ' + meshIndex + ' primitive ' + primIndex + ' ' + semantic;
      const data = new Float32Array(T * V * 3);
      const stat = { mesh: meshIndex, primitive: primIndex, semantic, vertexCount: V, triangleCount: triangles.length / 3,
        targetCount: T, streamBytes: 0, outputBytes: data.byteLength, decodeMs: 0, wallMs: 0, worker: false,
        stages: null, info: null, chunks: views.length };
      const t0 = performance.now();
      let first = 0;
      for (const view of views) {
        if (view === undefined) throw new Error(where + ' stream has no bufferView');
        const buffer = await parser.getDependency('bufferView', view);
        const stream = new Uint8Array(buffer);
        const info = decoder.info(stream);
        if (info.vertexCount !== V || first + info.targetCount > T) {
          throw new Error(where + ' stream is for ' + info.vertexCount + ' vertices and ' + info.targetCount +
            ' targets from target ' + first + ', the primitive has ' + V + ' and ' + T);
        }
        let ms = 0, inWorker = false, stages = null;
        const part = await decoder.decodeAsync(stream, triangles, base, (t, w, st) => { ms = t; inWorker = w; stages = st; });
        data.set(part, first * V * 3);
        first += info.targetCount;
        stat.streamBytes += stream.length;
        stat.decodeMs += ms;
        stat.worker = inWorker;
        stat.stages = stat.stages || stages;
        stat.info = stat.info || info;
      }
      if (first !== T) throw new Error(where + ' streams hold ' + first + ' targets, the primitive has ' + T);
      stat.wallMs = performance.now() - t0;
      this.stats.push(stat);
      return [name, semantic, data, stat];
    }));

    const names = targetNames(parser.json.meshes[meshIndex]);
    geometry.userData.dmc = geometry.userData.dmc || {};
    for (const [name, semantic, data, stat] of decoded) {
      const list = [];
      for (let k = 0; k < T; ++k) {
        const attr = new Float32BufferAttribute(data.subarray(k * V * 3, (k + 1) * V * 3), 3);
        if (names && names[k] !== undefined) attr.name = String(names[k]);
        list.push(attr);
      }
      geometry.morphAttributes[name] = list;
      geometry.userData.dmc[semantic] = { streamBytes: stat.streamBytes, decodeMs: stat.decodeMs, worker: stat.worker };
    }
    if (ext.recomputeNormals && geometry.attributes.normal && !(ext.attributes && ext.attributes.NORMAL !== undefined)) {
      geometry.morphAttributes.normal = recomputedNormalTargets(geometry, triangles, decoded[0][2], T, names);
    }
    geometry.morphTargetsRelative = true;
    computeMorphBounds(geometry, base, decoded[0][2], T);
    this._decoded.add(geometry);
  }

  // Influences and names as GLTFLoader sets them (mesh.updateMorphTargets
  // alone would zero the weights and name targets by index).
  _updateMesh(mesh, meshDef) {
    const influences = mesh.morphTargetInfluences ? mesh.morphTargetInfluences.slice() : null;
    const dictionary = mesh.morphTargetDictionary;
    mesh.updateMorphTargets();
    if (influences && influences.length === mesh.morphTargetInfluences.length) {
      for (let i = 0; i < influences.length; ++i) mesh.morphTargetInfluences[i] = influences[i];
    } else if (meshDef.weights) {
      for (let i = 0; i < meshDef.weights.length && i < mesh.morphTargetInfluences.length; ++i)
        mesh.morphTargetInfluences[i] = meshDef.weights[i];
    }
    if (dictionary && Object.keys(dictionary).length === mesh.morphTargetInfluences.length) mesh.morphTargetDictionary = dictionary;
    // Not mesh.computeBoundingBox(): a SkinnedMesh has no skeleton yet (see afterRoot).
    if (mesh.isSkinnedMesh) mesh.boundingBox = mesh.boundingSphere = null;
  }

  // Every skin is bound now: the bounds of each skinned mesh with decoded
  // targets, in the pose the file loads in. Meshes loaded outside
  // GLTFLoader.parse (parser.getDependency) keep null bounds, which three.js
  // computes itself on first use.
  afterRoot(result) {
    if (!this._decoded.size) return null;
    const t0 = performance.now();
    for (const scene of result.scenes || [result.scene]) {
      if (!scene) continue;
      scene.updateMatrixWorld(true);
      scene.traverse((o) => {
        if (!o.isSkinnedMesh || !o.skeleton || !this._decoded.has(o.geometry)) return;
        computeSkinnedMorphBounds(o);
        ++this.skinnedBounds.meshes;
      });
    }
    this.skinnedBounds.ms = performance.now() - t0;
    return null;
  }
}

// The skinned mesh's own box and sphere (three.js's SkinnedMesh bounds, in
// the mesh's space after skinning) of the base and of base + target k at
// full weight, for every k, in the skeleton's current pose. Two passes over
// the points (box, then the sphere about its centre), none stored: a long
// skinned animation has (T + 1) V of them.
function computeSkinnedMorphBounds(mesh) {
  const g = mesh.geometry;
  const base = floatsOf(g.attributes.position);
  const targets = (g.morphAttributes.position || []).map((a) => floatsOf(a));
  const blend = blendedSkinMatrices(mesh);
  const V = base.length / 3;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  const q = new Float64Array(3);
  for (let v = 0; v < V; ++v)
    for (let k = -1; k < targets.length; ++k) {
      skinPoint(blend, v, base, k < 0 ? null : targets[k], q);
      for (let a = 0; a < 3; ++a) {
        if (q[a] < lo[a]) lo[a] = q[a];
        if (q[a] > hi[a]) hi[a] = q[a];
      }
    }
  mesh.boundingBox = new Box3();
  mesh.boundingSphere = new Sphere();
  if (V === 0) return;
  mesh.boundingBox.set(new Vector3(...lo), new Vector3(...hi));
  const c = mesh.boundingBox.getCenter(new Vector3());
  let r2 = 0;
  for (let v = 0; v < V; ++v)
    for (let k = -1; k < targets.length; ++k) {
      skinPoint(blend, v, base, k < 0 ? null : targets[k], q);
      r2 = Math.max(r2, (q[0] - c.x) ** 2 + (q[1] - c.y) ** 2 + (q[2] - c.z) ** 2);
    }
  mesh.boundingSphere.set(c, Math.sqrt(r2));
}

// Vertex v of base (+ target d) through its blended skin matrix, into q.
function skinPoint(blend, v, base, d, q) {
  const i = 3 * v, m = 12 * v;
  const x = base[i] + (d ? d[i] : 0), y = base[i + 1] + (d ? d[i + 1] : 0), z = base[i + 2] + (d ? d[i + 2] : 0);
  q[0] = blend[m] * x + blend[m + 3] * y + blend[m + 6] * z + blend[m + 9];
  q[1] = blend[m + 1] * x + blend[m + 4] * y + blend[m + 7] * z + blend[m + 10];
  q[2] = blend[m + 2] * x + blend[m + 5] * y + blend[m + 8] * z + blend[m + 11];
}

// Per vertex, the weighted sum of its bones' transforms (boneTransforms),
// 12 values each: the matrix SkinnedMesh.applyBoneTransform applies.
function blendedSkinMatrices(mesh) {
  const g = mesh.geometry;
  const joints = floatsOf(g.attributes.skinIndex), weights = floatsOf(g.attributes.skinWeight);
  const n = g.attributes.skinIndex.itemSize, V = g.attributes.position.count;
  const bones = boneTransforms(mesh);
  const out = new Float64Array(12 * V);
  for (let v = 0; v < V; ++v)
    for (let c = 0; c < n; ++c) {
      const w = weights[n * v + c], b = bones[joints[n * v + c]];
      if (w === 0 || !b) continue;
      for (let i = 0; i < 12; ++i) out[12 * v + i] += w * b[i];
    }
  return out;
}

// Per bone, the affine part (column-major 3x4) of bindMatrixInverse *
// bone.matrixWorld * boneInverse * bindMatrix, which SkinnedMesh's
// applyBoneTransform applies with the vertex's weights.
function boneTransforms(mesh) {
  const { bones, boneInverses } = mesh.skeleton;
  const t = new Matrix4();
  return bones.map((bone, i) => {
    if (!bone) return null;
    t.multiplyMatrices(mesh.bindMatrixInverse, bone.matrixWorld).multiply(boneInverses[i]).multiply(mesh.bindMatrix);
    const e = t.elements;
    return [e[0], e[1], e[2], e[4], e[5], e[6], e[8], e[9], e[10], e[12], e[13], e[14]];
  });
}

// Bounds of the base and of every frame base + target k, hence of any blend
// with non-negative weights summing to at most 1 (three.js's own
// computeBoundingBox accumulates the targets' boxes and grows with T).
function computeMorphBounds(geometry, base, displacements, T) {
  const V = base.length / 3;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let k = -1; k < T; ++k) {
    const o = k * V * 3;
    for (let i = 0; i < 3 * V; i += 3)
      for (let a = 0; a < 3; ++a) {
        const x = base[i + a] + (k >= 0 ? displacements[o + i + a] : 0);
        if (x < lo[a]) lo[a] = x;
        if (x > hi[a]) hi[a] = x;
      }
  }
  if (!geometry.boundingBox) geometry.boundingBox = new Box3();
  if (V === 0) { geometry.boundingBox.makeEmpty(); lo.fill(0); hi.fill(0); }
  else geometry.boundingBox.set(new Vector3(...lo), new Vector3(...hi));
  const c = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  let r2 = 0;
  for (let k = -1; k < T; ++k) {
    const o = k * V * 3;
    for (let i = 0; i < 3 * V; i += 3) {
      let d2 = 0;
      for (let a = 0; a < 3; ++a) {
        const d = base[i + a] + (k >= 0 ? displacements[o + i + a] : 0) - c[a];
        d2 += d * d;
      }
      if (d2 > r2) r2 = d2;
    }
  }
  if (!geometry.boundingSphere) geometry.boundingSphere = new Sphere();
  geometry.boundingSphere.set(new Vector3(...c), Math.sqrt(r2));
}

function targetNames(meshDef) {
  return meshDef.extras && Array.isArray(meshDef.extras.targetNames) ? meshDef.extras.targetNames : null;
}

// The attribute's values as plain floats (Float32Array view when possible;
// gathered, denormalised, for interleaved or quantised attributes).
function floatsOf(attr) {
  if (!attr.isInterleavedBufferAttribute && attr.array instanceof Float32Array && !attr.normalized &&
      attr.array.length === attr.count * attr.itemSize) return attr.array;
  const out = new Float32Array(attr.count * attr.itemSize);
  for (let i = 0; i < attr.count; ++i)
    for (let c = 0; c < attr.itemSize; ++c) out[i * attr.itemSize + c] = attr.getComponent(i, c);
  return out;
}

// recomputeNormals: per target, the area-weighted vertex normals of
// base + displacement minus the base's own normals (so influence 1 of a
// target shows exactly the recomputed normals of that frame).
function recomputedNormalTargets(geometry, triangles, displacements, T, names) {
  const V = geometry.attributes.position.count;
  const base = floatsOf(geometry.attributes.position);
  const baseNormal = floatsOf(geometry.attributes.normal);
  const out = new Float32Array(T * V * 3);
  const p = new Float32Array(V * 3), n = new Float32Array(V * 3);
  const list = [];
  for (let k = 0; k < T; ++k) {
    const d = displacements.subarray(k * V * 3, (k + 1) * V * 3);
    for (let i = 0; i < 3 * V; ++i) p[i] = base[i] + d[i];
    n.fill(0);
    for (let f = 0; f + 2 < triangles.length; f += 3) {
      const a = 3 * triangles[f], b = 3 * triangles[f + 1], c = 3 * triangles[f + 2];
      const e1x = p[b] - p[a], e1y = p[b + 1] - p[a + 1], e1z = p[b + 2] - p[a + 2];
      const e2x = p[c] - p[a], e2y = p[c + 1] - p[a + 1], e2z = p[c + 2] - p[a + 2];
      const nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
      n[a] += nx; n[a + 1] += ny; n[a + 2] += nz;
      n[b] += nx; n[b + 1] += ny; n[b + 2] += nz;
      n[c] += nx; n[c + 1] += ny; n[c + 2] += nz;
    }
    const o = out.subarray(k * V * 3, (k + 1) * V * 3);
    for (let v = 0; v < 3 * V; v += 3) {
      const len = Math.hypot(n[v], n[v + 1], n[v + 2]);
      if (len > 0) {
        o[v] = n[v] / len - baseNormal[v]; o[v + 1] = n[v + 1] / len - baseNormal[v + 1]; o[v + 2] = n[v + 2] / len - baseNormal[v + 2];
      }  // isolated vertex: keep the base normal (zero displacement)
    }
    const attr = new Float32BufferAttribute(o, 3);
    if (names && names[k] !== undefined) attr.name = String(names[k]);
    list.push(attr);
  }
  return list;
}
