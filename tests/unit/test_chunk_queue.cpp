// ChunkQueue (core/chunk_queue.hpp): the order the tiled bond kernels rely on for sums that do not
// depend on the number of threads (each thread walks all chunks from its own share on and takes those
// no other thread has). Chunk c writes to itself and the next `span` chunks, so of two chunks closer
// than span + 1 the one of lower colour (c mod (span + 1)) must be done before the other starts.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "pdlee/core/chunk_queue.hpp"

namespace pdlee {
namespace {

TEST(ChunkQueue, EveryThreadVisitsEveryChunkOnceAfterItsLowerColouredNeighbours) {
  for (size_t span : {1, 2, 3})
    for (size_t threads : {1, 2, 3, 5})
      for (size_t n = 1; n <= 40; ++n) {
        const ChunkQueue q(n, threads, span);
        for (size_t t = 0; t < threads; ++t) {
          const std::vector<uint32_t>& order = q.order(t);
          ASSERT_EQ(order.size(), n);
          std::vector<int> at(n, -1);
          for (size_t p = 0; p < n; ++p) {
            ASSERT_LT(order[p], n);
            ASSERT_EQ(at[order[p]], -1) << "chunk " << order[p] << " twice, n = " << n;
            at[order[p]] = static_cast<int>(p);
          }
          for (size_t c = 0; c < n; ++c)
            for (size_t b = c + 1; b < n && b <= c + span; ++b) {
              const bool c_first = c % (span + 1) < b % (span + 1);
              EXPECT_EQ(at[c] < at[b], c_first)
                  << "chunks " << c << " and " << b << ", n = " << n << ", span " << span << ", thread " << t;
            }
          // each thread starts in its own share of the chunks: at the first of colour 0 from t n / threads on
          size_t first = t * n / threads;
          while (first % (span + 1) != 0 && first < n) ++first;
          EXPECT_EQ(order[0], first < n ? first : 0) << "n = " << n << ", span " << span << ", thread " << t;
        }
      }
}

// Three threads (more than this machine's cores), chunks of random length: when a chunk starts, its
// lower-coloured neighbours within span have finished and its higher-coloured ones have not started.
TEST(ChunkQueue, ThreadsKeepTheColourOrder) {
  constexpr int kNotStarted = 0, kRunning = 1, kDone = 2;
  for (size_t span : {1, 2})
    for (size_t n : {1, 2, 5, 8, 21}) {
      for (int rep = 0; rep < 20; ++rep) {
        ChunkQueue q(n, 3, span);
        std::vector<std::atomic<int>> state(n);
        for (auto& s : state) s.store(kNotStarted);
        std::atomic<int> violations{0}, runs{0};
        std::atomic<int> team{0};
#pragma omp parallel num_threads(3)
        {
          if (omp_get_thread_num() == 0) team = omp_get_num_threads();
          std::mt19937 rng(static_cast<unsigned>(1000 * rep + omp_get_thread_num()));
          std::uniform_int_distribution<int> us(0, 200);
          const auto me = static_cast<size_t>(omp_get_thread_num());
          for (size_t c; (c = q.take(me)) < q.size(); q.done(c)) {
            for (size_t m = c >= span ? c - span : 0; m < n && m <= c + span; ++m) {
              if (m == c) continue;
              const int s = state[m].load();
              if (m % (span + 1) < c % (span + 1) ? s != kDone : s != kNotStarted) ++violations;
            }
            state[c].store(kRunning);
            std::this_thread::sleep_for(std::chrono::microseconds(us(rng)));
            state[c].store(kDone);
            ++runs;
          }
        }
        ASSERT_EQ(team.load(), 3) << "OpenMP gave fewer threads (OMP_THREAD_LIMIT?)";
        EXPECT_EQ(violations.load(), 0) << "n = " << n << ", span " << span;
        EXPECT_EQ(runs.load(), static_cast<int>(n));
      }
    }
}

// What the kernels need: plain (non-atomic) sums into places of chunk c and the next `span` ones
// come out bit for bit as on one thread, whatever the threads and timings (the terms differ in
// magnitude, so another order of addition would show in the last bits).
TEST(ChunkQueue, PlainSumsComeOutAsOnOneThread) {
  constexpr size_t kPer = 64, kChunks = 17;
  for (size_t span : {1, 2, 3}) {
    auto run = [&](int threads, unsigned seed) {
      std::vector<double> sum(kPer * (kChunks + span));
      for (size_t k = 0; k < sum.size(); ++k) sum[k] = 0.1 + 1e-3 * double(k);  // (from 0, two terms commute)
      ChunkQueue q(kChunks, static_cast<size_t>(threads), span);
#pragma omp parallel num_threads(threads)
      {
        const auto me = static_cast<size_t>(omp_get_thread_num());
        std::mt19937 rng(seed + static_cast<unsigned>(me));
        std::uniform_int_distribution<int> us(0, 100);
        for (size_t c; (c = q.take(me)) < q.size(); q.done(c)) {
          std::this_thread::sleep_for(std::chrono::microseconds(us(rng)));
          for (size_t k = 0; k < (span + 1) * kPer; ++k)
            sum[c * kPer + k] += 1.0 / double(3 + 7 * c + k) + double(c % (span + 1)) * 1e8;
        }
      }
      return sum;
    };
    const std::vector<double> one = run(1, 0);
    for (int threads : {2, 3, 5})
      for (unsigned seed = 1; seed <= 5; ++seed) {
        const std::vector<double> s = run(threads, seed);
        EXPECT_EQ(std::memcmp(s.data(), one.data(), one.size() * sizeof(double)), 0)
            << threads << " threads, seed " << seed << ", span " << span;
      }
  }
}

}  // namespace
}  // namespace pdlee
