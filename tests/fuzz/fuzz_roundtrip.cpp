// fuzz_roundtrip: encode, then decode, meshes made from the input.
//
// The input describes a small primitive (V <= 48 vertices, T <= 6 targets,
// M <= 95 triangles whose indices come from the input or from a grid, strip
// or fan with damage: degenerate, duplicated, flipped and non-manifold
// triangles), its base positions and motion at scales from 2^-24 to 2^100,
// and the encoder options (fixed k and N or an error target; strategy, cost,
// predictor, basis precision).
//
// Checked: the encoder either refuses with a message (never its internal
// self-check failure) or writes a stream that dmc_read_info and dmc_decode
// accept, whose header matches the stats, and whose decoded targets have
// exactly the error the encoder reported; an error target is met; and a
// second encode with more threads writes the same bytes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "fuzz_common.h"

using namespace dmc;
using namespace dmc::fuzz;

namespace {

MorphPrimitive make_primitive(Reader& in) {
  MorphPrimitive m;
  const uint32_t V = 1 + in.u8() % 48;
  const uint32_t T = 1 + in.u8() % 6;
  const uint32_t M = in.u8() % 96;
  const uint8_t shape = in.u8();
  m.vertex_count = V;
  uint32_t w = 2;
  while (w * w < V) ++w;
  for (uint32_t t = 0; t < M; ++t) {
    uint32_t a, b, c;
    switch (shape & 3) {
      case 0:  // from the input
        a = in.u8() % V, b = in.u8() % V, c = in.u8() % V;
        break;
      case 1: {  // grid
        uint32_t cell = (t / 2) % std::max<uint32_t>(1, (w - 1) * (w - 1));
        uint32_t v00 = (cell / (w - 1)) * w + cell % (w - 1);
        a = (t & 1) ? v00 + 1 : v00, b = v00 + w, c = (t & 1) ? v00 + w + 1 : v00 + 1;
        a %= V, b %= V, c %= V;
        break;
      }
      case 2:  // strip
        a = t % V, b = (t + 1 + (t & 1)) % V, c = (t + 2 - (t & 1)) % V;
        break;
      default:  // fan, or many triangles on one edge
        a = 0, b = (1 + t) % V, c = (2 + t) % V;
        if (shape & 4) b = 1 % V, c = (2 + t) % V;
        break;
    }
    if ((shape & 8) && (in.u8() & 7) == 0) {  // damage from the input
      uint8_t k = in.u8();
      if (k & 1) b = a;
      if (k & 2) std::swap(b, c);
      if ((k & 4) && t > 0) {
        a = m.indices[3 * (t - 1)];
        b = m.indices[3 * (t - 1) + 1];
        c = m.indices[3 * (t - 1) + 2];
      }
    }
    m.indices.insert(m.indices.end(), {a, b, c});
  }
  // Mostly 2^-24 .. 2^24; sometimes up to 2^100 (about 1e30, near float's end).
  const uint8_t se = in.u8();
  const int scale_exp = se < 200 ? int(se % 49) - 24 : int(se - 200) * 2 - 10;
  const float scale = std::ldexp(1.0f, scale_exp);
  const uint8_t layout = in.u8();
  m.base.resize(size_t(V) * 3);
  for (uint32_t v = 0; v < V; ++v)
    for (int a = 0; a < 3; ++a) {
      float g = a == 0 ? float(v % w) : a == 2 ? float(v / w) : 0.0f;
      float x = (layout & 1) ? float(in.i8()) : g + float(in.i8()) / 256.0f;
      if ((layout & 6) == 2 && a > 0) x = 0;  // collinear
      if ((layout & 6) == 4) x = 0;           // all at one point
      m.base[3 * v + a] = x * scale;
    }
  const uint8_t motion = in.u8();
  const float amp = std::ldexp(1.0f, int(in.u8() % 33) - 24) * scale;
  m.targets.resize(size_t(T) * V * 3);
  for (uint32_t t = 0; t < T; ++t)
    for (uint32_t v = 0; v < V; ++v)
      for (int a = 0; a < 3; ++a) {
        float* d = &m.targets[(size_t(t) * V + v) * 3 + a];
        const float* p = &m.base[3 * v];
        float ph = float(t + 1) / float(T + 1);
        switch (motion & 3) {
          case 0:  // from the input
            *d = float(in.i8()) * amp;
            break;
          case 1:  // smooth wave
            *d = amp * std::sin(6.2831853f * ph + 3 * p[(a + 2) % 3] / scale);
            break;
          case 2:  // rigid translation
            *d = amp * ph * float(a + 1);
            break;
          default:  // still
            *d = 0;
            break;
        }
      }
  return m;
}

EncodeOptions make_options(Reader& in, uint32_t T) {
  EncodeOptions o;
  const uint8_t k = in.u8();
  o.strategy = k & 3;
  o.cost = (k >> 2) & 1;
  o.predictor = (k >> 3) & 1;
  static const double precisions[] = {1.0, 0.25, 4.0, 1.0};
  o.basis_precision = precisions[(k >> 4) & 3];
  o.threads = 1;
  if (k & 0x40) {
    static const double errors[] = {0.01, 0.05, 0.2, 1.0, 5.0, 30.0, 100.0, 0.001};
    o.mode = RateMode::kErrorTarget;
    o.error_pct = errors[in.u8() & 7];
  } else {
    o.mode = RateMode::kFixed;
    o.quant_bits = double(int(in.u8() % 40) - 8) / 2;  // -4 .. 15.5
    o.basis_size = in.u8() % (3 * T + 2);
  }
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;
  Reader in(data, size);
  const bool check_threads = (in.u8() & 7) == 0;
  MorphPrimitive m = make_primitive(in);
  const uint32_t V = m.vertex_count, T = m.target_count();
  EncodeOptions o = make_options(in, T);

  std::vector<uint8_t> stream;
  EncodeStats stats;
  Status st = encode_morph(m, o, &stream, &stats);
  if (!st.ok) {
    FUZZ_CHECK(!st.message.empty());
    if (st.message.find("internal error") != std::string::npos)
      std::fprintf(stderr, "encoder: %s\n", st.message.c_str());
    FUZZ_CHECK(st.message.find("internal error") == std::string::npos);
    return 0;
  }

  // The decoder accepts the stream; its header is what the stats say.
  std::vector<uint8_t> exact(stream);
  dmc_info info;
  const char* detail = nullptr;
  FUZZ_CHECK(dmc_read_info(exact.data(), exact.size(), nullptr, &info, &detail) == DMC_OK);
  FUZZ_CHECK(info.vertex_count == V && info.target_count == T);
  FUZZ_CHECK(info.triangle_count == m.indices.size() / 3);
  FUZZ_CHECK(info.basis_size == stats.basis_size && info.strategy == o.strategy &&
             info.predictor == o.predictor && info.cost == o.cost);
  FUZZ_CHECK(stats.stream_bytes == exact.size());
  for (int i = 0; i < DMC_SECTION_COUNT; ++i) FUZZ_CHECK(info.section_bytes[i] == stats.section_bytes[i]);
  std::vector<float> out(info.output_floats);
  dmc_decode_params p = {};
  p.indices = m.indices.data();
  p.index_count = m.indices.size();
  p.base_positions = m.base.data();
  p.targets = out.data();
  p.target_floats = out.size();
  dmc_result r = dmc_decode(exact.data(), exact.size(), &p);
  if (r != DMC_OK) std::fprintf(stderr, "decode: %s\n", p.error_detail);
  FUZZ_CHECK(r == DMC_OK);

  // The error the encoder reported is the error of what the decoder gives.
  // Both measure frames (base + displacement) in double, so each coordinate
  // may be off by a rounding of the largest coordinate: slack for that.
  FrameError e = frame_error(V, T, m.base.data(), m.targets.data(), m.base.data(), out.data());
  double big = 0;
  for (size_t i = 0; i < m.targets.size(); ++i)
    big = std::max({big, std::fabs(double(m.base[i % (3 * size_t(V))])),
                    std::fabs(double(m.base[i % (3 * size_t(V))]) + double(m.targets[i]))});
  const double slack = 4 * std::numeric_limits<double>::epsilon() * big * std::sqrt(3.0);
  const bool max_ok = std::fabs(e.max_error - stats.max_error) <= 1e-9 * e.max_error + slack;
  if (!max_ok) std::fprintf(stderr, "max error: decoded %.17g, encoder %.17g\n", e.max_error, stats.max_error);
  FUZZ_CHECK(max_ok);
  if (e.energy_sq > 0) {
    const double kg_slack = 100 * slack * std::sqrt(double(V) * (T + 1)) / std::sqrt(e.energy_sq);
    const bool kg_ok = std::fabs(e.kg_pct() - stats.kg_error_pct) <= 1e-6 * e.kg_pct() + kg_slack;
    if (!kg_ok) std::fprintf(stderr, "KG error: decoded %.17g, encoder %.17g\n", e.kg_pct(), stats.kg_error_pct);
    FUZZ_CHECK(kg_ok);
    if (o.mode == RateMode::kErrorTarget) FUZZ_CHECK(e.kg_pct() <= o.error_pct * (1 + 1e-9) + kg_slack);
  }

  // More threads, same bytes.
  if (check_threads) {
    EncodeOptions o2 = o;
    o2.threads = 3;
    std::vector<uint8_t> stream2;
    FUZZ_CHECK(encode_morph(m, o2, &stream2, nullptr).ok);
    FUZZ_CHECK(stream2 == stream);
  }
  return 0;
}
