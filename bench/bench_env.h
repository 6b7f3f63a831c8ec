#pragma once
// The environment the rgnf CLI runs in, for the benchmarks that time the solver: they call
// rgnf::cli::reexec_for_speed (apps/rgnf/reexec.h) first, so their figures are the CLI's, and print it.

#include <cstdio>
#include <cstdlib>
#include <string>

#include "../apps/rgnf/reexec.h"

namespace rgnf::bench {

inline void print_environment_note() {
  const char* dropped = std::getenv("RGNF_DROPPED_OPENBLAS_CORETYPE");
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::printf("Environment (as the rgnf CLI sets it): GLIBC_TUNABLES=%s; OPENBLAS_CORETYPE=%s%s%s\n", tunables ? tunables : "",
              std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "(unset)",
              dropped ? ", dropped " : "", dropped ? dropped : "");
}

}  // namespace rgnf::bench
