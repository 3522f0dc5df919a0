#pragma once

#include <cstddef>

#include <omp.h>

namespace tangle {

/// Work items below which a loop stays on one thread: a parallel region costs more than the
/// work on a small system (the pair test), and far more on a loaded machine.
constexpr std::size_t kParallelWork = 4096;

/// Threads for a loop over `work` items: one below kParallelWork, OpenMP's maximum above.
inline int threads_for_work(std::size_t work) { return work >= kParallelWork ? omp_get_max_threads() : 1; }

}  // namespace tangle
