#pragma once
// Reductions whose result does not depend on the number of threads: fixed blocks, summed in order.
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace pdlee {

constexpr size_t kSumBlock = 4096;

// body(block, first, end) for the fixed blocks [first, end) of [0, n), shared among the threads.
template <class Body>
void for_each_sum_block(size_t n, Body&& body) {
  const size_t nb = (n + kSumBlock - 1) / kSumBlock;
#pragma omp parallel for schedule(static)
  for (size_t b = 0; b < nb; ++b) body(b, b * kSumBlock, std::min(n, (b + 1) * kSumBlock));
}

template <class F>
double deterministic_sum(size_t n, F&& term) {
  std::vector<double> part((n + kSumBlock - 1) / kSumBlock, 0.0);
  for_each_sum_block(n, [&](size_t b, size_t first, size_t end) {
    double s = 0;
    for (size_t i = first; i < end; ++i) s += term(i);
    part[b] = s;
  });
  double total = 0;
  for (double p : part) total += p;
  return total;
}

// The sums of term(i) over the i of each group (group(i) < ngroups), block by block like
// deterministic_sum: the same bits for any number of threads.
template <class G, class F>
std::vector<double> deterministic_group_sums(size_t n, size_t ngroups, G&& group, F&& term) {
  if (ngroups == 0) return {};
  const size_t nb = (n + kSumBlock - 1) / kSumBlock;
  std::vector<double> part(nb * ngroups, 0.0), total(ngroups, 0.0);
  for_each_sum_block(n, [&](size_t b, size_t first, size_t end) {
    // a run of one group is summed in a register (particles of a layer come in runs)
    double* s = part.data() + b * ngroups;
    size_t cur = group(first);
    double run = 0;
    for (size_t i = first; i < end; ++i) {
      const size_t g = group(i);
      if (g != cur) {
        s[cur] += run;
        run = 0;
        cur = g;
      }
      run += term(i);
    }
    s[cur] += run;
  });
  for (size_t b = 0; b < nb; ++b)
    for (size_t g = 0; g < ngroups; ++g) total[g] += part[b * ngroups + g];
  return total;
}

}  // namespace pdlee
