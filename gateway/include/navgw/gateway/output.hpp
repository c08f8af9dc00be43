// Navigation output frames (dbc/nav_output.dbc, or a user's variant of it): each message's signals are
// bound by name to quantities of the Solution at load time, and frames are scheduled at fixed rates on
// the pipeline's sensor time base — slots at integer multiples of each message's period — so that a live
// run and a replay of the same traffic produce the same frames. Every frame gets its alive counter and
// CRC from the DBC's E2E description (e2e_dbc.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/can/id_filter.hpp"
#include "navgw/fusion/solution.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/output_quantities.hpp"

namespace navgw::gw {

struct OutputMessageCount {
  std::string name;
  std::uint32_t id = 0;
  bool extended = false;
  std::uint64_t frames = 0;
};

struct OutputCounters {
  std::uint64_t frames = 0;         // encoded
  std::uint64_t saturated = 0;      // frames with a value clamped into its signal's range
  std::uint64_t skipped_slots = 0;  // slots passed over after a time gap (only the latest is sent)
};

class OutputScheduler {
 public:
  using Sink = std::function<void(std::int64_t slot_ns, const can::Frame& frame)>;

  // Throws ConfigError naming the message or signal: a message in the configuration that is not in the
  // DBC, a signal without a navgw quantity, a message without a rate, ids used twice.
  OutputScheduler(const OutputConfig& config, std::shared_ptr<const can::Database> database);

  // Encodes every frame whose slot is at or before now_ns, slot by slot in time order, from `solution`
  // (the state after everything that happened before now_ns). Slots before the first call are not sent.
  void advance(std::int64_t now_ns, const Solution& solution, const OutputDiagnostics& diagnostics,
               const Sink& sink);

  // Earliest pending slot (for a live loop's timer); before the first advance() the minimum of int64:
  // that first call is due whatever its time.
  [[nodiscard]] std::int64_t next_slot_ns() const noexcept { return next_slot_ns_; }
  // The identifiers this gateway transmits on: nothing else is ever sent.
  [[nodiscard]] std::vector<can::IdFilter> owned_ids() const;
  [[nodiscard]] const OutputCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::vector<OutputMessageCount> message_counts() const;

 private:
  using Getter = double (*)(const Solution&, const OutputDiagnostics&, double slot_s);
  struct Field {
    std::size_t signal = 0;
    Getter get = nullptr;
    // The physical value of the signal's VAL_ "not_available" raw value, sent for a quantity that is not
    // available (a non-finite getter value); without that label such a value withholds the frame.
    std::optional<double> not_available;
  };
  struct Scheduled {
    const can::MessageCodec* codec = nullptr;
    std::uint32_t id = 0;
    bool extended = false;
    std::int64_t period_ns = 0;
    std::int64_t next_ns = 0;
    std::vector<Field> fields;
    std::optional<can::E2eProtector> protector;
    std::vector<std::optional<double>> values;  // scratch, one per signal
    std::uint64_t frames = 0;
  };
  void update_next_slot() noexcept;
  void emit(Scheduled& m, std::int64_t slot_ns, const Solution& s, const OutputDiagnostics& d,
            const Sink& sink);

  std::shared_ptr<const can::Database> database_;
  std::unique_ptr<can::Codec> codec_;
  std::vector<Scheduled> messages_;
  OutputCounters counters_;
  bool started_ = false;
  // The earliest next_ns, kept by advance() (the pipeline asks on every frame).
  std::int64_t next_slot_ns_ = std::numeric_limits<std::int64_t>::min();
};

}  // namespace navgw::gw
