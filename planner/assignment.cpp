#include "planner/assignment.h"

#include <cmath>
#include <limits>

#include "models/demand.h"

namespace uavsim {

std::vector<int> min_cost_assignment(const std::vector<std::vector<double>>& cost) {
  const int r = static_cast<int>(cost.size());
  if (r == 0) return {};
  const int c = static_cast<int>(cost[0].size());
  UAVSIM_DEMAND(c >= r);
  for (const auto& row : cost) {
    UAVSIM_DEMAND(static_cast<int>(row.size()) == c);
    for (double v : row) UAVSIM_DEMAND(std::isfinite(v));
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // 1-based rows and columns; column 0 is the virtual start of each augmenting path
  std::vector<double> u(static_cast<std::size_t>(r) + 1, 0.0), v(static_cast<std::size_t>(c) + 1, 0.0);
  std::vector<int> row_of(static_cast<std::size_t>(c) + 1, 0), way(static_cast<std::size_t>(c) + 1, 0);
  std::vector<double> minv(static_cast<std::size_t>(c) + 1);
  std::vector<char> used(static_cast<std::size_t>(c) + 1);
  for (int i = 1; i <= r; ++i) {
    row_of[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = row_of[static_cast<std::size_t>(j0)];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= c; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (used[uj]) continue;
        const double cur = cost[static_cast<std::size_t>(i0 - 1)][uj - 1] -
                           u[static_cast<std::size_t>(i0)] - v[uj];
        if (cur < minv[uj]) {
          minv[uj] = cur;
          way[uj] = j0;
        }
        if (minv[uj] < delta) {  // strict: the lowest column wins a tie
          delta = minv[uj];
          j1 = j;
        }
      }
      for (int j = 0; j <= c; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (used[uj]) {
          u[static_cast<std::size_t>(row_of[uj])] += delta;
          v[uj] -= delta;
        } else {
          minv[uj] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[static_cast<std::size_t>(j0)] != 0);
    do {  // flip the augmenting path
      const int j1 = way[static_cast<std::size_t>(j0)];
      row_of[static_cast<std::size_t>(j0)] = row_of[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col(static_cast<std::size_t>(r), -1);
  for (int j = 1; j <= c; ++j)
    if (row_of[static_cast<std::size_t>(j)] > 0)
      col[static_cast<std::size_t>(row_of[static_cast<std::size_t>(j)] - 1)] = j - 1;
  return col;
}

}  // namespace uavsim
