// tests/fuzz/run_dir_fuzz.cpp: libFuzzer target for the run-directory reader (parse_run: what
// load_run, `render --replay`, `uavsim view` and the Python reader get from disk) and the replay
// path that samples it. The input is the four files of a run joined by kSep lines, in the order
// run_scene.json, trajectory.csv, events.jsonl, metrics.json (missing parts: that file is absent).
// Any input must either load, and then sample at any time without trouble, or be refused with
// InputError; any other exception, crash, sanitizer report or hang is a bug. Seeded with
// tests/fuzz/corpus/run_dir/ (a real run's files joined; see tools/fuzz).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "sim/errors.h"
#include "sim/run_format.h"

namespace {
constexpr std::string_view kSep = "\n--uavsim-fuzz-file--\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (std::size_t pos = 0;;) {
    const std::size_t e = in.find(kSep, pos);
    parts.emplace_back(in.substr(pos, e == std::string_view::npos ? std::string_view::npos : e - pos));
    if (e == std::string_view::npos || parts.size() == 4) break;
    pos = e + kSep.size();
  }
  uavsim::RunFiles f;
  // relative heightmap paths resolve against a folder that holds nothing; there is no
  // trajectory.h5 there either
  f.dir = "/nonexistent-fuzz-run";
  f.run_scene_json = parts[0];
  f.trajectory_csv = parts.size() > 1 ? parts[1] : std::string();
  if (parts.size() > 2) f.events_jsonl = parts[2];
  if (parts.size() > 3) f.metrics_json = parts[3];
  try {
    const uavsim::RunData run = uavsim::parse_run(f);
    // the replay path: samples before, inside and after the run
    std::vector<uavsim::TrajectorySample> s;
    const double t0 = run.t_begin_s(), t1 = run.t_end_s();
    for (double t : {t0 - 1, t0, 0.5 * (t0 + t1), t1, t1 + 1}) uavsim::sample_at(run, t, s);
    (void)uavsim::trajectory_hash(run);
  } catch (const uavsim::InputError&) {
    // refused with a message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parse_run let a non-InputError escape: %s\n", e.what());
    std::abort();
  }
  return 0;
}
