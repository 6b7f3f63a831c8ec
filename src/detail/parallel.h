#pragma once
// Thread-count control shared by the multi-threaded steps: threads <= 0 means "all cores".

#include <memory>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

namespace rgnf::detail {

template <class Fn>
decltype(auto) with_threads(int threads, Fn&& fn) {
  if (threads <= 0) return fn();
  // More threads than cores is allowed (results never depend on it) but TBB must be told.
  std::unique_ptr<tbb::global_control> allow;
  if (threads > tbb::info::default_concurrency())
    allow = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<Fn>(fn));
}

}  // namespace rgnf::detail
