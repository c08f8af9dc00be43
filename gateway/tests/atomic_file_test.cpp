// AtomicFile: a file appears under its name complete or not at all; outputs that are inputs are found.
#include "navgw/gateway/atomic_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "test_files.hpp"

namespace navgw::gw {
namespace {

using test::names_in;
using test::slurp;
using test::test_dir;

TEST(AtomicFile, CommitPutsTheWholeFileUnderItsNameAndLeavesNothingElse) {
  const std::filesystem::path dir = test_dir("atomic_commit");
  std::ofstream(dir / "out.txt") << "old\n";
  {
    AtomicFile f(dir / "out.txt");
    // GIVEN more than one buffer's worth of data being written
    const std::string line(999, 'x');
    for (int i = 0; i < 200; ++i)
      f.stream() << line << '\n';
    // THEN until the commit the target is the old file, the data are in a temporary beside it
    EXPECT_EQ(slurp(dir / "out.txt"), "old\n");
    EXPECT_EQ(f.temporary().parent_path(), dir);
    EXPECT_EQ(names_in(dir).size(), 2U);
    f.commit();
  }
  // AND after it the target is the new file, whole, and the temporary is gone
  EXPECT_EQ(std::filesystem::file_size(dir / "out.txt"), 200U * 1000U);
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, WithoutCommitTheTargetStaysAsItWas) {
  const std::filesystem::path dir = test_dir("atomic_discard");
  std::ofstream(dir / "out.txt") << "old\n";
  try {
    AtomicFile f(dir / "out.txt");
    f.stream() << "half a file";
    throw std::runtime_error("an error half-way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(slurp(dir / "out.txt"), "old\n");
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"out.txt"});
  // AND a new name that was never committed does not appear at all
  { AtomicFile f(dir / "new.txt"); }
  EXPECT_FALSE(std::filesystem::exists(dir / "new.txt"));
}

TEST(AtomicFile, ASymbolicLinkAtTheTargetIsReplacedNotFollowed) {
  const std::filesystem::path dir = test_dir("atomic_symlink");
  std::ofstream(dir / "precious.txt") << "keep me\n";
  std::filesystem::create_symlink(dir / "precious.txt", dir / "out.txt");
  {
    AtomicFile f(dir / "out.txt");
    f.stream() << "new\n";
    f.commit();
  }
  EXPECT_EQ(slurp(dir / "precious.txt"), "keep me\n");
  EXPECT_FALSE(std::filesystem::is_symlink(dir / "out.txt"));
  EXPECT_EQ(slurp(dir / "out.txt"), "new\n");
}

TEST(AtomicFile, AMissingDirectoryIsAnErrorNamingTheTarget) {
  const std::filesystem::path dir = test_dir("atomic_missing");
  try {
    AtomicFile f(dir / "no_such_dir" / "out.txt");
    FAIL() << "created a file in a missing directory";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "no_such_dir" / "out.txt").string()), std::string::npos)
        << e.what();
    EXPECT_EQ(e.code(), std::errc::no_such_file_or_directory);
  }
}

TEST(AtomicFile, AStreamTargetIsWrittenDirectlyAndADirectoryIsAnError) {
  // GIVEN /dev/null, reached through a symbolic link as /dev/stdout would be
  const std::filesystem::path dir = test_dir("atomic_stream");
  std::filesystem::create_symlink("/dev/null", dir / "sink");
  {
    AtomicFile f(dir / "sink");
    EXPECT_TRUE(f.direct());
    f.stream() << "discarded\n";
    f.commit();
  }
  // THEN the link and the device stay what they were, and nothing else appears
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "sink"));
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"sink"});
  // AND a directory is no output
  try {
    AtomicFile f(dir);
    FAIL() << "a directory accepted as an output";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code(), std::errc::is_a_directory);
  }
}

TEST(RemoveOutput, RemovesTheFileAndTheTemporariesAKilledWriterLeftButNothingElse) {
  const std::filesystem::path dir = test_dir("atomic_remove");
  for (const char* name : {"out.txt", ".out.txt.0123456789abcdef.tmp", ".out.txt.notmine.tmp", "out.txt.bak",
                           ".other.txt.0123456789abcdef.tmp"})
    std::ofstream(dir / name) << "x";
  remove_output(dir / "out.txt");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{".other.txt.0123456789abcdef.tmp",
                                                     ".out.txt.notmine.tmp", "out.txt.bak"}));
  // AND removing what is not there is not an error
  EXPECT_NO_THROW(remove_output(dir / "out.txt"));
}

TEST(InputThatIs, ComparesFilesNotNames) {
  const std::filesystem::path dir = test_dir("atomic_same_file");
  std::filesystem::create_directories(dir / "sub");
  std::ofstream(dir / "a.log") << "same content";
  std::ofstream(dir / "b.log") << "same content";
  std::filesystem::create_hard_link(dir / "a.log", dir / "hard.log");
  std::filesystem::create_symlink(dir / "a.log", dir / "soft.log");
  const std::vector<std::filesystem::path> inputs{dir / "b.log", dir / "sub" / ".." / "a.log"};
  // The same file under another spelling, a hard link, a symbolic link: found, the input as given.
  for (const char* name : {"a.log", "hard.log", "soft.log"}) {
    const std::filesystem::path* input = input_that_is(dir / name, inputs);
    ASSERT_NE(input, nullptr) << name;
    EXPECT_EQ(*input, inputs[1]) << name;
  }
  // Another file with the same content, and a name that does not exist, are not inputs.
  EXPECT_EQ(input_that_is(dir / "c.log", inputs), nullptr);
  const std::vector<std::filesystem::path> others{dir / "b.log"};
  EXPECT_EQ(input_that_is(dir / "a.log", others), nullptr);
  // AND the refusal names both
  try {
    const std::vector<std::filesystem::path> outputs{dir / "c.log", dir / "hard.log"};
    refuse_overwriting_inputs(outputs, inputs);
    FAIL() << "an input accepted as an output";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hard.log is the input"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("a.log: refusing to overwrite an input"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace navgw::gw
