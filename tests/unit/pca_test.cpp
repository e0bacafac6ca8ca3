// PCA: all components reconstruct the data to float precision; truncation
// errors match the reference table for the shipped datasets.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "encode/pca.h"
#include "gltf/document.h"
#include "gltf/morph_file.h"
#include "test_meshes.h"

namespace dmc {
namespace {

void check_full_reconstruction(uint32_t V, uint32_t T) {
  std::mt19937 rng(V * 131 + T);
  std::normal_distribution<double> g;
  std::vector<double> disp(size_t(T) * V * 3);
  for (double& d : disp) d = g(rng);
  Pca pca = compute_pca(disp.data(), V, T, 2);
  uint32_t R = uint32_t(pca.values.size());
  ASSERT_EQ(R, std::min(V, 3 * T));
  for (size_t i = 1; i < pca.values.size(); ++i) EXPECT_GE(pca.values[i - 1], pca.values[i]);
  std::vector<double> C = pca_coefficients(pca, disp.data(), V, R);
  double max_err = 0, scale = 0;
  for (uint32_t t = 0; t < T; ++t)
    for (uint32_t v = 0; v < V; ++v)
      for (uint32_t a = 0; a < 3; ++a) {
        uint32_t r = 3 * t + a;
        double x = pca.mean[r];
        for (uint32_t j = 0; j < R; ++j) x += C[size_t(v) * R + j] * pca.vectors(r, j);
        double orig = disp[(size_t(t) * V + v) * 3 + a];
        max_err = std::max(max_err, std::fabs(x - orig));
        scale = std::max(scale, std::fabs(orig));
      }
  EXPECT_LT(max_err, 1e-6 * scale);  // float precision is 6e-8 relative
  EXPECT_NEAR(pca.truncation_sq(0), pca.total_energy, 1e-9 * pca.total_energy);
  EXPECT_NEAR(pca.truncation_sq(R), 0.0, 1e-9 * pca.total_energy);
}

TEST(Pca, AllComponentsReconstructManyVertices) { check_full_reconstruction(500, 12); }
TEST(Pca, AllComponentsReconstructFewVertices) { check_full_reconstruction(20, 30); }

// Reads ../shared/reference/pca-truncation.tsv: dataset -> (N -> KG %).
std::map<std::string, std::map<int, double>> truncation_table(const std::string& path) {
  std::map<std::string, std::map<int, double>> out;
  std::ifstream f(path);
  std::string line;
  std::vector<int> ns;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(in, cell, '\t')) cells.push_back(cell);
    if (cells[0] == "dataset") {
      for (size_t i = 3; i < cells.size(); ++i) ns.push_back(std::stoi(cells[i].substr(1)));
      continue;
    }
    for (size_t i = 3; i < cells.size() && i - 3 < ns.size(); ++i)
      if (!cells[i].empty()) out[cells[0]][ns[i - 3]] = std::stod(cells[i]);
  }
  return out;
}

TEST(Pca, MatchesTruncationOracleOnDatasets) {
  std::string dir = DMC_SHARED_DATA_DIR;
  std::string table = dir + "/../reference/pca-truncation.tsv";
  if (!test::file_exists(dir + "/horse-gallop.glb") || !test::file_exists(table))
    GTEST_SKIP() << "../shared/data not present; skipping the dataset PCA check";
  auto oracle = truncation_table(table);
  for (const char* name : {"horse-gallop", "cow"}) {
    gltf::Document doc;
    ASSERT_TRUE(gltf::load_document(dir + "/" + name + ".glb", &doc).ok);
    std::vector<gltf::MorphFrames> frames;
    ASSERT_TRUE(gltf::extract_frames(doc, &frames).ok);
    const auto& f = frames[0];
    const uint32_t V = f.vertex_count, F = f.target_count + 1;
    // The oracle is PCA of full trajectories: every frame, base included.
    std::vector<double> traj(size_t(F) * V * 3);
    for (uint32_t k = 0; k < F; ++k)
      for (size_t i = 0; i < size_t(V) * 3; ++i)
        traj[size_t(k) * V * 3 + i] = double(f.base[i]) + (k ? double(f.targets[size_t(k - 1) * V * 3 + i]) : 0.0);
    Pca pca = compute_pca(traj.data(), V, F, 2);
    FrameError energy = frame_error(V, f.target_count, f.base.data(), f.targets.data(), f.base.data(),
                                    f.targets.data());
    for (auto [n, expected] : oracle[name]) {
      if (uint32_t(n) > pca.values.size()) continue;
      double kg = 100.0 * std::sqrt(pca.truncation_sq(uint32_t(n)) / energy.energy_sq);
      if (expected < 1e-3) continue;  // below float noise of the input
      EXPECT_NEAR(kg, expected, 2e-3 * expected) << name << " N=" << n;
    }
  }
}

}  // namespace
}  // namespace dmc
