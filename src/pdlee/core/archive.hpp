#pragma once
// The run's state as bytes, for checkpoints (io/checkpoint.hpp): one visitor for both directions,
// so that what is written and what is read back are the same list, written once. A class lists
// its state in `void state(StateArchive& a)` (or a free `state(StateArchive&, T&)`), calling a(x)
// for each member: writing appends x's bytes, reading overwrites x from them.
//
// Values are kept bit for bit (a resumed run must give the same bits as an uninterrupted one):
// trivially copyable values as their bytes, containers as a count and their elements, maps in key
// order. tag() marks sections, so that a reader out of step says where.
#include <array>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace pdlee {

// A checkpoint that cannot be read: truncated, out of step with this build, or not this run's.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateArchive;

template <class T>
concept HasStateMember = requires(T& x, StateArchive& a) {
  x.state(a);
};
template <class T>
concept HasStateFunction = requires(T& x, StateArchive& a) {
  state(a, x);
};

class StateArchive {
 public:
  // Writing: appends to *out.
  explicit StateArchive(std::string* out) : out_(out) {}
  // Reading: from data (which must outlive the archive).
  explicit StateArchive(std::string_view data) : in_(data) {}

  [[nodiscard]] bool reading() const { return out_ == nullptr; }
  [[nodiscard]] bool at_end() const { return pos_ == in_.size(); }
  [[nodiscard]] size_t position() const { return reading() ? pos_ : out_->size(); }

  // A section's name: written, or checked when reading (a mismatch names both).
  void tag(std::string_view name) {
    std::string s(name);
    (*this)(s);
    if (reading() && s != name)
      throw CheckpointError("section '" + std::string(name) + "' expected at byte " + std::to_string(pos_) +
                            ", found '" + s.substr(0, 40) + "'");
  }

  template <class... T>
  void operator()(T&... xs) {
    (one(xs), ...);
  }

  // Mostly-zero arrays (released energy, plastic sets): the size and the non-zero entries. Reading
  // refuses a size above max_size (the array's size in this run: the bytes cannot bound it).
  template <class T>
  requires std::is_arithmetic_v<T>
  void sparse(std::vector<T>& v, uint64_t max_size) {
    uint64_t n = v.size(), nz = 0;
    (*this)(n);
    if (reading()) {
      if (n > max_size)
        throw CheckpointError("a sparse array of " + std::to_string(n) + " entries where at most " +
                              std::to_string(max_size) + " fit");
      v.assign(n, T{});
      (*this)(nz);
      check_count(nz, sizeof(uint64_t) + sizeof(T));
      for (uint64_t k = 0; k < nz; ++k) {
        uint64_t i = 0;
        T x{};
        (*this)(i, x);
        if (i >= n) throw CheckpointError("sparse entry " + std::to_string(i) + " beyond its array's size");
        v[i] = x;
      }
      return;
    }
    const T zero{};
    for (const T& x : v) nz += std::memcmp(&x, &zero, sizeof(T)) != 0;
    (*this)(nz);
    for (uint64_t i = 0; i < n; ++i)
      if (std::memcmp(&v[i], &zero, sizeof(T)) != 0) {
        T x = v[i];
        (*this)(i, x);
      }
  }

  // A value that must equal this run's (the body's size, a count of tiles): reading refuses another.
  template <class T>
  void expect(const T& value, const char* what) {
    T x = value;
    (*this)(x);
    if (reading() && !(x == value))
      throw CheckpointError(std::string("the checkpoint's ") + what + " differs from this run's");
  }

 private:
  void bytes(void* p, size_t n) {
    if (!reading()) {
      out_->append(static_cast<const char*>(p), n);
      return;
    }
    if (n > in_.size() - pos_)
      throw CheckpointError("truncated: " + std::to_string(n) + " bytes wanted at byte " + std::to_string(pos_) +
                            " of " + std::to_string(in_.size()));
    if (n) std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  // A count read back, against what the bytes left can hold (a damaged count must not allocate).
  void check_count(uint64_t n, size_t min_bytes_each) const {
    if (min_bytes_each && n > (in_.size() - pos_) / min_bytes_each)
      throw CheckpointError("a count of " + std::to_string(n) + " at byte " + std::to_string(pos_) +
                            " exceeds what is left of the checkpoint");
    if (n > (uint64_t(1) << 40)) throw CheckpointError("an impossible count of " + std::to_string(n));
  }
  uint64_t size_of(size_t n, size_t min_bytes_each) {
    uint64_t m = n;
    (*this)(m);
    if (reading()) check_count(m, min_bytes_each);
    return m;
  }

  template <class T>
  void one(T& x) {
    if constexpr (std::is_same_v<T, bool>) {  // (a byte other than 0 or 1 is no bool: refused, not loaded)
      uint8_t b = x;
      bytes(&b, 1);
      if (b > 1) throw CheckpointError("a flag of value " + std::to_string(b) + " at byte " + std::to_string(pos_));
      x = b != 0;
    } else if constexpr (HasStateMember<T>) {
      x.state(*this);
    } else if constexpr (HasStateFunction<T>) {
      state(*this, x);
    } else if constexpr (std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>) {
      bytes(&x, sizeof(T));
    } else {
      container(x);
    }
  }
  template <class T>
  void container(std::vector<T>& v) {
    const uint64_t n = size_of(v.size(), std::is_trivially_copyable_v<T> ? sizeof(T) : 1);
    if (reading()) v.resize(n);
    if constexpr (std::is_trivially_copyable_v<T> && !HasStateMember<T> && !HasStateFunction<T>)
      bytes(v.data(), n * sizeof(T));
    else
      for (auto& x : v) one(x);
  }
  void container(std::vector<bool>& v) {
    const uint64_t n = size_of(v.size(), 1);
    if (reading()) v.resize(n);
    for (uint64_t i = 0; i < n; ++i) {
      uint8_t b = v[i];
      one(b);
      v[i] = b != 0;
    }
  }
  void container(std::string& s) {
    const uint64_t n = size_of(s.size(), 1);
    if (reading()) s.resize(n);
    bytes(s.data(), n);
  }
  template <class T, size_t N>
  void container(std::array<T, N>& a) {
    for (auto& x : a) one(x);
  }
  template <class A, class B>
  void container(std::pair<A, B>& p) {
    one(p.first);
    one(p.second);
  }
  template <class T>
  void container(std::optional<T>& o) {
    uint8_t has = o.has_value();
    one(has);
    if (reading()) {
      if (has)
        o.emplace();
      else
        o.reset();
    }
    if (has) one(*o);
  }
  // (in key order, so that equal maps give equal bytes; the maps' users look keys up, never iterate)
  template <class K, class V, class... R>
  void container(std::unordered_map<K, V, R...>& m) {
    std::map<K, V> sorted;
    if (!reading()) sorted.insert(m.begin(), m.end());
    const uint64_t n = size_of(sorted.size(), sizeof(K));
    if (!reading()) {
      for (auto& [k, v] : sorted) {
        K key = k;
        one(key);
        one(v);
      }
      return;
    }
    m.clear();
    m.reserve(n);
    for (uint64_t i = 0; i < n; ++i) {
      K k{};
      V v{};
      one(k);
      one(v);
      m.emplace(k, std::move(v));
    }
  }

  std::string* out_ = nullptr;
  std::string_view in_;
  size_t pos_ = 0;
};

}  // namespace pdlee
