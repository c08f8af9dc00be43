#include "navgw/can/file_input.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <system_error>

namespace navgw::can {

std::string open_input(std::ifstream& in, const std::filesystem::path& path) {
  // A directory opens (open(2) allows O_RDONLY on one) and then reads as an empty file: refuse it first.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return "is a directory";
  errno = 0;
  in.open(path, std::ios::binary);
  if (in.is_open()) return {};
  const int error = errno;
  return "cannot open: " + (error != 0 ? std::generic_category().message(error) : std::string("unreadable"));
}

FileText read_file_text(const std::filesystem::path& path, std::size_t max_bytes) {
  FileText out;
  std::ifstream in;
  out.error = open_input(in, path);
  if (!out.ok()) return out;
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_regular_file(status)) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > max_bytes) {
      out.error =
          "is " + std::to_string(size) + " bytes, above the limit of " + std::to_string(max_bytes) + " bytes";
      return out;
    }
    if (!ec) out.text.reserve(static_cast<std::size_t>(size));
  }
  // Whatever the size said (the file may grow, or have none), read at most max_bytes + 1 bytes.
  constexpr std::size_t kChunk = 64 * 1024;
  std::string chunk(kChunk, '\0');
  while (in) {
    const std::size_t want = std::min(kChunk, max_bytes + 1 - out.text.size());
    in.read(chunk.data(), static_cast<std::streamsize>(want));
    out.text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (out.text.size() > max_bytes) {
      out.text.clear();
      out.error = "is longer than the limit of " + std::to_string(max_bytes) + " bytes";
      return out;
    }
  }
  if (in.bad()) {
    out.text.clear();
    out.error = "cannot read";
  }
  return out;
}

}  // namespace navgw::can
