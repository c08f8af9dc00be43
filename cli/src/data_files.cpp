// The shipped data files (the bus contracts in dbc/) found from the executable's location (cli.hpp).
#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "navgw/cli/cli.hpp"

namespace navgw::gw {

std::vector<std::filesystem::path> data_file_candidates(const std::filesystem::path& exe,
                                                        std::string_view relative, const BuildTree& build) {
  const std::filesystem::path bin = exe.parent_path().lexically_normal();
  std::vector<std::filesystem::path> candidates;
  if (bin == build.binary_dir.lexically_normal())
    candidates.push_back((build.source_dir / relative).lexically_normal());
  candidates.push_back((bin / "../share/navgw" / relative).lexically_normal());
  return candidates;
}

std::filesystem::path shipped_data_file(std::string_view relative) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    throw CliError(fmt::format("cannot find the default {}: /proc/self/exe: {}; give the file explicitly",
                               relative, ec.message()));
  }
  // NAVGW_BUILD_BINARY_DIR and NAVGW_BUILD_SOURCE_DIR: cli/CMakeLists.txt. The build directory may be
  // reached through a symbolic link, /proc/self/exe never is.
  const BuildTree build{std::filesystem::weakly_canonical(NAVGW_BUILD_BINARY_DIR, ec),
                        NAVGW_BUILD_SOURCE_DIR};
  std::string looked_at;
  for (const std::filesystem::path& candidate : data_file_candidates(exe, relative, build)) {
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    looked_at += fmt::format("\n  {}", candidate.string());
  }
  throw CliError(fmt::format("cannot find the default {} of {}; looked at:{}\ngive the file explicitly",
                             relative, exe.string(), looked_at));
}

}  // namespace navgw::gw
