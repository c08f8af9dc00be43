// `navgw ins`: the offline strapdown INS (contract in ins_offline.hpp). This file parses the arguments and
// opens the files; the work is in ins_offline.cpp.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "navgw/can/file_input.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/gateway/atomic_file.hpp"
#include "navgw/tools/ins_offline.hpp"

namespace navgw::gw {
namespace {

struct InsArgs {
  std::string imu;
  std::string init;
  std::string out;
  std::string mechanization = "ned";
};

void run_ins(const InsArgs& a) {
  const nav::NavState init = parse_ins_init(a.init);
  const InsMechanization mechanization = *parse_mechanization(a.mechanization);  // CLI::IsMember checked it
  std::ifstream imu;
  const std::string error = can::open_input(imu, a.imu);
  if (!error.empty()) throw CliError(fmt::format("{}: {}", a.imu, error));
  const std::vector<std::filesystem::path> output{a.out};
  const std::vector<std::filesystem::path> input{a.imu};
  refuse_overwriting_inputs(output, input);  // std::invalid_argument: main() reports it, exit status 1
  // No half-written NAV.csv that a script could mistake for a result: an error in the samples leaves
  // --out as it was (AtomicFile).
  AtomicFile out(a.out);
  const InsRunSummary summary = run_offline_ins(imu, a.imu, init, mechanization, out.stream());
  out.commit();
  fmt::print(stderr, "navgw ins: {} samples, {} mechanization, final t {} s -> {}\n", summary.samples,
             mechanization_name(mechanization), summary.final_state.t_s, a.out);
}

}  // namespace

void add_ins_commands(CLI::App& app) {
  auto args = std::make_shared<InsArgs>();
  CLI::App* ins = app.add_subcommand("ins", "Offline strapdown INS: IMU.csv + initial state -> NAV.csv");
  ins->add_option("--imu", args->imu, "IMU samples: header t,wx,wy,wz,fx,fy,fz (s, rad/s, m/s^2)")
      ->required();
  ins->add_option("--init", args->init,
                  "initial state T,LAT_DEG,LON_DEG,H_M,VN,VE,VD,ROLL_DEG,PITCH_DEG,YAW_DEG")
      ->required();
  ins->add_option("--out", args->out,
                  "output NAV.csv: t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg")
      ->required();
  ins->add_option("--mechanization", args->mechanization,
                  "ned (precision NED, default) or eci-first-order (the course's first-order ECI)")
      ->check(CLI::IsMember({"ned", "eci-first-order"}));
  ins->callback([args] { run_ins(*args); });
}

}  // namespace navgw::gw
