#include "reports.h"

#include "rgnf/linalg/spd_solver.h"

namespace rgnf::cli {

nlohmann::json solver_json(const VertexUpdater& updater) {
  nlohmann::json j = nlohmann::json::object();
  if (const PoissonReconstructor* rec = updater.poisson()) {
    const ReconstructInfo& info = rec->info();
    const BlasInfo blas = blas_info();
    j = {{"backend", std::string(to_string(info.solver.backend))},
         {"ordering", info.solver.ordering},
         {"supernodal", info.solver.supernodal},
         {"unknowns", info.unknowns},
         {"nnz_lower", info.solver.nnz_lower},
         {"nnz_factor", info.solver.nnz_factor},
         {"components", info.components},
         {"degenerate_faces", info.degenerate_faces},
         {"nonmanifold_edges", info.nonmanifold_edges},
         {"isolated_vertices", info.isolated_vertices},
         {"assemble_s", info.assemble_s},
         {"analyse_s", info.analyse_s},
         {"numeric_factorise_s", info.factorise_s},
         {"blas", blas.library},
         {"blas_threads", blas.threads}};
  }
  return j;
}

}  // namespace rgnf::cli
