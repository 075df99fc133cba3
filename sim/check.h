// sim/check.h: the scene regression check (`uavsim check`, uavsim.check() in Python): run a scene
// and compare what it measured with its expect block; and the JUnit XML report of a set of them.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "sim/expect.h"
#include "sim/metrics.h"
#include "sim/runner.h"
#include "sim/scene.h"

namespace uavsim {

struct CheckCase {
  std::string name;             // the scene's name (its file's stem when it did not load)
  std::filesystem::path file;
  bool loaded = false;          // false: an error (bad scene file), not a failure
  std::string error;            // why it did not load
  bool ran = false;             // false: not loaded, or interrupted before it finished
  bool no_expectations = false;
  bool pass = false;            // loaded, ran, has expectations and meets every one
  Metrics metrics;
  std::vector<ExpectResult> rows;
  double wall_s = 0;            // this scene's wall-clock time
  std::string replay;           // the command that runs it alone
};

// Loads `file` with the overrides and runs it headless. A scene that does not load is returned
// with loaded = false and the error; an interrupted run with ran = false.
CheckCase check_scene(const std::filesystem::path& file, const SceneOverrides& ov,
                      const RunOptions& opts = {});
// the same for a scene already loaded
CheckCase check_scene(const Scene& scene, const RunOptions& opts = {});

// the failed rows as lines ("figure measured (want OP expected), where")
std::string failure_text(const CheckCase& c);
// one row's text
std::string row_text(const ExpectResult& r);
// "5" -> "== 5"; "<= 0", ">= 100" as they are
std::string with_op(const std::string& expected);

// JUnit XML in the schema Jenkins and GitLab read (Ant's): per suite tests, failures, errors,
// skipped, time, timestamp, hostname; per case time, a <failure type="expectation"> with the
// failed rows (or <error type="scene"> for a scene that did not load, <skipped> for one that
// was not run), the measured metrics as <properties>, and the replay command in <system-out>.
std::string junit_xml(std::span<const CheckCase> cases, const std::string& suite = "uavsim check");

}  // namespace uavsim
