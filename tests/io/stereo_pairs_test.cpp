#include "onlinesurg/io/stereo_pairs.hpp"

#include <gtest/gtest.h>

#include <string_view>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  write_file_atomic(p, std::string_view("x"));
}

TEST(StereoPairs, BothLayoutsSortedByNameWithOptionalGroundTruth) {
  const testing::TempDir dir;
  const fs::path d = dir.path();
  touch(d / "b_left.png");
  touch(d / "b_right.ppm");
  touch(d / "b_gt.pfm");  // not an image extension: no ground truth image
  touch(d / "a" / "left.tif");
  touch(d / "a" / "right.tif");
  touch(d / "a" / "gt.png");
  touch(d / "c_left.png");  // no right: skipped
  touch(d / "empty" / "left.png");
  const auto pairs = discover_stereo_pairs(d);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].name, "a");
  EXPECT_EQ(pairs[0].left, d / "a" / "left.tif");
  EXPECT_EQ(pairs[0].gt, d / "a" / "gt.png");
  EXPECT_EQ(pairs[0].gt_scale, d / "a" / "gt_scale.txt");
  EXPECT_EQ(pairs[1].name, "b");
  EXPECT_EQ(pairs[1].right, d / "b_right.ppm");
  EXPECT_TRUE(pairs[1].gt.empty());
  EXPECT_EQ(pairs[1].gt_scale, d / "b_gt_scale.txt");
}

TEST(StereoPairs, FirstExtensionInOrderWins) {
  const testing::TempDir dir;
  touch(dir.path() / "x.jpg");
  touch(dir.path() / "x.pgm");
  EXPECT_EQ(find_image_with_stem(dir.path(), "x"), dir.path() / "x.pgm");
  EXPECT_TRUE(find_image_with_stem(dir.path(), "y").empty());
}

TEST(StereoPairs, NoPairOrNoFolderIsAnInputErrorNamingTheFolder) {
  const testing::TempDir dir;
  touch(dir.path() / "only_left.png");
  for (const fs::path& folder : {dir.path(), dir.path() / "missing"}) {
    try {
      (void)discover_stereo_pairs(folder);
      ADD_FAILURE() << "accepted " << folder;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(folder.string()), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace onlinesurg::io
