// The output files of a replay in one directory, fed one solution at a time:
//   trajectory.csv, trajectory.gpx, trajectory.geojson   written as solutions arrive (trajectory_io.hpp);
//                                                        only solutions with a position (has_position()),
//                                                        a stretch without one breaks the GPX segment and
//                                                        the GeoJSON line
//   summary.json                                         at finish() (summary.hpp)
//   trajectory.svg                                       at finish(): map of the solution (and the truth)
//   errors.svg                                           at finish(), with a truth: errors against time
// Memory: the truth, its error samples (one per compared solution) and at most max_plot_points solution
// points for the map; the trajectory files are never held.
// Every file is an AtomicFile (gateway's atomic_file.hpp): under its name it is complete or absent. The
// trajectory files appear at finish(); without finish() (an exception, the process killed) none does.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/fusion/solution.hpp"
#include "navgw/gateway/atomic_file.hpp"
#include "navgw/tools/plots.hpp"
#include "navgw/tools/summary.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"

namespace navgw::gw {

struct ReplayFilesOptions {
  std::filesystem::path directory;  // created (with parents) if missing
  std::string name = "navgw";       // track name in GPX/GeoJSON and plot titles
  UtcOffset utc_minus_t_s;          // trajectory_io.hpp: UTC times in GPX/GeoJSON when known
  std::size_t max_plot_points = kMaxPlotPoints;
  std::optional<double> score_from_s;  // with a truth: TruthComparison's score start
};

// The names ReplayFiles may write in its directory, errors.svg included (only with a truth).
inline constexpr std::array<std::string_view, 6> kReplayFileNames{
    "trajectory.csv", "trajectory.gpx", "trajectory.geojson", "summary.json", "trajectory.svg", "errors.svg"};

// Before a run into `directory`: removes the files of kReplayFileNames and `extra_names` that a previous
// run left there (with the temporaries of one that was killed), so that the directory never mixes two
// runs. Throws std::system_error naming the file that could not be removed.
void remove_previous_run(const std::filesystem::path& directory,
                         std::span<const std::string_view> extra_names);

class ReplayFiles {
 public:
  // Creates the directory and opens the trajectory files; throws std::runtime_error naming the path if
  // that fails, std::invalid_argument for a truth of fewer than two points (TruthComparison).
  ReplayFiles(ReplayFilesOptions options, std::optional<std::vector<TrajectoryPoint>> truth);

  void add(const Solution& solution);

  // Completes the trajectory files (the GPX and GeoJSON documents closed) and writes summary.json and the
  // plots. Throws std::system_error naming the file if any could not be written completely. Call once.
  void finish(const SummaryInputs& inputs, const RunCounters& counters);

  [[nodiscard]] const SolutionTally& tally() const noexcept { return tally_; }
  [[nodiscard]] const TruthComparison* comparison() const noexcept {
    return comparison_ ? &*comparison_ : nullptr;
  }
  // Every file put in place (all of them after finish()).
  [[nodiscard]] const std::vector<std::filesystem::path>& files() const noexcept { return files_; }

 private:
  [[nodiscard]] std::filesystem::path path(std::string_view file_name) const;
  void commit(AtomicFile& file);

  ReplayFilesOptions options_;
  std::optional<TruthComparison> comparison_;
  SolutionTally tally_;
  TrackDecimator map_track_;
  std::vector<std::filesystem::path> files_;
  AtomicFile csv_file_;
  AtomicFile gpx_file_;
  AtomicFile geojson_file_;
  TrajectoryCsvWriter csv_;
  GpxWriter gpx_;
  GeoJsonWriter geojson_;
  bool in_gap_ = false;  // the previous solution had no position
};

}  // namespace navgw::gw
