// Regression cases from the parse_scene fuzzer (tests/fuzz/scene_fuzz.cpp): inputs that once let
// an exception other than InputError escape. Each must now be refused with InputError.
#include <gtest/gtest.h>

#include "helpers.h"

namespace uavsim::test {
namespace {

void expect_input_error(const std::string& text, const char* fragment) {
  try {
    parse_scene(text, "fuzz.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what() << "\ninput: " << text;
  }
}

// nlohmann reports a number beyond double as out_of_range, not parse_error
TEST(FuzzRegression, NumberOverflowIsAnInputError) {
  expect_input_error("{\"dt_s\": 1e999}", "fuzz.json: malformed JSON: number overflow");
  expect_input_error("{\"uavs\": [{\"position_m\": [0, 0, -1e400]}]}", "number overflow");
}

}  // namespace
}  // namespace uavsim::test
