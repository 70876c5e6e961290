#include "onlinesurg/io/file.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "onlinesurg/core/error.hpp"
#include "temp_dir.hpp"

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

}  // namespace
}  // namespace onlinesurg::io
