// Generates the animations in samples/: small, deterministic morph-target
// GLBs laid out like the standard datasets (base = frame 1, target k = frame
// k+1 minus frame 1, a one-hot LINEAR weights track at 25 fps), and
// skinned-face.glb, laid out like an avatar's face instead: a skinned mesh
// with local blendshapes that one clip mixes while it turns the joints.
//
//   make_samples OUTDIR
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

using Json = nlohmann::json;

namespace {

struct Mesh {
  std::vector<float> rest;  // V x 3
  std::vector<uint32_t> tris;
};

using Deform = std::function<void(const float* rest, float t, float* out)>;

void append(std::vector<uint8_t>& bin, const void* data, size_t n) {
  while (bin.size() % 4) bin.push_back(0);
  const uint8_t* p = static_cast<const uint8_t*>(data);
  bin.insert(bin.end(), p, p + n);
}

// Pads |bin|, sets buffers[0] and writes JSON and BIN chunks; returns the file size.
size_t write_glb_file(const std::string& path, Json& j, std::vector<uint8_t>& bin) {
  while (bin.size() % 4) bin.push_back(0);
  j["buffers"] = Json::array({{{"byteLength", bin.size()}}});
  std::string text = j.dump();
  while (text.size() % 4) text.push_back(' ');
  std::ofstream out(path, std::ios::binary);
  auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);
  u32(2);
  u32(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);
  out.write(text.data(), std::streamsize(text.size()));
  u32(uint32_t(bin.size()));
  u32(0x004E4942);
  out.write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
  return 12 + 8 + text.size() + 8 + bin.size();
}

void write_glb(const std::string& path, const std::string& name, const Mesh& mesh, int frames,
               const Deform& deform) {
  const size_t V = mesh.rest.size() / 3;
  std::vector<std::vector<float>> pos(frames, std::vector<float>(V * 3));
  for (int f = 0; f < frames; ++f) {
    float t = float(f) / float(frames);
    for (size_t v = 0; v < V; ++v) deform(&mesh.rest[3 * v], t, &pos[f][3 * v]);
  }
  Json j;
  j["asset"] = {{"version", "2.0"}, {"generator", "dmc make_samples"}};
  j["scene"] = 0;
  j["scenes"] = Json::array({{{"nodes", {0}}}});
  j["nodes"] = Json::array({{{"mesh", 0}, {"name", name}}});
  std::vector<uint8_t> bin;
  Json views = Json::array(), accessors = Json::array();
  auto add_view = [&](const void* data, size_t n, int target) {
    append(bin, data, n);
    Json v = {{"buffer", 0}, {"byteOffset", bin.size() - n}, {"byteLength", n}};
    if (target) v["target"] = target;
    views.push_back(v);
    return int(views.size()) - 1;
  };
  auto add_vec3 = [&](const std::vector<float>& d) {
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t v = 0; v < V; ++v)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], d[3 * v + a]);
        hi[a] = std::max(hi[a], d[3 * v + a]);
      }
    int view = add_view(d.data(), d.size() * 4, 34962);
    accessors.push_back({{"bufferView", view}, {"componentType", 5126}, {"count", V}, {"type", "VEC3"},
                         {"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}});
    return int(accessors.size()) - 1;
  };
  int base = add_vec3(pos[0]);
  std::vector<uint16_t> idx(mesh.tris.begin(), mesh.tris.end());
  int iview = add_view(idx.data(), idx.size() * 2, 34963);
  accessors.push_back({{"bufferView", iview}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}});
  int index_acc = int(accessors.size()) - 1;
  Json targets = Json::array(), names = Json::array(), weights = Json::array();
  for (int f = 1; f < frames; ++f) {
    std::vector<float> d(V * 3);
    for (size_t i = 0; i < V * 3; ++i) d[i] = pos[f][i] - pos[0][i];
    targets.push_back({{"POSITION", add_vec3(d)}});
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame_%04d", f);
    names.push_back(buf);
    weights.push_back(0.0);
  }
  // One-hot weights: at frame f only target f-1 is 1.
  std::vector<float> times(frames), w(size_t(frames) * (frames - 1), 0.0f);
  for (int f = 0; f < frames; ++f) {
    times[f] = float(f) / 25.0f;
    if (f > 0) w[size_t(f) * (frames - 1) + (f - 1)] = 1.0f;
  }
  int tview = add_view(times.data(), times.size() * 4, 0);
  accessors.push_back({{"bufferView", tview}, {"componentType", 5126}, {"count", frames}, {"type", "SCALAR"},
                       {"min", {times.front()}}, {"max", {times.back()}}});
  int wview = add_view(w.data(), w.size() * 4, 0);
  accessors.push_back({{"bufferView", wview}, {"componentType", 5126}, {"count", w.size()}, {"type", "SCALAR"}});
  int tacc = int(accessors.size()) - 2, wacc = int(accessors.size()) - 1;
  j["meshes"] = Json::array({{{"name", name},
                              {"primitives", Json::array({{{"attributes", {{"POSITION", base}}},
                                                           {"indices", index_acc},
                                                           {"mode", 4},
                                                           {"targets", targets}}})},
                              {"weights", weights},
                              {"extras", {{"targetNames", names}}}}});
  j["animations"] = Json::array(
      {{{"name", name},
        {"samplers", Json::array({{{"input", tacc}, {"output", wacc}, {"interpolation", "LINEAR"}}})},
        {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})}}});
  j["accessors"] = accessors;
  j["bufferViews"] = views;
  write_glb_file(path, j, bin);
  std::printf("%s: %zu vertices, %zu triangles, %d frames\n", path.c_str(), V, mesh.tris.size() / 3, frames);
}

Mesh grid(int nx, int ny, float size) {
  Mesh m;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x) {
      m.rest.push_back(size * (float(x) / nx - 0.5f));
      m.rest.push_back(0.0f);
      m.rest.push_back(size * (float(y) / ny - 0.5f));
    }
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      uint32_t a = uint32_t(y * (nx + 1) + x), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
      m.tris.insert(m.tris.end(), {a, c, b, b, c, d});
    }
  return m;
}

Mesh tube(int around, int along, float radius, float length) {
  Mesh m;
  for (int i = 0; i <= along; ++i)
    for (int k = 0; k < around; ++k) {
      float a = 6.2831853f * float(k) / float(around);
      m.rest.push_back(radius * std::cos(a));
      m.rest.push_back(length * float(i) / float(along));
      m.rest.push_back(radius * std::sin(a));
    }
  for (int i = 0; i < along; ++i)
    for (int k = 0; k < around; ++k) {
      uint32_t a = uint32_t(i * around + k), b = uint32_t(i * around + (k + 1) % around);
      uint32_t c = a + uint32_t(around), d = b + uint32_t(around);
      m.tris.insert(m.tris.end(), {a, b, c, b, d, c});
    }
  return m;
}

// Icosphere by repeated subdivision, vertices on the unit sphere.
Mesh sphere(int levels) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  Mesh m;
  float base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                       {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : base) {
    float n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    m.rest.insert(m.rest.end(), {p[0] / n, p[1] / n, p[2] / n});
  }
  m.tris = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
            3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (int l = 0; l < levels; ++l) {
    std::vector<uint32_t> next;
    std::vector<std::pair<uint64_t, uint32_t>> mids;
    auto mid = [&](uint32_t a, uint32_t b) {
      uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      for (auto& kv : mids)
        if (kv.first == key) return kv.second;
      float p[3];
      for (int k = 0; k < 3; ++k) p[k] = m.rest[3 * a + k] + m.rest[3 * b + k];
      float n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      m.rest.insert(m.rest.end(), {p[0] / n, p[1] / n, p[2] / n});
      uint32_t id = uint32_t(m.rest.size() / 3 - 1);
      mids.push_back({key, id});
      return id;
    };
    for (size_t i = 0; i < m.tris.size(); i += 3) {
      uint32_t a = m.tris[i], b = m.tris[i + 1], c = m.tris[i + 2];
      uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    m.tris = next;
  }
  return m;
}

void merge(Mesh& a, const Mesh& b) {
  uint32_t off = uint32_t(a.rest.size() / 3);
  a.rest.insert(a.rest.end(), b.rest.begin(), b.rest.end());
  for (uint32_t i : b.tris) a.tris.push_back(i + off);
}


// ---- skinned-face.glb: a skinned head whose local blendshapes a clip mixes.

float smoothstep(float e0, float e1, float x) {
  float t = std::min(1.0f, std::max(0.0f, (x - e0) / (e1 - e0)));
  return t * t * (3 - 2 * t);
}

float gauss(const float* p, float cx, float cy, float cz, float s) {
  float dx = p[0] - cx, dy = p[1] - cy, dz = p[2] - cz;
  return std::exp(-(dx * dx + dy * dy + dz * dz) / (s * s));
}

// A surface of revolution around y with poles: a head (ellipsoid, 0.55 x
// 0.7 x 0.6 about y = 1.5) narrowing into a neck that ends at y = 0.3.
Mesh head_surface(int around, int rings) {
  Mesh m;
  const float pi = 3.14159265f;
  auto ring = [&](float th, float& y, float& r) {
    float neck = smoothstep(0.62f * pi, 0.8f * pi, th);
    float y_head = 1.5f + 0.7f * std::cos(th), r_head = std::sin(th);
    float y_neck = 1.5f + 0.7f * std::cos(0.62f * pi) - 0.8f * (th - 0.62f * pi);
    y = y_head + neck * (y_neck - y_head);
    r = r_head + neck * (0.4f - r_head);
  };
  m.rest.insert(m.rest.end(), {0.0f, 2.2f, 0.0f});
  for (int i = 1; i <= rings; ++i) {
    float y, r;
    ring(pi * float(i) / float(rings + 1), y, r);
    for (int k = 0; k < around; ++k) {
      float a = 6.2831853f * float(k) / float(around);
      m.rest.insert(m.rest.end(), {0.55f * r * std::cos(a), y, 0.6f * r * std::sin(a)});
    }
  }
  float y_end, r_end;
  ring(pi, y_end, r_end);
  m.rest.insert(m.rest.end(), {0.0f, y_end, 0.0f});
  const uint32_t A = uint32_t(around), last = uint32_t(m.rest.size() / 3 - 1);
  for (uint32_t k = 0; k < A; ++k) m.tris.insert(m.tris.end(), {0, 1 + (k + 1) % A, 1 + k});
  for (uint32_t i = 0; i + 1 < uint32_t(rings); ++i)
    for (uint32_t k = 0; k < A; ++k) {
      uint32_t a = 1 + i * A + k, b = 1 + i * A + (k + 1) % A, c = a + A, d = b + A;
      m.tris.insert(m.tris.end(), {a, b, c, b, d, c});
    }
  for (uint32_t k = 0; k < A; ++k) {
    uint32_t a = 1 + (uint32_t(rings) - 1) * A + k, b = 1 + (uint32_t(rings) - 1) * A + (k + 1) % A;
    m.tris.insert(m.tris.end(), {a, b, last});
  }
  return m;
}

// Area-weighted unit vertex normals.
std::vector<float> vertex_normals(const std::vector<float>& pos, const std::vector<uint32_t>& tris) {
  std::vector<float> n(pos.size(), 0.0f);
  for (size_t f = 0; f < tris.size(); f += 3) {
    const float *a = &pos[3 * tris[f]], *b = &pos[3 * tris[f + 1]], *c = &pos[3 * tris[f + 2]];
    float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float x[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    for (uint32_t i : {tris[f], tris[f + 1], tris[f + 2]})
      for (int k = 0; k < 3; ++k) n[3 * i + k] += x[k];
  }
  for (size_t i = 0; i < n.size(); i += 3) {
    float l = std::sqrt(n[i] * n[i] + n[i + 1] * n[i + 1] + n[i + 2] * n[i + 2]);
    for (int k = 0; k < 3; ++k) n[i + k] = l > 0 ? n[i + k] / l : (k == 1 ? 1.0f : 0.0f);
  }
  return n;
}

struct Part {
  Mesh mesh;
  std::vector<float> normals;
  std::vector<uint8_t> joints;   // V x 4
  std::vector<float> weights;    // V x 4, sums of 1
  std::vector<std::vector<float>> targets, normal_targets;  // V x 3 displacements each
  int material = 0;
};

const char* const kFaceTargets[] = {"jawOpen", "mouthSmileLeft", "mouthSmileRight", "browInnerUp",
                                    "eyeBlinkLeft", "eyesLookLeft", "noseSneer"};
const int kFaceTargetCount = 7;

// Displacement of head vertex p by target k: each moves its own region; the
// nose target is 1 % of the jaw's amplitude (small-target fidelity).
void head_target(int k, const float* p, float* d) {
  d[0] = d[1] = d[2] = 0.0f;
  float front = smoothstep(0.0f, 0.25f, p[2]);
  if (k == 0) {  // the jaw turns down about x through (0, 1.4, 0)
    float w = smoothstep(1.42f, 1.22f, p[1]) * smoothstep(0.7f, 0.95f, p[1]) * smoothstep(-0.1f, 0.3f, p[2]);
    float a = 0.3f * w, y = p[1] - 1.4f, z = p[2];
    d[1] = y * std::cos(a) + z * std::sin(a) - y;
    d[2] = -y * std::sin(a) + z * std::cos(a) - z;
  } else if (k == 1 || k == 2) {
    float side = k == 1 ? 1.0f : -1.0f, g = front * gauss(p, 0.25f * side, 1.22f, 0.5f, 0.13f);
    d[0] = 0.03f * side * g; d[1] = 0.05f * g; d[2] = -0.02f * g;
  } else if (k == 3) {
    float g = front * gauss(p, 0.0f, 1.85f, 0.45f, 0.2f);
    d[1] = 0.06f * g;
  } else if (k == 4) {
    float g = front * gauss(p, 0.22f, 1.74f, 0.5f, 0.08f);
    d[1] = -0.05f * g; d[2] = 0.01f * g;
  } else if (k == 6) {
    float g = front * gauss(p, 0.0f, 1.5f, 0.6f, 0.08f);
    d[1] = 0.0023f * g;
  }
}

// Eyes: blink squashes the left eye, look shifts both; the rest do not move them.
void eye_target(int k, const float* p, const float* centre, float* d) {
  d[0] = d[1] = d[2] = 0.0f;
  if (k == 4 && centre[0] > 0) d[1] = -0.85f * (p[1] - centre[1]);
  if (k == 5) d[0] = 0.025f;
}

// Weights of joints root (0), neck (1), head (2) by height.
void skin_by_height(Part& part) {
  size_t V = part.mesh.rest.size() / 3;
  for (size_t v = 0; v < V; ++v) {
    float y = part.mesh.rest[3 * v + 1];
    float head = smoothstep(1.05f, 1.3f, y), root = 1.0f - smoothstep(0.45f, 0.85f, y);
    float w[3] = {root, 1.0f - root - head, head};
    uint8_t j[4] = {0, 0, 0, 0};
    float out[4] = {0, 0, 0, 0};
    int n = 0;
    for (int i = 0; i < 3; ++i)
      if (w[i] > 0) { j[n] = uint8_t(i); out[n] = w[i]; ++n; }
    part.joints.insert(part.joints.end(), j, j + 4);
    part.weights.insert(part.weights.end(), out, out + 4);
  }
}

Part make_head() {
  Part head;
  head.mesh = head_surface(36, 24);
  head.normals = vertex_normals(head.mesh.rest, head.mesh.tris);
  skin_by_height(head);
  size_t V = head.mesh.rest.size() / 3;
  for (int k = 0; k < kFaceTargetCount; ++k) {
    std::vector<float> d(3 * V), moved(head.mesh.rest);
    for (size_t v = 0; v < V; ++v) head_target(k, &head.mesh.rest[3 * v], &d[3 * v]);
    for (size_t i = 0; i < 3 * V; ++i) moved[i] += d[i];
    std::vector<float> n = vertex_normals(moved, head.mesh.tris);
    for (size_t i = 0; i < 3 * V; ++i) n[i] -= head.normals[i];
    head.targets.push_back(d);
    head.normal_targets.push_back(n);
  }
  return head;
}

Part make_eyes() {
  Part eyes;
  eyes.material = 1;
  const float centres[2][3] = {{0.22f, 1.66f, 0.5f}, {-0.22f, 1.66f, 0.5f}};
  for (const auto& c : centres) {
    Mesh e = sphere(2);
    for (size_t i = 0; i < e.rest.size(); ++i) e.rest[i] = c[i % 3] + 0.08f * e.rest[i];
    merge(eyes.mesh, e);
  }
  eyes.normals = vertex_normals(eyes.mesh.rest, eyes.mesh.tris);
  size_t V = eyes.mesh.rest.size() / 3;
  for (size_t v = 0; v < V; ++v) {
    eyes.joints.insert(eyes.joints.end(), {2, 0, 0, 0});
    eyes.weights.insert(eyes.weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  }
  for (int k = 0; k < kFaceTargetCount; ++k) {
    std::vector<float> d(3 * V);
    for (size_t v = 0; v < V; ++v) eye_target(k, &eyes.mesh.rest[3 * v], centres[v < V / 2 ? 0 : 1], &d[3 * v]);
    eyes.targets.push_back(d);
  }
  return eyes;
}

// Shoulders: no targets, skinned to the root.
Part make_body() {
  Part body;
  body.material = 2;
  body.mesh = sphere(2);
  for (size_t v = 0; v < body.mesh.rest.size(); v += 3) {
    body.mesh.rest[v] *= 0.95f;
    body.mesh.rest[v + 1] = 0.15f + 0.32f * body.mesh.rest[v + 1];
    body.mesh.rest[v + 2] *= 0.45f;
  }
  body.normals = vertex_normals(body.mesh.rest, body.mesh.tris);
  for (size_t v = 0; v < body.mesh.rest.size() / 3; ++v) {
    body.joints.insert(body.joints.end(), {0, 0, 0, 0});
    body.weights.insert(body.weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  }
  return body;
}

struct GlbBuilder {
  std::vector<uint8_t> bin;
  Json views = Json::array(), accessors = Json::array();

  int view(const void* data, size_t n, int target) {
    append(bin, data, n);
    Json v = {{"buffer", 0}, {"byteOffset", bin.size() - n}, {"byteLength", n}};
    if (target) v["target"] = target;
    views.push_back(v);
    return int(views.size()) - 1;
  }
  int accessor(Json a) {
    accessors.push_back(std::move(a));
    return int(accessors.size()) - 1;
  }
  int floats(const std::vector<float>& d, int comps, const char* type, int target, bool bounds) {
    Json a = {{"bufferView", view(d.data(), d.size() * 4, target)}, {"componentType", 5126},
              {"count", d.size() / size_t(comps)}, {"type", type}};
    if (bounds) {
      std::vector<float> lo(comps, 1e30f), hi(comps, -1e30f);
      for (size_t i = 0; i < d.size(); ++i) {
        lo[i % comps] = std::min(lo[i % comps], d[i]);
        hi[i % comps] = std::max(hi[i % comps], d[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    return accessor(a);
  }
};

Json part_primitive(GlbBuilder& b, const Part& p) {
  Json attrs = {{"POSITION", b.floats(p.mesh.rest, 3, "VEC3", 34962, true)},
                {"NORMAL", b.floats(p.normals, 3, "VEC3", 34962, false)},
                {"JOINTS_0", b.accessor({{"bufferView", b.view(p.joints.data(), p.joints.size(), 34962)},
                                         {"componentType", 5121}, {"count", p.joints.size() / 4}, {"type", "VEC4"}})},
                {"WEIGHTS_0", b.floats(p.weights, 4, "VEC4", 34962, false)}};
  std::vector<uint16_t> idx(p.mesh.tris.begin(), p.mesh.tris.end());
  Json prim = {{"attributes", attrs}, {"material", p.material}, {"mode", 4},
               {"indices", b.accessor({{"bufferView", b.view(idx.data(), idx.size() * 2, 34963)},
                                       {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}})}};
  if (p.targets.empty()) return prim;
  Json targets = Json::array();
  for (size_t k = 0; k < p.targets.size(); ++k) {
    Json t = {{"POSITION", b.floats(p.targets[k], 3, "VEC3", 34962, true)}};
    if (!p.normal_targets.empty()) t["NORMAL"] = b.floats(p.normal_targets[k], 3, "VEC3", 34962, false);
    targets.push_back(t);
  }
  prim["targets"] = targets;
  return prim;
}

// One clip, 2.4 s: the weights mix several targets at every key (jaw,
// smiles, brow, nose at once; a blink and a look on top), the neck turns and
// the head nods.
Json face_animation(GlbBuilder& b) {
  const int keys = 25;
  const float pi = 3.14159265f;
  std::vector<float> times(keys), w, neck, head;
  for (int i = 0; i < keys; ++i) {
    float t = 0.1f * float(i);
    times[i] = t;
    auto sin2 = [](float x) { return std::sin(x) * std::sin(x); };
    float in_smile = t >= 0.4f && t <= 1.6f ? 1.0f : 0.0f, in_smile_r = t >= 0.6f && t <= 1.8f ? 1.0f : 0.0f;
    float look = t >= 1.2f ? 0.8f * sin2(pi * (t - 1.2f) / 1.2f) : 0.0f;
    float wk[kFaceTargetCount] = {0.5f - 0.5f * std::cos(2 * pi * t / 0.8f), in_smile * 0.8f * sin2(pi * (t - 0.4f) / 1.2f),
                                  in_smile_r * 0.8f * sin2(pi * (t - 0.6f) / 1.2f), 0.6f * sin2(pi * t / 2.4f),
                                  std::max(0.0f, 1.0f - std::fabs(t - 1.1f) / 0.15f), look,
                                  0.5f + 0.5f * std::sin(2 * pi * t / 0.6f)};
    w.insert(w.end(), wk, wk + kFaceTargetCount);
    float yaw = 0.25f * std::sin(2 * pi * t / 2.4f), nod = 0.15f * std::sin(4 * pi * t / 2.4f);
    neck.insert(neck.end(), {0.0f, std::sin(yaw / 2), 0.0f, std::cos(yaw / 2)});
    head.insert(head.end(), {std::sin(nod / 2), 0.0f, 0.0f, std::cos(nod / 2)});
  }
  int input = b.floats(times, 1, "SCALAR", 0, true);
  Json samplers = Json::array();
  for (const auto* out : {&w, &neck, &head})
    samplers.push_back({{"input", input}, {"interpolation", "LINEAR"},
                        {"output", b.floats(*out, out == &w ? 1 : 4, out == &w ? "SCALAR" : "VEC4", 0, false)}});
  Json channels = Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}},
                               {{"sampler", 1}, {"target", {{"node", 3}, {"path", "rotation"}}}},
                               {{"sampler", 2}, {"target", {{"node", 4}, {"path", "rotation"}}}}});
  return Json::array({{{"name", "talk"}, {"samplers", samplers}, {"channels", channels}}});
}

Json pbr(const char* name, float r, float g, float bl, float rough) {
  return {{"name", name}, {"pbrMetallicRoughness", {{"baseColorFactor", {r, g, bl, 1.0f}}, {"metallicFactor", 0.0f},
                                                    {"roughnessFactor", rough}}}};
}

// Nodes: 0 face (mesh 0, skin 0), 1 body (mesh 1, skin 0), joints 2 root ->
// 3 neck (y 0.95) -> 4 head (y 0.45 more, the jaw's pivot height).
void write_skinned_face(const std::string& path) {
  Part head = make_head(), eyes = make_eyes(), body = make_body();
  GlbBuilder b;
  Json face_prims = Json::array({part_primitive(b, head), part_primitive(b, eyes)});
  Json body_prim = part_primitive(b, body);
  const float joint_y[3] = {0.0f, 0.95f, 1.4f};
  std::vector<float> ibm;
  for (float y : joint_y) ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -y, 0, 1});
  int ibm_acc = b.floats(ibm, 16, "MAT4", 0, false);
  Json j;
  j["asset"] = {{"version", "2.0"}, {"generator", "dmc make_samples"}};
  j["scene"] = 0;
  j["scenes"] = Json::array({{{"nodes", {0, 1, 2}}}});
  j["nodes"] = Json::array({{{"name", "face"}, {"mesh", 0}, {"skin", 0}},
                            {{"name", "body"}, {"mesh", 1}, {"skin", 0}},
                            {{"name", "root"}, {"children", {3}}},
                            {{"name", "neck"}, {"translation", {0.0f, 0.95f, 0.0f}}, {"children", {4}}},
                            {{"name", "head"}, {"translation", {0.0f, 0.45f, 0.0f}}}});
  j["skins"] = Json::array({{{"name", "rig"}, {"joints", {2, 3, 4}}, {"skeleton", 2}, {"inverseBindMatrices", ibm_acc}}});
  Json names = Json::array(), weights = Json::array();
  for (int k = 0; k < kFaceTargetCount; ++k) {
    names.push_back(kFaceTargets[k]);
    weights.push_back(0.0);
  }
  j["meshes"] = Json::array({{{"name", "face"}, {"primitives", face_prims}, {"weights", weights},
                              {"extras", {{"targetNames", names}}}},
                             {{"name", "body"}, {"primitives", Json::array({body_prim})}}});
  j["materials"] = Json::array({pbr("skin", 0.86f, 0.62f, 0.5f, 0.6f), pbr("eye", 0.92f, 0.92f, 0.9f, 0.2f),
                                pbr("shirt", 0.2f, 0.32f, 0.62f, 0.8f)});
  j["animations"] = face_animation(b);
  j["accessors"] = b.accessors;
  j["bufferViews"] = b.views;
  size_t bytes = write_glb_file(path, j, b.bin);
  auto peak = [](const std::vector<float>& d) {
    float m = 0;
    for (size_t i = 0; i < d.size(); i += 3) m = std::max(m, std::sqrt(d[i] * d[i] + d[i + 1] * d[i + 1] + d[i + 2] * d[i + 2]));
    return m;
  };
  std::printf("%s: face %zu + %zu vertices, body %zu, %d targets (largest jaw %.4f, nose %.5f), %zu bytes\n", path.c_str(),
              head.mesh.rest.size() / 3, eyes.mesh.rest.size() / 3, body.mesh.rest.size() / 3, kFaceTargetCount,
              peak(head.targets[0]), peak(head.targets[6]), bytes);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_samples OUTDIR\n");
    return 2;
  }
  std::string dir = argv[1];
  const float pi2 = 6.2831853f;

  // A cloth-like sheet with a travelling wave and a slow fold: boundaries.
  write_glb(dir + "/wave-sheet.glb", "wave-sheet", grid(28, 28, 2.0f), 48,
            [&](const float* p, float t, float* o) {
              float r = std::sqrt(p[0] * p[0] + p[2] * p[2]);
              o[0] = p[0];
              o[1] = 0.12f * std::sin(pi2 * (1.5f * r - t)) * (0.4f + r) + 0.2f * p[0] * p[0] * std::sin(pi2 * t);
              o[2] = p[2];
            });

  // A tube that bends like a finger and twists along its length.
  write_glb(dir + "/bending-tube.glb", "bending-tube", tube(24, 40, 0.25f, 3.0f), 60,
            [&](const float* p, float t, float* o) {
              // Bend in the x-y plane with curvature k about a centre at x = 1/k.
              float k = 0.5f * std::sin(pi2 * t);
              float twist = 0.8f * std::sin(2 * pi2 * t) * p[1] / 3.0f;
              float x = p[0] * std::cos(twist) - p[2] * std::sin(twist);
              float z = p[0] * std::sin(twist) + p[2] * std::cos(twist);
              if (std::fabs(k) < 1e-4f) {
                o[0] = x;
                o[1] = p[1];
              } else {
                float r = 1.0f / k, ang = p[1] * k;
                o[0] = r - (r - x) * std::cos(ang);
                o[1] = (r - x) * std::sin(ang);
              }
              o[2] = z;
            });

  // A pulsing blob with a small orbiting moon: two components.
  Mesh blob = sphere(3);
  Mesh moon = sphere(1);
  for (float& f : moon.rest) f *= 0.25f;
  size_t blob_vertices = blob.rest.size() / 3;
  merge(blob, moon);
  write_glb(dir + "/blob-moon.glb", "blob-moon", blob, 40, [&](const float* p, float t, float* o) {
    bool is_moon = std::fabs(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - 0.0625f) < 1e-3f;
    if (!is_moon) {
      float bump = 0.15f * std::sin(3 * p[0] + pi2 * t) * std::cos(2 * p[1] - pi2 * t) +
                   0.08f * std::sin(5 * p[2] + 2 * pi2 * t);
      for (int a = 0; a < 3; ++a) o[a] = p[a] * (1 + bump);
    } else {
      float a = pi2 * t;
      o[0] = p[0] + 1.6f * std::cos(a);
      o[1] = p[1] + 0.3f * std::sin(2 * a);
      o[2] = p[2] + 1.6f * std::sin(a);
    }
  });
  (void)blob_vertices;

  write_skinned_face(dir + "/skinned-face.glb");
  return 0;
}
