#include "navgw/can/file_input.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

std::filesystem::path test_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(FileInput, ReadsAFileUpToTheLimit) {
  const std::filesystem::path file = test_dir("file_input_limit") / "ten.txt";
  std::ofstream(file) << "0123456789";
  const FileText exact = read_file_text(file, 10);
  EXPECT_TRUE(exact.ok()) << exact.error;
  EXPECT_EQ(exact.text, "0123456789");
  // One byte above the limit: refused from the size, before reading.
  const FileText over = read_file_text(file, 9);
  EXPECT_EQ(over.error, "is 10 bytes, above the limit of 9 bytes");
  EXPECT_TRUE(over.text.empty());
}

TEST(FileInput, AFileWithoutASizeStopsOneByteAfterTheLimit) {
  // /dev/zero never ends: without the bound the reader would fill memory.
  const FileText zero = read_file_text("/dev/zero", 1000);
  EXPECT_EQ(zero.error, "is longer than the limit of 1000 bytes");
  EXPECT_TRUE(zero.text.empty());
  // A FIFO has no size either; its writer gives fewer bytes than the limit, which are read whole.
  const std::filesystem::path fifo = test_dir("file_input_fifo") / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { std::ofstream(fifo) << "BO_"; });
  const FileText short_fifo = read_file_text(fifo, 1000);
  writer.join();
  EXPECT_TRUE(short_fifo.ok()) << short_fifo.error;
  EXPECT_EQ(short_fifo.text, "BO_");
}

TEST(FileInput, ADirectoryOrAMissingFileIsAnErrorNotAnEmptyInput) {
  const std::filesystem::path dir = test_dir("file_input_dir");
  EXPECT_EQ(read_file_text(dir, 1000).error, "is a directory");
  std::ifstream in;
  EXPECT_EQ(open_input(in, dir), "is a directory");
  EXPECT_EQ(open_input(in, dir / "missing.log"), "cannot open: No such file or directory");
  EXPECT_EQ(open_input(in, "/dev/null"), "");
}

TEST(FileInput, LoadDbcRefusesADirectoryAndDevZeroQuickly) {
  const std::filesystem::path dir = test_dir("file_input_dbc_dir");
  const DbcParseResult from_dir = load_dbc(dir);
  ASSERT_EQ(from_dir.errors.size(), 1U);
  EXPECT_EQ(from_dir.errors[0].to_string(), dir.string() + ": error: cannot read the file: is a directory");
  // /dev/zero: at most 64 MiB + 1 bytes are read, then the error (well under a second).
  const auto start = std::chrono::steady_clock::now();
  const DbcParseResult zero = load_dbc("/dev/zero");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(zero.errors.size(), 1U);
  EXPECT_EQ(zero.errors[0].to_string(),
            "/dev/zero: error: cannot read the file: is longer than the limit of 67108864 bytes");
  EXPECT_LT(seconds, 10.0);
}

}  // namespace
}  // namespace navgw::can
