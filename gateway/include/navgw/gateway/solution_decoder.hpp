// The consumer side of the output contract: navigation frames (dbc/nav_output.dbc, or a variant with the
// same signal names) decoded back into Solutions — what `navgw log evaluate` does with a candump of the
// bus, and a reference for integrators writing their own receiver.
//
// Epochs: the gateway sends each output message once per slot, so a frame begins a new epoch when its
// message was already seen in the current epoch, or when it carries a SOLUTION_TIME other than the
// epoch's. Frame timestamps are not used: live, the frames of one slot may be spread over milliseconds,
// and after a stall several slots go out in one burst. The decoded state is sticky: slower messages
// (NAV_STATUS at 10 Hz, accuracies) keep their last value in the epochs between; a slow message sent
// before NAV_TIME in its slot (NAV_STATUS, id 0x600) is applied to the epoch before, one output period
// early. An epoch's time is its SOLUTION_TIME (NAV_TIME or NAV_SOLUTION_FD); an epoch without one is not
// emitted and is counted.
// Frames with a bad CRC or alive counter are counted and not used.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/fusion/solution.hpp"

namespace navgw::gw {

struct SolutionDecoderCounters {
  std::uint64_t frames = 0;        // every frame fed
  std::uint64_t used = 0;          // decoded and applied
  std::uint64_t other_id = 0;      // not a message of the DBC
  std::uint64_t rejected_e2e = 0;  // bad checksum or counter
  std::uint64_t short_frames = 0;  // shorter than the DBC length (the signals that fit are used)
  std::uint64_t epochs = 0;        // solutions emitted
  std::uint64_t epochs_without_time = 0;
};

class SolutionDecoder {
 public:
  // Throws std::invalid_argument naming the message when the DBC's E2E description cannot be checked.
  explicit SolutionDecoder(std::shared_ptr<const can::Database> database);

  // Feeds one frame. Returns the previous epoch's solution when this frame begins a new epoch.
  std::optional<Solution> feed(const can::Frame& frame);
  // The last epoch's solution, once the input has ended.
  std::optional<Solution> finish();

  [[nodiscard]] const SolutionDecoderCounters& counters() const noexcept { return counters_; }

 private:
  struct Binding {
    std::size_t signal = 0;
    void (*set)(Solution&, double) = nullptr;
  };
  struct Bound {
    std::vector<Binding> bindings;
    std::optional<std::size_t> solution_time;  // signal index of SOLUTION_TIME
    std::optional<can::E2eChecker> e2e;
  };
  std::optional<Solution> close_epoch();

  std::shared_ptr<const can::Database> database_;
  can::Codec codec_;
  std::vector<Bound> bound_;  // per Codec::messages() index
  std::vector<can::SignalValue> values_;
  Solution state_;
  std::optional<double> epoch_time_s_;
  bool epoch_open_ = false;
  std::set<std::size_t> epoch_messages_;
  SolutionDecoderCounters counters_;
};

}  // namespace navgw::gw
