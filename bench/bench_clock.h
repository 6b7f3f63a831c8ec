#pragma once
// Wall and CPU clocks shared by the benchmarks.

#include <time.h>

#include <chrono>

namespace rgnf::bench {

using Clock = std::chrono::steady_clock;

/// Wall seconds since t.
inline double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// CPU seconds of the whole process (all threads): on a machine shared with other jobs this is
/// what the work costs, wall time is what it took.
inline double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace rgnf::bench
