#pragma once
// Flags shared by the subcommands that filter or reconstruct (filter, reconstruct, edit, decompose,
// coating): the filter's and the vertex update's parameters, mapped 1:1 to FilterParams / ReconstructParams, and their
// JSON for reports.

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/reconstruct/poisson_reconstructor.h"

namespace rgnf::cli {

struct FilterFlags {
  double sigma_s = FilterParams{}.sigma_s;
  double sigma_s_abs = 0.0;
  double sigma_r = FilterParams{}.sigma_r;
  int iterations = FilterParams{}.iterations;
  std::string backend = std::string(to_string(FilterParams{}.backend));
  int threads = 0;
  FilterParams params() const;
};

struct ReconstructFlags {
  double lambda = ReconstructParams{}.lambda;
  std::string target = std::string(to_string(ReconstructParams{}.target));
  std::string smooth_term = std::string(to_string(ReconstructParams{}.smooth_term));
  std::string solver = std::string(to_string(ReconstructParams{}.solver));
  std::string ordering = std::string(to_string(ReconstructParams{}.ordering));
  bool flip_repair = ReconstructParams{}.flip_repair;
  ReconstructParams params() const;
};

/// --sigma-s (unless `with_sigma` is false: the command has its own scale flags), --sigma-s-abs,
/// --sigma-r, --iterations, --backend, --threads.
void add_filter_flags(CLI::App& app, FilterFlags& f, bool with_sigma = true);
/// --lambda, --smooth-term, --target, --solver, --ordering, --flip-repair.
void add_reconstruct_flags(CLI::App& app, ReconstructFlags& r);

/// Bounds every parallel stage by --threads (null when 0 = all cores).
std::unique_ptr<tbb::global_control> limit_threads(int threads);

nlohmann::json filter_json(const FilterParams& p);
nlohmann::json reconstructor_json(const PoissonReconstructor& rec);
/// What one solve's flip repair did (report field "flip_repair").
nlohmann::json flip_repair_json(bool enabled, const FlipRepairInfo& info);
/// "N of M" flipped faces, with the count before the repair where it changed anything.
std::string flipped_text(Index flipped, Index faces, const FlipRepairInfo& info);

/// Peak resident memory of this process, MiB.
double peak_memory_mb();

}  // namespace rgnf::cli
