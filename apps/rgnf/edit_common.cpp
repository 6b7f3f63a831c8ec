#include "edit_common.h"

#include <sys/resource.h>

#include "rgnf/linalg/spd_solver.h"

namespace rgnf::cli {

FilterParams FilterFlags::params() const {
  FilterParams p;
  p.sigma_s = sigma_s;
  p.sigma_s_abs = sigma_s_abs;
  p.sigma_r = sigma_r;
  p.iterations = iterations;
  p.backend = parse_filter_backend(backend);
  p.threads = threads;
  p.validate();
  return p;
}

ReconstructParams ReconstructFlags::params() const {
  ReconstructParams p;
  p.lambda = lambda;
  p.target = parse_target_mode(target);
  p.smooth_term = parse_smooth_term(smooth_term);
  p.solver = parse_spd_backend(solver);
  p.ordering = parse_spd_ordering(ordering);
  p.flip_repair = flip_repair;
  p.validate();
  return p;
}

void add_filter_flags(CLI::App& app, FilterFlags& f, bool with_sigma) {
  if (with_sigma) {
    auto* ss = app.add_option("--sigma-s", f.sigma_s, "spatial sigma of the filter in mean edge lengths")
                   ->capture_default_str();
    app.add_option("--sigma-s-abs", f.sigma_s_abs, "spatial sigma in model units (instead of --sigma-s)")->excludes(ss);
  }
  app.add_option("--sigma-r", f.sigma_r, "range sigma on unit normals (0.1-0.6 in the paper)")->capture_default_str();
  app.add_option("--iterations", f.iterations, "rolling iterations")->capture_default_str();
  app.add_option("--backend", f.backend, "filter backend: auto, cluster, lattice or exact")
      ->check(CLI::IsMember({"auto", "cluster", "lattice", "exact"}))
      ->capture_default_str();
  app.add_option("--threads", f.threads, "worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
}

void add_reconstruct_flags(CLI::App& app, ReconstructFlags& r) {
  app.add_option("--lambda", r.lambda, "weight of the smoothness term of Eq. 2 (0 = plain Poisson)")
      ->capture_default_str();
  app.add_option("--smooth-term", r.smooth_term, "E_smooth compares: paper (the gradients, Eq. 2 as printed) or residual (their misfit to the targets: keeps sharp edges and texture the targets keep)")
      ->check(CLI::IsMember({"paper", "residual"}))
      ->capture_default_str();
  app.add_option("--target", r.target,
                 "triangle targets: project (onto the target plane: lands on the base) or rotate (the paper)")
      ->check(CLI::IsMember({"rotate", "project"}))
      ->capture_default_str();
  app.add_option("--solver", r.solver, "sparse Cholesky: auto, cholmod or eigen")
      ->check(CLI::IsMember({"auto", "cholmod", "eigen"}))
      ->capture_default_str();
  app.add_option("--ordering", r.ordering, "fill-reducing ordering: nested, geometric, auto, amd or metis (CHOLMOD)")
      ->check(CLI::IsMember({"nested", "geometric", "auto", "amd", "metis"}))
      ->capture_default_str();
  app.add_option("--flip-repair", r.flip_repair,
                 "re-solve around faces that come out flipped, holding them towards their targets (on/off)")
      ->capture_default_str();
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
}

nlohmann::json filter_json(const FilterParams& p) {
  return {{"sigma_s", p.sigma_s},       {"sigma_s_abs", p.sigma_s_abs},
          {"sigma_r", p.sigma_r},       {"iterations", p.iterations},
          {"backend", std::string(to_string(p.backend))}, {"threads", p.threads}};
}

nlohmann::json reconstructor_json(const PoissonReconstructor& rec) {
  const ReconstructInfo& info = rec.info();
  return {{"lambda", rec.params().lambda},
          {"target", std::string(to_string(rec.params().target))},
          {"smooth_term", std::string(to_string(rec.params().smooth_term))},
          {"flip_repair", rec.params().flip_repair},
          {"backend", std::string(to_string(info.solver.backend))},
          {"ordering", info.solver.ordering},
          {"unknowns", info.unknowns},
          {"fixed_vertices", info.fixed_vertices},
          {"nnz_factor", info.solver.nnz_factor},
          {"components", info.components},
          {"assemble_s", info.assemble_s},
          {"analyse_s", info.analyse_s},
          {"numeric_factorise_s", info.factorise_s}};
}

nlohmann::json flip_repair_json(bool enabled, const FlipRepairInfo& info) {
  return {{"enabled", enabled},
          {"flipped_before", info.before},
          {"rounds", info.rounds},
          {"moved_vertices", info.moved_vertices},
          {"limit", info.limit}};
}

std::string flipped_text(Index flipped, Index faces, const FlipRepairInfo& info) {
  std::string s = std::to_string(flipped) + " of " + std::to_string(faces);
  if (info.before != flipped) s += " (" + std::to_string(info.before) + " before the flip repair)";
  else if (info.before > info.limit && info.limit > 0) s += " (too many for the flip repair)";
  return s;
}

double peak_memory_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
}

}  // namespace rgnf::cli
