#include "sim/spatial_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/demand.h"

namespace uavsim {
namespace {
// a box's centre in the plane
Eigen::Vector2d centre(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return 0.5 * lo.head<2>() + 0.5 * hi.head<2>();
}
}  // namespace

void SpatialGrid::build(std::span<const Eigen::Vector3d> lo, std::span<const Eigen::Vector3d> hi,
                        double cell_m, std::span<const Eigen::Vector3d> points) {
  UAVSIM_DEMAND(lo.size() == hi.size() && cell_m > 0 && (points.empty() || points.size() == lo.size()));
  const std::size_t n = lo.size();
  n_ = n;
  // cells by the centre of each box; queries widen by the largest half-extent
  Eigen::Vector2d a(1e300, 1e300), b(-1e300, -1e300);
  max_half_ = 0;
  // halves before sums (the same values bit for bit, and no overflow for any finite bounds: a UAV
  // placed near the largest double through Simulator::override_state must not break the grid)
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d c = centre(lo[i], hi[i]);
    a = a.cwiseMin(c);
    b = b.cwiseMax(c);
    max_half_ =
        std::max({max_half_, 0.5 * hi[i].x() - 0.5 * lo[i].x(), 0.5 * hi[i].y() - 0.5 * lo[i].y()});
  }
  if (n == 0) a = b = Eigen::Vector2d::Zero();
  origin_ = a;
  // at most ~4 cells per UAV (plus a few): UAVs spread over a huge area get bigger cells
  cell_ = cell_m;
  const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
  // b - a overflows only for centres near both ends of the doubles: the grid then spans the
  // largest double, and cell_x/cell_y clamp what lies beyond into the edge cells (queries stay
  // exact: the clamped cell of a point is monotone in the point)
  const Eigen::Vector2d span =
      (b - a)
          .cwiseMax(Eigen::Vector2d(1, 1))
          .cwiseMin(Eigen::Vector2d::Constant(std::numeric_limits<double>::max()));
  while ((span.x() / cell_ + 1) * (span.y() / cell_ + 1) > max_cells) cell_ *= 2;
  nx_ = static_cast<int>(span.x() / cell_) + 1;
  ny_ = static_cast<int>(span.y() / cell_) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  start_.assign(cells + 1, 0);
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d c = centre(lo[i], hi[i]);
    cell_of_[i] = cell_y(c.y()) * nx_ + cell_x(c.x());
    ++start_[static_cast<std::size_t>(cell_of_[i]) + 1];
  }
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  order_.resize(n);
  // a stable counting sort: within a cell, UAVs by index
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    order_[fill_[static_cast<std::size_t>(cell_of_[i])]++] = static_cast<int>(i);
  slot_box_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(order_[k]);
    slot_box_[k] = {lo[i].x(), lo[i].y(), lo[i].z(), hi[i].x(), hi[i].y(), hi[i].z()};
  }
  slot_point_.clear();
  if (!points.empty()) {
    slot_point_.resize(n);
    for (std::size_t k = 0; k < n; ++k) slot_point_[k] = points[static_cast<std::size_t>(order_[k])];
  }
}

template <class Keep>
void SpatialGrid::scan(int x0, int x1, int y0, int y1, std::vector<int>& out, Keep keep) const {
  auto range = [&](int y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_);
    return std::pair{start_[row + static_cast<std::size_t>(x0)], start_[row + static_cast<std::size_t>(x1) + 1]};
  };
  std::size_t most = 0;
  for (int y = y0; y <= y1; ++y) most += range(y).second - range(y).first;
  const std::size_t at = out.size();
  out.resize(at + most);
  int* o = out.data() + at;
  std::size_t m = 0;
  for (int y = y0; y <= y1; ++y) {
    const auto [k0, k1] = range(y);
    for (std::size_t k = k0; k < k1; ++k) {
      o[m] = order_[k];
      m += keep(k) ? 1 : 0;
    }
  }
  out.resize(at + m);
}

void SpatialGrid::query_within(const Eigen::Vector3d& c, double r, std::vector<int>& out) const {
  if (n_ == 0) return;
  UAVSIM_DEMAND(slot_point_.size() == n_);
  // a point lies in its bounds, whose centre (its cell's) is within max_half_ of it
  const double w = r + max_half_;
  const double r2 = r * r;
  scan(cell_x(c.x() - w), cell_x(c.x() + w), cell_y(c.y() - w), cell_y(c.y() + w), out,
       [&](std::size_t k) { return within(slot_point_[k], c, r2); });
}

void SpatialGrid::sort_ids(std::vector<int>& v) {
  if (v.size() > 64) {
    std::sort(v.begin(), v.end());
    return;
  }
  for (std::size_t a = 1; a < v.size(); ++a) {
    const int x = v[a];
    std::size_t b = a;
    for (; b > 0 && v[b - 1] > x; --b) v[b] = v[b - 1];
    v[b] = x;
  }
}

// clamped as doubles, then converted: a coordinate far outside the grid (or a query widened to
// infinity by an enormous box) has no int of its own
int SpatialGrid::cell_x(double x) const {
  return static_cast<int>(
      std::clamp(std::floor((x - origin_.x()) / cell_), 0.0, static_cast<double>(nx_ - 1)));
}
int SpatialGrid::cell_y(double y) const {
  return static_cast<int>(
      std::clamp(std::floor((y - origin_.y()) / cell_), 0.0, static_cast<double>(ny_ - 1)));
}

void SpatialGrid::query(const Eigen::Vector3d& qlo, const Eigen::Vector3d& qhi,
                        std::vector<int>& out) const {
  if (n_ == 0) return;
  // a box centre lies within max_half_ of any point of the box
  const double xa = qlo.x() - max_half_, xb = qhi.x() + max_half_;
  const double ya = qlo.y() - max_half_, yb = qhi.y() + max_half_;
  scan(cell_x(xa), cell_x(xb), cell_y(ya), cell_y(yb), out, [&](std::size_t k) {
    const std::array<double, 6>& b = slot_box_[k];
    return overlaps(Eigen::Map<const Eigen::Vector3d>(b.data()),
                    Eigen::Map<const Eigen::Vector3d>(b.data() + 3), qlo, qhi);
  });
}

}  // namespace uavsim
