// Writes seed inputs for fuzz_decode and fuzz_roundtrip:
//   fuzz_make_seeds OUTDIR   ->  OUTDIR/decode/*.dmc, OUTDIR/roundtrip/*.bin
// Decode seeds are real streams encoded against fuzz_common.h's meshes with
// the connectivity_hash field set to the mesh seed, so the harness decodes
// them successfully, and named by the bitstream major the encoder writes
// (seed-v2-*.dmc since 2.0; the saved corpus keeps the 1.0 streams);
// roundtrip seeds are byte strings covering each mesh shape, motion and
// option mode.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dmc/dmc_encode.h"
#include "fuzz_common.h"

using namespace dmc;
using namespace dmc::fuzz;

static void write(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR (with OUTDIR/decode and OUTDIR/roundtrip existing)\n", argv[0]);
    return 2;
  }
  std::string out = argv[1];
  int written = 0;
  struct Case {
    uint32_t seed, V, M, T, N;
    uint8_t strategy, predictor;
  };
  std::vector<Case> cases;
  const uint32_t kinds[] = {0, 3, 4, 5, 6, 7};
  const uint32_t layouts[] = {0x000, 0x100, 0x200, 0x400};
  uint32_t n = 0;
  for (uint32_t kind : kinds)
    for (uint32_t layout : layouts) {
      uint32_t V = 4 + (n * 7) % 40, M = (n % 5 == 4) ? 0 : 2 + (n * 11) % 60, T = 1 + n % 5;
      cases.push_back({kind | layout | (n << 16 & 0x07FF0000u), V, M, T, 1 + n % 4, uint8_t(n % 4),
                       uint8_t((n / 4) % 2)});
      ++n;
    }
  cases.push_back({0x08000000u, 9, 8, 2, 0, 2, 1});     // no basis
  cases.push_back({0x00000005u, 1, 0, 1, 1, 0, 0});     // one vertex
  cases.push_back({0x08000104u, 30, 40, 4, 12, 3, 1});  // N = 3T
  for (const Case& c : cases) {
    MorphPrimitive m;
    m.vertex_count = c.V;
    make_mesh(c.seed, c.V, c.M, &m.indices, &m.base);
    m.targets.resize(size_t(c.T) * c.V * 3);
    for (uint32_t t = 0; t < c.T; ++t)
      for (uint32_t v = 0; v < c.V; ++v)
        for (int a = 0; a < 3; ++a)
          m.targets[(size_t(t) * c.V + v) * 3 + a] =
              0.05f * std::sin(float(t + 1) + 2.0f * m.base[3 * v + (a + 1) % 3] + float(a));
    EncodeOptions o;
    o.mode = RateMode::kFixed;
    o.quant_bits = 5;
    o.basis_size = c.N;
    o.strategy = c.strategy;
    o.predictor = c.predictor;
    o.threads = 1;
    std::vector<uint8_t> s;
    Status st = encode_morph(m, o, &s, nullptr);
    if (!st.ok) {
      std::fprintf(stderr, "seed %08x: %s\n", c.seed, st.message.c_str());
      continue;
    }
    put_le32(&s[12], c.seed);
    seal_stream(s);
    char name[64];
    std::snprintf(name, sizeof name, "/decode/seed-v%u-%08x.dmc", unsigned(s[4]), c.seed);
    write(out + name, s);
    ++written;
  }

  // Roundtrip: every mesh shape x motion x option mode, the rest filler.
  SplitMix r{42};
  for (int i = 0; i < 48; ++i) {
    std::vector<uint8_t> b;
    b.push_back(uint8_t(i % 8 == 0 ? 0 : 1));  // thread check
    b.push_back(uint8_t(3 + i * 5));           // V
    b.push_back(uint8_t(i % 6));               // T
    b.push_back(uint8_t(8 + i * 3));           // M
    b.push_back(uint8_t((i & 3) | ((i & 4) << 1) | (i & 4)));  // shape
    size_t fill = 64 + size_t(r.below(400));
    for (size_t k = 0; k < fill; ++k) b.push_back(uint8_t(r.next()));
    // Scale, layout, motion, amplitude and options near the end are then
    // read from filler; put explicit ones at the front of the tail.
    b.push_back(uint8_t(24 + (i % 5) - 2));
    b.push_back(uint8_t(i));
    b.push_back(uint8_t(i / 3));
    b.push_back(uint8_t(18));
    b.push_back(uint8_t((i * 37) & 0x7F));
    b.push_back(uint8_t(20 + i % 12));
    b.push_back(uint8_t(1 + i % 7));
    char name[64];
    std::snprintf(name, sizeof name, "/roundtrip/seed-%02d.bin", i);
    write(out + name, b);
    ++written;
  }
  std::printf("wrote %d seeds\n", written);
  return 0;
}
