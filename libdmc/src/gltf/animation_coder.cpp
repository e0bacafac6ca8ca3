#include "animation_coder.h"

#include <cmath>
#include <cstring>
#include <map>

#include "accessor.h"

namespace dmc {
namespace gltf {

namespace {

int components_of(const std::string& type) {
  return type == "SCALAR" ? 1 : type == "VEC3" ? 3 : type == "VEC4" ? 4 : 0;
}

float round_mantissa(float f) {
  if (!std::isfinite(f) || f == 0) return f;
  int e;
  double m = std::frexp(double(f), &e);
  return float(std::ldexp(std::nearbyint(std::ldexp(m, 16)), e - 16));
}

// The rewritten sampler data of a document, packed into one bufferView (a
// view per track would cost more JSON than a short track has data).
struct Pack {
  std::vector<uint8_t> bytes;
  std::vector<std::pair<size_t, size_t>> placed;  // accessor, byteOffset
  std::map<uint32_t, size_t> one_key_inputs;      // time's bits -> accessor

  template <typename T>
  void add(size_t accessor, const std::vector<T>& values) {
    while (bytes.size() % 4) bytes.push_back(0);
    placed.emplace_back(accessor, bytes.size());
    const uint8_t* p = reinterpret_cast<const uint8_t*>(values.data());
    bytes.insert(bytes.end(), p, p + values.size() * sizeof(T));
  }

  void write(Document* doc) {
    if (placed.empty()) return;
    const int view = add_buffer_view(doc, bytes);
    for (auto [a, offset] : placed) {
      Json& acc = doc->json["accessors"][a];
      acc["bufferView"] = view;
      if (offset) acc["byteOffset"] = offset;
      else acc.erase("byteOffset");
    }
  }
};

// A plain float accessor with data, read as floats; false otherwise.
bool plain_floats(const Document& doc, int index, int components, std::vector<float>* out) {
  const Json& acc = member(doc.json, "accessors");
  if (index < 0 || size_t(index) >= acc.size()) return false;
  const Json& a = acc[size_t(index)];
  if (a.value("componentType", 0) != 5126 || !a.contains("bufferView") || a.contains("sparse") ||
      components_of(a.value("type", "")) != components)
    return false;
  return read_floats(doc, index, components, out).ok;
}

// The first key's values repeated at every key.
template <typename T>
bool constant(const std::vector<T>& v, size_t per_key) {
  for (size_t i = per_key; i < v.size(); ++i)
    if (v[i] != v[i % per_key]) return false;
  return true;
}

struct Track {
  Json* sampler;
  std::string path;
};

// Samplers with the path of the channels that use them (one path each).
std::vector<Track> tracks_of(Json& anim) {
  std::vector<Track> out;
  if (!anim.contains("samplers") || !anim["samplers"].is_array()) return out;
  std::map<int64_t, std::string> path;
  std::map<int64_t, bool> mixed;
  for (const Json& ch : member(anim, "channels")) {
    int64_t s = ch.value("sampler", int64_t(-1));
    std::string p = member(ch, "target").value("path", "");
    if (path.count(s) && path[s] != p) mixed[s] = true;
    path[s] = p;
  }
  Json& samplers = anim["samplers"];
  for (size_t s = 0; s < samplers.size(); ++s)
    if (path.count(int64_t(s)) && !mixed[int64_t(s)]) out.push_back({&samplers[s], path[int64_t(s)]});
  return out;
}

void compact_track(Document* doc, Json& sampler, const std::string& path, const std::map<int64_t, int>& uses,
                   Pack* pack, AnimationReport* r) {
  if (!sampler.is_object() || sampler.value("interpolation", "LINEAR") == "CUBICSPLINE") return;
  int64_t in = sampler.value("input", int64_t(-1)), out = sampler.value("output", int64_t(-1));
  auto u = uses.find(out);
  if (u == uses.end() || u->second != 1 || in < 0) return;
  const int comps = path == "rotation" ? 4 : path == "weights" ? 1 : 3;
  std::vector<float> times, values;
  if (!plain_floats(*doc, int(in), 1, &times) || !plain_floats(*doc, int(out), comps, &values)) return;
  if (times.empty() || values.size() % times.size() != 0) return;
  const size_t per_key = values.size() / times.size();
  Json& accessors = doc->json["accessors"];
  r->bytes_before += values.size() * 4;
  // Quantised first: keys that differ only by float noise become equal, and
  // the track constant.
  // Rotations, and weights within [-1, 1], as normalised 16-bit integers
  // (unsigned where no weight is negative); the rest as rounded floats.
  float lo = 0, hi = 0;
  for (float v : values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const bool integers = path == "rotation" || (path == "weights" && lo >= -1 && hi <= 1);
  const bool unsigned_ints = path == "weights" && lo >= 0;
  std::vector<int16_t> q;
  if (integers) {
    q.resize(values.size());
    for (size_t i = 0; i < values.size(); ++i) {
      float v = std::max(-1.0f, std::min(1.0f, values[i]));
      // 12 significant bits, as gltfpack's default: the low bits left zero
      // are what the transport's compression removes.
      double grid = unsigned_ints ? 65535.0 / 16 : 32767.0 / 16;
      double x = std::nearbyint(double(v) * grid) * 16;
      q[i] = unsigned_ints ? int16_t(uint16_t(std::min(65535.0, x))) : int16_t(std::max(-32767.0, std::min(32767.0, x)));
    }
  } else {
    for (float& v : values) v = round_mantissa(v);
  }
  const bool flat = times.size() > 1 && (q.empty() ? constant(values, per_key) : constant(q, per_key));
  if (flat) {
    // One key holds the whole track: the same pose at every time.
    values.resize(per_key);
    if (!q.empty()) q.resize(per_key);
    uint32_t bits;
    std::memcpy(&bits, &times[0], 4);
    auto known = pack->one_key_inputs.find(bits);
    if (known == pack->one_key_inputs.end()) {
      accessors.push_back(
          {{"componentType", 5126}, {"count", 1}, {"type", "SCALAR"}, {"min", {times[0]}}, {"max", {times[0]}}});
      known = pack->one_key_inputs.emplace(bits, accessors.size() - 1).first;
      pack->add(known->second, std::vector<float>{times[0]});
    }
    sampler["input"] = known->second;
    ++r->constant_tracks;
  }
  Json& acc = accessors[size_t(out)];
  acc.erase("byteOffset");
  acc.erase("min");
  acc.erase("max");
  acc["count"] = values.size() / size_t(comps);
  if (!q.empty()) {
    pack->add(size_t(out), q);
    acc["componentType"] = unsigned_ints ? 5123 : 5122;
    acc["normalized"] = true;
    r->bytes_after += q.size() * 2;
    ++r->integer_tracks;
  } else {
    pack->add(size_t(out), values);
    r->bytes_after += values.size() * 4;
    ++r->rounded_tracks;
  }
}

}  // namespace

void compact_animations(Document* doc, AnimationReport* report) {
  std::map<int64_t, int> uses;
  for_each_accessor_ref(doc->json, [&](Json& ref) { ++uses[ref.get<int64_t>()]; });
  if (!doc->json.contains("animations") || !doc->json["animations"].is_array()) return;
  Pack pack;
  for (Json& anim : doc->json["animations"])
    for (const Track& t : tracks_of(anim)) compact_track(doc, *t.sampler, t.path, uses, &pack, report);
  pack.write(doc);
}

}  // namespace gltf
}  // namespace dmc
