// Opening the files navgw reads (DBC and TOML files, candump logs, CSV inputs), with the reasons a user
// needs: a directory, a missing or unreadable file and a file above a size limit are errors, never an
// empty input. The whole-file reader is bounded both ways: a regular file's size is checked before any byte
// is read, and a file without a size (a FIFO, /dev/zero, a character device) is refused as soon as its
// (limit + 1)-th byte arrives, so that no input can grow memory without bound or hang the reader.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

namespace navgw::can {

// The DBC limit: the largest production DBCs (a whole vehicle's CANdb++ export) are a few MiB.
inline constexpr std::size_t kMaxDbcFileBytes = std::size_t{64} << 20;  // 64 MiB

// Opens `path` for binary reading into `in`. Returns "" on success, else the reason without the path
// ("is a directory", "cannot open: No such file or directory").
[[nodiscard]] std::string open_input(std::ifstream& in, const std::filesystem::path& path);

struct FileText {
  std::string text;
  std::string error;  // empty on success, else the reason without the path (as open_input's)
  [[nodiscard]] bool ok() const noexcept { return error.empty(); }
};

// The whole of `path`, at most `max_bytes` bytes ("is 70000000 bytes, above the limit of 67108864 bytes"
// for a regular file, "is longer than the limit of 67108864 bytes" for one without a size).
[[nodiscard]] FileText read_file_text(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace navgw::can
