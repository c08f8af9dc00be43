#include "navgw/tools/replay_files.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <system_error>
#include <utility>

namespace navgw::gw {
namespace {

ReplayFilesOptions with_directory(ReplayFilesOptions options) {
  std::error_code ec;
  std::filesystem::create_directories(options.directory, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("{}: cannot create the directory: {}", options.directory.string(), ec.message()));
  return options;
}

std::optional<TruthComparison> comparison_of(std::optional<std::vector<TrajectoryPoint>> truth) {
  if (!truth) return std::nullopt;
  return TruthComparison(std::move(*truth));
}

}  // namespace

ReplayFiles::ReplayFiles(ReplayFilesOptions options, std::optional<std::vector<TrajectoryPoint>> truth)
    : options_(with_directory(std::move(options))),
      comparison_(comparison_of(std::move(truth))),
      map_track_(options_.max_plot_points),
      csv_file_(open("trajectory.csv")),
      gpx_file_(open("trajectory.gpx")),
      geojson_file_(open("trajectory.geojson")),
      csv_(csv_file_),
      gpx_(gpx_file_, options_.name, options_.utc_minus_t_s),
      geojson_(geojson_file_, options_.name, options_.utc_minus_t_s) {}

std::ofstream ReplayFiles::open(const std::string& file_name) {
  const std::filesystem::path path = options_.directory / file_name;
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  if (!stream) throw std::runtime_error(fmt::format("{}: cannot create the file", path.string()));
  files_.push_back(path);
  return stream;
}

void ReplayFiles::close(std::ofstream& stream, const std::string& file_name) {
  stream.close();
  if (!stream)
    throw std::runtime_error(fmt::format("{}: write error", (options_.directory / file_name).string()));
}

void ReplayFiles::add(const Solution& solution) {
  tally_.add(solution);
  if (comparison_) comparison_->add(solution);
  if (!has_position(solution)) {
    if (!in_gap_) {
      gpx_.break_segment();
      geojson_.break_segment();
      in_gap_ = true;
    }
    return;
  }
  in_gap_ = false;
  const TrajectoryPoint p = to_trajectory_point(solution);
  csv_.write(p);
  gpx_.write(p);
  geojson_.write(p, solution.mode);
  map_track_.add(p);
}

void ReplayFiles::finish(const SummaryInputs& inputs, const RunCounters& counters) {
  gpx_.finish();
  geojson_.finish();
  close(csv_file_, "trajectory.csv");
  close(gpx_file_, "trajectory.gpx");
  close(geojson_file_, "trajectory.geojson");

  std::optional<TruthComparisonReport> report;
  if (comparison_) report = comparison_->report();
  {
    std::ofstream summary = open("summary.json");
    write_summary_json(summary, inputs, counters, tally_, report);
    close(summary, "summary.json");
  }
  {
    std::ofstream map = open("trajectory.svg");
    const std::vector<TrajectoryPoint> track = map_track_.points();
    const std::span<const TrajectoryPoint> truth =
        comparison_ ? std::span<const TrajectoryPoint>(comparison_->truth())
                    : std::span<const TrajectoryPoint>();
    write_map_svg(map, track, truth,
                  fmt::format("{}: trajectory{}", options_.name, comparison_ ? " vs truth" : ""),
                  options_.max_plot_points);
    close(map, "trajectory.svg");
  }
  if (comparison_) {
    std::ofstream errors = open("errors.svg");
    write_error_svg(errors, comparison_->samples(), fmt::format("{}: errors against truth", options_.name),
                    options_.max_plot_points);
    close(errors, "errors.svg");
  }
}

}  // namespace navgw::gw
