#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/pattern/checker.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"

namespace onlinesurg::pattern {
namespace {
namespace fs = std::filesystem;

class PatternFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("onlinesurg_pattern_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const GeneratorResult g = generate_pattern(
        {.width = 30, .height = 20, .word_size = 5, .min_distance = 4, .seed = 7, .verify = true});
    ASSERT_TRUE(g.ok());
    pattern_ = g.pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  Pattern pattern_;
};

TEST_F(PatternFiles, RoundTripKeepsCellsAndInfo) {
  const fs::path png = dir_ / "p.png";
  write_pattern(png, pattern_);
  EXPECT_TRUE(fs::exists(dir_ / "p.json"));
  const Pattern back = read_pattern(png);
  EXPECT_EQ(cv::countNonZero(back.cells != pattern_.cells), 0);
  EXPECT_EQ(back.info.width, 30);
  EXPECT_EQ(back.info.height, 20);
  EXPECT_EQ(back.info.word_size, 5);
  EXPECT_EQ(back.info.min_distance, 4);
  EXPECT_EQ(back.info.seed, 7U);
  EXPECT_EQ(back.info.achieved_min_distance, pattern_.info.achieved_min_distance);
  EXPECT_GE(back.info.achieved_min_distance, 4);
  EXPECT_EQ(back.info.generator, kGeneratorVersion);
  EXPECT_EQ(cv::countNonZero(read_pattern_cells(png) != pattern_.cells), 0);
}

TEST_F(PatternFiles, SidecarMismatchIsAnInputError) {
  const fs::path png = dir_ / "p.png";
  write_pattern(png, pattern_);
  // Another image under the same sidecar: the checksum catches it.
  cv::Mat other = pattern_.cells.clone();
  other.at<std::uint8_t>(0, 0) ^= 255;
  io::write_image(png, other);
  EXPECT_THROW(static_cast<void>(read_pattern(png)), InputError);
  // Wrong size in the sidecar.
  write_pattern(png, pattern_);
  std::ofstream(dir_ / "p.json")
      << R"({"width": 31, "height": 20, "word_size": 5, "min_distance": 4, "seed": 7, "generator": "x"})";
  EXPECT_THROW(static_cast<void>(read_pattern(png)), InputError);
  std::ofstream(dir_ / "p.json")
      << R"({"width": 30, "height": 20, "word_size": 40, "min_distance": 4, "seed": 7, "generator": "x"})";
  EXPECT_THROW(static_cast<void>(read_pattern(png)), InputError);
  std::ofstream(dir_ / "p.json") << R"({"width": 30, "height": 20})";
  EXPECT_THROW(static_cast<void>(read_pattern(png)), InputError);
  std::ofstream(dir_ / "p.json") << "{not json";
  EXPECT_THROW(static_cast<void>(read_pattern(png)), InputError);
  fs::remove(dir_ / "p.json");
  EXPECT_THROW(static_cast<void>(read_pattern(png)), InputError);
  EXPECT_NO_THROW(static_cast<void>(read_pattern_cells(png)));
}

TEST_F(PatternFiles, NonBinaryOrColourImagesAreRejected) {
  cv::Mat grey = pattern_.cells.clone();
  grey.at<std::uint8_t>(3, 4) = 128;
  io::write_image(dir_ / "grey.png", grey);
  EXPECT_THROW(static_cast<void>(read_pattern_cells(dir_ / "grey.png")), InputError);
  cv::Mat colour;
  cv::cvtColor(pattern_.cells, colour, cv::COLOR_GRAY2BGR);
  io::write_image(dir_ / "colour.png", colour);
  EXPECT_THROW(static_cast<void>(read_pattern_cells(dir_ / "colour.png")), InputError);
  std::ofstream(dir_ / "junk.png") << "not a png";
  EXPECT_THROW(static_cast<void>(read_pattern_cells(dir_ / "junk.png")), InputError);
  EXPECT_THROW(static_cast<void>(read_pattern_cells(dir_ / "missing.png")), InputError);
  Pattern bad = pattern_;
  bad.cells = grey;
  EXPECT_THROW(write_pattern(dir_ / "bad.png", bad), InvalidArgument);
  bad = pattern_;
  bad.info.width = 29;
  EXPECT_THROW(write_pattern(dir_ / "bad.png", bad), InvalidArgument);
  EXPECT_THROW(write_pattern(dir_ / "bad.jpg", pattern_), InvalidArgument);
}

TEST(DefaultPattern, ShippedPatternIs125With7x7WordsAndDistance8) {
  const Pattern p = read_pattern(fs::path(ONLINESURG_DATA_DIR) / "pattern" / "pattern_125_7_8.png");
  EXPECT_EQ(p.cells.cols, 125);
  EXPECT_EQ(p.cells.rows, 125);
  EXPECT_EQ(p.info.word_size, 7);
  EXPECT_EQ(p.info.min_distance, 8);
  EXPECT_EQ(p.info.seed, 1U);
  const CheckResult c = check_pattern(p.cells, {.word_size = 7});
  EXPECT_EQ(c.windows, 14161U);
  EXPECT_TRUE(c.unique);
  EXPECT_GE(c.min_distance, 8);
  EXPECT_EQ(c.min_distance, p.info.achieved_min_distance);
  // It is what the generator makes for these parameters today.
  const GeneratorResult g =
      generate_pattern({.width = 125, .height = 125, .word_size = 7, .min_distance = 8, .seed = 1});
  EXPECT_EQ(cv::countNonZero(g.pattern.cells != p.cells), 0);
}

TEST(DefaultPattern, ShippedDistance14PatternIsThePseudoRandomArray) {
  const Pattern p =
      read_pattern(fs::path(ONLINESURG_DATA_DIR) / "pattern" / "pattern_125_7_14.png");
  EXPECT_EQ(p.info.word_size, 7);
  EXPECT_EQ(p.info.min_distance, 14);
  EXPECT_EQ(p.info.generator, kPseudoRandomArrayVersion);
  const CheckResult c = check_pattern(p.cells, {.word_size = 7});
  EXPECT_EQ(c.windows, 14161U);
  EXPECT_TRUE(c.unique);
  EXPECT_EQ(c.min_distance, 14);
  EXPECT_EQ(p.info.achieved_min_distance, 14);
  GeneratorOptions o{.width = 125, .height = 125, .word_size = 7, .min_distance = 14, .seed = 1};
  o.method = GeneratorMethod::kPseudoRandomArray;
  EXPECT_EQ(cv::countNonZero(generate_pattern(o).pattern.cells != p.cells), 0);
}

}  // namespace
}  // namespace onlinesurg::pattern
