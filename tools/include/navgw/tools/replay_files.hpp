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
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "navgw/fusion/solution.hpp"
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
};

class ReplayFiles {
 public:
  // Creates the directory and opens the trajectory files; throws std::runtime_error naming the path if
  // that fails, std::invalid_argument for a truth of fewer than two points (TruthComparison).
  ReplayFiles(ReplayFilesOptions options, std::optional<std::vector<TrajectoryPoint>> truth);

  void add(const Solution& solution);

  // Completes the trajectory files and writes summary.json and the plots. Throws std::runtime_error
  // naming the file if any could not be written completely. Call once.
  void finish(const SummaryInputs& inputs, const RunCounters& counters);

  [[nodiscard]] const SolutionTally& tally() const noexcept { return tally_; }
  [[nodiscard]] const TruthComparison* comparison() const noexcept {
    return comparison_ ? &*comparison_ : nullptr;
  }
  // Every file written so far (all of them after finish()).
  [[nodiscard]] const std::vector<std::filesystem::path>& files() const noexcept { return files_; }

 private:
  std::ofstream open(const std::string& file_name);
  void close(std::ofstream& stream, const std::string& file_name);

  ReplayFilesOptions options_;
  std::optional<TruthComparison> comparison_;
  SolutionTally tally_;
  TrackDecimator map_track_;
  std::vector<std::filesystem::path> files_;
  std::ofstream csv_file_;
  std::ofstream gpx_file_;
  std::ofstream geojson_file_;
  TrajectoryCsvWriter csv_;
  GpxWriter gpx_;
  GeoJsonWriter geojson_;
  bool in_gap_ = false;  // the previous solution had no position
};

}  // namespace navgw::gw
