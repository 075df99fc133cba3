// models/lanes.h: doubles in vector lanes, two at a time (SSE2, __m128d) or four (AVX, __m256d),
// for the hot loops of the primitives (models/primitives.cpp: the one-tick positions) and of the
// planner (the attraction in planner/attraction.h, segment distances in planner/geometry.h).
// Internal to the simulator.
//
// Every lane function here is its scalar counterpart, operation for operation: IEEE sums,
// products, quotients and square roots round the same in a vector lane as in a scalar one, and
// -ffp-contract=off keeps products and sums apart, so each lane's result is the scalar's bits.
// Eigen's fixed-size reductions sum (x + y) + z, and so do these. The tests compare them bit for
// bit (tests/planner/attraction_test.cpp, tests/planner/geometry_test.cpp). The arithmetic is
// written once, on either width: the operations below are overloaded on the vector type V.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace uavsim::lanes {

// a double is one lane: code written once over V also runs as its own scalar fallback
inline double vadd(double a, double b) { return a + b; }
inline double vmul(double a, double b) { return a * b; }

#if defined(__SSE2__)
// the operations, per width. Comparisons are ordered (false where a lane is NaN), as the
// scalar's <, <=, >= and > are.
inline __m128d vadd(__m128d a, __m128d b) { return _mm_add_pd(a, b); }
inline __m128d vsub(__m128d a, __m128d b) { return _mm_sub_pd(a, b); }
inline __m128d vmul(__m128d a, __m128d b) { return _mm_mul_pd(a, b); }
inline __m128d vdiv(__m128d a, __m128d b) { return _mm_div_pd(a, b); }
inline __m128d vsqrt(__m128d a) { return _mm_sqrt_pd(a); }
inline __m128d vlt(__m128d a, __m128d b) { return _mm_cmplt_pd(a, b); }
inline __m128d vle(__m128d a, __m128d b) { return _mm_cmple_pd(a, b); }
inline __m128d vge(__m128d a, __m128d b) { return _mm_cmpge_pd(a, b); }
inline __m128d vgt(__m128d a, __m128d b) { return _mm_cmpgt_pd(a, b); }
inline __m128d vand(__m128d a, __m128d b) { return _mm_and_pd(a, b); }
inline __m128d vor(__m128d a, __m128d b) { return _mm_or_pd(a, b); }
inline __m128d vandnot(__m128d a, __m128d b) { return _mm_andnot_pd(a, b); }  // ~a & b
// a < b ? a : b, lane by lane (std::min(b, a): a NaN in a gives b)
inline __m128d vmin(__m128d a, __m128d b) { return _mm_min_pd(a, b); }
inline __m128d vneg(__m128d a) { return _mm_xor_pd(a, _mm_set1_pd(-0.0)); }    // -a
// whether any lane, every lane, of a comparison's mask is set
inline bool any(__m128d mask) { return _mm_movemask_pd(mask) != 0; }
inline bool all(__m128d mask) { return _mm_movemask_pd(mask) == 3; }
// v's lanes into out[0 .. width); p[0 .. width) into lanes
inline void vstore(double* out, __m128d v) { _mm_storeu_pd(out, v); }
template <class V>
V vload(const double* p);
template <>
inline __m128d vload<__m128d>(const double* p) {
  return _mm_loadu_pd(p);
}
template <class V>
V splat(double x);
template <>
inline __m128d splat<__m128d>(double x) {
  return _mm_set1_pd(x);
}
// 0, 1, ... in the lanes
template <class V>
V lane_index();
template <>
inline __m128d lane_index<__m128d>() {
  return _mm_set_pd(1.0, 0.0);
}
#endif

#if defined(__AVX__)
inline __m256d vadd(__m256d a, __m256d b) { return _mm256_add_pd(a, b); }
inline __m256d vsub(__m256d a, __m256d b) { return _mm256_sub_pd(a, b); }
inline __m256d vmul(__m256d a, __m256d b) { return _mm256_mul_pd(a, b); }
inline __m256d vdiv(__m256d a, __m256d b) { return _mm256_div_pd(a, b); }
inline __m256d vsqrt(__m256d a) { return _mm256_sqrt_pd(a); }
inline __m256d vlt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
inline __m256d vle(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
inline __m256d vge(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
inline __m256d vgt(__m256d a, __m256d b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
inline __m256d vand(__m256d a, __m256d b) { return _mm256_and_pd(a, b); }
inline __m256d vor(__m256d a, __m256d b) { return _mm256_or_pd(a, b); }
inline __m256d vandnot(__m256d a, __m256d b) { return _mm256_andnot_pd(a, b); }
inline __m256d vmin(__m256d a, __m256d b) { return _mm256_min_pd(a, b); }
inline __m256d vneg(__m256d a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
inline bool any(__m256d mask) { return _mm256_movemask_pd(mask) != 0; }
inline bool all(__m256d mask) { return _mm256_movemask_pd(mask) == 15; }
inline void vstore(double* out, __m256d v) { _mm256_storeu_pd(out, v); }
template <>
inline __m256d vload<__m256d>(const double* p) {
  return _mm256_loadu_pd(p);
}
template <>
inline __m256d splat<__m256d>(double x) {
  return _mm256_set1_pd(x);
}
template <>
inline __m256d lane_index<__m256d>() {
  return _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
}
#endif

#if defined(__SSE2__)
// lane i of v, on either width
template <class V>
double lane(V v, int i) {
  double d[sizeof(V) / sizeof(double)];
  vstore(d, v);
  return d[i];
}

// three coordinates of one vector per lane: two vectors (lane 0 and lane 1), or four
struct Lanes {
  __m128d x, y, z;
};
inline Lanes load(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {_mm_set_pd(b.x(), a.x()), _mm_set_pd(b.y(), a.y()), _mm_set_pd(b.z(), a.z())};
}
template <class L>
inline constexpr bool kIsLanes = std::is_same_v<L, Lanes>;
#if defined(__AVX__)
struct Lanes4 {
  __m256d x, y, z;
};
inline Lanes4 load(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d) {
  return {_mm256_set_pd(d.x(), c.x(), b.x(), a.x()), _mm256_set_pd(d.y(), c.y(), b.y(), a.y()),
          _mm256_set_pd(d.z(), c.z(), b.z(), a.z())};
}
template <>
inline constexpr bool kIsLanes<Lanes4> = true;
#endif
// the vector type of a Lanes (a class template on __m128d itself would drop its attributes)
template <class L>
using VectorOf = decltype(L::x);
// the widest this build has: four lanes with AVX, else two
#if defined(__AVX__)
using WideLanes = Lanes4;
#else
using WideLanes = Lanes;
#endif
using Wide = VectorOf<WideLanes>;

template <class L>
  requires kIsLanes<L>
L broadcast(const Eigen::Vector3d& a) {
  using V = VectorOf<L>;
  return {splat<V>(a.x()), splat<V>(a.y()), splat<V>(a.z())};
}
template <class L>
  requires kIsLanes<L>
L operator-(const L& a, const L& b) {
  return {vsub(a.x, b.x), vsub(a.y, b.y), vsub(a.z, b.z)};
}
template <class L>
  requires kIsLanes<L>
L operator+(const L& a, const L& b) {
  return {vadd(a.x, b.x), vadd(a.y, b.y), vadd(a.z, b.z)};
}
template <class L>
  requires kIsLanes<L>
L operator*(VectorOf<L> s, const L& a) {
  return {vmul(s, a.x), vmul(s, a.y), vmul(s, a.z)};
}
template <class L>
  requires kIsLanes<L>
L operator/(const L& a, VectorOf<L> s) {
  return {vdiv(a.x, s), vdiv(a.y, s), vdiv(a.z, s)};
}
// mask ? a : b, lane by lane (mask lanes all ones or all zeros)
template <class V>
V blend(V mask, V a, V b) {
  return vor(vand(mask, a), vandnot(mask, b));
}
// Eigen's a.dot(b) and v.squaredNorm(), v.norm()
template <class L>
  requires kIsLanes<L>
VectorOf<L> dot(const L& a, const L& b) {
  return vadd(vadd(vmul(a.x, b.x), vmul(a.y, b.y)), vmul(a.z, b.z));
}
template <class L>
  requires kIsLanes<L>
VectorOf<L> squared_norm(const L& v) {
  return dot(v, v);
}
template <class L>
  requires kIsLanes<L>
VectorOf<L> norm(const L& v) {
  return vsqrt(squared_norm(v));
}
// std::clamp(x, lo, hi): x < lo gives lo, hi < x gives hi, anything else (NaN too) x
template <class V>
V clamp(V x, V lo, V hi) {
  return blend(vlt(x, lo), lo, blend(vlt(hi, x), hi, x));
}
// std::clamp(x, 0.0, 1.0)
template <class V>
V clamp01(V x) {
  return clamp(x, splat<V>(0.0), splat<V>(1.0));
}
#endif

}  // namespace uavsim::lanes
