#pragma once
// The environment the rgnf CLI runs in (apps/rgnf/main.cpp), for the benchmarks that time the
// solver: their figures are then the CLI's.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "rgnf/linalg/spd_solver.h"

namespace rgnf::bench {

/// As the rgnf CLI does (apps/rgnf/main.cpp): re-execute once with glibc's malloc on transparent
/// huge pages and without an OPENBLAS_CORETYPE older than the CPU, so the timings are the CLI's.
/// RGNF_NO_HUGEPAGES=1 / RGNF_KEEP_OPENBLAS_CORETYPE=1 opt out.
inline void reexec_like_the_cli(char** argv) {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  bool again = false;
  if (std::getenv("RGNF_NO_HUGEPAGES") == nullptr && current.find("glibc.malloc.hugetlb") == std::string::npos) {
    again = ::setenv("GLIBC_TUNABLES", (current.empty() ? "" : current + ":").append("glibc.malloc.hugetlb=1").c_str(), 1) == 0;
  }
  if (std::getenv("RGNF_KEEP_OPENBLAS_CORETYPE") == nullptr) {
    const std::string dropped = rgnf::outdated_openblas_coretype();
    if (!dropped.empty() && ::setenv("RGNF_DROPPED_OPENBLAS_CORETYPE", dropped.c_str(), 1) == 0) {
      ::unsetenv("OPENBLAS_CORETYPE");
      again = true;
    }
  }
  if (again) ::execv("/proc/self/exe", argv);  // on failure: measure as we are
}

inline void print_environment_note() {
  const char* dropped = std::getenv("RGNF_DROPPED_OPENBLAS_CORETYPE");
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::printf("Environment (as the rgnf CLI sets it): GLIBC_TUNABLES=%s; OPENBLAS_CORETYPE=%s%s%s\n", tunables ? tunables : "",
              std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "(unset)",
              dropped ? ", dropped " : "", dropped ? dropped : "");
}

}  // namespace rgnf::bench
