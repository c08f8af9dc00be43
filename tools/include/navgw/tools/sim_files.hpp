// The files of a simulated drive (`navgw sim`): a FrameSink (frame_generator.hpp) that writes
//   log      the frames as a candump -L log (seconds with 6 digits) on the interface named,
//   truth    the truth rows in trajectory_io.hpp's trajectory.csv layout (Groves profile, with header),
//   signals  "t,message,signal,value" rows of every value encoded, before quantization.
// A file whose path is empty is not written. Each is an AtomicFile (gateway's atomic_file.hpp): it appears
// under its name at finish(), complete; a simulation that fails or is killed leaves no partial file.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "navgw/can/candump.hpp"
#include "navgw/gateway/atomic_file.hpp"
#include "navgw/sim/frame_generator.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {

struct SimFilePaths {
  std::string log;
  std::string interface = "can0";  // the log's interface name: 1 to can::kMaxInterfaceNameLen characters
  std::string truth;
  std::string signals;
};

class SimFiles final : public nav::FrameSink {
 public:
  // Creates the temporaries of the files given, in the order log, truth, signals, and writes their
  // headers. Throws InputError "PATH: cannot open for writing: reason".
  explicit SimFiles(SimFilePaths paths);
  SimFiles(const SimFiles&) = delete;  // the log records point at the interface name
  SimFiles& operator=(const SimFiles&) = delete;

  // Throws InputError "cannot write the log".
  void frame(std::int64_t t_ns, const can::Frame& frame) override;
  void truth(double t_s, const nav::VehicleTruth& truth) override;
  void value(double t_s, std::string_view message, std::string_view signal, double value) override;

  // Puts the files in place (AtomicFile::commit); throws std::system_error naming the file that could not
  // be written completely.
  void finish();
  [[nodiscard]] std::uint64_t truth_rows() const noexcept {
    return truth_writer_ ? truth_writer_->rows() : 0;
  }

 private:
  SimFilePaths paths_;
  std::unique_ptr<AtomicFile> log_;
  std::unique_ptr<AtomicFile> truth_;
  std::unique_ptr<AtomicFile> signals_;
  std::optional<can::CandumpWriter> log_writer_;
  std::optional<TrajectoryCsvWriter> truth_writer_;
};

}  // namespace navgw::gw
