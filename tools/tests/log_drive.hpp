#pragma once
// A recorded drive for the pipeline tests: the frames of a candump -L log and its truth trajectory.
#include <fstream>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw::test {

struct LogDrive {
  std::vector<can::TimedFrame> frames;
  std::vector<TrajectoryPoint> truth;
};

inline LogDrive load_log_drive(const std::string& log, const std::string& truth_csv) {
  LogDrive out;
  std::ifstream in(log);
  can::CandumpReader reader(in);
  can::CandumpRecord rec;
  while (reader.next(rec) == can::ReadResult::kRecord)
    out.frames.push_back({rec.t_ns, rec.frame});
  out.truth = load_trajectory_csv(truth_csv).points;
  return out;
}

}  // namespace navgw::gw::test
