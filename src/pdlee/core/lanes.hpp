#pragma once
// The arithmetic the bond laws use, for one double (the row kernels, the observers' scalar paths)
// and for the eight lanes of an AVX-512 register (the tiled kernels), so that a law is written once
// as a template on its value type V (pd/bond_law.hpp). Comparisons give a bool or an 8-bit lane mask.
#include <algorithm>
#include <cmath>
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#endif

namespace pdlee {

inline double max(double a, double b) { return std::max(a, b); }
inline double min(double a, double b) { return std::min(a, b); }
inline double fmadd(double a, double b, double c) { return std::fma(a, b, c); }
inline bool less(double a, double b) { return a < b; }
inline bool greater(double a, double b) { return a > b; }
inline double select(bool m, double a, double b) { return m ? a : b; }
// x rounded to the nearest float (a value stored per bond in 4 bytes), as a double
inline double round_to_float(double x) { return static_cast<double>(static_cast<float>(x)); }

#if defined(__AVX512F__) && defined(__AVX512VL__)
#define PDLEE_LANES 1
// Eight doubles; a thin wrapper, so every operation is the one intrinsic it names.
struct Lanes {
  __m512d v;
  Lanes() = default;
  explicit Lanes(__m512d x) : v(x) {}
  explicit Lanes(double x) : v(_mm512_set1_pd(x)) {}
};
using LaneMask = __mmask8;
inline Lanes operator+(Lanes a, Lanes b) { return Lanes(_mm512_add_pd(a.v, b.v)); }
inline Lanes operator-(Lanes a, Lanes b) { return Lanes(_mm512_sub_pd(a.v, b.v)); }
inline Lanes operator*(Lanes a, Lanes b) { return Lanes(_mm512_mul_pd(a.v, b.v)); }
// (max, min and the conversion in their masked forms, every lane on: the plain ones start from
// _mm512_undefined_*, which trips GCC 12's -Wuninitialized where they are inlined into tests)
inline Lanes max(Lanes a, Lanes b) { return Lanes(_mm512_mask_max_pd(a.v, 0xFF, a.v, b.v)); }
inline Lanes min(Lanes a, Lanes b) { return Lanes(_mm512_mask_min_pd(a.v, 0xFF, a.v, b.v)); }
inline Lanes fmadd(Lanes a, Lanes b, Lanes c) { return Lanes(_mm512_fmadd_pd(a.v, b.v, c.v)); }
inline LaneMask less(Lanes a, Lanes b) { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ); }
inline LaneMask greater(Lanes a, Lanes b) { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ); }
inline Lanes select(LaneMask m, Lanes a, Lanes b) { return Lanes(_mm512_mask_mov_pd(b.v, m, a.v)); }
inline Lanes round_to_float(Lanes a) {
  return Lanes(_mm512_mask_cvtps_pd(a.v, 0xFF, _mm512_mask_cvtpd_ps(_mm256_setzero_ps(), 0xFF, a.v)));
}
#endif

}  // namespace pdlee
