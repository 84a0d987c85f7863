#pragma once
// The order in which a team of threads runs chunks of work where chunk c writes only to itself and
// the next `span` chunks (the tiled bond kernels, pd/bond_tiles.cpp). Chunk c has colour
// c mod (span + 1): two chunks closer than span + 1 have different colours, and the one of lower
// colour runs first (a chunk starts once its lower-coloured neighbours within span are done), while
// chunks of one colour never write to the same place. Every place thus gets its writes in the
// order of their chunks' colours, whatever the number of threads (the same order as all chunks of
// colour 0, a barrier, then colour 1, ...), while a thread that is ahead, or on a faster core, goes
// on to the next chunk that is ready instead of waiting at a barrier. With span 1: the even chunks,
// then the odd ones once both their even neighbours are done.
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
  ChunkQueue(size_t nchunk, size_t nthreads, size_t span = 1)
      : state_(new std::atomic<uint8_t>[nchunk]),
        n_(nchunk),
        span_(span < 1 ? 1 : span),
        walk_(nthreads < 1 ? 1 : nthreads),
        pos_(walk_.size()) {
    for (size_t c = 0; c < n_; ++c) state_[c].store(kFree, std::memory_order_relaxed);
    for (size_t t = 0; t < walk_.size(); ++t) walk_[t] = visiting_order(t * n_ / walk_.size());
  }
  [[nodiscard]] size_t size() const { return n_; }
  [[nodiscard]] size_t threads() const { return walk_.size(); }
  [[nodiscard]] size_t span() const { return span_; }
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
      if (!state_[c].compare_exchange_strong(expected, kTaken, std::memory_order_relaxed))
        continue;  // another thread's
      for_each_before(c, [&](size_t b) { wait(b); });
      return c;
    }
    return n_;
  }
  // Chunk c has run (its writes are then seen by the chunks that wait for it).
  void done(size_t c) { state_[c].store(kDone, std::memory_order_release); }

 private:
  static constexpr uint8_t kFree = 0, kTaken = 1, kDone = 2;
  // Chunk c's colour is c mod (span + 1); chunks closer than span + 1 have different colours, and the
  // lower colour runs first: f(b) for each chunk b that must be done before c starts.
  template <class F>
  void for_each_before(size_t c, F&& f) const {
    const size_t colour = c % (span_ + 1);
    for (size_t b = c >= span_ ? c - span_ : 0; b <= c + span_ && b < n_; ++b)
      if (b % (span_ + 1) < colour) f(b);
  }
  // From `start` on, wrapping round, each time the first chunk not yet visited whose earlier
  // neighbours (for_each_before) have all been visited. A thread thus reaches a chunk only after
  // those, which it has taken itself or found taken: it never waits for a chunk no one runs.
  [[nodiscard]] std::vector<uint32_t> visiting_order(size_t start) const {
    std::vector<uint32_t> w;
    w.reserve(n_);
    std::vector<char> seen(n_, 0);
    size_t first = 0;  // (every chunk before start + first is visited: a scan skips at most about span^2)
    while (w.size() < n_) {
      while (seen[(start + first) % n_]) ++first;
      for (size_t k = first; k < n_; ++k) {
        const size_t c = (start + k) % n_;
        if (seen[c]) continue;
        bool ready = true;
        for_each_before(c, [&](size_t b) { ready = ready && seen[b]; });
        if (!ready) continue;
        w.push_back(static_cast<uint32_t>(c));
        seen[c] = 1;
        break;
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
  size_t n_, span_;
  std::vector<std::vector<uint32_t>> walk_;
  std::vector<Pos> pos_;
};

}  // namespace pdlee
