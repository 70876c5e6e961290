#pragma once
// A fresh temporary folder per test, removed afterwards.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <string>

namespace onlinesurg::testing {

inline std::filesystem::path make_temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("onlinesurg-" + std::string(info->test_suite_name()) + "-" + info->name() +
                    "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace onlinesurg::testing
