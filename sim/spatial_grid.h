// sim/spatial_grid.h: which UAVs are near a box, for the planner's neighbour lists and the
// continuous separation checks.
//
// A uniform grid over the horizontal plane, rebuilt every tick from each UAV's swept bounds (the
// box covering its sphere over the tick just flown) by a counting sort: no allocation once its
// arrays have grown, and read-only queries, so any number of threads may query it at once.
// Bullet's dbvt broadphase did this before; it is single-threaded, allocates on every query and
// was a fifth of a swarm tick. A query returns exactly the UAVs whose bounds overlap the box
// (inclusive), the test the broadphase made.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace uavsim {

class SpatialGrid {
 public:
  // lo[i], hi[i]: UAV i's bounds; cell_m: the side of a cell (the grid may enlarge it so it has
  // at most a few cells per UAV); points[i] (optional, else empty): a point of UAV i inside its
  // bounds, for query_within
  void build(std::span<const Eigen::Vector3d> lo, std::span<const Eigen::Vector3d> hi,
             double cell_m, std::span<const Eigen::Vector3d> points = {});
  // appends every i whose bounds overlap [qlo, qhi], each once, in no particular order
  void query(const Eigen::Vector3d& qlo, const Eigen::Vector3d& qhi, std::vector<int>& out) const;
  // appends every i whose point lies within r of c (|points[i] - c| <= r), each once, in no
  // particular order; build() must have been given the points
  void query_within(const Eigen::Vector3d& c, double r, std::vector<int>& out) const;
  // a query's result into ascending order. Each cell lists its UAVs by index and a query reads
  // cells in rows, so a short result comes in long ascending runs, which an insertion sort
  // takes in about one pass; a long one goes to std::sort
  static void sort_ids(std::vector<int>& ids);
  // query_within's test: point p within r of c, given r2 = r * r (one home for it, so a caller
  // filtering a query's result again gets the same answers bit for bit)
  static bool within(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double r2) {
    return (p - c).squaredNorm() <= r2;
  }
  // query's test: bounds [lo, hi] overlap [qlo, qhi], inclusive; every comparison, no branch
  // (& of their 0 or 1, not &&)
  template <class P>
  static bool overlaps(const P& lo, const P& hi, const Eigen::Vector3d& qlo,
                       const Eigen::Vector3d& qhi) {
    auto b = [](bool t) { return static_cast<unsigned>(t); };
    return (b(lo.x() <= qhi.x()) & b(hi.x() >= qlo.x()) & b(lo.y() <= qhi.y()) &
            b(hi.y() >= qlo.y()) & b(lo.z() <= qhi.z()) & b(hi.z() >= qlo.z())) != 0;
  }
  std::size_t size() const { return n_; }

 private:
  // every slot k of the cells the query rows [y0, y1] x [x0, x1] hold that keep(k) accepts, its
  // UAV appended to out in slot order: without a branch on keep (its answers do not follow a
  // pattern a predictor learns, and a miss cost more than the test)
  template <class Keep>
  void scan(int x0, int x1, int y0, int y1, std::vector<int>& out, Keep keep) const;
  // the column and row of the cell holding x and y (clamped to the grid)
  int cell_x(double x) const;
  int cell_y(double y) const;
  std::size_t n_ = 0;               // UAVs
  std::vector<int> order_;          // UAV indices by cell
  // the bounds in cell order (slot k is order_[k]), so a query reads them in sequence (the only
  // copy the grid keeps)
  std::vector<std::array<double, 6>> slot_box_;
  std::vector<Eigen::Vector3d> slot_point_;  // the points in cell order (empty: none given)
  std::vector<std::size_t> start_;  // cell c holds order_[start_[c] .. start_[c + 1])
  std::vector<int> cell_of_;
  std::vector<std::size_t> fill_;  // build's scratch
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  double max_half_ = 0.0;  // the largest half-extent of any bounds (x or y)
};

}  // namespace uavsim
