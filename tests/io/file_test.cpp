#include "onlinesurg/io/file.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <fstream>
#include <string>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

TEST(WriteFileAtomic, WritesAndLeavesNoTemporaryFile) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "out.txt", std::string_view("hello\n"));
  EXPECT_EQ(read_file(dir / "out.txt"), "hello\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(WriteFileAtomic, FailedWriteKeepsTheOldFile) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "out.txt", std::string_view("old"));
  EXPECT_THROW(write_file_atomic(dir / "out.txt",
                                 [](std::ostream& out) {
                                   out << "partial";
                                   throw std::runtime_error("interrupted");
                                 }),
               std::runtime_error);
  EXPECT_EQ(read_file(dir / "out.txt"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(WriteFileAtomic, MissingFolderIsAnIoError) {
  const fs::path dir = testing::make_temp_dir();
  EXPECT_THROW(write_file_atomic(dir / "no" / "such" / "out.txt", std::string_view("x")), IoError);
}

TEST(WriteFileAtomic, NamesOf230To255BytesWork) {
  const fs::path dir = testing::make_temp_dir();
  for (const std::size_t length : {230u, 250u, 255u}) {
    const std::string name = std::string(length - 4, 'n') + ".png";
    ASSERT_EQ(name.size(), length);
    write_file_atomic(dir / name, std::string_view("x"));
    EXPECT_EQ(read_file(dir / name), "x") << length;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 3);
}

/// The pid of a process that has exited (a "killed run").
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

void touch(const fs::path& path) { std::ofstream(path) << "partial"; }

TEST(WriteFileAtomic, RemovesLeftoverTemporaryFilesOfKilledRuns) {
  const fs::path dir = testing::make_temp_dir();
  const std::string pid = std::to_string(dead_pid());
  const fs::path current = dir / (".onlinesurg-0123456789abcdef-" + pid + "-0badf00d.tmp");
  const fs::path legacy = dir / (".out.txt.tmp" + pid + "-12345");
  const fs::path live = dir / ".onlinesurg-0123456789abcdef-1-0badf00d.tmp";  // pid 1 runs
  const fs::path user = dir / ".notes.tmp";  // not a temporary file of ours
  for (const auto& p : {current, legacy, live, user}) touch(p);
  write_file_atomic(dir / "other.txt", std::string_view("x"));
  EXPECT_FALSE(fs::exists(current));
  EXPECT_FALSE(fs::exists(legacy));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(user));
  EXPECT_EQ(read_file(dir / "other.txt"), "x");
}

TEST(ListFolder, SortedEntriesAndInputErrorsNamingTheFolder) {
  const fs::path dir = testing::make_temp_dir();
  touch(dir / "b.csv");
  touch(dir / "a.csv");
  const auto entries = list_folder(dir);
  ASSERT_EQ(entries.size(), 2U);
  EXPECT_EQ(entries[0].path().filename(), "a.csv");
  const auto refused = [](const fs::path& path, const std::string& reason) {
    try {
      (void)list_folder(path);
      ADD_FAILURE() << "expected InputError for " << path;
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), path.string());
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  refused(dir / "missing", "no such folder");
  refused(dir / "a.csv", "not a folder");
}

TEST(ReadFile, MissingFileNamesThePath) {
  try {
    (void)read_file("/nonexistent/onlinesurg.txt");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "/nonexistent/onlinesurg.txt");
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
}

TEST(CheckNotSameFile, RefusesToOverwriteAnInput) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "in.csv", std::string_view("1,2\n"));
  EXPECT_THROW(check_not_same_file(dir / "in.csv", dir / "." / "in.csv"), InvalidArgument);
  EXPECT_NO_THROW(check_not_same_file(dir / "in.csv", dir / "out.csv"));
}

// Hostile input (issue 14): each of these crashed, hung, wrapped a value or gave a message without
// the file before its fix; now each is an InputError naming the file.
using namespace test;  // helpers of hostile.hpp

TEST(ReadFile, RefusesDevicesInsteadOfReadingForever) {
  const std::string message = input_error([] { (void)read_file("/dev/zero"); });
  EXPECT_NE(message.find("/dev/zero"), std::string::npos);
  EXPECT_NE(message.find("not a regular file"), std::string::npos);
}

TEST(ReadFile, RefusesFilesAboveMaxFileBytesNamingTheLimit) {
  const fs::path file = write(testing::make_temp_dir(), "big.csv", std::string(100, '1'));
  const ScopedLimits limits({.max_file_bytes = 99});
  const std::string message = input_error([&] { (void)read_file(file); });
  EXPECT_NE(message.find("big.csv"), std::string::npos);
  EXPECT_NE(message.find("max_file_bytes = 99"), std::string::npos);
}

}  // namespace
}  // namespace onlinesurg::io
