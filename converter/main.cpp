// dmc: command-line converter for compressed glTF morph-target animations.
//
//   dmc encode IN -o OUT [--error PCT | --bits K --basis N] [--strategy s2] [--cost entropy]
//   dmc decode IN -o OUT
//   dmc compare ORIGINAL CANDIDATE [--json]
//   dmc info FILE [--json]
//
// Exit status 0 on success, 1 on a failed operation, 2 on a usage error; every
// failure prints one line naming the problem and leaves no output file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"dmc: compress glTF morph-target animations (trajectory PCA + optimised traversal)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dmc ") + DMC_VERSION_STRING + " (bitstream " +
                                        std::to_string(DMC_BITSTREAM_MAJOR) + "." +
                                        std::to_string(DMC_BITSTREAM_MINOR) + ")");

  dmc::cli::EncodeArgs enc;
  CLI::App* e = app.add_subcommand("encode", "compress the morph targets of a glTF/GLB file");
  e->add_option("inputs", enc.inputs, "input .glb or .gltf files")->required()->check(CLI::ExistingFile);
  CLI::Option* out_opt = e->add_option("-o,--output", enc.output, "output .glb (one input)");
  CLI::Option* dir_opt =
      e->add_option("--out-dir", enc.out_dir, "directory for the outputs of several inputs, converted in parallel");
  out_opt->excludes(dir_opt);
  CLI::Option* err_opt =
      e->add_option("--error", enc.error_pct, "KG error target in percent (default 0.05)");
  CLI::Option* bits_opt = e->add_option("--bits", enc.bits, "quantisation k: Q = E(l) / 2^k");
  CLI::Option* basis_opt = e->add_option("--basis", enc.basis, "number of PCA components N");
  bits_opt->needs(basis_opt);
  basis_opt->needs(bits_opt);
  err_opt->excludes(bits_opt)->excludes(basis_opt);
  e->add_option("--strategy", enc.strategy, "gate selection: s0, s1, s2 (default) or s3")
      ->check(CLI::IsMember({"s0", "s1", "s2", "s3"}));
  e->add_option("--cost", enc.cost, "gate cost: length (K_l) or entropy (K_e, default)")
      ->check(CLI::IsMember({"length", "entropy"}));
  e->add_option("--predictor", enc.predictor,
                "feature prediction: geometric (default, uses the base positions) or parallelogram")
      ->check(CLI::IsMember({"geometric", "parallelogram"}));
  e->add_option("--base", enc.base, "base mesh storage: draco (default) or raw")
      ->check(CLI::IsMember({"draco", "raw"}));
  e->add_option("--draco-position-bits", enc.draco_position_bits,
                "Draco position quantisation (default: chosen from the error target)")
      ->check(CLI::Range(4, 24));
  e->add_option("--max-error", enc.max_error,
                "every vertex of every target within this distance, in POSITION units (default: no bound)")
      ->check(CLI::PositiveNumber);
  e->add_option("--target-error", enc.target_error,
                "blendshapes: each target within this percentage of its own largest displacement (default 1; 0: off)")
      ->check(CLI::NonNegativeNumber);
  e->add_option("--representation", enc.representation,
                "targets under error bounds: auto (default: blendshapes try both, the smaller kept), pca or per-target")
      ->check(CLI::IsMember({"auto", "pca", "per-target"}));
  e->add_flag("--draco-all,!--keep-static", enc.draco_all,
              "Draco-compress primitives without morph targets too (default; --keep-static leaves them as they are)");
  e->add_option("--weight-bits", enc.weight_bits,
                "skin weights in Draco as normalised 8- or 16-bit integers, each vertex's sum kept (default 8; 0: floats)")
      ->check(CLI::IsMember({0, 8, 16}));
  e->add_flag("--fallback", enc.fallback,
              "also keep float32 targets so viewers without the dmc plugin play the file");
  e->add_option("--target-normals", enc.target_normals,
                "target NORMAL/TANGENT: compress (default), keep (uncompressed) or recompute (dropped)")
      ->check(CLI::IsMember({"compress", "keep", "recompute"}));
  e->add_option("--normal-error", enc.normal_error, "KG error target for target normals in percent (default 1)");
  e->add_flag("--keep-animations", enc.keep_animations,
              "leave animation data as it is (default: constant tracks to one key, rotations as 16-bit integers, "
              "other values to 16 significant bits, one-hot weight tracks as sparse accessors)");
  e->add_option("--basis-precision", enc.basis_precision,
                "scale of basis/average steps relative to the balance point (default: 1, 1.5 or 2.25, "
                "whichever the rate search prices cheapest)")
      ->check(CLI::PositiveNumber);
  e->add_option("--rdo", enc.rdo,
                "rate-distortion optimised quantisation strength (default 1, 0 for plain rounding)")
      ->check(CLI::Range(0.0, 10.0));
  e->add_option("--threads", enc.threads, "worker threads (default: all cores)");
  e->add_flag("--json", enc.json, "print the result as JSON");
  e->add_flag("-q,--quiet", enc.quiet, "print nothing on success");

  // -q for the commands other than encode (which also hides its progress
  // line): their output goes to stdout and errors to stderr, so silencing
  // stdout is all it takes.
  bool quiet = false;
  dmc::cli::DecodeArgs dec;
  CLI::App* d = app.add_subcommand("decode", "expand dmc streams into a plain glTF/GLB");
  d->add_option("input", dec.input, "input .glb")->required()->check(CLI::ExistingFile);
  d->add_option("-o,--output", dec.output, "output .glb or .gltf")->required();
  d->add_flag("-q,--quiet", quiet, "print nothing on success");

  dmc::cli::CompareArgs cmp;
  CLI::App* c = app.add_subcommand("compare", "error and size of a candidate against the original");
  c->add_option("original", cmp.original, "original file")->required()->check(CLI::ExistingFile);
  c->add_option("candidate", cmp.candidate, "compressed or decoded file")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_flag("--json", cmp.json, "print one JSON object");
  c->add_flag("-q,--quiet", quiet, "print nothing on success (the exit status tells)");

  dmc::cli::InfoArgs inf;
  CLI::App* i = app.add_subcommand("info", "describe the dmc streams of a file");
  i->add_option("file", inf.file, "a .glb with dmc streams")->required()->check(CLI::ExistingFile);
  i->add_flag("--json", inf.json, "print one JSON object");
  i->add_flag("-q,--quiet", quiet, "print nothing on success");

  dmc::cli::BenchArgs bench;
  CLI::App* b = app.add_subcommand("bench", "time the decoder on the dmc streams of a file");
  b->add_option("files", bench.files, "one or more .glb files with dmc streams, timed one after the other")
      ->required()
      ->check(CLI::ExistingFile);
  b->add_option("--runs", bench.runs, "timed runs after a warm-up (default 20)")->check(CLI::Range(1, 100000));
  b->add_option("--meshopt", bench.meshopt,
                "also time meshopt decoding the target bufferViews of this gltfpack file, in the same process")
      ->check(CLI::ExistingFile);
  b->add_flag("--json", bench.json, "print one JSON object");
  b->add_flag("-q,--quiet", quiet, "print nothing on success");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& ex) {
    return app.exit(ex);
  } catch (const CLI::CallForAllHelp& ex) {
    return app.exit(ex);
  } catch (const CLI::CallForVersion& ex) {
    return app.exit(ex);
  } catch (const CLI::ParseError& ex) {
    std::fprintf(stderr, "dmc: %s (see dmc --help)\n", ex.what());
    return 2;
  }
  if (*e && !out_opt->count() && !dir_opt->count()) {
    std::fprintf(stderr, "dmc: encode needs -o OUTPUT or --out-dir DIR (see dmc --help)\n");
    return 2;
  }
  if (*e && out_opt->count() && enc.inputs.size() > 1) {
    std::fprintf(stderr, "dmc: -o takes one input; use --out-dir DIR for several (see dmc --help)\n");
    return 2;
  }
  enc.error_given = err_opt->count() > 0;
  enc.fixed = bits_opt->count() > 0;

  if (quiet && !std::freopen("/dev/null", "w", stdout)) {
    std::fprintf(stderr, "dmc: error: cannot silence the output\n");
    return 1;
  }
  try {
    if (*e) return dmc::cli::run_encode(enc);
    if (*d) return dmc::cli::run_decode(dec);
    if (*c) return dmc::cli::run_compare(cmp);
    if (*i) return dmc::cli::run_info(inf);
    if (*b) return dmc::cli::run_bench(bench);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "dmc: error: malformed input: %s\n", ex.what());
    return 1;
  }
  return 2;
}
