#include "navgw/gateway/solution_decoder.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "navgw/can/e2e_dbc.hpp"
#include "navgw/gateway/output_quantities.hpp"

namespace navgw::gw {

SolutionDecoder::SolutionDecoder(std::shared_ptr<const can::Database> database)
    : database_(std::move(database)), codec_(database_), values_(codec_.max_signal_count()) {
  const std::span<const can::MessageCodec> messages = codec_.messages();
  bound_.resize(messages.size());
  for (std::size_t m = 0; m < messages.size(); ++m) {
    const can::Message& message = messages[m].message();
    const can::E2eFromDbc e2e = can::e2e_profile_from_dbc(message);
    if (!e2e.error.empty()) throw std::invalid_argument(e2e.error);
    if (e2e.profile) bound_[m].e2e.emplace(*e2e.profile);
    for (std::size_t i = 0; i < message.signals().size(); ++i) {
      const std::string& name = message.signals()[i].name;
      if (name == "SOLUTION_TIME") {
        bound_[m].solution_time = i;
        continue;
      }
      const OutputQuantity* q = find_output_quantity(name);
      if (q != nullptr && q->set != nullptr) bound_[m].bindings.push_back({i, q->set});
    }
  }
}

std::optional<Solution> SolutionDecoder::close_epoch() {
  std::optional<Solution> out;
  if (epoch_open_) {
    if (epoch_time_s_) {
      state_.t_s = *epoch_time_s_;
      out = state_;
      ++counters_.epochs;
    } else {
      ++counters_.epochs_without_time;
    }
  }
  epoch_time_s_.reset();
  epoch_open_ = false;
  epoch_messages_.clear();
  return out;
}

std::optional<Solution> SolutionDecoder::feed(const can::Frame& frame) {
  ++counters_.frames;
  const can::MessageCodec* mc = codec_.find(frame);
  if (mc == nullptr) {
    ++counters_.other_id;
    return std::nullopt;
  }
  const auto index = static_cast<std::size_t>(mc - codec_.messages().data());
  Bound& b = bound_[index];
  if (b.e2e && !b.e2e->check(frame).frame_ok()) {
    ++counters_.rejected_e2e;
    return std::nullopt;
  }
  const can::DecodeResult r = mc->decode(frame, values_);
  if (r.length == can::LengthCheck::kShort) ++counters_.short_frames;
  std::optional<double> time_s;
  if (b.solution_time && values_[*b.solution_time].status == can::SignalStatus::kValid)
    time_s = values_[*b.solution_time].value;

  std::optional<Solution> done;
  if (epoch_open_ &&
      (epoch_messages_.contains(index) || (time_s && epoch_time_s_ && *time_s != *epoch_time_s_)))
    done = close_epoch();
  epoch_open_ = true;
  epoch_messages_.insert(index);
  for (const Binding& bind : b.bindings)
    if (values_[bind.signal].status == can::SignalStatus::kValid)
      bind.set(state_, values_[bind.signal].value);
  if (time_s) epoch_time_s_ = time_s;
  ++counters_.used;
  return done;
}

std::optional<Solution> SolutionDecoder::finish() {
  return close_epoch();
}

}  // namespace navgw::gw
