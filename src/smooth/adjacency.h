#pragma once
// Vertex-vertex adjacency (CSR) of a mesh and which vertices the smoothing baselines keep fixed.

#include <cstdint>
#include <vector>

#include "rgnf/mesh/topology.h"
#include "rgnf/types.h"

namespace rgnf::detail {

struct VertexAdjacency {
  std::vector<Index> ptr;          // #V + 1
  std::vector<std::int32_t> idx;   // neighbours of v: idx[ptr[v] .. ptr[v+1])
  std::vector<char> fixed;         // on a boundary / non-manifold edge, or unreferenced
};

inline VertexAdjacency vertex_adjacency(const MeshTopology& topo) {
  const Index nv = topo.num_vertices();
  VertexAdjacency a;
  a.ptr.assign(static_cast<size_t>(nv) + 1, 0);
  a.fixed.assign(static_cast<size_t>(nv), 0);
  const auto& E = topo.edges();
  for (Index e = 0; e < E.rows(); ++e) {
    ++a.ptr[static_cast<size_t>(E(e, 0)) + 1];
    ++a.ptr[static_cast<size_t>(E(e, 1)) + 1];
    if (topo.edge_valence(e) != 2) {
      a.fixed[static_cast<size_t>(E(e, 0))] = 1;
      a.fixed[static_cast<size_t>(E(e, 1))] = 1;
    }
  }
  for (size_t v = 0; v < static_cast<size_t>(nv); ++v) a.ptr[v + 1] += a.ptr[v];
  a.idx.resize(static_cast<size_t>(a.ptr.back()));
  std::vector<Index> fill(a.ptr.begin(), a.ptr.end() - 1);
  for (Index e = 0; e < E.rows(); ++e) {
    a.idx[static_cast<size_t>(fill[static_cast<size_t>(E(e, 0))]++)] = E(e, 1);
    a.idx[static_cast<size_t>(fill[static_cast<size_t>(E(e, 1))]++)] = E(e, 0);
  }
  for (Index v = 0; v < nv; ++v)
    if (a.ptr[static_cast<size_t>(v) + 1] == a.ptr[static_cast<size_t>(v)]) a.fixed[static_cast<size_t>(v)] = 1;
  return a;
}

}  // namespace rgnf::detail
