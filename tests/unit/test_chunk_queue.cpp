// ChunkQueue (core/chunk_queue.hpp): the order the tiled bond kernels rely on for sums that do not
// depend on the number of threads (each thread walks all chunks from its own share on and takes those
// no other thread has). Chunk c writes to itself and c + 1, so an odd chunk must start
// only after both its even neighbours are done, and no even chunk may start after an odd
// neighbour has.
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

TEST(ChunkQueue, EveryThreadVisitsEveryChunkOnceEachOddOneAfterItsNeighbours) {
  for (size_t threads : {1, 2, 3, 5})
    for (size_t n = 1; n <= 40; ++n) {
      const ChunkQueue q(n, threads);
      for (size_t t = 0; t < threads; ++t) {
        const std::vector<uint32_t>& order = q.order(t);
        ASSERT_EQ(order.size(), n);
        std::vector<int> at(n, -1);
        for (size_t p = 0; p < n; ++p) {
          ASSERT_LT(order[p], n);
          ASSERT_EQ(at[order[p]], -1) << "chunk " << order[p] << " twice, n = " << n;
          at[order[p]] = static_cast<int>(p);
        }
        for (size_t c = 1; c < n; c += 2) {
          EXPECT_LT(at[c - 1], at[c]) << "n = " << n << ", thread " << t;
          if (c + 1 < n) {
            EXPECT_LT(at[c + 1], at[c]) << "n = " << n << ", thread " << t;
          }
        }
        // each thread starts in its own share of the chunks (near t n / threads)
        EXPECT_EQ(order[0], 2 * ((t * n / threads) / 2)) << "n = " << n << ", thread " << t;
      }
    }
}

// Three threads (more than this machine's cores), chunks of random length: every even chunk starts
// before its odd neighbours, every odd one after both even neighbours have finished.
TEST(ChunkQueue, ThreadsKeepTheEvenBeforeOddOrder) {
  constexpr int kNotStarted = 0, kRunning = 1, kDone = 2;
  for (size_t n : {1, 2, 5, 8, 21}) {
    for (int rep = 0; rep < 20; ++rep) {
      ChunkQueue q(n, 3);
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
          for (size_t m : {c - 1, c + 1}) {
            if (m >= n) continue;  // (c - 1 wraps for c = 0)
            const int s = state[m].load();
            if (c % 2 ? s != kDone : s != kNotStarted) ++violations;
          }
          state[c].store(kRunning);
          std::this_thread::sleep_for(std::chrono::microseconds(us(rng)));
          state[c].store(kDone);
          ++runs;
        }
      }
      ASSERT_EQ(team.load(), 3) << "OpenMP gave fewer threads (OMP_THREAD_LIMIT?)";
      EXPECT_EQ(violations.load(), 0) << "n = " << n;
      EXPECT_EQ(runs.load(), static_cast<int>(n));
    }
  }
}

// What the kernels need: plain (non-atomic) sums into places of chunk c and c + 1 come out bit for bit
// as on one thread, whatever the threads and timings (the terms differ in magnitude, so another
// order of addition would show in the last bits).
TEST(ChunkQueue, PlainSumsComeOutAsOnOneThread) {
  constexpr size_t kPer = 64, kChunks = 17;
  auto run = [&](int threads, unsigned seed) {
    std::vector<double> sum(kPer * (kChunks + 1));
    for (size_t k = 0; k < sum.size(); ++k) sum[k] = 0.1 + 1e-3 * double(k);  // (from 0, two terms commute)
    ChunkQueue q(kChunks, static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
      const auto me = static_cast<size_t>(omp_get_thread_num());
      std::mt19937 rng(seed + static_cast<unsigned>(me));
      std::uniform_int_distribution<int> us(0, 100);
      for (size_t c; (c = q.take(me)) < q.size(); q.done(c)) {
        std::this_thread::sleep_for(std::chrono::microseconds(us(rng)));
        for (size_t k = 0; k < 2 * kPer; ++k) sum[c * kPer + k] += 1.0 / double(3 + 7 * c + k) + (c % 2 ? 1e8 : 0.0);
      }
    }
    return sum;
  };
  const std::vector<double> one = run(1, 0);
  for (int threads : {2, 3, 5})
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const std::vector<double> s = run(threads, seed);
      EXPECT_EQ(std::memcmp(s.data(), one.data(), one.size() * sizeof(double)), 0) << threads << " threads, seed " << seed;
    }
}

}  // namespace
}  // namespace pdlee
