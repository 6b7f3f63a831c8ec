#pragma once
// Pieces of the JSON reports shared by the subcommands.

#include <nlohmann/json.hpp>

#include "rgnf/reconstruct/vertex_update.h"

namespace rgnf::cli {

/// The sparse solver's figures (backend, ordering, fill, stage times, BLAS) of a Poisson updater;
/// empty for the Sun update.
nlohmann::json solver_json(const VertexUpdater& updater);

}  // namespace rgnf::cli
