#pragma once
// The simulated drive on the bus: the sensor outputs of a VehicleSimulator (sensor_sim.hpp) encoded into
// the frames of the bus contract dbc/vehicle_sensors.dbc — can_protocol's codec, alive counters and CRCs by
// the rule of e2e_dbc.hpp — in time order, with the exact truth beside them. No I/O: frames, truth rows and
// the values encoded go to a FrameSink, which writes them where the caller wants.
//
// Time: everything shares the log's time base, so that a replay of the frames compares with the truth
// without an offset: truth rows and values are at start + t (t: seconds from the truth source's start);
// frames are stamped start + t + latency, where each message's constant latency is the time its
// transmission would end if every message were queued at once at its cycle instant, in CAN-id
// (arbitration) order at the DBC's Baudrate (classic frames of 47 + 8 n bits), plus the sensor's own delay
// from measurement to transmission. Each message is sampled at multiples of its GenMsgCycleTime (the IMU
// at its configured period when given), so cycle times in the log are exact.
//
// Signal conventions on the bus (the DBC's comments): wheel speeds are magnitudes in km/h with the
// direction in WHEEL_PULSES; ESC_KINEMATICS follows ISO 8855 (x forward, y left, z up: YAW_RATE and
// LAT_ACCEL positive to the left, the negatives of body z rate and body y specific force);
// STEERING_WHEEL_ANGLE is positive to the left; IMU frames are body frame x forward, y right, z down.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/can/dbc.hpp"
#include "navgw/can/frame.hpp"
#include "navgw/nav/imu_grades.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::nav {

// A bus contract the generator cannot use, or a value it cannot encode. The message starts with the DBC's
// name (or the message's) and reads as a user-facing error.
class FrameGeneratorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where the generated drive goes. The calls come in the simulation's order: for each epoch, the frames
// stamped before it, then its truth row, then the values of each message it encodes.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // A frame at log time t_ns; frames come in time order (equal stamps in the order they were encoded).
  virtual void frame(std::int64_t t_ns, const can::Frame& frame) = 0;
  // The exact truth at log time t_s, at the truth period.
  virtual void truth(double t_s, const VehicleTruth& truth) = 0;
  // One value a frame at log time t_s carries, in the signal's physical unit as set before encoding (not
  // quantized, not saturated), in the order of the message's signals.
  virtual void value(double t_s, std::string_view message, std::string_view signal, double value) = 0;
};

struct FrameGeneratorConfig {
  // The sensor models. run() sets the periods (period_ns) from the DBC and the fields below, and the wheel
  // pulse counters' width from WHEEL_PULSES; max_duration_s and everything else are used as given.
  SimulatorConfig sensors;
  // kAutomotiveEsc: the vehicle has no navigation IMU; the ESC cluster runs at the IMU period instead and
  // no IMU frames are sent.
  ImuGrade imu_grade = ImuGrade::kIndustrial;
  std::uint64_t seed = 1;
  std::int64_t start_ns = 0;         // log time of the truth source's start, ns
  std::int64_t imu_period_ns = 0;    // 0: the DBC's GenMsgCycleTime of IMU_RATES (ESC_KINEMATICS for esc)
  std::int64_t truth_period_ns = 0;  // 0: no truth rows
  bool gnss = false;                 // the receiver, at the cycle time of GNSS_POSITION
  // Each sensor's delay from measurement to transmission (s), by stream_index(SimStream); added to the bus
  // latency, so that its frames carry the values of that much earlier. The kTruth entry is unused.
  std::array<double, kSimStreamCount> sensor_latency_s{};
};

struct MessageSaturation {
  std::string message;
  std::uint64_t values = 0;  // values clamped to their signal's range
};

struct FrameGeneratorSummary {
  double simulated_s = 0.0;  // the simulator's end minus the truth source's start
  double distance_m = 0.0;   // path length: |speed| integrated over the epochs by the trapezoidal rule
  std::uint64_t frames = 0;
  std::vector<MessageSaturation> saturated;  // messages with clamped values, in the DBC binding's order
  // Set if the truth source had no state at this sample instant (source time, s) — a profile whose time
  // step does not divide a sensor period: the drive stopped there, the frames not yet due were dropped and
  // the other fields are not filled in.
  std::optional<double> no_truth_at_s;
};

class FrameGenerator {
 public:
  // Binds the messages of the bus contract in `dbc` (names `dbc_name` in the errors): WHEEL_SPEEDS,
  // WHEEL_PULSES, IMU_RATES, IMU_ACCEL, ESC_KINEMATICS, BARO, MAGNETOMETER, GEAR, STEERING, GNSS_POSITION,
  // GNSS_ALTITUDE and GNSS_VELOCITY, each with the signals the simulator sets, its E2E protection and a
  // GenMsgCycleTime; the messages of one sensor must share their cycle time. Throws FrameGeneratorError
  // (std::invalid_argument from can::Codec for what a parsed DBC cannot contain).
  FrameGenerator(std::shared_ptr<const can::Database> dbc, std::string_view dbc_name);
  ~FrameGenerator();
  FrameGenerator(FrameGenerator&&) noexcept;
  FrameGenerator& operator=(FrameGenerator&&) noexcept;

  // Simulates the drive over `truth` (from its start; see the file comment) into `sink`. Every run starts
  // from fresh alive counters. Throws FrameGeneratorError for a value that cannot be encoded or a VAL_
  // label the DBC lacks, and what the sink throws.
  [[nodiscard]] FrameGeneratorSummary run(TruthSource& truth, const FrameGeneratorConfig& config,
                                          FrameSink& sink) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgw::nav
