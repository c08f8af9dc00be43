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

std::optional<TruthComparison> comparison_of(std::optional<std::vector<TrajectoryPoint>> truth,
                                             std::optional<double> score_from_s) {
  if (!truth) return std::nullopt;
  return TruthComparison(std::move(*truth), score_from_s);
}

}  // namespace

void remove_previous_run(const std::filesystem::path& directory,
                         std::span<const std::string_view> extra_names) {
  for (const std::string_view name : kReplayFileNames)
    remove_output(directory / name);
  for (const std::string_view name : extra_names)
    remove_output(directory / name);
}

ReplayFiles::ReplayFiles(ReplayFilesOptions options, std::optional<std::vector<TrajectoryPoint>> truth)
    : options_(with_directory(std::move(options))),
      comparison_(comparison_of(std::move(truth), options_.score_from_s)),
      map_track_(options_.max_plot_points),
      csv_file_(path("trajectory.csv")),
      gpx_file_(path("trajectory.gpx")),
      geojson_file_(path("trajectory.geojson")),
      csv_(csv_file_.stream()),
      gpx_(gpx_file_.stream(), options_.name, options_.utc_minus_t_s),
      geojson_(geojson_file_.stream(), options_.name, options_.utc_minus_t_s) {}

std::filesystem::path ReplayFiles::path(std::string_view file_name) const {
  return options_.directory / file_name;
}

void ReplayFiles::commit(AtomicFile& file) {
  file.commit();
  files_.push_back(file.target());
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
  commit(csv_file_);
  commit(gpx_file_);
  commit(geojson_file_);

  std::optional<TruthComparisonReport> report;
  if (comparison_) report = comparison_->report();
  {
    AtomicFile summary(path("summary.json"));
    write_summary_json(summary.stream(), inputs, counters, tally_, report);
    commit(summary);
  }
  {
    AtomicFile map(path("trajectory.svg"));
    const std::vector<TrajectoryPoint> track = map_track_.points();
    const std::span<const TrajectoryPoint> truth =
        comparison_ ? std::span<const TrajectoryPoint>(comparison_->truth())
                    : std::span<const TrajectoryPoint>();
    write_map_svg(map.stream(), track, truth,
                  fmt::format("{}: trajectory{}", options_.name, comparison_ ? " vs truth" : ""),
                  options_.max_plot_points);
    commit(map);
  }
  if (comparison_) {
    AtomicFile errors(path("errors.svg"));
    write_error_svg(errors.stream(), comparison_->samples(),
                    fmt::format("{}: errors against truth", options_.name), options_.max_plot_points);
    commit(errors);
  }
}

}  // namespace navgw::gw
