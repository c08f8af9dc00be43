// A file that appears under its name complete or not at all: every output navgw writes (the state file,
// the files of `navgw replay`, `log merge`, `log encode-csv`, `log evaluate`, `navgw ins --out`).
//
// The data go to a temporary file beside the target, ".<name>.<random>.tmp" in the same directory (so
// that the rename stays on one file system), created with O_CREAT | O_EXCL | O_NOFOLLOW: a name that
// exists, also as a symbolic link, is never opened, never truncated and never followed. commit() flushes,
// fsync(2)s the file, renames it onto the target (rename(2) replaces the target atomically, a symbolic
// link at the target itself rather than what it points to) and fsyncs the directory, so that after a
// crash or a power loss the target is either the old file or the new one, whole. Without commit() the
// destructor removes the temporary file: an error or an exception half-way leaves the target as it was.
// A process killed outright (SIGKILL, power loss) leaves at most the temporary file behind;
// remove_temporaries() clears those.
// A target that exists and is a stream rather than a regular file (/dev/null, a FIFO, a terminal, also
// through a symbolic link such as /dev/stdout) cannot be replaced and must not be: it is written directly
// (direct()), and commit() only flushes and closes it. A directory at the target is an error.
#pragma once

#include <filesystem>
#include <ostream>
#include <span>
#include <streambuf>
#include <vector>

namespace navgw::gw {

class AtomicFile {
 public:
  // Creates the temporary file in target's directory (which must exist), or opens a stream target.
  // Throws std::system_error naming the target when it cannot.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  AtomicFile(AtomicFile&&) = delete;
  AtomicFile& operator=(AtomicFile&&) = delete;

  // The stream to write to; its state reports write errors (badbit), as a std::ofstream's does.
  [[nodiscard]] std::ostream& stream() noexcept { return stream_; }

  // Flush + fsync + rename onto the target + fsync of the directory. Throws std::system_error naming the
  // target on any failure (then the target is unchanged and the temporary file removed). Call once.
  void commit();

  [[nodiscard]] const std::filesystem::path& target() const noexcept { return target_; }
  [[nodiscard]] const std::filesystem::path& temporary() const noexcept { return temporary_; }
  [[nodiscard]] bool direct() const noexcept { return temporary_.empty(); }

 private:
  // An output buffer over the file descriptor (write(2) in 64 KiB blocks, EINTR retried).
  class Buffer : public std::streambuf {
   public:
    explicit Buffer(int fd);
    [[nodiscard]] bool flush_all() noexcept;

   protected:
    int_type overflow(int_type c) override;
    int sync() override;

   private:
    int fd_;
    std::vector<char> data_;
  };

  void discard() noexcept;

  std::filesystem::path target_;
  std::filesystem::path temporary_;
  int fd_ = -1;
  Buffer buffer_;
  std::ostream stream_;
};

// Removes the temporary files AtomicFile left beside `target` when a process writing it was killed.
// Throws std::system_error naming the file that could not be removed.
void remove_temporaries(const std::filesystem::path& target);
// Removes `target` and its temporaries (remove_temporaries()). Missing files are not an error.
void remove_output(const std::filesystem::path& target);

// The first of `inputs` that is the same file as `output` (same device and inode: also through another
// name, a hard link or a symbolic link), or nullptr. Names that do not exist match nothing.
[[nodiscard]] const std::filesystem::path* input_that_is(const std::filesystem::path& output,
                                                         std::span<const std::filesystem::path> inputs);

// Throws std::invalid_argument "OUTPUT is the input INPUT: refusing to overwrite an input" if any of
// `outputs` is one of `inputs` (input_that_is()).
void refuse_overwriting_inputs(std::span<const std::filesystem::path> outputs,
                               std::span<const std::filesystem::path> inputs);

}  // namespace navgw::gw
