#pragma once
/// The two Middlebury 2001 scenes the stereo tests and benchmarks score against (Scharstein &
/// Szeliski 2002), read from shared_data_dir()/middlebury/<scene>/ with their ground truth.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>

#include "onlinesurg/io/image.hpp"
#include "onlinesurg/stereo/metrics.hpp"
#include "onlinesurg/testing/data.hpp"

namespace onlinesurg::testing {

struct MiddleburyScene {
  const char* name;
  const char* left;   ///< file name of the left (reference) image
  const char* right;  ///< file name of the right image
  double scale;       ///< gt.pgm grey value per px of disparity
  int labels;         ///< disparity labels the scene needs
};

inline constexpr MiddleburyScene kTsukuba{"tsukuba", "left.png", "right.png", 16, 16};
inline constexpr MiddleburyScene kVenus{"venus", "left.ppm", "right.ppm", 8, 20};
inline constexpr MiddleburyScene kMiddleburyScenes[] = {kTsukuba, kVenus};

/// A scene's colour pair and its ground truth in px (NaN = unknown).
struct MiddleburyPair {
  cv::Mat left, right, ground_truth;
};

[[nodiscard]] inline std::filesystem::path middlebury_dir(const MiddleburyScene& scene) {
  return shared_data_dir() / "middlebury" / scene.name;
}

/// The scene's images, or nullopt when the shared data are absent (callers skip).
[[nodiscard]] inline std::optional<MiddleburyPair> load_middlebury(const MiddleburyScene& scene) {
  const std::filesystem::path dir = middlebury_dir(scene);
  if (!std::filesystem::exists(dir / "gt.pgm")) return std::nullopt;
  return MiddleburyPair{io::read_image(dir / scene.left, io::ImageMode::kColor),
                        io::read_image(dir / scene.right, io::ImageMode::kColor),
                        stereo::scaled_ground_truth(
                            io::read_image(dir / "gt.pgm", io::ImageMode::kGray), scene.scale)};
}

}  // namespace onlinesurg::testing
