// Generates the animations in samples/: small, deterministic morph-target
// GLBs laid out like the standard datasets (base = frame 1, target k = frame
// k+1 minus frame 1, a one-hot LINEAR weights track at 25 fps).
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
  while (bin.size() % 4) bin.push_back(0);
  j["accessors"] = accessors;
  j["bufferViews"] = views;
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
  return 0;
}
