#include "onlinesurg/sim/output.hpp"

#include <cmath>
#include <limits>
#include <opencv2/core/eigen.hpp>

#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/yaml.hpp"

namespace onlinesurg::sim {

cv::Mat cell_map_picture(const cv::Mat& pattern_coords, int pattern_cols, int pattern_rows) {
  check_argument(pattern_coords.type() == CV_32FC2,
                 "cell_map_picture: expected CV_32FC2 pattern coordinates");
  check_argument(pattern_cols > 0 && pattern_rows > 0,
                 "cell_map_picture: pattern size must be positive");
  cv::Mat picture(pattern_coords.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int r = 0; r < pattern_coords.rows; ++r) {
    for (int c = 0; c < pattern_coords.cols; ++c) {
      const cv::Vec2f p = pattern_coords.at<cv::Vec2f>(r, c);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
      const auto scale = [](double v, int n) {
        return static_cast<std::uint8_t>(std::clamp(40.0 + 215.0 * (v + 0.5) / n, 0.0, 255.0));
      };
      picture.at<cv::Vec3b>(r, c) =
          cv::Vec3b(96, scale(p[1], pattern_rows), scale(p[0], pattern_cols));
    }
  }
  return picture;
}

namespace {
cv::Mat cells_pfm(const ViewImages& view) {
  cv::Mat out(view.cells.size(), CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const int cell = view.cells.at<int>(r, c);
      const cv::Vec2f p = view.pattern_coords.at<cv::Vec2f>(r, c);
      out.at<cv::Vec3f>(r, c) =
          cell < 0 ? cv::Vec3f(nan, nan, nan) : cv::Vec3f(p[0], p[1], static_cast<float>(cell));
    }
  }
  return out;
}

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}
}  // namespace

std::vector<std::filesystem::path> write_stereo_frame(const std::filesystem::path& folder,
                                                      const StereoFrame& frame,
                                                      const camera::StereoRig& true_rig,
                                                      const camera::StereoRig& handed_rig,
                                                      const Projector* projector) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw IoError("cannot create output folder '" + folder.string() + "': " + ec.message());
  std::vector<std::filesystem::path> written;
  const auto put = [&](const std::string& name, const auto& write) {
    const std::filesystem::path path = folder / name;
    write(path);
    written.push_back(path);
  };
  put("left.png", [&](const auto& p) { io::write_image(p, frame.left.image); });
  put("right.png", [&](const auto& p) { io::write_image(p, frame.right.image); });
  put("depth_left.pfm", [&](const auto& p) { io::write_pfm(p, frame.left.depth); });
  put("depth_right.pfm", [&](const auto& p) { io::write_pfm(p, frame.right.depth); });
  put("disparity.pfm", [&](const auto& p) { io::write_pfm(p, frame.disparity); });
  put("disparity.png", [&](const auto& p) {
    io::write_image(p, io::colorize_with_legend(frame.disparity, "disparity [px]"));
  });
  put("visible_right.png", [&](const auto& p) { io::write_image(p, frame.visible_right); });
  if (projector != nullptr) {
    put("cells_left.pfm", [&](const auto& p) { io::write_pfm(p, cells_pfm(frame.left)); });
    put("cells_right.pfm", [&](const auto& p) { io::write_pfm(p, cells_pfm(frame.right)); });
    const int pc = projector->pattern().cols;
    const int pr = projector->pattern().rows;
    put("cells_left.png", [&](const auto& p) {
      io::write_image(p, cell_map_picture(frame.left.pattern_coords, pc, pr));
    });
    put("cells_right.png", [&](const auto& p) {
      io::write_image(p, cell_map_picture(frame.right.pattern_coords, pc, pr));
    });
    put("pattern.png", [&](const auto& p) { io::write_image(p, projector->pattern()); });
  }
  put("calibration_true.yaml", [&](const auto& p) { camera::write_stereo_rig(p, true_rig); });
  put("calibration.yaml", [&](const auto& p) { camera::write_stereo_rig(p, handed_rig); });
  put("rectification.yaml", [&](const auto& p) {
    const Rectification& r = frame.rectification;
    io::write_storage(p, [&](cv::FileStorage& fs) {
      fs << "image_width" << r.width << "image_height" << r.height;
      fs << "R1" << to_cv(r.R_rect_left) << "R2" << to_cv(r.R_rect_right);
      fs << "P1" << to_cv(r.P1()) << "P2" << to_cv(r.P2()) << "Q" << to_cv(r.Q());
      fs << "baseline_mm" << r.baseline_mm;
    });
  });
  return written;
}

}  // namespace onlinesurg::sim
