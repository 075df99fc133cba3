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
//
// A trend's end velocity is its end speed along its end attitude (v1 = v (cos th cos psi,
// cos th sin psi, sin th), |th| below the pitch limit), so its level horizontal velocity is
// v (cos psi, sin psi): (h1x, h1y), taken from the yaw phasor (PrimitiveTable::TickFan's
// head_x, head_y) without a root or a quotient. v_des's is v_des_h |v_des| / |v_des_h|; a
// target area's v_des is its cruise speed towards the goal, whose level horizontal velocity is
// speed d_h / |d_h| (d = goal - p1), one root and one quotient. Where v_des has no horizontal
// part to speak of (below 1e-9 m/s, or a goal within 1e-9 m of straight above or below) the
// plain squared difference. (The divisions and roots, not the products, were what the
// attraction pass waited on: 5 roots and 7 quotients a trend before, 2 and 2 for an area now.)
//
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
// v1, its level horizontal velocity (h1x, h1y), against v_des
inline double attraction_sq(const Eigen::Vector3d& v1, double h1x, double h1y, const DesiredPart& d) {
  if (d.hd < 1e-9) return (v1 - d.vd).squaredNorm();
  const double dx = h1x - d.vd.x() * d.nd, dy = h1y - d.vd.y() * d.nd;
  const double dz = v1.z() - d.vd.z();
  return dx * dx + dy * dy + dz * dz;
}
// the same against a target area's v_des, speed * d / |d|, d = goal - p1 (a goal within 1e-6 m:
// v_des (speed, 0, 0), as desired_velocity_of<kArea> gives it)
inline double area_attraction_sq(const Eigen::Vector3d& v1, double h1x, double h1y,
                                 const Eigen::Vector3d& d, double speed) {
  const double n = d.norm();
  if (n < 1e-6) return attraction_sq(v1, h1x, h1y, desired_part(Eigen::Vector3d(speed, 0, 0)));
  const double dh = std::sqrt(d.x() * d.x() + d.y() * d.y());
  if (dh < 1e-9) return (v1 - speed * d / n).squaredNorm();
  const double sh = speed / dh;
  const double dx = h1x - sh * d.x(), dy = h1y - sh * d.y();
  const double dz = v1.z() - speed * d.z() / n;
  return dx * dx + dy * dy + dz * dz;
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
// attraction_sq of every lane (false where a lane takes the plain difference: the scalar then)
template <class L, class V = lanes::VectorOf<L>>
inline bool attraction_sq_lanes(const L& v1, V h1x, V h1y, const L& vd, V hd, V nd, V* out) {
  using namespace lanes;
  if (any(vlt(hd, splat<V>(1e-9)))) return false;
  const V dx = vsub(h1x, vmul(vd.x, nd));
  const V dy = vsub(h1y, vmul(vd.y, nd));
  const V dz = vsub(v1.z, vd.z);
  *out = squared_norm(L{dx, dy, dz});
  return true;
}
// area_attraction_sq of every lane, d = goal - p1 (false at its special cases)
template <class L, class V = lanes::VectorOf<L>>
inline bool area_attraction_sq_lanes(const L& v1, V h1x, V h1y, const L& d, double speed, V* out) {
  using namespace lanes;
  const V n = norm(d), dh = vsqrt(vadd(vmul(d.x, d.x), vmul(d.y, d.y)));
  if (any(vor(vlt(n, splat<V>(1e-6)), vlt(dh, splat<V>(1e-9))))) return false;
  const V sp = splat<V>(speed), sh = vdiv(sp, dh);
  const V dx = vsub(h1x, vmul(sh, d.x));
  const V dy = vsub(h1y, vmul(sh, d.y));
  const V dz = vsub(v1.z, vdiv(vmul(sp, d.z), n));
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
