#pragma once
// The CLI's start-up re-exec, shared with the benchmarks that time the solver (bench/bench_env.h) so
// that their figures are the CLI's.

#include <unistd.h>

#include <cstdlib>
#include <string>

#include "rgnf/linalg/spd_solver.h"

namespace rgnf::cli {

// Both tweaks below are read at start-up only (glibc's tunables, and OpenBLAS's core type when the
// library is loaded), so they are set and the program re-executes itself once.
// * On the virtual machines this runs on, first touching a 4 KiB page costs ~10-20 us; a filter
//   run touches a few hundred MB, so page faults would cost as much as the arithmetic. glibc's
//   malloc backs its big blocks with transparent huge pages when the tunable is set
//   (RGNF_NO_HUGEPAGES=1 opts out).
// * An OPENBLAS_CORETYPE naming an older core than the CPU (e.g. Haswell on an AVX-512 machine)
//   forces slower kernels (dgemm 52 instead of 78 GFlop/s on this VM); it is dropped so that OpenBLAS picks
//   its kernels itself (RGNF_KEEP_OPENBLAS_CORETYPE=1 opts out). RGNF_DROPPED_OPENBLAS_CORETYPE
//   records what was dropped.
inline void reexec_for_speed(char** argv) {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  bool again = false;
  if (std::getenv("RGNF_NO_HUGEPAGES") == nullptr && current.find("glibc.malloc.hugetlb") == std::string::npos) {
    const std::string value = current.empty() ? "glibc.malloc.hugetlb=1" : current + ":glibc.malloc.hugetlb=1";
    again = ::setenv("GLIBC_TUNABLES", value.c_str(), 1) == 0;
  }
  std::string dropped;
  if (std::getenv("RGNF_KEEP_OPENBLAS_CORETYPE") == nullptr) {
    dropped = rgnf::outdated_openblas_coretype();
    if (!dropped.empty() && ::setenv("RGNF_DROPPED_OPENBLAS_CORETYPE", dropped.c_str(), 1) == 0) {
      ::unsetenv("OPENBLAS_CORETYPE");
      again = true;
    }
  }
  if (!again) return;
  ::execv("/proc/self/exe", argv);
  // exec failed: carry on with the environment as it was
  if (tunables) ::setenv("GLIBC_TUNABLES", tunables, 1);
  else ::unsetenv("GLIBC_TUNABLES");
  if (!dropped.empty()) {
    ::setenv("OPENBLAS_CORETYPE", dropped.c_str(), 1);
    ::unsetenv("RGNF_DROPPED_OPENBLAS_CORETYPE");
  }
}

}  // namespace rgnf::cli
