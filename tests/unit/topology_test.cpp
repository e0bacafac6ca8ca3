// Meshes the traversal must survive: several components, boundaries,
// isolated vertices, non-manifold edges and vertices, degenerate and
// duplicate triangles, no triangles at all.
#include <gtest/gtest.h>

#include "dmc/dmc_decode.h"
#include "dmc/dmc_encode.h"
#include "test_meshes.h"

namespace dmc {
namespace {

void round_trip_all_strategies(const MorphPrimitive& m, const char* what) {
  for (uint8_t s = 0; s <= 3; ++s)
    for (uint8_t c = 0; c <= 1; ++c) {
      EncodeOptions o;
      o.error_pct = 0.1;
      o.strategy = s;
      o.cost = c;
      std::vector<uint8_t> stream;
      EncodeStats stats;
      Status st = encode_morph(m, o, &stream, &stats);
      ASSERT_TRUE(st.ok) << what << ": " << st.message;
      std::vector<float> out(size_t(m.vertex_count) * m.target_count() * 3);
      dmc_decode_params p = {};
      p.indices = m.indices.data();
      p.index_count = m.indices.size();
  p.base_positions = m.base.data();
      p.targets = out.data();
      p.target_floats = out.size();
      ASSERT_EQ(dmc_decode(stream.data(), stream.size(), &p), DMC_OK) << what;
      double kg = frame_error(m.vertex_count, m.target_count(), m.base.data(), m.targets.data(),
                              m.base.data(), out.data())
                      .kg_pct();
      EXPECT_LE(kg, 0.1) << what << " strategy " << int(s) << " cost " << int(c);
    }
}

TEST(Topology, SeveralComponents) {
  MorphPrimitive m;
  test::add_grid(m, 6, 5, 0, 0);
  test::add_grid(m, 3, 3, 2, 0);
  test::add_grid(m, 1, 1, -2, 1);
  test::animate(m, 12);
  round_trip_all_strategies(m, "components");
}

TEST(Topology, IsolatedVertices) {
  MorphPrimitive m;
  test::add_grid(m, 5, 5, 0, 0);
  for (int i = 0; i < 7; ++i) {
    m.base.insert(m.base.end(), {0.3f * i, 1.0f, -0.5f});
    ++m.vertex_count;
  }
  test::animate(m, 10);
  round_trip_all_strategies(m, "isolated");
}

TEST(Topology, NonManifoldEdgesAndVertices) {
  MorphPrimitive m;
  test::add_grid(m, 4, 4, 0, 0);
  // Three fins on the edge (0, 1), and a bow-tie touching vertex 24 only.
  for (int i = 0; i < 3; ++i) {
    m.base.insert(m.base.end(), {0.05f, 0.1f * (i + 1), -0.1f * i});
    m.indices.insert(m.indices.end(), {0u, 1u, m.vertex_count});
    ++m.vertex_count;
  }
  uint32_t a = m.vertex_count;
  m.base.insert(m.base.end(), {0.5f, 0.0f, 0.5f, 0.45f, 0.0f, 0.6f});
  m.vertex_count += 2;
  m.indices.insert(m.indices.end(), {24u, a, a + 1});
  test::animate(m, 10);
  round_trip_all_strategies(m, "non-manifold");
}

TEST(Topology, DegenerateAndDuplicateTriangles) {
  MorphPrimitive m;
  test::add_grid(m, 5, 4, 0, 0);
  m.indices.insert(m.indices.end(), {3u, 3u, 4u, 5u, 6u, 5u, 0u, 6u, 1u, 0u, 6u, 1u, 1u, 6u, 0u});
  test::animate(m, 8);
  round_trip_all_strategies(m, "degenerate");
}

TEST(Topology, NoTrianglesAtAll) {
  MorphPrimitive m;
  test::add_grid(m, 3, 3, 0, 0);
  m.indices.clear();
  test::animate(m, 6);
  round_trip_all_strategies(m, "point cloud");
}

TEST(Topology, SingleVertex) {
  // Eq. 16 is undefined for one vertex; the error is then relative to the
  // frames' energy about the origin, and the motion survives closely.
  MorphPrimitive one;
  one.vertex_count = 1;
  one.base = {1, 2, 3};
  one.targets = {0.1f, 0, 0, 0.2f, 0, 0};
  std::vector<uint8_t> stream;
  EncodeStats stats;
  ASSERT_TRUE(encode_morph(one, {}, &stream, &stats).ok);
  float out[6];
  dmc_decode_params p = {};
  p.base_positions = one.base.data();
  p.targets = out;
  p.target_floats = 6;
  ASSERT_EQ(dmc_decode(stream.data(), stream.size(), &p), DMC_OK);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(out[i], one.targets[i], 5e-3);
}

TEST(Topology, TinyMeshes) {
  MorphPrimitive tri;
  tri.vertex_count = 3;
  tri.base = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  tri.indices = {0, 1, 2};
  test::animate(tri, 4);
  round_trip_all_strategies(tri, "one triangle");
}

TEST(Topology, StaticAnimation) {
  MorphPrimitive m;
  test::add_grid(m, 4, 4, 0, 0);
  m.targets.assign(size_t(5) * m.vertex_count * 3, 0.0f);
  round_trip_all_strategies(m, "static");
}

}  // namespace
}  // namespace dmc
