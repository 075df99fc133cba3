// sim/sweep_wire.h: sweep runs as bytes, to move them between processes (`mpirun ... uavsim
// sweep`: every rank sends its runs to rank 0, which writes sweep.json).
//
// A small binary record rather than JSON text: every double travels as its 64 bits, so infinities
// (no pair ever within separation_watch_m) and the last bit of every figure arrive unchanged, and
// the gathered runs give a sweep.json byte-identical to a one-process sweep. Integers are
// little-endian whatever the host. Every field of SweepRun, Metrics and ExpectResult is sent
// (tests/robustness/sweep_wire_test.cpp compares Metrics::to_json before and after): a field
// added to Metrics must be added here too, or it arrives as its default.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sim/sweep.h"

namespace uavsim {

std::string encode_sweep_runs(const std::vector<SweepRun>& runs);
// the runs encoded by encode_sweep_runs; std::runtime_error on truncated or foreign bytes
std::vector<SweepRun> decode_sweep_runs(std::string_view bytes);

}  // namespace uavsim
