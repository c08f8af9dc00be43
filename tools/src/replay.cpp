#include "navgw/tools/replay.hpp"

#include <fmt/format.h>

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <future>
#include <istream>
#include <streambuf>
#include <string_view>
#include <thread>
#include <variant>

#include "navgw/can/candump.hpp"
#include "navgw/can/file_input.hpp"
#include "navgw/gateway/atomic_file.hpp"
#include "navgw/tools/batch_worker.hpp"
#include "navgw/tools/replay_files.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

constexpr std::size_t kMaxReportedBadLines = 20;
// Items per hand-over to the file writer: ~1 MB, a few hundred handovers an hour of 200 Hz drive.
constexpr std::size_t kWriterBatch = 2048;
constexpr std::chrono::milliseconds kStopPoll{50};

// What the replay hands to the file writer, in the order it happened.
struct OutputFrame {
  std::int64_t t_ns = 0;
  can::Frame frame;
};
using WriterItem = std::variant<Solution, OutputFrame>;

void draw_progress(std::uint64_t bytes, std::uint64_t total, std::uint64_t records, double wall_s) {
  const double fraction =
      total > 0 ? std::min(1.0, static_cast<double>(bytes) / static_cast<double>(total)) : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  fmt::print(stderr, "\r[{:=<{}}{: <{}}] {:5.1f} %  {} frames  {:.2f} M frames/s", "", filled, "",
             kWidth - filled, fraction * 100.0, records,
             wall_s > 0 ? static_cast<double>(records) / wall_s / 1e6 : 0.0);
}

// Standard input as a stream that a stop request ends: it waits for data with poll(2) in steps of
// kStopPoll and reports the end of input once stopped() (a blocking read would wait for the producer, and
// libstdc++ retries a read that a signal interrupted).
class StoppableInput : public std::streambuf {
 public:
  StoppableInput(int fd, std::function<bool()> stopped)
      : fd_(fd), stopped_(std::move(stopped)), data_(kBytes) {}

 protected:
  int_type underflow() override {
    for (;;) {
      if (stopped_()) return traits_type::eof();
      pollfd p{fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(kStopPoll.count()));
      if (ready == 0 || (ready < 0 && errno == EINTR)) continue;
      const ssize_t n = ready < 0 ? -1 : ::read(fd_, data_.data(), data_.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return traits_type::eof();  // end of input, or an error the reader reports as its end
      setg(data_.data(), data_.data(), data_.data() + n);
      return traits_type::to_int_type(data_[0]);
    }
  }

 private:
  static constexpr std::size_t kBytes = 64 * 1024;
  int fd_;
  std::function<bool()> stopped_;
  std::vector<char> data_;
};

}  // namespace

ReplayResult run_replay(const Config& config, const ReplayOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  Pipeline pipeline(config);
  const auto stopped = [&options] {
    return options.stop != nullptr && options.stop->load(std::memory_order_relaxed);
  };

  // Nothing is removed or written before the outputs are known not to be inputs.
  constexpr std::array<std::string_view, 1> kNavLogName{"nav.log"};
  std::vector<std::filesystem::path> outputs{options.out_dir / kNavLogName[0]};
  for (const std::string_view name : kReplayFileNames)
    outputs.push_back(options.out_dir / name);
  std::vector<std::filesystem::path> inputs{config.file};
  if (options.log != "-") inputs.push_back(options.log);
  if (options.truth) inputs.push_back(*options.truth);
  refuse_overwriting_inputs(outputs, inputs);

  std::ifstream file;
  StoppableInput standard_input(STDIN_FILENO, stopped);
  std::istream stdin_stream(&standard_input);
  std::istream* in = &stdin_stream;
  std::uint64_t total_bytes = 0;
  if (options.log != "-") {
    const std::string error = can::open_input(file, options.log);
    if (!error.empty()) throw std::runtime_error(fmt::format("{}: {}", options.log.string(), error));
    in = &file;
    std::error_code ec;
    total_bytes = std::filesystem::file_size(options.log, ec);
  }
  can::CandumpReader reader(*in);

  // The truth (40 MB of CSV for an hour at 100 Hz) loads beside the replay; the files open once it is in,
  // before the file writer's first item. A bad truth file fails the replay with its line and column.
  std::future<std::optional<std::vector<TrajectoryPoint>>> truth =
      std::async(std::launch::async, [&options]() -> std::optional<std::vector<TrajectoryPoint>> {
        if (!options.truth) return std::nullopt;
        TrajectoryLoad t = load_trajectory_csv(*options.truth);
        if (!t.ok()) throw std::runtime_error(t.error->to_string(options.truth->string()));
        return std::move(t.points);
      });
  std::filesystem::create_directories(options.out_dir);
  ReplayFilesOptions fo;
  fo.directory = options.out_dir;
  fo.name = config.file.stem().string();
  fo.utc_minus_t_s = utc_offset_of_log(first_frame_time_s(options.log));
  fo.score_from_s = options.score_from_s;
  std::optional<ReplayFiles> files;
  std::optional<AtomicFile> nav;
  std::optional<can::CandumpWriter> writer;
  // Every file opens with the file writer's first item (or at the end, for a log without output), once
  // the truth has loaded. Then the previous run's files go: a bad truth leaves them, and no file of this
  // run is in place before the end, so that the directory never mixes the two.
  const auto open_files = [&] {
    if (files) return;
    std::optional<std::vector<TrajectoryPoint>> reference = truth.get();
    remove_previous_run(options.out_dir, kNavLogName);
    nav.emplace(outputs[0]);
    writer.emplace(nav->stream());
    files.emplace(fo, std::move(reference));
  };

  const std::string out_iface = pipeline.bus(pipeline.output_bus()).log_interface;
  can::CandumpRecord out_record;
  out_record.time = can::CandumpTime::kSeconds;
  out_record.iface = out_iface;
  // Files are formatted and written on the worker's thread, in the order the pipeline produced them.
  BatchWorker<WriterItem> file_writer(
      [&](const WriterItem& item) {
        open_files();
        if (const Solution* s = std::get_if<Solution>(&item)) {
          files->add(*s);
          return;
        }
        const OutputFrame& f = std::get<OutputFrame>(item);
        out_record.t_ns = f.t_ns;
        out_record.frame = f.frame;
        writer->write(out_record);
      },
      kWriterBatch);
  pipeline.set_observer([&](const Solution& s) { file_writer.push(s); });
  ReplayResult result;
  const Pipeline::OutputSink sink = [&](std::int64_t t_ns, const can::Frame& frame) {
    file_writer.push(OutputFrame{t_ns, frame});
    ++result.output_frames;
  };

  // Log interface -> bus, resolved once per interface name of the reader.
  std::vector<std::optional<std::size_t>> bus_of_reader;
  std::optional<std::int64_t> first_log_ns;
  std::optional<std::int64_t> first_record_ns;
  std::int64_t last_record_ns = 0;
  const auto real_start = std::chrono::steady_clock::now();
  can::CandumpRecord rec;
  std::uint64_t next_progress = 0;
  while (!stopped()) {
    const can::ReadResult r = reader.next(rec);
    if (r == can::ReadResult::kEnd) break;
    if (r == can::ReadResult::kBadLine) {
      if (result.bad_line_messages.size() < kMaxReportedBadLines) {
        const can::CandumpLineError& e = reader.last_error();
        result.bad_line_messages.push_back(
            fmt::format("{}:{}:{}: {}", options.log.string(), e.line, e.column, can::describe(e.error)));
      }
      continue;
    }
    ++result.log_records;
    if (!first_record_ns) first_record_ns = rec.t_ns;
    last_record_ns = rec.t_ns;
    while (bus_of_reader.size() <= rec.bus) {
      bus_of_reader.push_back(pipeline.bus_for_log_interface(reader.bus_name(bus_of_reader.size())));
    }
    const std::optional<std::size_t> bus = bus_of_reader[rec.bus];
    if (!bus) {
      ++result.other_interface;
      continue;
    }
    if (options.realtime) {
      if (!first_log_ns) first_log_ns = rec.t_ns;
      // In steps of at most 50 ms, so that a stop request ends a long pause of the log promptly.
      const auto due = real_start + std::chrono::nanoseconds(rec.t_ns - *first_log_ns);
      while (!stopped() && std::chrono::steady_clock::now() < due)
        std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + kStopPoll));
      if (stopped()) break;
    }
    pipeline.on_frame(*bus, can::TimedFrame{rec.t_ns, rec.frame}, sink);
    if (options.progress && result.log_records >= next_progress) {
      next_progress = result.log_records + 50000;
      draw_progress(reader.stats().bytes, total_bytes, result.log_records,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
    }
  }
  if (options.progress) {
    draw_progress(reader.stats().bytes, total_bytes, result.log_records,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
    fmt::print(stderr, "\n");
  }
  // Also when the request ended standard input (StoppableInput): the request decides.
  result.interrupted = stopped();
  file_writer.finish();

  result.counters = pipeline.counters();
  result.time_faults = pipeline.solution().time_faults;
  result.bad_log_lines = reader.stats().bad_lines;
  RunCounters rc;
  rc.input_frames = result.log_records;
  rc.unknown_id = result.counters.unknown_id;
  rc.unmapped = result.counters.unmapped;
  rc.other_interface = result.other_interface;
  rc.bad_log_lines = result.bad_log_lines;
  rc.sensor_timeouts = result.counters.timeouts;
  if (first_record_ns) {
    rc.first_frame_s = static_cast<double>(*first_record_ns) * 1e-9;
    rc.last_frame_s = static_cast<double>(last_record_ns) * 1e-9;
  }
  for (const OutputMessageCount& o : pipeline.output_message_counts())
    rc.outputs.push_back({o.name, o.id, o.extended, o.frames});
  for (const MessageCount& m : pipeline.message_counts()) {
    MessageFrameCounts c;
    c.bus = config.find_bus(m.bus)->log_interface;
    c.name = m.message;
    c.id = m.id;
    c.extended = m.extended;
    c.decoded = m.accepted;
    c.rejected_checksum = m.rejected_checksum;
    c.rejected_counter = m.rejected_counter;
    c.rejected_length = m.rejected_length;
    c.rejected_range = m.rejected_range;
    c.rejected_invalid = m.rejected_invalid;
    rc.messages.push_back(c);
  }
  SummaryInputs si;
  si.generator = "navgw 0.1.0";
  si.log = options.log.string();
  si.config = config.file.string();
  si.truth = options.truth ? options.truth->string() : "";
  si.interrupted = result.interrupted;
  open_files();  // a log without output
  files->finish(si, rc);
  nav->commit();
  result.files = files->files();
  result.files.insert(result.files.begin(), nav->target());
  if (files->comparison() != nullptr) result.truth = files->comparison()->report();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace navgw::gw
