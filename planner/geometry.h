// planner/geometry.h: small geometric helpers shared by the planner and the simulator.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "models/lanes.h"

namespace uavsim {

// Closest approach of two points moving linearly over one interval: a from a0 to a1 and b from
// b0 to b1. Returns the minimum distance and, in *s_out (if given), the interval fraction
// s in [0, 1] at which it occurs (the earliest one on ties).
double closest_approach(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                        const Eigen::Vector3d& b0, const Eigen::Vector3d& b1,
                        double* s_out = nullptr);

// The same, squared, without the square root (for comparisons against a threshold). Inline:
// the planner's repulsion calls it per candidate, teammate and segment.
inline double closest_approach_sq(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                  const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  const Eigen::Vector3d d0 = a0 - b0;
  const Eigen::Vector3d dd = (a1 - b1) - d0;
  const double dd2 = dd.squaredNorm();
  double s = 0.0;
  if (dd2 > 0) s = std::clamp(-d0.dot(dd) / dd2, 0.0, 1.0);
  return (d0 + s * dd).squaredNorm();
}

// distance from point p to the segment [a, b] (inline: the planner's neighbour bounds)
inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

#if defined(__SSE2__)
// closest_approach_sq of two (SSE2) or four (AVX) segment pairs at once (lane i: a0 a1 against
// b0 b1, each lane i of the Lanes of the points), the scalar's bits in each lane (models/lanes.h);
// *s_out (if given) the fraction s of each
template <class L, class V = lanes::VectorOf<L>>
inline V closest_approach_sq_lanes(const L& a0, const L& a1, const L& b0, const L& b1,
                                   V* s_out = nullptr) {
  using namespace lanes;
  const L d0 = a0 - b0;
  const L dd = (a1 - b1) - d0;
  const V dd2 = squared_norm(dd), zero = splat<V>(0.0);
  const V s = blend(vgt(dd2, zero), clamp01(vdiv(vneg(dot(d0, dd)), dd2)), zero);
  if (s_out) *s_out = s;
  return squared_norm(d0 + s * dd);
}
// A path of samples 0 .. n in rows, as path_approach_sq reads it: x, y and z, kPathRow doubles
// apart, each padded past sample n with sample n as far as a group of lanes reads (n + 3; room
// for n <= kPathRowSamples)
inline constexpr std::size_t kPathRowSamples = 48;
inline constexpr std::size_t kPathRowPad = 4;
inline constexpr std::size_t kPathRow = kPathRowSamples + 1 + kPathRowPad;
// point p as entry k of the rows
inline void put_row(double* rows, std::size_t k, const Eigen::Vector3d& p) {
  rows[k] = p.x();
  rows[kPathRow + k] = p.y();
  rows[2 * kPathRow + k] = p.z();
}
inline void path_rows(const Eigen::Vector3d* pos, int n, double* rows) {
  const auto m = static_cast<std::size_t>(n);
  double* x = rows;
  double* y = rows + kPathRow;
  double* z = rows + 2 * kPathRow;
  for (std::size_t k = 0; k <= m; ++k) {
    x[k] = pos[k].x();
    y[k] = pos[k].y();
    z[k] = pos[k].z();
  }
  // the padding: sample n again, as one store per row where the lanes are there (a fixed count,
  // against a min() per entry: a path's rows are laid out per candidate and per neighbour)
  const Eigen::Vector3d& last = pos[m];
#if defined(__AVX__)
  static_assert(kPathRowPad == 4);
  lanes::vstore(x + m + 1, lanes::splat<__m256d>(last.x()));
  lanes::vstore(y + m + 1, lanes::splat<__m256d>(last.y()));
  lanes::vstore(z + m + 1, lanes::splat<__m256d>(last.z()));
#else
  for (std::size_t k = m + 1; k <= m + kPathRowPad; ++k) put_row(rows, k, last);
#endif
}
// a point that stays where it is, in rows: every entry
inline void still_rows(const Eigen::Vector3d& p, double* rows) {
  for (std::size_t k = 0; k < kPathRow; ++k) put_row(rows, k, p);
}

// The nearest approach, squared, of path a to path b (rows, path_rows) over their segments
// 1 .. n, the closest point of each (closest_approach_sq), except the first's, which counts only
// where the pair closes (s > 0) and is the segment's end where it does not: the barrier looks at
// the approach from now on. Every segment, W at a time (AVX four, SSE2 two), each lane the
// scalar's bits, no branch on the data; the least of them is exact (a minimum does not round).
[[gnu::always_inline]] inline double path_approach_sq(const double* a, const double* b, int n) {
  using namespace lanes;
  using L = WideLanes;
  using V = VectorOf<L>;
  constexpr int W = sizeof(V) / sizeof(double);
  constexpr std::size_t R = kPathRow;
  const V lane = lane_index<V>(), last = splat<V>(static_cast<double>(n)), inf = splat<V>(std::numeric_limits<double>::infinity());
  auto at = [](const double* rows, int k) {
    const double* p = rows + k;
    return L{vload<V>(p), vload<V>(p + R), vload<V>(p + 2 * R)};
  };
  V best = inf;
  for (int k = 1; k <= n; k += W) {  // segments k .. k + W - 1: samples k - 1 .. to k ..
    V s;
    const L a0 = at(a, k - 1), b0 = at(b, k - 1);
    V d = closest_approach_sq_lanes(a0, at(a, k), b0, at(b, k), &s);
    if (k == 1) {
      const L d0 = a0 - b0, end = d0 + ((at(a, 1) - at(b, 1)) - d0);  // the scalar's d0 + dd
      const V first = vlt(lane, splat<V>(0.5)), opening = vandnot(vgt(s, splat<V>(0.0)), first);
      d = blend(opening, squared_norm(end), d);
    }
    const V past = vgt(vadd(splat<V>(static_cast<double>(k)), lane), last);
    best = vmin(blend(past, inf, d), best);
  }
  double out[W];
  vstore(out, best);
  double m = out[0];
  for (int i = 1; i < W; ++i) m = std::min(m, out[i]);
  return m;
}
#endif

#if defined(__SSE2__)
// point_segment_distance of p to two segments at once (lane 0: [a, b] from a's and b's lane 0)
inline __m128d point_segment_distance2(const lanes::Lanes& p, const lanes::Lanes& a,
                                       const lanes::Lanes& b) {
  using namespace lanes;
  const Lanes ab = b - a;
  const __m128d l2 = squared_norm(ab), zero = splat<__m128d>(0.0);
  const __m128d s = blend(vgt(l2, zero), clamp01(vdiv(dot(p - a, ab), l2)), zero);
  return norm((a + s * ab) - p);
}
#endif

// sqrt(x^2 + y^2) without undue overflow or underflow, as C's hypot, inline (the planner's
// attraction takes two per trend). The algorithm is Borges's corrected square root ("An
// Improved Algorithm for hypot(a, b)", 2019, arXiv:1904.09481): the rounded root of the sum of
// squares, then one correction from the squares' rounding errors, within ~0.8 ulp. Where the
// squares could overflow or underflow, and for infinities and NaN, it is libm's hypot. The
// result is glibc's hypot's, bit for bit (its generic x86-64 build uses the same correction;
// tests/planner/geometry_test.cpp checks it against std::hypot), so switching to it changed no
// trajectory.
inline double hypot_fast(double x, double y) {
  const double a = std::abs(x), b = std::abs(y);
  const double hi = a < b ? b : a, lo = a < b ? a : b;
  if (!(hi <= 0x1p+511) || !(lo >= 0x1p-459)) return std::hypot(x, y);  // NaN: both tests fail
  double h = std::sqrt(hi * hi + lo * lo);
  double e1, e2;  // (h^2 - hi^2 - lo^2) split so that neither part loses bits
  if (h <= 2.0 * lo) {
    const double d = h - lo;
    e1 = hi * (2.0 * d - hi);
    e2 = (d - 2.0 * (hi - lo)) * d;
  } else {
    const double d = h - hi;
    e1 = 2.0 * d * (hi - 2.0 * lo);
    e2 = (4.0 * d - lo) * lo + d * d;
  }
  h -= (e1 + e2) / (2.0 * h);
  return h;
}

// A static obstacle: sphere, axis-aligned box or vertical cylinder, in the inertial frame.
struct Obstacle {
  enum class Type { kSphere, kBox, kCylinder };
  Type type = Type::kSphere;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();        // cylinder: only x, y are used
  double radius_m = 0.0;                                     // sphere, cylinder
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  // box
  double z_min_m = 0.0, z_max_m = 0.0;                       // cylinder

  // axis-aligned bounds
  Eigen::Vector3d lo() const;
  Eigen::Vector3d hi() const;
};

// Euclidean distance from p to the obstacle's surface; negative inside (exact for all three).
double signed_distance(const Obstacle& o, const Eigen::Vector3d& p);

}  // namespace uavsim
