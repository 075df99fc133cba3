// planner/lanes.h: two doubles at a time in SSE2 lanes, for the planner's hot loops (the
// attraction in planner/attraction.h, segment distances in planner/geometry.h). Internal to the
// planner.
//
// Every two-lane function here is its scalar counterpart, operation for operation: IEEE sums,
// products, quotients and square roots round the same in a vector lane as in a scalar one, and
// -ffp-contract=off keeps products and sums apart, so each lane's result is the scalar's bits.
// Eigen's fixed-size reductions sum (x + y) + z, and so do these. The tests compare them bit for
// bit (tests/planner/attraction_test.cpp, tests/planner/geometry_test.cpp).
#pragma once

#include <Eigen/Core>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace uavsim::lanes {

#if defined(__SSE2__)
// three coordinates of two vectors, lane 0 and lane 1
struct Lanes {
  __m128d x, y, z;
};
inline Lanes load(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {_mm_set_pd(b.x(), a.x()), _mm_set_pd(b.y(), a.y()), _mm_set_pd(b.z(), a.z())};
}
inline Lanes broadcast(const Eigen::Vector3d& a) {
  return {_mm_set1_pd(a.x()), _mm_set1_pd(a.y()), _mm_set1_pd(a.z())};
}
inline Lanes operator-(const Lanes& a, const Lanes& b) {
  return {_mm_sub_pd(a.x, b.x), _mm_sub_pd(a.y, b.y), _mm_sub_pd(a.z, b.z)};
}
inline Lanes operator+(const Lanes& a, const Lanes& b) {
  return {_mm_add_pd(a.x, b.x), _mm_add_pd(a.y, b.y), _mm_add_pd(a.z, b.z)};
}
inline Lanes operator*(__m128d s, const Lanes& a) {
  return {_mm_mul_pd(s, a.x), _mm_mul_pd(s, a.y), _mm_mul_pd(s, a.z)};
}
inline Lanes operator/(const Lanes& a, __m128d s) {
  return {_mm_div_pd(a.x, s), _mm_div_pd(a.y, s), _mm_div_pd(a.z, s)};
}
// lane i (0 or 1) of v
inline double lane(__m128d v, int i) {
  alignas(16) double d[2];
  _mm_store_pd(d, v);
  return d[i];
}
// mask ? a : b, lane by lane (mask lanes all ones or all zeros)
inline __m128d blend(__m128d mask, __m128d a, __m128d b) {
  return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
}
// Eigen's a.dot(b) and v.squaredNorm(), v.norm()
inline __m128d dot2(const Lanes& a, const Lanes& b) {
  return _mm_add_pd(_mm_add_pd(_mm_mul_pd(a.x, b.x), _mm_mul_pd(a.y, b.y)), _mm_mul_pd(a.z, b.z));
}
inline __m128d squared_norm2(const Lanes& v) { return dot2(v, v); }
inline __m128d norm2(const Lanes& v) { return _mm_sqrt_pd(squared_norm2(v)); }
// std::clamp(x, 0.0, 1.0): x < 0 gives 0, 1 < x gives 1, anything else (NaN too) x
inline __m128d clamp01(__m128d x) {
  const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
  return blend(_mm_cmplt_pd(x, zero), zero, blend(_mm_cmplt_pd(one, x), one, x));
}
#endif

}  // namespace uavsim::lanes
