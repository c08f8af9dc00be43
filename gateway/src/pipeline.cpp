#include "navgw/gateway/pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>

#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/fusion/navigator.hpp"
#include "navgw/gateway/navigator_factory.hpp"
#include "navgw/nav/imu_model.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {

std::string describe_frame_use(const PipelineCounters& counters) {
  return fmt::format("{} decoded, {} unknown id, {} unmapped", counters.accepted, counters.unknown_id,
                     counters.unmapped);
}

std::string describe_rejections(const PipelineCounters& counters) {
  return fmt::format("rejected: {} checksum, {} counter, {} length, {} range, {} invalid",
                     counters.rejected_checksum, counters.rejected_counter, counters.rejected_length,
                     counters.rejected_range, counters.rejected_invalid);
}
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

enum class GroupKind : std::uint8_t { kWheels, kImu, kEsc, kBaro, kMag, kGear, kSteering, kGnss };

std::uint8_t sensor_bit(GroupKind k) {
  switch (k) {
    case GroupKind::kWheels:
      return kSensorWheels;
    case GroupKind::kImu:
      return kSensorImu;
    case GroupKind::kEsc:
      return kSensorEsc;
    case GroupKind::kBaro:
      return kSensorBaro;
    case GroupKind::kMag:
      return kSensorMag;
    case GroupKind::kGear:
      return kSensorGear;
    case GroupKind::kSteering:
      return kSensorSteering;
    case GroupKind::kGnss:
      return kSensorGnss;
  }
  return 0;
}

// A DBC [min|max] that the raw field cannot reach on one side (opendbc's Toyota KINEMATICS says
// [0|65535] for a 10-bit yaw rate whose physical range is -125..124.6 deg/s) is a placeholder, not a
// limit: checking it would reject valid negative values.
bool range_is_meaningful(const can::Signal& s) {
  if (s.is_float() || (s.minimum == 0.0 && s.maximum == 0.0)) return true;
  const double n = static_cast<double>(s.length);
  const double raw_lo = s.is_signed ? -std::exp2(n - 1) : 0.0;
  const double raw_hi = s.is_signed ? std::exp2(n - 1) - 1 : std::exp2(n) - 1;
  const double a = raw_lo * s.factor + s.offset;
  const double b = raw_hi * s.factor + s.offset;
  const double tol = std::abs(s.factor);
  return s.minimum >= std::min(a, b) - tol && s.maximum <= std::max(a, b) + tol;
}

bool label_means_backwards(const std::string* label) {
  if (label == nullptr) return false;
  std::string l;
  for (char c : *label)
    l.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return l.rfind("back", 0) == 0 || l.rfind("rev", 0) == 0;
}

}  // namespace

struct Pipeline::Impl {
  struct Bus {
    BusConfig config;
    std::vector<std::unique_ptr<can::Codec>> codecs;
    std::vector<std::vector<int>> binding_of;  // per codec: message index -> binding, -1 if unmapped
    can::TimeoutMonitor monitor;
    bool j1939_bound = false;
  };
  struct Use {
    std::size_t group = 0;
    std::uint64_t bit = 0;  // this message's bit in the group's completeness mask
  };
  struct Binding {
    std::size_t bus = 0;
    const can::MessageCodec* codec = nullptr;
    std::optional<can::E2eChecker> e2e;
    std::size_t timing = 0;
    std::uint8_t sensors = 0;
    struct Mapped {
      std::size_t index = 0;
      bool check_range = true;  // false when the DBC range cannot be meant (see range_is_meaningful)
    };
    std::vector<Mapped> signals;
    std::vector<Use> uses;
    MessageCount count;
  };
  struct Slot {
    std::size_t binding = 0;
    std::size_t signal = 0;
    double sign = 1.0;
    int role = 0;
  };
  struct Group {
    GroupKind kind = GroupKind::kWheels;
    std::vector<Slot> slots;
    std::array<double, 8> value{};
    std::array<std::int64_t, 8> raw{};
    std::array<bool, 8> present{};
    std::array<const std::string*, 8> label{};
    std::uint64_t all = 0;
    std::uint64_t fresh = 0;
  };

  Config config;
  std::vector<std::string> warnings;
  std::vector<Bus> buses;
  std::vector<Binding> bindings;
  std::vector<Group> groups;
  std::vector<can::SignalValue> scratch;
  std::unique_ptr<Navigator> navigator;
  std::unique_ptr<OutputScheduler> output;
  std::size_t output_bus = 0;
  nav::Mat3 C_b_v = nav::Mat3::Identity();
  nav::Mat3 soft_iron = nav::Mat3::Identity();
  nav::Vec3 hard_iron = nav::Vec3::Zero();
  double wheel_speed_scale = 1.0;  // the wheel signal's unit to SI
  std::vector<std::int64_t> gear_reverse, gear_park, gear_neutral;
  std::optional<double> first_gnss_t_s;  // for inputs.gnss.stop_after_s

  std::size_t bus_index(const std::string& name) const {
    for (std::size_t i = 0; i < buses.size(); ++i)
      if (buses[i].config.name == name) return i;
    return 0;  // validated by the configuration loader
  }

  // The binding of (bus, message), created on first use.
  std::size_t bind_message(std::size_t bus, const SignalRef& ref, std::size_t& signal_index) {
    Bus& b = buses[bus];
    for (std::size_t c = 0; c < b.codecs.size(); ++c) {
      const can::MessageCodec* mc = b.codecs[c]->find(ref.message);
      if (mc == nullptr) continue;
      const std::optional<std::size_t> si = mc->message().signal_index(ref.signal);
      if (!si) {
        throw ConfigError(
            fmt::format("{}: {}: message {} has no signal {}", ref.where, ref.key, ref.message, ref.signal));
      }
      signal_index = *si;
      const auto mi = static_cast<std::size_t>(mc - b.codecs[c]->messages().data());
      int& slot = b.binding_of[c][mi];
      if (slot < 0) {
        Binding nb;
        nb.bus = bus;
        nb.codec = mc;
        const can::Message& m = mc->message();
        nb.count.bus = b.config.name;
        nb.count.message = m.name();
        nb.count.id = m.id();
        nb.count.extended = m.is_extended();
        const can::E2eFromDbc e2e = can::e2e_profile_from_dbc(m, b.config.e2e_fallback);
        if (!e2e.error.empty())
          throw ConfigError(fmt::format("{}: bus {}: {}", ref.where, b.config.name, e2e.error));
        if (e2e.profile) {
          can::E2eProfile p = *e2e.profile;
          p.invalid_after = config.health.invalid_after;
          nb.e2e.emplace(p);
        }
        const std::int64_t cycle_ns = m.cycle_time_ms().value_or(0) > 0 ? *m.cycle_time_ms() * 1'000'000 : 0;
        nb.timing = b.monitor.add(m.id(), m.is_extended(), cycle_ns);
        if (mc->is_j1939()) b.j1939_bound = true;
        slot = static_cast<int>(bindings.size());
        bindings.push_back(std::move(nb));
      }
      return static_cast<std::size_t>(slot);
    }
    throw ConfigError(fmt::format("{}: {}: no message {} in the DBC files of bus {}", ref.where, ref.key,
                                  ref.message, b.config.name));
  }

  void add_slot(Group& g, const std::string& bus_name, const SignalRef& ref, int role) {
    const std::size_t bus = bus_index(bus_name);
    std::size_t signal = 0;
    const std::size_t binding = bind_message(bus, ref, signal);
    Binding& b = bindings[binding];
    if (std::none_of(b.signals.begin(), b.signals.end(),
                     [&](const Binding::Mapped& m) { return m.index == signal; })) {
      const can::Signal& sig = b.codec->message().signals()[signal];
      const bool meaningful = range_is_meaningful(sig);
      if (!meaningful) {
        warnings.push_back(
            fmt::format("{}: {}: range check of {}.{} disabled: its DBC range [{}|{}] lies outside what "
                        "its {}-bit field can represent",
                        ref.where, ref.key, ref.message, ref.signal, sig.minimum, sig.maximum, sig.length));
      }
      b.signals.push_back({signal, meaningful});
    }
    const std::size_t group_index = static_cast<std::size_t>(&g - groups.data());
    auto use =
        std::find_if(b.uses.begin(), b.uses.end(), [&](const Use& u) { return u.group == group_index; });
    if (use == b.uses.end()) {
      std::uint64_t bit = 1;
      while ((g.all & bit) != 0)
        bit <<= 1U;
      g.all |= bit;
      b.uses.push_back({group_index, bit});
    }
    b.sensors |= sensor_bit(g.kind);
    g.slots.push_back({binding, signal, ref.sign, role});
  }

  std::vector<std::int64_t> gear_values(const std::vector<std::string>& values, const SignalRef& ref) {
    std::vector<std::int64_t> out;
    const Slot& s = groups.back().slots.back();
    const can::MessageCodec& mc = *bindings[s.binding].codec;
    for (const std::string& v : values) {
      std::int64_t raw = 0;
      const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), raw);
      if (ec == std::errc{} && end == v.data() + v.size()) {
        out.push_back(raw);
      } else if (const std::optional<std::int64_t> r = mc.raw_for_label(s.signal, v)) {
        out.push_back(*r);
      } else {
        throw ConfigError(fmt::format("{}: {}: \"{}\" is neither an integer nor a value label of {}.{}",
                                      ref.where, ref.key, v, ref.message, ref.signal));
      }
    }
    return out;
  }
};

Pipeline::Pipeline(const Config& config) : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.config = config;
  can::TimeoutConfig tc;
  tc.timeout_cycles = config.health.timeout_cycles;
  for (const BusConfig& bc : config.buses) {
    Impl::Bus bus{bc, {}, {}, can::TimeoutMonitor(tc), false};
    for (const std::filesystem::path& path : bc.dbc) {
      can::DbcLoad r =
          can::load_dbc_for_use(path, fmt::format("bus {}: cannot load {}:", bc.name, path.string()));
      if (!r.ok()) throw ConfigError(r.error);
      for (const can::DbcDiagnostic& w : r.warnings)
        im.warnings.push_back(w.to_string());
      can::CodecOptions co;
      co.j1939 = bc.j1939;
      bus.codecs.push_back(std::make_unique<can::Codec>(r.database, co));
      bus.binding_of.emplace_back(bus.codecs.back()->messages().size(), -1);
    }
    im.buses.push_back(std::move(bus));
  }

  // Each input becomes a group of slots; the groups vector is reserved so that slot bookkeeping may keep
  // indices into it.
  im.groups.reserve(8);
  const auto new_group = [&](GroupKind kind) -> Impl::Group& {
    im.groups.push_back(Impl::Group{});
    im.groups.back().kind = kind;
    return im.groups.back();
  };
  if (config.wheels) {
    Impl::Group& g = new_group(GroupKind::kWheels);
    for (int i = 0; i < 4; ++i) {
      if (config.wheels->wheel[static_cast<std::size_t>(i)])
        im.add_slot(g, config.wheels->bus, *config.wheels->wheel[static_cast<std::size_t>(i)], i);
      if (config.wheels->direction[static_cast<std::size_t>(i)])
        im.add_slot(g, config.wheels->bus, *config.wheels->direction[static_cast<std::size_t>(i)], 4 + i);
    }
  }
  if (config.imu) {
    Impl::Group& g = new_group(GroupKind::kImu);
    for (int i = 0; i < 3; ++i)
      im.add_slot(g, config.imu->bus, config.imu->gyro[static_cast<std::size_t>(i)], i);
    for (int i = 0; i < 3; ++i)
      im.add_slot(g, config.imu->bus, config.imu->accel[static_cast<std::size_t>(i)], 3 + i);
  }
  if (config.esc) {
    Impl::Group& g = new_group(GroupKind::kEsc);
    im.add_slot(g, config.esc->bus, config.esc->yaw_rate, 0);
    if (config.esc->accel_x) im.add_slot(g, config.esc->bus, *config.esc->accel_x, 1);
    if (config.esc->accel_y) im.add_slot(g, config.esc->bus, *config.esc->accel_y, 2);
  }
  if (config.baro) im.add_slot(new_group(GroupKind::kBaro), config.baro->bus, config.baro->pressure, 0);
  if (config.mag) {
    Impl::Group& g = new_group(GroupKind::kMag);
    for (int i = 0; i < 3; ++i)
      im.add_slot(g, config.mag->bus, config.mag->axis[static_cast<std::size_t>(i)], i);
    for (std::size_t r = 0; r < 3; ++r) {
      im.hard_iron(static_cast<Eigen::Index>(r)) = config.mag->hard_iron[r];
      for (std::size_t k = 0; k < 3; ++k)
        im.soft_iron(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) =
            config.mag->soft_iron[r][k];
    }
  }
  if (config.gear) {
    im.add_slot(new_group(GroupKind::kGear), config.gear->bus, config.gear->signal, 0);
    im.gear_reverse = im.gear_values(config.gear->reverse, config.gear->signal);
    im.gear_park = im.gear_values(config.gear->park, config.gear->signal);
    im.gear_neutral = im.gear_values(config.gear->neutral, config.gear->signal);
  }
  if (config.steering)
    im.add_slot(new_group(GroupKind::kSteering), config.steering->bus, config.steering->signal, 0);
  if (config.gnss) {
    Impl::Group& g = new_group(GroupKind::kGnss);
    const GnssConfig& c = *config.gnss;
    im.add_slot(g, c.bus, c.latitude, 0);
    im.add_slot(g, c.bus, c.longitude, 1);
    if (c.altitude) im.add_slot(g, c.bus, *c.altitude, 2);
    if (c.vel_n && c.vel_e && c.vel_d) {
      im.add_slot(g, c.bus, *c.vel_n, 3);
      im.add_slot(g, c.bus, *c.vel_e, 4);
      im.add_slot(g, c.bus, *c.vel_d, 5);
    }
    if (c.fix) im.add_slot(g, c.bus, *c.fix, 6);
  }
  std::size_t max_signals = 0;
  for (const Impl::Bus& b : im.buses)
    for (const auto& codec : b.codecs)
      max_signals = std::max(max_signals, codec->max_signal_count());
  im.scratch.resize(max_signals);

  const std::array<double, 3>& m = config.vehicle.imu_mounting_deg;
  im.C_b_v = nav::ImuMounting::from_euler({m[0] * kDeg, m[1] * kDeg, m[2] * kDeg}, nav::Vec3::Zero()).C_b_v;
  im.navigator = with_delay_alignment(make_navigator(config), config);
  if (config.wheels) im.wheel_speed_scale = wheel_speed_si_scale(*config.wheels);

  can::DbcLoad out_dbc = can::load_dbc_for_use(
      config.output.dbc, fmt::format("output.dbc: cannot load {}:", config.output.dbc.string()));
  if (!out_dbc.ok()) throw ConfigError(out_dbc.error);
  im.output = std::make_unique<OutputScheduler>(config.output, out_dbc.database);
  im.output_bus = im.bus_index(config.output.bus);
  // Never transmit on an id that the output bus's DBCs give to another message.
  for (const can::IdFilter& id : im.output->owned_ids()) {
    for (const auto& codec : im.buses[im.output_bus].codecs) {
      if (const can::MessageCodec* other = codec->find(id.id, id.extended)) {
        throw ConfigError(
            fmt::format("output id 0x{:X} is message {} in a DBC of bus {}: choose another id with "
                        "output.messages.<NAME>.id",
                        id.id, other->message().name(), config.output.bus));
      }
    }
  }
}

Pipeline::~Pipeline() = default;

const std::vector<std::string>& Pipeline::warnings() const noexcept {
  return impl_->warnings;
}
std::size_t Pipeline::bus_count() const noexcept {
  return impl_->buses.size();
}
const BusConfig& Pipeline::bus(std::size_t index) const noexcept {
  return impl_->buses[index].config;
}
std::size_t Pipeline::output_bus() const noexcept {
  return impl_->output_bus;
}
std::vector<can::IdFilter> Pipeline::owned_ids() const {
  return impl_->output->owned_ids();
}
std::vector<OutputMessageCount> Pipeline::output_message_counts() const {
  return impl_->output->message_counts();
}
std::int64_t Pipeline::next_output_ns() const noexcept {
  return impl_->output->next_slot_ns();
}

std::optional<std::size_t> Pipeline::bus_for_log_interface(std::string_view iface) const noexcept {
  for (std::size_t i = 0; i < impl_->buses.size(); ++i)
    if (impl_->buses[i].config.log_interface == iface) return i;
  return std::nullopt;
}

std::optional<std::vector<can::IdFilter>> Pipeline::receive_filters(std::size_t bus) const {
  if (impl_->buses[bus].j1939_bound) return std::nullopt;
  std::vector<can::IdFilter> ids;
  for (const Impl::Binding& b : impl_->bindings)
    if (b.bus == bus) ids.push_back({b.codec->message().id(), b.codec->message().is_extended()});
  return ids;
}

std::vector<MessageCount> Pipeline::message_counts() const {
  std::vector<MessageCount> out;
  out.reserve(impl_->bindings.size());
  for (const Impl::Binding& b : impl_->bindings)
    out.push_back(b.count);
  return out;
}

void Pipeline::poll_timeouts(std::int64_t now_ns) {
  for (Impl::Bus& b : impl_->buses)
    counters_.timeouts += b.monitor.poll(now_ns).timed_out.size();
}

void Pipeline::report_timeouts(std::int64_t now_ns) {
  Impl& im = *impl_;
  std::uint8_t timed_out = 0;
  for (const Impl::Binding& b : im.bindings)
    if (im.buses[b.bus].monitor.message(b.timing).state == can::MessageState::kTimedOut)
      timed_out |= b.sensors;
  im.navigator->update(SensorTimeouts{static_cast<double>(now_ns - epoch_ns_) * 1e-9, timed_out});
}

void Pipeline::emit_outputs(std::int64_t now_ns, const OutputSink& sink) {
  Impl& im = *impl_;
  // Every frame is checked against the timeouts before it is fed (a message that comes back late is
  // counted as a timeout even between slots); the solution is only needed when a slot is due, and
  // most frames (all but ~1 in 15 at a 1 kHz IMU) fall between slots.
  poll_timeouts(now_ns);
  if (now_ns < im.output->next_slot_ns()) return;
  report_timeouts(now_ns);
  im.navigator->fill(static_cast<double>(now_ns - epoch_ns_) * 1e-9, solution_);
  solution_.t_s = static_cast<double>(now_ns) * 1e-9;  // published on the absolute sensor time base
  diagnostics_.rejected_checksum = counters_.rejected_checksum;
  diagnostics_.rejected_counter = counters_.rejected_counter;
  diagnostics_.rejected_length = counters_.rejected_length;
  diagnostics_.rejected_range = counters_.rejected_range;
  const std::uint64_t before = im.output->counters().frames;
  im.output->advance(now_ns, solution_, diagnostics_, sink);
  if (observer_ && im.output->counters().frames != before) observer_(solution_);
}

void Pipeline::advance(std::int64_t now_ns, const OutputSink& sink) {
  if (!have_epoch_) {
    epoch_ns_ = now_ns;
    have_epoch_ = true;
    for (Impl::Bus& b : impl_->buses)
      b.monitor.start(now_ns);
  }
  if (now_ns < last_ns_) return;
  emit_outputs(now_ns, sink);
  last_ns_ = now_ns;
}

void Pipeline::on_frame(std::size_t bus, const can::TimedFrame& frame, const OutputSink& sink) {
  if (!frame.frame.is_data() || bus >= impl_->buses.size()) return;
  if (!have_epoch_) advance(frame.t_ns, sink);
  // A frame stamped before the latest processed time (another bus's batch, or the live slot timer ran
  // first) is still a valid measurement; only the outputs of slots already sent cannot include it. Each
  // sensor's own time order is guarded by the navigator.
  if (frame.t_ns >= last_ns_) {
    emit_outputs(frame.t_ns, sink);
    last_ns_ = frame.t_ns;
  } else {
    ++counters_.late_frames;
  }
  process(bus, frame);
}

void Pipeline::process(std::size_t bus_index, const can::TimedFrame& tf) {
  Impl& im = *impl_;
  Impl::Bus& bus = im.buses[bus_index];
  ++counters_.frames;
  const can::Frame& frame = tf.frame;
  int binding_index = -1;
  bool known = false;
  for (std::size_t c = 0; c < bus.codecs.size() && !known; ++c) {
    const can::MessageCodec* mc = bus.codecs[c]->find(frame);
    if (mc == nullptr) continue;
    known = true;
    binding_index = bus.binding_of[c][static_cast<std::size_t>(mc - bus.codecs[c]->messages().data())];
  }
  if (!known) {
    ++counters_.unknown_id;
    return;
  }
  if (binding_index < 0) {
    ++counters_.unmapped;
    return;
  }
  Impl::Binding& b = im.bindings[static_cast<std::size_t>(binding_index)];
  if (b.e2e) {
    const can::E2eResult r = b.e2e->check(frame);
    switch (r.status) {
      case can::E2eStatus::kOk:
        break;
      case can::E2eStatus::kTooShort:
        ++counters_.rejected_length;
        ++b.count.rejected_length;
        return;
      case can::E2eStatus::kBadChecksum:
        ++counters_.rejected_checksum;
        ++b.count.rejected_checksum;
        return;
      case can::E2eStatus::kCounterRepeated:
      case can::E2eStatus::kCounterJump:
        ++counters_.rejected_counter;
        ++b.count.rejected_counter;
        return;
    }
    if (!r.message_valid) {
      ++counters_.rejected_invalid;
      ++b.count.rejected_invalid;
      return;
    }
  }
  b.codec->decode(frame, im.scratch);
  for (const Impl::Binding::Mapped& m : b.signals) {
    const can::SignalValue& v = im.scratch[m.index];
    if (!v.valid()) {
      ++counters_.rejected_length;
      ++b.count.rejected_length;
      return;
    }
    if (m.check_range && b.codec->out_of_range(m.index, v)) {
      ++counters_.rejected_range;
      ++b.count.rejected_range;
      return;
    }
  }
  bus.monitor.feed(b.codec->message().id(), b.codec->message().is_extended(), tf.t_ns);
  ++counters_.accepted;
  ++b.count.accepted;
  const double t_s = static_cast<double>(tf.t_ns - epoch_ns_) * 1e-9;
  for (const Impl::Use& use : b.uses) {
    Impl::Group& g = im.groups[use.group];
    for (const Impl::Slot& slot : g.slots) {
      if (slot.binding != static_cast<std::size_t>(binding_index)) continue;
      const can::SignalValue& v = im.scratch[slot.signal];
      const auto r = static_cast<std::size_t>(slot.role);
      g.value[r] = v.value * slot.sign;
      g.raw[r] = v.raw;
      g.present[r] = true;
      g.label[r] = b.codec->label(slot.signal, v.raw);
    }
    g.fresh |= use.bit;
    if (g.fresh != g.all) continue;
    g.fresh = 0;
    Navigator& n = *im.navigator;
    const Config& c = im.config;
    switch (g.kind) {
      case GroupKind::kWheels: {
        WheelSample w;
        w.t_s = t_s;
        for (std::size_t i = 0; i < 4; ++i) {
          w.valid[i] = g.present[i];
          w.speed[i] = g.value[i] * im.wheel_speed_scale;
          w.ticks[i] = static_cast<std::uint32_t>(g.raw[i]);
          if (g.present[4 + i]) w.backwards[i] = label_means_backwards(g.label[4 + i]);
        }
        n.update(w);
        break;
      }
      case GroupKind::kImu: {
        const double rs = si_scale(c.imu->gyro_unit);
        const double as = si_scale(c.imu->accel_unit);
        nav::ImuSample s;
        s.t_s = t_s;
        s.omega_ib_b_radps = im.C_b_v * nav::Vec3(g.value[0] * rs, g.value[1] * rs, g.value[2] * rs);
        s.f_ib_b_mps2 = im.C_b_v * nav::Vec3(g.value[3] * as, g.value[4] * as, g.value[5] * as);
        n.update(s);
        break;
      }
      case GroupKind::kEsc: {
        EscSample e;
        e.t_s = t_s;
        e.yaw_rate_radps = g.value[0] * si_scale(c.esc->yaw_rate_unit);
        if (g.present[1]) e.accel_x_mps2 = g.value[1] * si_scale(c.esc->accel_unit);
        if (g.present[2]) e.accel_y_mps2 = g.value[2] * si_scale(c.esc->accel_unit);
        n.update(e);
        break;
      }
      case GroupKind::kBaro: {
        const double scale = c.baro->unit == PressureUnit::kHpa   ? 100.0
                             : c.baro->unit == PressureUnit::kKpa ? 1000.0
                                                                  : 1.0;
        n.update(BaroSample{t_s, g.value[0] * scale});
        break;
      }
      case GroupKind::kMag:
        n.update(MagSample{
            t_s, im.C_b_v * (im.soft_iron * (nav::Vec3(g.value[0], g.value[1], g.value[2]) - im.hard_iron))});
        break;
      case GroupKind::kGear: {
        const std::int64_t raw = g.raw[0];
        const auto in = [&](const std::vector<std::int64_t>& set) {
          return std::find(set.begin(), set.end(), raw) != set.end();
        };
        n.update(GearSample{t_s, in(im.gear_reverse)   ? nav::Gear::kReverse
                                 : in(im.gear_park)    ? nav::Gear::kPark
                                 : in(im.gear_neutral) ? nav::Gear::kNeutral
                                                       : nav::Gear::kDrive});
        break;
      }
      case GroupKind::kSteering:
        n.update(SteeringSample{t_s, g.value[0] * kDeg / c.steering->ratio});
        break;
      case GroupKind::kGnss: {
        if (g.present[6] && g.value[6] < c.gnss->min_fix) break;
        if (!im.first_gnss_t_s) im.first_gnss_t_s = t_s;
        if (c.gnss->stop_after_s && t_s - *im.first_gnss_t_s > *c.gnss->stop_after_s) break;
        GnssSample s;
        s.t_s = t_s;
        s.age_s = c.gnss->delay_s;
        s.sigma_horizontal_m = c.gnss->position_sigma_m;
        s.sigma_vertical_m = c.gnss->height_sigma_m;
        s.sigma_velocity_mps = c.gnss->velocity_sigma_mps;
        s.lat_rad = g.value[0] * kDeg;
        s.lon_rad = g.value[1] * kDeg;
        if (g.present[2]) s.h_m = g.value[2];
        if (g.present[3]) s.v_eb_n_mps = nav::Vec3(g.value[3], g.value[4], g.value[5]);
        n.update(s);
        break;
      }
    }
  }
}

}  // namespace navgw::gw
