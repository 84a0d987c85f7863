#pragma once
// Reductions whose result does not depend on the number of threads: fixed blocks, summed in order.
#include <omp.h>

#include <cstddef>
#include <vector>

namespace pdlee {

template <class F>
double deterministic_sum(size_t n, F&& term) {
  constexpr size_t kBlock = 4096;
  const size_t nb = (n + kBlock - 1) / kBlock;
  std::vector<double> part(nb, 0.0);
#pragma omp parallel for schedule(static)
  for (size_t b = 0; b < nb; ++b) {
    double s = 0;
    const size_t end = std::min(n, (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) s += term(i);
    part[b] = s;
  }
  double total = 0;
  for (double p : part) total += p;
  return total;
}

}  // namespace pdlee
