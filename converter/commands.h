// The dmc subcommands, one function each; main.cpp only parses arguments.
#pragma once

#include <string>
#include <vector>

#include "dmc/dmc_decode.h"

namespace dmc {
namespace cli {

struct EncodeArgs {
  std::vector<std::string> inputs;
  std::string output, out_dir;
  double error_pct = 0.05;
  double bits = 0;
  unsigned basis = 0;
  std::string strategy = "s2", cost = "entropy", predictor = "geometric";
  double basis_precision = 0;  // 0: chosen by the rate search
  double rdo = 1.0;
  int threads = 0;
  std::string base = "draco", target_normals = "compress";
  bool draco_all = true, fallback = false, keep_animations = false;
  std::string representation = "auto";
  double max_error = 0, target_error = 1.0;
  double normal_error = 1.0;
  int draco_position_bits = 0;
  int weight_bits = 8;
  bool json = false, quiet = false;
  bool error_given = false, fixed = false;
};
int run_encode(const EncodeArgs& a);

struct DecodeArgs {
  std::string input, output;
};
int run_decode(const DecodeArgs& a);

struct CompareArgs {
  std::string original, candidate;
  bool json = false;
};
int run_compare(const CompareArgs& a);

struct BenchArgs {
  std::vector<std::string> files;
  std::string meshopt;
  int runs = 20;
  bool json = false;
};
int run_bench(const BenchArgs& a);

struct InfoArgs {
  std::string file;
  bool json = false;
};
int run_info(const InfoArgs& a);

}  // namespace cli
}  // namespace dmc
