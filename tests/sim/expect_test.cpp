// check_expectations: each figure compared the right way round, failures say where.
#include "sim/expect.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace uavsim {
namespace {

TEST(Expect, RowsCompareEachFigureTheRightWay) {
  Scene s =
      test::scene_from(R"({"uavs": [{"id": "a", "position_m": [0, 0, 500], "target_m": [1, 1, 1]},
      {"id": "b", "position_m": [0, 500, 500], "target_m": [1, 1, 1]}],
      "expect": {"collisions": 0, "min_separation_m": 100, "max_assembly_time_s": 60, "all_arrive": true}})");
  Metrics m;
  m.completed = true;
  m.collisions = 0;
  m.min_separation_m = 120;
  m.min_separation_pair = {0, 1};
  m.min_separation_time_s = 12.5;
  m.assembly_time_s = 30;
  m.per_uav.resize(2);
  m.per_uav[0].arrival_time_s = 50;
  m.per_uav[1].arrival_time_s = 55;
  auto rows = check_expectations(s, m);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_TRUE(all_pass(rows));
  m.min_separation_m = 99;
  m.per_uav[1].arrival_time_s.reset();
  m.assembly_time_s.reset();
  rows = check_expectations(s, m);
  EXPECT_FALSE(all_pass(rows));
  for (const auto& r : rows) {
    if (r.figure == "min_separation_m") {
      EXPECT_FALSE(r.pass);
      EXPECT_EQ(r.expected, ">= 100");
      EXPECT_NE(r.where.find("t=12.5 s, a-b"), std::string::npos) << r.where;
    }
    if (r.figure == "arrivals") {
      EXPECT_FALSE(r.pass);
      EXPECT_NE(r.where.find("b"), std::string::npos);
    }
    if (r.figure == "assembly_time_s") {
      EXPECT_FALSE(r.pass);
      EXPECT_EQ(r.measured, "never");
    }
    if (r.figure == "collisions") {
      EXPECT_TRUE(r.pass);
    }
  }
  m.completed = false;
  m.stop_reason = "interrupted";
  EXPECT_EQ(check_expectations(s, m)[0].figure, "completed");
}

}  // namespace
}  // namespace uavsim
