#pragma once
// Scatter loops over particles or contacts without atomics: each OpenMP thread deposits into its
// own copy of the grid (thread 0 into the output itself), and the copies are summed at the end.
// Extra copies are limited to ~1 GB; beyond that the loop runs on fewer threads.
#include <omp.h>

#include <algorithm>
#include <exception>
#include <vector>

#include "coarse/fields/field_grid.hpp"

namespace mm::coarse {

// make_worker() returns a callable worker(std::size_t item, double* grid) (one per thread, so it
// may keep scratch buffers). threads <= 0: OpenMP's default.
template <class MakeWorker>
void parallel_deposit(FieldSums& out, std::size_t items, int threads, MakeWorker make_worker) {
  int nt = threads > 0 ? threads : omp_get_max_threads();
  const double grid_bytes = double(out.data.size()) * sizeof(double);
  nt = std::max(1, std::min<int>(nt, 1 + int(1e9 / std::max(grid_bytes, 1.0))));
  if (items < 1000) nt = 1;
  std::vector<std::vector<double>> extra(nt - 1);
  std::exception_ptr error;
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    double* grid = out.data.data();
    if (t > 0) {
      extra[t - 1].assign(out.data.size(), 0.0);
      grid = extra[t - 1].data();
    }
    auto worker = make_worker();
#pragma omp for schedule(dynamic, 64)
    for (std::size_t i = 0; i < items; ++i) {
      try {
        worker(i, grid);
      } catch (...) {
#pragma omp critical(mm_deposit_error)
        if (!error) error = std::current_exception();
      }
    }
  }
  if (error) std::rethrow_exception(error);
  if (!extra.empty()) {
    const std::size_t n = out.data.size();
#pragma omp parallel for num_threads(nt) schedule(static)
    for (std::size_t i = 0; i < n; ++i)
      for (const auto& e : extra) out.data[i] += e[i];
  }
}

}  // namespace mm::coarse
