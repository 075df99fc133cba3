// Section 4.2: priority falls as the number rises; a UAV avoids only higher-priority teammates.
#include "planner/priority.h"

#include <gtest/gtest.h>

namespace uavsim {
namespace {

TEST(Priority, ByIndexEachAvoidsOnlyLowerIndices) {
  const Priority p = Priority::by_index(5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      EXPECT_EQ(must_avoid(Avoidance::kPriority, p, i, j), j < i) << i << " avoids " << j;
  // Figure 4: wingman 1 avoids only the leader; wingman 2 the leader and wingman 1
  EXPECT_TRUE(must_avoid(Avoidance::kPriority, p, 1, 0));
  EXPECT_FALSE(must_avoid(Avoidance::kPriority, p, 1, 2));
  EXPECT_TRUE(must_avoid(Avoidance::kPriority, p, 2, 1));
}

TEST(Priority, ExplicitOrder) {
  const Priority p = Priority::from_order({0, 3, 1, 2});
  EXPECT_EQ(p.rank[3], 1);
  EXPECT_EQ(p.rank[2], 3);
  EXPECT_TRUE(must_avoid(Avoidance::kPriority, p, 1, 3));
  EXPECT_FALSE(must_avoid(Avoidance::kPriority, p, 3, 1));
}

TEST(Priority, MutualAndNone) {
  const Priority p = Priority::by_index(3);
  EXPECT_TRUE(must_avoid(Avoidance::kMutual, p, 0, 2));
  EXPECT_TRUE(must_avoid(Avoidance::kMutual, p, 2, 0));
  EXPECT_FALSE(must_avoid(Avoidance::kMutual, p, 1, 1));
  EXPECT_FALSE(must_avoid(Avoidance::kNone, p, 2, 0));
  Avoidance a{};
  EXPECT_TRUE(parse_avoidance("mutual", &a));
  EXPECT_EQ(a, Avoidance::kMutual);
  EXPECT_FALSE(parse_avoidance("Priority", &a));
}

}  // namespace
}  // namespace uavsim
