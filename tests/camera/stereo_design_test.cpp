#include "onlinesurg/camera/stereo_design.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "onlinesurg/camera/stereo_rig.hpp"

namespace onlinesurg::camera {
namespace {

// The defaults are the dissertation's Table 3.1 grid: f = 125 px (ERRATA), four baselines, six
// distances; its first row at 1.2 mm reads 75, 38, 25, 19, 15, 10 px (f·b/z rounded).
TEST(StereoDesignOptions, DefaultsAreTheGridOfTable31) {
  const StereoDesignOptions o;
  EXPECT_EQ(o.focal_px, 125.0);
  EXPECT_EQ(o.baselines_mm, (std::vector<double>{1.2, 1.5, 2.0, 3.0}));
  EXPECT_EQ(o.distances_mm, (std::vector<double>{2, 4, 6, 8, 10, 15}));
  const DisparityTable table = disparity_table(o.focal_px, o.baselines_mm, o.distances_mm);
  EXPECT_EQ(table.rounded[0], (std::vector<long>{75, 38, 25, 19, 15, 10}));
}

TEST(StereoDesignOptions, RefusesEachFieldOutOfRangeNamingIt) {
  const auto reason = [](const StereoDesignOptions& o) {
    std::string why;
    EXPECT_FALSE(o.is_valid(&why));
    return why;
  };
  StereoDesignOptions o;
  o.focal_px = 0.0;
  EXPECT_NE(reason(o).find("focal_px"), std::string::npos);
  o = {};
  o.baselines_mm = {1.2, -1.0};
  EXPECT_NE(reason(o).find("baselines_mm"), std::string::npos);
  o = {};
  o.distances_mm = {NAN};
  EXPECT_NE(reason(o).find("distances_mm"), std::string::npos);
  o = {};
  o.disparity_error_px = 0.0;
  EXPECT_NE(reason(o).find("disparity_error_px"), std::string::npos);
  o = {};
  o.field_of_view_deg = 180.0;
  EXPECT_NE(reason(o).find("field_of_view_deg"), std::string::npos);
  o.field_of_view_deg = 179.0;
  EXPECT_TRUE(o.is_valid(nullptr));
}

}  // namespace
}  // namespace onlinesurg::camera
