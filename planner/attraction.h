// planner/attraction.h: the APF's attraction term (planner/apf_planner.cpp), scalar and two
// trends at a time. Internal to the planner (a header so that apf_planner.h and the test can
// name it).
#pragma once

#include <Eigen/Core>

#include "planner/geometry.h"
#include "models/lanes.h"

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
// Lanes of the scalar arithmetic above, two (SSE2) or four (AVX) at a time, operation for
// operation (IEEE sqrt, division and products round the same in a vector lane as in a scalar
// one, and -ffp-contract=off keeps them apart), so each lane's result is the scalar's bits:
// tests/planner/attraction_test.cpp checks them against each other. Where a lane leaves the
// common case (hypot_fast's range, the attraction's near-zero guards, an area target reached)
// the caller takes every lane through the scalar code instead.
using lanes::Lanes;
// hypot_fast of every lane; false when a lane needs libm's hypot
template <class V>
inline bool hypot_fast_lanes(V x, V y, V* out) {
  using namespace lanes;
  const V sign = splat<V>(-0.0), two = splat<V>(2.0), four = splat<V>(4.0);
  const V a = vandnot(sign, x), b = vandnot(sign, y);
  const V lt = vlt(a, b);
  const V hi = blend(lt, b, a), lo = blend(lt, a, b);
  if (!all(vand(vle(hi, splat<V>(0x1p+511)), vge(lo, splat<V>(0x1p-459))))) return false;
  const V h = vsqrt(vadd(vmul(hi, hi), vmul(lo, lo)));
  const V first = vle(h, vmul(two, lo));
  const V d1 = vsub(h, lo), d2 = vsub(h, hi);
  const V e1 = blend(first, vmul(hi, vsub(vmul(two, d1), hi)),
                     vmul(vmul(two, d2), vsub(hi, vmul(two, lo))));
  const V e2 = blend(first, vmul(vsub(d1, vmul(two, vsub(hi, lo))), d1),
                     vadd(vmul(vsub(vmul(four, d2), lo), lo), vmul(d2, d2)));
  *out = vsub(h, vdiv(vadd(e1, e2), vmul(two, h)));
  return true;
}
// attraction_sq(v1, {vd, hd, nd}) of every lane; false: take them through the scalar code
template <class L, class V = lanes::VectorOf<L>>
inline bool attraction_sq_lanes(const L& v1, const L& vd, V hd, V nd, V* out) {
  using namespace lanes;
  V h1;
  if (!hypot_fast_lanes(v1.x, v1.y, &h1)) return false;
  const V tiny = splat<V>(1e-9);
  if (any(vor(vlt(h1, tiny), vlt(hd, tiny)))) return false;
  const V n1 = vdiv(norm(v1), h1);
  const V dx = vsub(vmul(v1.x, n1), vmul(vd.x, nd));
  const V dy = vsub(vmul(v1.y, n1), vmul(vd.y, nd));
  const V dz = vsub(v1.z, vd.z);
  *out = squared_norm(L{dx, dy, dz});
  return true;
}
// desired_part's hd and nd of every lane
template <class L, class V = lanes::VectorOf<L>>
inline bool desired_part_lanes(const L& vd, V* hd, V* nd) {
  if (!hypot_fast_lanes(vd.x, vd.y, hd)) return false;
  *nd = lanes::vdiv(lanes::norm(vd), *hd);
  return true;
}
#endif

}  // namespace uavsim::attraction
