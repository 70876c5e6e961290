#include <gtest/gtest.h>
#include <filesystem>
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/stereo.hpp"
using namespace onlinesurg;
using namespace onlinesurg::stereo;
TEST(Scratch, Middlebury) {
  const std::filesystem::path root = std::filesystem::path(ONLINESURG_SHARED_DATA_DIR) / "middlebury";
  struct S { const char* n; const char* l; const char* r; double scale; int labels; };
  for (S s : {S{"tsukuba", "left.png", "right.png", 16, 16}, S{"venus", "left.ppm", "right.ppm", 8, 20}}) {
    auto dir = root / s.n;
    if (!std::filesystem::exists(dir)) GTEST_SKIP();
    StereoInput in{io::read_image(dir / s.l, io::ImageMode::kColor), io::read_image(dir / s.r, io::ImageMode::kColor), {}};
    cv::Mat gt = scaled_ground_truth(io::read_image(dir / "gt.pgm", io::ImageMode::kGray), s.scale);
    for (std::string opt : {"bp", "gc"}) {
      StereoOptions o;
      o.cost.num_disparities = s.labels;
      o.optimizer = parse_optimizer_type(opt);
      if (getenv("LAMBDA")) o.smoothness.lambda = atoi(getenv("LAMBDA"));
      if (getenv("TRUNC")) o.smoothness.truncation = atoi(getenv("TRUNC"));
      if (getenv("CT")) o.cost.truncation = atoi(getenv("CT"));
      if (getenv("EF")) o.smoothness.edge_factor = atof(getenv("EF"));
      if (getenv("ET")) o.smoothness.edge_threshold = atoi(getenv("ET"));
      if (getenv("NOLR")) o.refinement.left_right_check = false;
      auto r = compute_disparity(in, o);
      auto m = evaluate_disparity(r.disparity, gt);
      auto mr = evaluate_disparity(r.raw_disparity, gt);
      printf("%s %s bad %.2f%% (raw %.2f%%) rms %.2f  E=%.0f t=%.3fs\n", s.n, opt.c_str(), m.bad_percent, mr.bad_percent, m.rms, r.energy, r.seconds);
    }
  }
}
