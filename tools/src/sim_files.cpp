#include "navgw/tools/sim_files.hpp"

#include <fmt/format.h>

#include <system_error>
#include <utility>

#include "navgw/nav/rotation.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {
namespace {

std::unique_ptr<AtomicFile> open_output(const std::string& path) {
  if (path.empty()) return nullptr;
  try {
    return std::make_unique<AtomicFile>(path);
  } catch (const std::system_error& e) {
    throw InputError(fmt::format("{}: cannot open for writing: {}", path, e.code().message()));
  }
}

}  // namespace

SimFiles::SimFiles(SimFilePaths paths)
    : paths_(std::move(paths)),
      log_(open_output(paths_.log)),
      truth_(open_output(paths_.truth)),
      signals_(open_output(paths_.signals)) {
  if (log_) log_writer_.emplace(log_->stream());
  if (truth_) truth_writer_.emplace(truth_->stream());
  if (signals_) signals_->stream() << "t,message,signal,value\n";
}

void SimFiles::frame(std::int64_t t_ns, const can::Frame& frame) {
  if (!log_writer_) return;
  can::CandumpRecord record;
  record.t_ns = t_ns;
  record.time = can::CandumpTime::kSeconds;
  record.iface = paths_.interface;
  record.frame = frame;
  if (!log_writer_->write(record)) throw InputError("cannot write the log");
}

void SimFiles::truth(double t_s, const nav::VehicleTruth& truth) {
  if (!truth_writer_) return;
  const nav::Euler eu = nav::euler_from_dcm(truth.nav.C_b_n);
  const nav::Vec3& v = truth.nav.v_eb_n_mps;
  truth_writer_->write({t_s, truth.nav.pos.lat_rad, truth.nav.pos.lon_rad, truth.nav.pos.h_m, v.x(), v.y(),
                        v.z(), eu.roll_rad, eu.pitch_rad, eu.yaw_rad});
}

void SimFiles::value(double t_s, std::string_view message, std::string_view signal, double value) {
  if (signals_) signals_->stream() << fmt::format("{},{},{},{}\n", t_s, message, signal, value);
}

void SimFiles::finish() {
  for (AtomicFile* f : {log_.get(), truth_.get(), signals_.get()}) {
    if (f != nullptr) f->commit();
  }
}

}  // namespace navgw::gw
