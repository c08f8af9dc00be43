#include "navgw/gateway/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace navgw::gw {
namespace {

constexpr std::size_t kBufferBytes = 64 * 1024;
// Names tried before giving up: a collision of 64 random bits means something else is wrong.
constexpr int kNameAttempts = 16;

std::filesystem::path directory_of(const std::filesystem::path& target) {
  const std::filesystem::path parent = target.parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

[[noreturn]] void fail(int error, const std::string& what) {
  throw std::system_error(error, std::generic_category(), what);
}

// Opens a new ".<name>.<16 hex digits>.tmp" beside `target` and sets `temporary` to its path; or, for a
// target that is a stream (AtomicFile::direct()), opens the target itself and leaves `temporary` empty.
int create_temporary(const std::filesystem::path& target, std::filesystem::path& temporary) {
  thread_local std::mt19937_64 random{std::random_device{}()};
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..") fail(EISDIR, target.string());
  struct stat existing {};
  if (::stat(target.c_str(), &existing) == 0) {
    if (S_ISDIR(existing.st_mode)) fail(EISDIR, target.string());
    if (!S_ISREG(existing.st_mode)) {
      const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd < 0) fail(errno, fmt::format("{}: cannot open for writing", target.string()));
      return fd;
    }
  }
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    temporary = directory_of(target) / fmt::format(".{}.{:016x}.tmp", name, random());
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) fail(errno, fmt::format("{}: cannot create a file beside it", target.string()));
  }
  fail(EEXIST, fmt::format("{}: no free temporary name beside it", target.string()));
}

}  // namespace

AtomicFile::Buffer::Buffer(int fd) : fd_(fd), data_(kBufferBytes) {
  setp(data_.data(), data_.data() + data_.size());
}

bool AtomicFile::Buffer::flush_all() noexcept {
  const char* p = pbase();
  while (p < pptr()) {
    const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
  }
  setp(data_.data(), data_.data() + data_.size());
  return true;
}

AtomicFile::Buffer::int_type AtomicFile::Buffer::overflow(int_type c) {
  if (!flush_all()) return traits_type::eof();
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  *pptr() = traits_type::to_char_type(c);
  pbump(1);
  return c;
}

int AtomicFile::Buffer::sync() {
  return flush_all() ? 0 : -1;
}

AtomicFile::AtomicFile(std::filesystem::path target)
    : target_(std::move(target)),
      fd_(create_temporary(target_, temporary_)),
      buffer_(fd_),
      stream_(&buffer_) {}

AtomicFile::~AtomicFile() {
  discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
  if (!direct()) ::unlink(temporary_.c_str());
}

void AtomicFile::commit() {
  if (fd_ < 0) throw std::logic_error(fmt::format("{}: committed twice", target_.string()));
  const auto failed = [this](const char* step) {
    const int error = errno;
    discard();
    fail(error, fmt::format("{}: {}", target_.string(), step));
  };
  errno = EIO;  // a stream that failed before (badbit) without a system error of its own
  if (!stream_.flush()) failed("write error");
  if (direct()) {
    if (::close(std::exchange(fd_, -1)) != 0) fail(errno, fmt::format("{}: close", target_.string()));
    return;
  }
  if (::fsync(fd_) != 0) failed("fsync");
  const int fd = std::exchange(fd_, -1);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    fail(error, fmt::format("{}: close", target_.string()));
  }
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    fail(error, fmt::format("{}: cannot rename {} onto it", target_.string(), temporary_.string()));
  }
  // The rename is durable only once the directory entry is on disk (fsync(2), "NOTES").
  const std::filesystem::path dir = directory_of(target_);
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) fail(errno, fmt::format("{}: cannot open its directory to sync it", target_.string()));
  const int synced = ::fsync(dir_fd);
  const int error = errno;
  ::close(dir_fd);
  if (synced != 0) fail(error, fmt::format("{}: fsync of its directory", target_.string()));
}

void remove_output(const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::remove(target, ec);
  if (ec) throw std::system_error(ec, fmt::format("{}: cannot remove", target.string()));
  remove_temporaries(target);
}

void remove_temporaries(const std::filesystem::path& target) {
  std::error_code ec;
  const std::string prefix = "." + target.filename().string() + ".";
  std::filesystem::directory_iterator it(directory_of(target), ec);
  if (ec) return;  // no directory: nothing left behind in it
  for (const std::filesystem::directory_entry& entry : it) {
    const std::string name = entry.path().filename().string();
    // ".<name>.<16 hex digits>.tmp", the temporaries' names (create_temporary()).
    if (name.size() == prefix.size() + 16 + 4 && name.starts_with(prefix) && name.ends_with(".tmp")) {
      std::filesystem::remove(entry.path(), ec);
      if (ec) throw std::system_error(ec, fmt::format("{}: cannot remove", entry.path().string()));
    }
  }
}

const std::filesystem::path* input_that_is(const std::filesystem::path& output,
                                           std::span<const std::filesystem::path> inputs) {
  struct stat out {};
  if (::stat(output.c_str(), &out) != 0) return nullptr;
  for (const std::filesystem::path& input : inputs) {
    struct stat in {};
    if (::stat(input.c_str(), &in) == 0 && in.st_dev == out.st_dev && in.st_ino == out.st_ino) return &input;
  }
  return nullptr;
}

void refuse_overwriting_inputs(std::span<const std::filesystem::path> outputs,
                               std::span<const std::filesystem::path> inputs) {
  for (const std::filesystem::path& output : outputs) {
    if (const std::filesystem::path* input = input_that_is(output, inputs))
      throw std::invalid_argument(fmt::format("{} is the input {}: refusing to overwrite an input",
                                              output.string(), input->string()));
  }
}

}  // namespace navgw::gw
