#include "planner/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

namespace uavsim {
namespace {

double total(const std::vector<std::vector<double>>& c, const std::vector<int>& col) {
  double t = 0;
  for (std::size_t i = 0; i < col.size(); ++i) t += c[i][static_cast<std::size_t>(col[i])];
  return t;
}

// the oracle: every injective map of rows to columns
double brute_force(const std::vector<std::vector<double>>& c) {
  const std::size_t r = c.size(), n = c[0].size();
  std::vector<int> cols(n);
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double t = 0;
    for (std::size_t i = 0; i < r; ++i) t += c[i][static_cast<std::size_t>(cols[i])];
    best = std::min(best, t);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int r = 1 + trial % 6, c = r + (trial / 6) % 3;
    std::vector<std::vector<double>> m(static_cast<std::size_t>(r),
                                       std::vector<double>(static_cast<std::size_t>(c)));
    for (auto& row : m)
      for (double& v : row) v = trial % 5 == 0 ? std::round(u(rng) / 25) : u(rng);  // with ties
    const std::vector<int> col = min_cost_assignment(m);
    ASSERT_EQ(col.size(), static_cast<std::size_t>(r));
    std::vector<int> sorted = col;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) << "trial " << trial;
    for (int j : col) EXPECT_TRUE(j >= 0 && j < c);
    EXPECT_NEAR(total(m, col), brute_force(m), 1e-9) << "trial " << trial;
  }
}

TEST(Assignment, PicksTheCheapColumnsOfAWideMatrix) {
  // two rows, four columns: row 0 prefers column 3, row 1 column 1
  const std::vector<std::vector<double>> m = {{9, 5, 9, 1}, {9, 0, 9, 4}};
  EXPECT_EQ(min_cost_assignment(m), (std::vector<int>{3, 1}));
  EXPECT_TRUE(min_cost_assignment({}).empty());
}

}  // namespace
}  // namespace uavsim
