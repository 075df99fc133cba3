// The controller registry (planner/controller.h).
#include "planner/controller.h"

#include <gtest/gtest.h>

#include "planner/apf_planner.h"

namespace uavsim {
namespace {

TEST(Controllers, BuiltinsAreListedWithTheirParameterTables) {
  const auto all = builtin_controllers();
  ASSERT_GE(all.size(), 2u);
  EXPECT_STREQ(all[0].name, "apf");
  EXPECT_STREQ(all[1].name, "guidance");
  ASSERT_NE(find_controller("apf"), nullptr);
  EXPECT_EQ(find_controller("apf")->params.size(), apf_fields().size());
  EXPECT_EQ(find_controller("nope"), nullptr);
  // defaults make a controller whose parameters are the struct's defaults
  const ControllerSpec spec{"apf", {}};
  auto c = spec.make();
  EXPECT_STREQ(c->name(), "apf");
  EXPECT_EQ(dynamic_cast<ApfPlanner&>(*c).params().horizon_s, ApfParams{}.horizon_s);
  // each default lies in its own range
  for (const ControllerInfo& info : all)
    for (const ParamSpec& p : info.params)
      EXPECT_TRUE(p.in_range(p.default_value)) << info.name << "." << p.key;
}

TEST(Controllers, RegistrationRefusesDuplicatesAndNamelessEntries) {
  ControllerInfo dup = builtin_controllers()[0];
  EXPECT_NE(register_controller(dup).find("exists already"), std::string::npos);
  ControllerInfo anon = dup;
  anon.name = "";
  EXPECT_NE(register_controller(anon).find("needs a name"), std::string::npos);
  ControllerInfo fresh = dup;
  fresh.name = "apf_copy_for_test";
  EXPECT_EQ(register_controller(fresh), "");
  EXPECT_NE(find_controller("apf_copy_for_test"), nullptr);
}

}  // namespace
}  // namespace uavsim
