#include "rgnf/reconstruct/vertex_update.h"

#include <optional>
#include <string>

#include "reconstruct/detail.h"
#include "rgnf/errors.h"
#include "rgnf/mesh/geometry.h"

namespace rgnf {
namespace {

void check_targets(const TriMesh& mesh, const RowMatrixX3d& N, const char* where) {
  if (N.rows() != mesh.num_faces()) {
    throw InvalidInputError(std::string(where) + ": expected " + std::to_string(mesh.num_faces()) +
                            " target normals (one per face), got " + std::to_string(N.rows()));
  }
  if (!N.allFinite()) throw InvalidInputError(std::string(where) + ": target normals contain NaN or Inf");
}

/// Rows scaled to unit length; zero rows stay zero.
RowMatrixX3d unit_rows(const RowMatrixX3d& N) {
  RowMatrixX3d U = N;
  for (Index f = 0; f < U.rows(); ++f) {
    const double len = U.row(f).norm();
    if (len > 0.0) U.row(f) /= len;
  }
  return U;
}

}  // namespace

RowMatrixX3d sun_vertex_update(const TriMesh& mesh, const RowMatrixX3d& target_normals, int iterations,
                               const ProgressCallback& progress) {
  check_mesh(mesh, "sun_vertex_update");
  check_targets(mesh, target_normals, "sun_vertex_update");
  if (iterations < 1) throw InvalidInputError("sun_vertex_update: iterations must be >= 1, got " + std::to_string(iterations));
  const RowMatrixX3d N = unit_rows(target_normals);
  const RowMatrixX3i& F = mesh.F;
  const Index nv = mesh.num_vertices(), nf = mesh.num_faces();
  // |F_i|: faces with a target around each vertex (a vertex repeated in a face counts once).
  Eigen::VectorXd valence = Eigen::VectorXd::Zero(nv);
  for (Index f = 0; f < nf; ++f) {
    if (N.row(f).squaredNorm() == 0.0) continue;
    for (int k = 0; k < 3; ++k) {
      const bool repeated = (k > 0 && F(f, k) == F(f, 0)) || (k == 2 && F(f, 2) == F(f, 1));
      if (!repeated) valence[F(f, k)] += 1.0;
    }
  }
  RowMatrixX3d V = mesh.V, step(nv, 3);
  for (int it = 0; it < iterations; ++it) {
    step.setZero();
    for (Index f = 0; f < nf; ++f) {
      const Eigen::RowVector3d n = N.row(f);
      if (n.squaredNorm() == 0.0) continue;
      const Eigen::RowVector3d c = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3.0;
      for (int k = 0; k < 3; ++k) {
        const bool repeated = (k > 0 && F(f, k) == F(f, 0)) || (k == 2 && F(f, 2) == F(f, 1));
        if (repeated) continue;
        const Index v = F(f, k);
        step.row(v) += n.dot(c - V.row(v)) * n;
      }
    }
    for (Index v = 0; v < nv; ++v)
      if (valence[v] > 0.0) V.row(v) += step.row(v) / valence[v];
    detail::report_progress(progress, static_cast<double>(it + 1) / iterations, "sun");
  }
  return V;
}

double sun_energy(const TriMesh& mesh, const RowMatrixX3d& target_normals) {
  check_targets(mesh, target_normals, "sun_energy");
  const RowMatrixX3d N = unit_rows(target_normals);
  double energy = 0.0;
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const double d = N.row(f).dot(mesh.V.row(mesh.F(f, k)) - mesh.V.row(mesh.F(f, (k + 1) % 3)));
      energy += d * d;
    }
  }
  return energy;
}

std::vector<Index> flipped_faces(const TriMesh& mesh, const RowMatrixX3d& target_normals) {
  check_targets(mesh, target_normals, "flipped_faces");
  std::vector<Index> out;
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    if (detail::opposes(mesh.V.row(mesh.F(f, 0)).data(), mesh.V.row(mesh.F(f, 1)).data(),
                        mesh.V.row(mesh.F(f, 2)).data(), target_normals.row(f).data()))
      out.push_back(f);
  }
  return out;
}

Index count_flipped_faces(const TriMesh& mesh, const RowMatrixX3d& target_normals) {
  return static_cast<Index>(flipped_faces(mesh, target_normals).size());
}

struct VertexUpdater::Impl {
  ReconstructParams params;
  TriMesh reference;  // Sun only
  std::optional<PoissonReconstructor> poisson;
};

VertexUpdater::VertexUpdater(const TriMeshView& reference, const ReconstructParams& params,
                             const ProgressCallback& progress)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  impl_->params = params;
  if (params.update == UpdateMethod::kPoisson) {
    impl_->poisson.emplace(reference, params, std::vector<Index>{}, progress);
  } else {
    check_mesh(reference, "VertexUpdater");
    impl_->reference = reference.to_mesh();
  }
}

VertexUpdater::~VertexUpdater() = default;
VertexUpdater::VertexUpdater(VertexUpdater&&) noexcept = default;
VertexUpdater& VertexUpdater::operator=(VertexUpdater&&) noexcept = default;

RowMatrixX3d VertexUpdater::solve(const RowMatrixX3d& target_normals, const ProgressCallback& progress,
                                  FlipRepairInfo* repair) const {
  if (repair) *repair = FlipRepairInfo{};
  if (impl_->poisson) return impl_->poisson->solve(target_normals, repair);
  return sun_vertex_update(impl_->reference, target_normals, impl_->params.sun_iterations, progress);
}

const ReconstructParams& VertexUpdater::params() const { return impl_->params; }
const PoissonReconstructor* VertexUpdater::poisson() const { return impl_->poisson ? &*impl_->poisson : nullptr; }

}  // namespace rgnf
