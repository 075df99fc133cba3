// planner/attraction.h: the APF's attraction term (planner/apf_planner.cpp), scalar and two
// trends at a time. Internal to the planner (a header so that apf_planner.h and the test can
// name it).
#pragma once

#include <Eigen/Core>

#include "planner/geometry.h"
#include "planner/lanes.h"

namespace uavsim::attraction {

// Attraction |v1 - v_des|^2, decomposed: the horizontal velocity each would have level (speed
// along the heading's azimuth) and the vertical velocity apart. Undecomposed, a UAV turning back
// towards a level target scores a climb or dive better than level flight (pitching shortens the
// horizontal velocity that points away from the goal), so turn-backs climbed hundreds of metres;
// decomposed, pitch only ever buys vertical velocity towards v_des's. Both are zero only at
// v1 = v_des, and for small pitch this is the plain squared difference.
// attraction_sq's v_des part: taken once where v_des is the same for every trend (the same
// operations, so the same bits)
struct DesiredPart {
  Eigen::Vector3d vd;
  double hd, nd;
};
inline DesiredPart desired_part(const Eigen::Vector3d& vd) {
  const double hd = hypot_fast(vd.x(), vd.y());
  return {vd, hd, vd.norm() / hd};
}
inline double attraction_sq(const Eigen::Vector3d& v1, const DesiredPart& d) {
  const double h1 = hypot_fast(v1.x(), v1.y());
  if (h1 < 1e-9 || d.hd < 1e-9) return (v1 - d.vd).squaredNorm();
  const double n1 = v1.norm() / h1;
  const double dx = v1.x() * n1 - d.vd.x() * d.nd, dy = v1.y() * n1 - d.vd.y() * d.nd;
  const double dz = v1.z() - d.vd.z();
  return dx * dx + dy * dy + dz * dz;
}
inline double attraction_sq(const Eigen::Vector3d& v1, const Eigen::Vector3d& vd) {
  return attraction_sq(v1, desired_part(vd));
}

#if defined(__SSE2__)
// Two lanes of the scalar arithmetic above, operation for operation (IEEE sqrt, division and
// products round the same in a vector lane as in a scalar one, and -ffp-contract=off keeps
// them apart), so each lane's result is the scalar's bits: tests/planner/attraction_test.cpp
// checks them against each other. Where a lane leaves the common case (hypot_fast's range,
// the attraction's near-zero guards, an area target reached) the caller takes both lanes
// through the scalar code instead.
using lanes::Lanes;
using lanes::blend;
using lanes::norm2;
// hypot_fast of both lanes; false when a lane needs libm's hypot
inline bool hypot_fast2(__m128d x, __m128d y, __m128d* out) {
  const __m128d sign = _mm_set1_pd(-0.0), two = _mm_set1_pd(2.0), four = _mm_set1_pd(4.0);
  const __m128d a = _mm_andnot_pd(sign, x), b = _mm_andnot_pd(sign, y);
  const __m128d lt = _mm_cmplt_pd(a, b);
  const __m128d hi = blend(lt, b, a), lo = blend(lt, a, b);
  const __m128d ok = _mm_and_pd(_mm_cmple_pd(hi, _mm_set1_pd(0x1p+511)),
                                _mm_cmpge_pd(lo, _mm_set1_pd(0x1p-459)));
  if (_mm_movemask_pd(ok) != 3) return false;
  __m128d h = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(hi, hi), _mm_mul_pd(lo, lo)));
  const __m128d first = _mm_cmple_pd(h, _mm_mul_pd(two, lo));
  const __m128d d1 = _mm_sub_pd(h, lo), d2 = _mm_sub_pd(h, hi);
  const __m128d e1 = blend(first, _mm_mul_pd(hi, _mm_sub_pd(_mm_mul_pd(two, d1), hi)),
                           _mm_mul_pd(_mm_mul_pd(two, d2), _mm_sub_pd(hi, _mm_mul_pd(two, lo))));
  const __m128d e2 = blend(
      first, _mm_mul_pd(_mm_sub_pd(d1, _mm_mul_pd(two, _mm_sub_pd(hi, lo))), d1),
      _mm_add_pd(_mm_mul_pd(_mm_sub_pd(_mm_mul_pd(four, d2), lo), lo), _mm_mul_pd(d2, d2)));
  *out = _mm_sub_pd(h, _mm_div_pd(_mm_add_pd(e1, e2), _mm_mul_pd(two, h)));
  return true;
}
// attraction_sq(v1, {vd, hd, nd}) of both lanes; false: take them through the scalar code
inline bool attraction_sq2(const Lanes& v1, const Lanes& vd, __m128d hd, __m128d nd,
                           __m128d* out) {
  __m128d h1;
  if (!hypot_fast2(v1.x, v1.y, &h1)) return false;
  const __m128d tiny = _mm_set1_pd(1e-9);
  if (_mm_movemask_pd(_mm_or_pd(_mm_cmplt_pd(h1, tiny), _mm_cmplt_pd(hd, tiny))) != 0)
    return false;
  const __m128d n1 = _mm_div_pd(norm2(v1), h1);
  const __m128d dx = _mm_sub_pd(_mm_mul_pd(v1.x, n1), _mm_mul_pd(vd.x, nd));
  const __m128d dy = _mm_sub_pd(_mm_mul_pd(v1.y, n1), _mm_mul_pd(vd.y, nd));
  const __m128d dz = _mm_sub_pd(v1.z, vd.z);
  *out = lanes::squared_norm2({dx, dy, dz});
  return true;
}
// desired_part's hd and nd of both lanes
inline bool desired_part2(const Lanes& vd, __m128d* hd, __m128d* nd) {
  if (!hypot_fast2(vd.x, vd.y, hd)) return false;
  *nd = _mm_div_pd(norm2(vd), *hd);
  return true;
}
#endif

}  // namespace uavsim::attraction
