// Node tests: the WebAssembly module itself, its decodes against the native
// decoder (bit for bit, SHA-256 of the float32 targets), error handling, and
// the GLTFLoader plugin on files three.js can parse in Node (no Draco there).
//
// Run: node --test tests/node.test.mjs (run-tests.sh makes the inputs first)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { AnimationClip, AnimationMixer, Vector3 } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { DMCDecoder, createDMCDecoder } from '../src/dmc-decoder.js';
import { DMCMeshMorphCompression } from '../src/DMCMeshMorphCompression.js';
import { makeInputs } from './make-inputs.mjs';
import { readGLB, bufferViewBytes, compressedPrimitives, primitiveTriangles, accessorArray, targetData, sha256 } from './lib/glb.mjs';

const HERE = dirname(fileURLToPath(import.meta.url));
const WASM = resolve(HERE, '../build/dmc_decoder.wasm');
const manifest = makeInputs({ quick: process.env.DMC_QUICK === '1', log: () => {} });
for (const s of manifest.skipped) console.log('# skipped input ' + s);

// Each semantic's stream views in target order: POSITION's bufferView then
// its "chunks"; NORMAL and TANGENT one view or an array.
const list = (v) => (v === undefined ? [] : Array.isArray(v) ? v : [v]);
const STREAMS = [['POSITION', (e) => [e.bufferView, ...(e.chunks || [])]], ['NORMAL', (e) => list(e.attributes && e.attributes.NORMAL)],
  ['TANGENT', (e) => list(e.attributes && e.attributes.TANGENT)]];

// Every stream of a case, with the inputs a loader would pass: the triangle
// list and base positions of the natively decoded file (Draco expanded in
// the order the Draco decoder produces). A stream may be split into chunks
// of consecutive targets: |streams| lists them, |expected| is all targets.
function streamsOf(c) {
  const comp = readGLB(c.compressed), dec = readGLB(c.decoded);
  const out = [];
  for (const { mesh, primitive, ext } of compressedPrimitives(comp)) {
    const dp = dec.json.meshes[mesh].primitives[primitive];
    for (const [semantic, views] of STREAMS) {
      const v = views(ext);
      if (!v.length) continue;
      out.push({
        mesh, primitive, semantic, streams: v.map((x) => bufferViewBytes(comp, x)),
        triangles: primitiveTriangles(dec, dp), base: accessorArray(dec, dp.attributes.POSITION),
        expected: dp.targets.some((t) => t[semantic] !== undefined) ? targetData(dec, dp, semantic) : null,
      });
    }
  }
  return out;
}

// Decodes a semantic's chunks in order and concatenates them.
async function decodeChunks(decoder, s, async = false) {
  const parts = [];
  for (const stream of s.streams) parts.push(async ? await decoder.decodeAsync(stream, s.triangles, s.base) : decoder.decode(stream, s.triangles, s.base));
  const out = new Float32Array(parts.reduce((a, p) => a + p.length, 0));
  let o = 0;
  for (const p of parts) { out.set(p, o); o += p.length; }
  return out;
}

function parseWithPlugin(path, decoder = DMCDecoder, options) {
  const buf = readFileSync(path);
  const loader = new GLTFLoader();
  loader.setMeshoptDecoder(MeshoptDecoder);
  loader.register((p) => new DMCMeshMorphCompression(p, decoder, options));
  return loader.parseAsync(buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength), '');
}

// mesh/primitive -> geometry, via the parser's associations.
function geometries(gltf) {
  const out = new Map(), objects = new Map();
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    const a = gltf.parser.associations.get(o);
    if (!a || a.meshes === undefined) return;
    const key = a.meshes + '/' + (a.primitives || 0);
    if (!out.has(key)) out.set(key, o.geometry);
    (objects.get(key) || objects.set(key, []).get(key)).push(o);
  });
  return { geometries: out, objects };
}

const VARIANTS = [['mvp', 'dmc_decoder'], ['simd', 'dmc_decoder.simd']];
const DECODERS = [['simd', DMCDecoder.variant === 'simd' ? DMCDecoder : createDMCDecoder({ simd: true })], ['mvp', createDMCDecoder({ simd: false })]];

for (const [variant, file] of VARIANTS) {
  test(`WebAssembly module (${variant}): size, imports, exports, no encoder code`, () => {
    const path = resolve(HERE, '../build/' + file + '.wasm');
    assert.ok(existsSync(path), path + ' missing: run build-wasm.sh');
    const bytes = readFileSync(path);
    const gz = gzipSync(bytes, { level: 9 }).length;
    const js = readFileSync(resolve(HERE, '../src/dmc-decoder.js'));
    const jsGz = gzipSync(js, { level: 9 }).length;
    console.log(`# ${file}.wasm: ${bytes.length} bytes, ${gz} gzipped; with src/dmc-decoder.js (${js.length} B, ${jsGz} gzipped): ` +
      `${bytes.length + js.length} bytes, ${gz + jsGz} gzipped`);
    assert.ok(gz + jsGz < 32 * 1024, 'gzipped size ' + (gz + jsGz) + ' is over 32 KB');
    const m = new WebAssembly.Module(bytes);
    // Only imports dmc-decoder.js implements.
    const imports = WebAssembly.Module.imports(m).map((i) => i.module + '.' + i.name);
    const known = ['env.emscripten_notify_memory_growth', 'wasi_snapshot_preview1.clock_time_get', 'wasi_snapshot_preview1.proc_exit'];
    assert.deepEqual(imports.filter((i) => !known.includes(i)), [], 'unexpected imports');
    console.log('# imports: ' + imports.join(', '));
    const exports = WebAssembly.Module.exports(m).map((e) => e.name);
    for (const e of ['memory', 'malloc', 'free', 'dmcw_info', 'dmcw_decode', 'dmcw_error_detail', 'dmcw_result_string'])
      assert.ok(exports.includes(e), 'missing export ' + e);
    const names = functionNames(readFileSync(resolve(HERE, '../build/' + file + '.names.wasm')));
    assert.ok(names.length > 20, 'name section not found');
    const bad = names.filter((n) => /encode|encoder|RangeEncoder|write_header|seal_stream|put_u|tinygltf|draco|Eigen|pca|gate_|feature_fit|basis_coder|bit_cost|std::__2::vector|printf/i.test(n));
    assert.deepEqual(bad, [], 'encoder or unexpected symbols in the module');
    console.log('# ' + names.length + ' functions, none from the encoder, tinygltf, Draco or Eigen');
  });
}

// Function names from the "name" custom section (subsection 1).
function functionNames(bytes) {
  const m = new WebAssembly.Module(bytes);
  const sec = WebAssembly.Module.customSections(m, 'name')[0];
  if (!sec) return [];
  const b = new Uint8Array(sec);
  let p = 0;
  const leb = () => { let r = 0, s = 0, x; do { x = b[p++]; r |= (x & 0x7f) << s; s += 7; } while (x & 0x80); return r >>> 0; };
  const names = [];
  while (p < b.length) {
    const id = b[p++], size = leb(), end = p + size;
    if (id === 1) {
      const n = leb();
      for (let i = 0; i < n; ++i) { leb(); const len = leb(); names.push(new TextDecoder().decode(b.subarray(p, p + len))); p += len; }
    }
    p = end;
  }
  return names;
}

for (const c of manifest.cases) {
  test(`${c.name}: WASM decode equals native decode bit for bit`, async () => {
    const streams = streamsOf(c);
    assert.ok(streams.length > 0, 'no dmc streams in ' + c.compressed);
    for (const [variant, decoder] of DECODERS) {
      await decoder.ready;
      for (const s of streams) {
        const where = `mesh ${s.mesh} primitive ${s.primitive} ${s.semantic}`;
        let floats = 0, T = 0;
        s.streams.forEach((stream, chunk) => {
          const info = decoder.info(stream);
          const ni = c.info.primitives.find((p) => p.mesh === s.mesh && p.primitive === s.primitive &&
            (p.semantic || 'POSITION') === s.semantic && (p.chunk || 0) === chunk);
          assert.ok(ni, where + ' chunk ' + chunk + ': not in dmc info');
          assert.equal(info.vertexCount, ni.vertices, where);
          assert.equal(info.targetCount + 1, ni.frames, where);
          assert.equal(info.basisSize, ni.basis_size, where);
          assert.equal(stream.length, ni.stream_bytes, where);
          floats += info.outputFloats;
          T += info.targetCount;
        });
        const out = await decodeChunks(decoder, s);
        assert.equal(out.length, floats);
        if (s.expected) assert.equal(sha256(out), sha256(s.expected), `${where} (${variant}): hash differs from the native decode`);
        const again = await decodeChunks(decoder, s, true);
        assert.equal(sha256(again), sha256(out), where + ': decodeAsync differs');
        console.log(`# ${c.name} ${where} (${variant}): V=${s.base.length / 3} T=${T} in ${s.streams.length} stream(s), sha256 ${sha256(out).slice(0, 16)} = native`);
      }
    }
  });

  if (!c.draco || c.skinned) {
    test(`${c.name}: GLTFLoader plugin in Node gives the native targets`, { skip: c.draco && 'Draco in the file (no DRACOLoader in Node)' }, async () => {
      const gltf = await parseWithPlugin(c.compressed, DMCDecoder, { tangents: true });
      const { geometries: geos, objects } = geometries(gltf);
      const dec = readGLB(c.decoded);
      const comp = readGLB(c.compressed);
      let checked = 0;
      for (const { mesh, primitive, prim, ext } of compressedPrimitives(comp)) {
        const key = mesh + '/' + primitive;
        const g = geos.get(key);
        assert.ok(g, key + ': no geometry');
        const dp = dec.json.meshes[mesh].primitives[primitive];
        const morphs = g.morphAttributes.position;
        assert.equal(morphs.length, prim.targets.length);
        assert.equal(new Set(morphs).size, morphs.length, key + ': targets share an attribute');
        assert.equal(g.morphTargetsRelative, true);
        assert.equal(sha256(...morphs.map((a) => a.array)), sha256(targetData(dec, dp)), key + ': position targets differ');
        if (ext.attributes && ext.attributes.NORMAL !== undefined)
          assert.equal(sha256(...g.morphAttributes.normal.map((a) => a.array)), sha256(targetData(dec, dp, 'NORMAL')), key + ': normal targets differ');
        if (ext.attributes && ext.attributes.TANGENT !== undefined)
          assert.equal(sha256(...g.morphAttributes.tangent.map((a) => a.array)), sha256(targetData(dec, dp, 'TANGENT')), key + ': tangent targets differ');
        if (ext.recomputeNormals && g.attributes.normal) {
          const n = g.morphAttributes.normal;
          assert.equal(n.length, prim.targets.length, key + ': recomputed normal targets');
          const bn = g.attributes.normal.array;
          for (const k of [0, n.length - 1]) {
            for (let v = 0; v < g.attributes.position.count; v += 97) {
              const l = Math.hypot(bn[3 * v] + n[k].array[3 * v], bn[3 * v + 1] + n[k].array[3 * v + 1], bn[3 * v + 2] + n[k].array[3 * v + 2]);
              assert.ok(Math.abs(l - 1) < 1e-3, key + ': recomputed normal of target ' + k + ' vertex ' + v + ' has length ' + l);
            }
          }
        }
        // Bounds hold every frame.
        const base = g.attributes.position;  // quantised and normalised positions read as loaders see them
        for (const k of [0, morphs.length - 1])
          for (let v = 0; v < base.count; ++v)
            for (let a = 0; a < 3; ++a) {
              const x = base.getComponent(v, a) + morphs[k].array[3 * v + a];
              assert.ok(x >= g.boundingBox.min.getComponent(a) - 1e-6 && x <= g.boundingBox.max.getComponent(a) + 1e-6, key + ': bounding box');
            }
        // A SkinnedMesh's own bounds (set in afterRoot, the skeleton bound)
        // hold every full-weight target as three.js skins it.
        for (const o of objects.get(key)) if (o.isSkinnedMesh) checkSkinnedBounds(o, key, clipPoses(gltf, o));
        // Weights and names as the file has them.
        const meshDef = comp.json.meshes[mesh];
        for (const o of objects.get(key)) {
          assert.equal(o.morphTargetInfluences.length, prim.targets.length);
          if (meshDef.weights) assert.deepEqual(o.morphTargetInfluences, meshDef.weights);
          if (meshDef.extras && meshDef.extras.targetNames)
            assert.deepEqual(Object.keys(o.morphTargetDictionary), meshDef.extras.targetNames);
        }
        ++checked;
      }
      if (c.reuse) {
        let users = 0;
        gltf.scene.traverse((o) => { if (o.isMesh && o.geometry === geos.get('0/0')) ++users; });
        assert.ok(users >= 3, 'reused mesh: expected the shared geometry on >= 3 objects, got ' + users);
      }
      const plugin = gltf.parser.plugins.DMC_mesh_morph_compression;
      console.log(`# ${c.name}: ${checked} primitives through the plugin, ${plugin.stats.length} streams decoded`);
    });
  }
}

// The weights of |o| at every key of every clip (weight tracks only: the
// joints stay in the pose the file loads in).
function clipPoses(gltf, o) {
  const poses = [], saved = o.morphTargetInfluences.slice();
  for (const clip of gltf.animations) {
    const tracks = clip.tracks.filter((t) => t.name.endsWith('.morphTargetInfluences'));
    if (!tracks.length) continue;
    const mixer = new AnimationMixer(gltf.scene);
    mixer.clipAction(new AnimationClip(clip.name, clip.duration, tracks)).play();
    for (const t of new Set(tracks.flatMap((x) => [...x.times]))) {
      mixer.setTime(t);
      poses.push(o.morphTargetInfluences.slice());
    }
    mixer.stopAllAction();
  }
  saved.forEach((w, i) => { o.morphTargetInfluences[i] = w; });
  return poses;
}

// A SkinnedMesh's own bounds hold its vertices as three.js skins them, with
// each target at full weight and in every clip pose.
function checkSkinnedBounds(o, key, clip) {
  assert.ok(o.skeleton, key + ': skeleton bound');
  assert.ok(o.boundingBox && o.boundingSphere, key + ': skinned bounds set after load');
  const inf = o.morphTargetInfluences, saved = inf.slice(), p = new Vector3();
  const eps = 1e-5 * o.boundingBox.min.distanceTo(o.boundingBox.max);
  const poses = [...Array.from({ length: inf.length + 1 }, (_, k) => inf.map((_, i) => (i === k - 1 ? 1 : 0))), ...clip];
  let n = 0;
  poses.forEach((pose, k) => {
    pose.forEach((w, i) => { inf[i] = w; });
    for (let v = 0; v < o.geometry.attributes.position.count; ++v, ++n) {
      o.getVertexPosition(v, p);
      assert.ok(o.boundingBox.distanceToPoint(p) <= eps, `${key}: pose ${k} vertex ${v} outside the skinned box`);
      assert.ok(p.distanceTo(o.boundingSphere.center) <= o.boundingSphere.radius + eps, `${key}: pose ${k} vertex ${v} outside the skinned sphere`);
    }
  });
  saved.forEach((w, i) => { inf[i] = w; });
  console.log(`# ${key}: skinned bounds hold ${n} skinned positions (base, every target, ${clip.length} clip poses)`);
}

test('errors: truncated, corrupt, wrong connectivity, wrong base', async () => {
  await DMCDecoder.ready;
  const c = manifest.cases.find((x) => x.name === 'wave-sheet');
  const [{ streams: [stream], triangles, base: b0, expected }] = streamsOf(c);
  const s = { stream, triangles, base: b0, expected };
  const code = (f) => { try { f(); } catch (e) { return e.code; } return 0; };
  assert.equal(code(() => DMCDecoder.decode(s.stream.subarray(0, 20), s.triangles, s.base)), -2);
  const bad = s.stream.slice();
  bad[0] ^= 0xff;
  assert.equal(code(() => DMCDecoder.decode(bad, s.triangles, s.base)), -3);
  const tris = s.triangles.slice();
  [tris[0], tris[1]] = [tris[1], tris[0]];
  assert.equal(code(() => DMCDecoder.decode(s.stream, tris, s.base)), -8);
  const base = s.base.slice();
  base[0] += 1e-3;
  assert.equal(code(() => DMCDecoder.decode(s.stream, s.triangles, base)), -11);
  try { DMCDecoder.decode(s.stream, s.triangles, base); } catch (e) { assert.match(e.message, /base/i); console.log('# ' + e.message); }
  // Residual bytes flipped: rejected or decoded, never a crash.
  for (let i = 40; i < s.stream.length; i += 37) {
    const x = s.stream.slice();
    x[i] ^= 0x5a;
    code(() => DMCDecoder.decode(x, s.triangles, s.base));
  }
  // The module still works afterwards.
  const again = DMCDecoder.decode(s.stream, s.triangles, s.base);
  assert.equal(sha256(again), sha256(s.expected.subarray(0, again.length)));
});

test('decoders from bytes and compiled modules; plugin errors', async () => {
  const fromBytes = createDMCDecoder({ wasm: readFileSync(WASM) });
  await fromBytes.ready;
  const c = manifest.cases.find((x) => x.name === 'bending-tube-raw');
  const gltf = await parseWithPlugin(c.compressed, fromBytes);
  assert.ok(gltf.scene);
  await assert.rejects(parseWithPlugin(c.compressed, null), /DMC_mesh_morph_compression is required but|is required by mesh 0 but no decoder/);
  await assert.rejects(createDMCDecoder({ wasm: new URL('file:///nonexistent/dmc.wasm') }).ready);
  // A fallback file loads its float targets without any decoder...
  const fb = manifest.cases.find((x) => x.name === 'blob-moon-fallback');
  const plain = await parseWithPlugin(fb.compressed, null);
  let n = 0;
  plain.scene.traverse((o) => { if (o.isMesh && o.geometry.morphAttributes.position) n += o.geometry.morphAttributes.position.length; });
  assert.ok(n > 0);
  // ... and with decodeFallback the streams replace them, bit-identically.
  const both = await parseWithPlugin(fb.compressed, DMCDecoder, { decodeFallback: true });
  assert.equal(both.parser.plugins.DMC_mesh_morph_compression.stats.length, 1);
  const dec = readGLB(fb.decoded);
  const g = geometries(both).geometries.get('0/0');
  assert.equal(sha256(...g.morphAttributes.position.map((a) => a.array)), sha256(targetData(dec, dec.json.meshes[0].primitives[0])));
});
