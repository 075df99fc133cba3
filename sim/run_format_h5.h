// sim/run_format_h5.h: trajectory.h5, inside the run-format module (sim/run_format.h has the
// layout). Only sim/run_format.cpp includes this.
#pragma once

#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "sim/run_format.h"

namespace uavsim {

// writes trajectory.h5 incrementally (chunked, shuffled, deflated column datasets)
class H5TrajectoryWriter {
 public:
  // `file` is where it writes (a staging name); `user_path` is what messages call it.
  // Throws OutputError.
  H5TrajectoryWriter(const std::filesystem::path& file, const std::filesystem::path& user_path);
  ~H5TrajectoryWriter();
  void append(double t_s, std::span<const TrajectorySample> rows);
  // writes what is buffered, the ids, the phase names and the attributes; closes the file
  void close(std::span<const std::string> ids, int record_every);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// reads trajectory.h5 into run.t_s / run.samples (run.uavs already read); InputError naming the
// file and the dataset or row
void read_trajectory_h5(const std::filesystem::path& file, RunData& run);

}  // namespace uavsim
