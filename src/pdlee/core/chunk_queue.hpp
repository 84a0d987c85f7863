#pragma once
// The order in which a team of threads runs chunks of work where chunk c writes only to itself and
// chunk c + 1 (the tiled bond kernels, pd/bond_tiles.cpp): two even chunks never write to the same
// place, nor two odd ones, and an odd chunk starts once both its even neighbours are done. Every
// place thus gets the writes of the even chunk before those of the odd one, whatever the number of
// threads (the same order as all even chunks, a barrier, then all odd ones), while a thread that is
// ahead, or on a faster core, goes on to the next chunk that is ready instead of waiting at a
// barrier for the slowest even chunk.
//
// Thread t of T starts at chunk t n / T and walks on, wrapping round, taking each chunk no thread has
// taken yet: the threads mostly run the same share of the body step after step (the share that the
// static loops of the integrator give them, so its data stays in that core's cache), and those that
// finish early take over the rest of the others' shares.
//
// Each thread of the team:  for (size_t c; (c = q.take(t)) < q.size(); q.done(c)) { run chunk c }
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace pdlee {

class ChunkQueue {
 public:
  ChunkQueue(size_t nchunk, size_t nthreads)
      : state_(new std::atomic<uint8_t>[nchunk]), n_(nchunk), walk_(nthreads < 1 ? 1 : nthreads), pos_(walk_.size()) {
    for (size_t c = 0; c < n_; ++c) state_[c].store(kFree, std::memory_order_relaxed);
    for (size_t t = 0; t < walk_.size(); ++t) walk_[t] = visiting_order(t * n_ / walk_.size());
  }
  [[nodiscard]] size_t size() const { return n_; }
  [[nodiscard]] size_t threads() const { return walk_.size(); }
  // Every chunk free again, every thread at the start of its walk (between parallel regions).
  void reset() {
    for (size_t c = 0; c < n_; ++c) state_[c].store(kFree, std::memory_order_relaxed);
    for (auto& p : pos_) p.p = 0;
  }
  // The chunks in the order thread t visits them.
  [[nodiscard]] const std::vector<uint32_t>& order(size_t t) const { return walk_[t]; }
  // The next chunk for thread t, once it may run; size() when none is left.
  size_t take(size_t t) {
    const std::vector<uint32_t>& w = walk_[t];
    for (size_t& p = pos_[t].p; p < w.size();) {
      const size_t c = w[p++];
      uint8_t expected = kFree;
      if (!state_[c].compare_exchange_strong(expected, kTaken, std::memory_order_relaxed)) continue;  // another thread's
      if (c % 2) {
        wait(c - 1);
        if (c + 1 < n_) wait(c + 1);
      }
      return c;
    }
    return n_;
  }
  // Chunk c has run (its writes are then seen by the chunks that wait for it).
  void done(size_t c) { state_[c].store(kDone, std::memory_order_release); }

 private:
  static constexpr uint8_t kFree = 0, kTaken = 1, kDone = 2;
  // The even chunks from `start` on, wrapping round, and after each the odd chunks whose two even
  // neighbours have both been visited. A thread thus reaches an odd chunk only after both its
  // neighbours, which it has taken itself or found taken: it never waits for a chunk no one runs.
  [[nodiscard]] std::vector<uint32_t> visiting_order(size_t start) const {
    std::vector<uint32_t> w;
    w.reserve(n_);
    std::vector<char> seen(n_ + 1, 0);
    seen[n_] = 1;  // (past the end: the last odd chunk has one neighbour)
    const size_t evens = (n_ + 1) / 2, first = start / 2;
    auto odd_ready = [&](size_t c) { return c < n_ && !seen[c] && seen[c - 1] && seen[c + 1]; };
    for (size_t k = 0; k < evens; ++k) {
      const size_t e = 2 * ((first + k) % evens);
      w.push_back(static_cast<uint32_t>(e));
      seen[e] = 1;
      for (const size_t c : {e - 1, e + 1})  // (e - 1 wraps for e = 0: then not < n)
        if (odd_ready(c)) {
          w.push_back(static_cast<uint32_t>(c));
          seen[c] = 1;
        }
    }
    return w;
  }
  void wait(size_t c) const {
    // (an even chunk waits for nothing: whichever thread took it finishes it)
    for (unsigned spins = 0; state_[c].load(std::memory_order_acquire) != kDone; ++spins) {
      if (spins < 4096) {
#if defined(__x86_64__)
        __builtin_ia32_pause();
#endif
      } else {
        std::this_thread::yield();  // (more threads than cores: let the one we wait for run)
      }
    }
  }
  struct alignas(64) Pos {  // (one cache line per thread)
    size_t p = 0;
  };
  std::unique_ptr<std::atomic<uint8_t>[]> state_;
  size_t n_;
  std::vector<std::vector<uint32_t>> walk_;
  std::vector<Pos> pos_;
};

}  // namespace pdlee
