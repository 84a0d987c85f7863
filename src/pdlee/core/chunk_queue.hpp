#pragma once
// The order in which a team of threads runs chunks of work where chunk c writes only to itself and
// chunk c + 1 (the tiled bond kernels, pd/bond_tiles.cpp): two even chunks never write to the same
// place, nor two odd ones, and an odd chunk starts once both its even neighbours are done. Every
// place thus gets the writes of the even chunk before those of the odd one, whatever the number of
// threads (the same order as all even chunks, a barrier, then all odd ones), while a thread that is
// ahead, or on a faster core, goes on to the next chunk that is ready instead of waiting at a
// barrier for the slowest even chunk.
//
// Each thread of the team:  for (size_t c; (c = q.take()) < q.size(); q.done(c)) { run chunk c }
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace pdlee {

class ChunkQueue {
 public:
  explicit ChunkQueue(size_t nchunk) : done_(new std::atomic<uint8_t>[nchunk]), n_(nchunk) {
    for (size_t c = 0; c < n_; ++c) done_[c].store(0, std::memory_order_relaxed);
    // The even chunks in order, each odd chunk c right after even chunk c + 3 (two or three places
    // after its later neighbour c + 1, which is then mostly done). Each odd chunk comes after both
    // its neighbours, so a thread never waits for a chunk that no thread has taken.
    order_.reserve(n_);
    for (size_t e = 0; e < n_ + 6; e += 2) {
      if (e < n_) order_.push_back(static_cast<uint32_t>(e));
      if (e >= 4 && e - 3 < n_) order_.push_back(static_cast<uint32_t>(e - 3));
    }
  }
  [[nodiscard]] size_t size() const { return n_; }
  [[nodiscard]] const std::vector<uint32_t>& order() const { return order_; }
  // The next chunk, once it may run; size() when none is left.
  size_t take() {
    const size_t p = next_.fetch_add(1, std::memory_order_relaxed);
    if (p >= order_.size()) return n_;
    const size_t c = order_[p];
    if (c % 2) {
      wait(c - 1);
      if (c + 1 < n_) wait(c + 1);
    }
    return c;
  }
  // Chunk c has run (its writes are then seen by the chunks that wait for it).
  void done(size_t c) { done_[c].store(1, std::memory_order_release); }

 private:
  void wait(size_t c) const {
    // (an even chunk waits for nothing: whichever thread took it finishes it)
    for (unsigned spins = 0; !done_[c].load(std::memory_order_acquire); ++spins) {
      if (spins < 4096) {
#if defined(__x86_64__)
        __builtin_ia32_pause();
#endif
      } else {
        std::this_thread::yield();  // (more threads than cores: let the one we wait for run)
      }
    }
  }
  std::vector<uint32_t> order_;
  std::unique_ptr<std::atomic<uint8_t>[]> done_;
  size_t n_;
  std::atomic<size_t> next_{0};
};

}  // namespace pdlee
