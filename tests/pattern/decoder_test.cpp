#include <gtest/gtest.h>

#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/decoder.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/testing/pattern_view.hpp"

namespace onlinesurg::pattern {
namespace {

const Pattern& test_pattern() {
  static const Pattern p = [] {
    const GeneratorResult g =
        generate_pattern({.width = 64, .height = 56, .word_size = 7, .min_distance = 8, .seed = 4});
    EXPECT_TRUE(g.ok());
    return g.pattern;
  }();
  return p;
}

// The pattern as a camera sees it (onlinesurg/testing/pattern_view.hpp); noise as a fraction of
// the grey range.
cv::Mat render(const cv::Mat& cells, double blur_sigma = 0.0, double noise = 0.0,
               double angle_deg = 0.0) {
  return testing::camera_view(cells, blur_sigma, noise * 255.0, angle_deg, 5);
}

// Every kept window must name the pattern cell that is really there (identity geometry).
std::size_t wrong_windows(const DecodeResult& r) {
  std::size_t wrong = 0;
  for (const DecodedWindow& w : r.windows) wrong += (w.cell != w.grid) ? 1U : 0U;
  return wrong;
}

TEST(PatternDecoder, ExactPatternImageDecodesEveryWindow) {
  const Pattern& p = test_pattern();
  const DecodeResult r = decode(p.cells, p, {.alpha = 1.0});
  EXPECT_EQ(r.windows_total, 58U * 50U);
  EXPECT_EQ(r.windows_matched, r.windows_total);
  EXPECT_EQ(r.windows_decoded, r.windows_total);
  EXPECT_EQ(wrong_windows(r), 0U);
  EXPECT_EQ(r.correction_radius, 3);
  for (const DecodedWindow& w : r.windows) {
    EXPECT_EQ(w.distance, 0);
    EXPECT_FLOAT_EQ(w.confidence, 1.0F);
  }
  // Per-pixel map: window centres carry their own cell, the border ring of n/2 cells is invalid.
  EXPECT_EQ(r.cells.at<cv::Vec2i>(3, 3), cv::Vec2i(3, 3));
  EXPECT_EQ(r.cells.at<cv::Vec2i>(20, 40), cv::Vec2i(40, 20));
  EXPECT_EQ(r.cells.at<cv::Vec2i>(0, 0), cv::Vec2i(-1, -1));
  EXPECT_EQ(r.confidence.at<float>(0, 0), 0.0F);
}

TEST(PatternDecoder, CameraResolutionImageAtHalfAlphaDecodesEveryWindow) {
  const Pattern& p = test_pattern();
  const cv::Mat image = render(p.cells);
  const DecodeResult r = decode(image, p, {.alpha = 0.5});
  EXPECT_EQ(r.windows_decoded, r.windows_total);
  EXPECT_EQ(wrong_windows(r), 0U);
  ASSERT_EQ(r.cells.size(), image.size());
  for (int v = 6; v < image.rows - 6; v += 5) {
    for (int u = 6; u < image.cols - 6; u += 3) {
      EXPECT_EQ(r.cells.at<cv::Vec2i>(v, u), cv::Vec2i(u / 2, v / 2)) << u << "," << v;
    }
  }
  const DecodedWindow& w = r.windows.front();
  EXPECT_NEAR(w.image_px.x, 2.0 * w.grid.x + 0.5, 1e-4);
}

TEST(PatternDecoder, UpToTFlippedCellsPerWindowStillDecodeEverything) {
  const Pattern& p = test_pattern();
  cv::Mat flipped = p.cells.clone();
  for (int y = 0; y < flipped.rows; y += 3) {
    for (int x = 0; x < flipped.cols; x += 7) flipped.at<std::uint8_t>(y, x) ^= 255;
  }
  // Each 7×7 window holds at most 1 flipped column × 3 flipped rows = 3 = t flips.
  const DecodeResult r = decode(flipped, p, {.alpha = 1.0});
  EXPECT_EQ(r.windows_decoded, r.windows_total);
  EXPECT_EQ(wrong_windows(r), 0U);
  int max_distance = 0;
  for (const DecodedWindow& w : r.windows) max_distance = std::max(max_distance, w.distance);
  EXPECT_EQ(max_distance, 3);
  // With radius 2 the windows holding 3 flips are lost, nothing is decoded wrongly.
  const DecodeResult r2 = decode(flipped, p, {.alpha = 1.0, .correction_radius = 2});
  EXPECT_LT(r2.windows_decoded, r.windows_decoded);
  EXPECT_EQ(wrong_windows(r2), 0U);
}

TEST(PatternDecoder, BlurNoiseAndRotationDegradeGracefully) {
  const Pattern& p = test_pattern();
  const DecodeResult clean = decode(render(p.cells), p);
  const DecodeResult blurred = decode(render(p.cells, 0.8, 0.0), p);
  const DecodeResult noisy = decode(render(p.cells, 0.6, 0.08), p);
  const DecodeResult rotated = decode(render(p.cells, 0.0, 0.0, 1.0), p);
  const DecodeResult rotated_more = decode(render(p.cells, 0.0, 0.0, 6.0), p);
  EXPECT_GT(blurred.windows_decoded, clean.windows_total * 9 / 10);
  EXPECT_EQ(wrong_windows(blurred), 0U);
  EXPECT_GT(noisy.windows_decoded, clean.windows_total / 2);
  EXPECT_LE(noisy.windows_decoded, blurred.windows_decoded);
  EXPECT_EQ(wrong_windows(noisy), 0U);
  EXPECT_LE(rotated_more.windows_decoded, rotated.windows_decoded);
  EXPECT_LT(rotated_more.windows_decoded, clean.windows_decoded);
  for (const DecodeResult* r : {&blurred, &noisy, &rotated, &rotated_more}) {
    EXPECT_EQ(r->windows_decoded, r->windows.size());
    EXPECT_LE(r->windows_decoded, r->windows_matched);
    for (const DecodedWindow& w : r->windows) {
      EXPECT_GT(w.confidence, 0.0F);
      EXPECT_LE(w.confidence, 1.0F);
      EXPECT_LE(w.distance, 3);
    }
  }
}

// Where the centre of pattern cell (cx, cy) lands in render(cells, 0, 0, angle): the 2× image
// rotated about (cols/2, rows/2) as render() does.
cv::Point2d rendered_cell_centre(cv::Point cell, cv::Size image, double angle_deg) {
  const cv::Mat rot =
      cv::getRotationMatrix2D({image.width / 2.0F, image.height / 2.0F}, angle_deg, 1.0);
  const double x = 2.0 * cell.x + 0.5;
  const double y = 2.0 * cell.y + 0.5;
  return {rot.at<double>(0, 0) * x + rot.at<double>(0, 1) * y + rot.at<double>(0, 2),
          rot.at<double>(1, 0) * x + rot.at<double>(1, 1) * y + rot.at<double>(1, 2)};
}

TEST(PatternDecoder, RotationSearchRecoversRotatedImages) {
  const Pattern& p = test_pattern();
  const PatternDecoder plain(p, {.alpha = 0.5});
  const PatternDecoder searching(p, {.alpha = 0.5, .max_rotation_deg = 6.0});
  for (const double angle : {3.0, -4.5, 6.0}) {
    SCOPED_TRACE(::testing::Message() << "angle " << angle);
    const cv::Mat image = render(p.cells, 0.6, 0.0, angle);
    const DecodeResult without = plain.decode(image);
    const DecodeResult with = searching.decode(image);
    EXPECT_NEAR(with.rotation_deg, angle, 0.76);  // within half a step of 1.5°
    // Most windows come back (the corners rotated out of the image are lost).
    EXPECT_GT(with.windows_decoded, with.windows_total * 7 / 10);
    EXPECT_GT(with.windows_decoded, 2 * without.windows_decoded);
    // Every decoded window sits where its cell really is in the rotated image.
    std::size_t far = 0;
    for (const DecodedWindow& w : with.windows) {
      const cv::Point2d truth = rendered_cell_centre(w.cell, image.size(), angle);
      far += cv::norm(cv::Point2d(w.image_px) - truth) > 2.0 ? 1U : 0U;
    }
    EXPECT_EQ(far, 0U);
    // The camera-resolution map names the same cell at a window's pixel.
    for (std::size_t i = 0; i < with.windows.size(); i += 97) {
      const DecodedWindow& w = with.windows[i];
      const cv::Point px(static_cast<int>(std::lround(w.image_px.x)),
                         static_cast<int>(std::lround(w.image_px.y)));
      if (px.x < 0 || px.y < 0 || px.x >= image.cols || px.y >= image.rows) continue;
      const cv::Vec2i c = with.cells.at<cv::Vec2i>(px);
      EXPECT_LE(std::abs(c[0] - w.cell.x) + std::abs(c[1] - w.cell.y), 1);
    }
  }
  // No rotation: the search keeps 0° and decodes what the plain decoder does.
  const cv::Mat straight = render(p.cells);
  const DecodeResult s = searching.decode(straight);
  EXPECT_EQ(s.rotation_deg, 0.0);
  EXPECT_EQ(s.windows_decoded, plain.decode(straight).windows_decoded);
  EXPECT_THROW(PatternDecoder(p, {.max_rotation_deg = 50.0}), InvalidArgument);
  EXPECT_THROW(PatternDecoder(p, {.rotation_step_deg = 0.0}), InvalidArgument);
}

TEST(PatternDecoder, CoherenceCheckRejectsIsolatedWindows) {
  const Pattern& p = test_pattern();
  // Random cells with one pattern window pasted in: it matches but has no coherent neighbour.
  cv::Mat image(40, 40, CV_8UC1);
  cv::RNG rng(11);
  rng.fill(image, cv::RNG::UNIFORM, 0, 2);
  image *= 255;
  p.cells(cv::Rect(20, 30, 7, 7)).copyTo(image(cv::Rect(10, 12, 7, 7)));
  const DecodeResult strict = decode(image, p, {.alpha = 1.0, .correction_radius = 0});
  const DecodeResult loose =
      decode(image, p, {.alpha = 1.0, .correction_radius = 0, .min_coherent_neighbors = 0});
  EXPECT_GE(loose.windows_matched, 1U);
  bool found = false;
  for (const DecodedWindow& w : loose.windows)
    found = found || (w.grid == cv::Point(13, 15) && w.cell == cv::Point(23, 33));
  EXPECT_TRUE(found);
  for (const DecodedWindow& w : strict.windows) EXPECT_FALSE(w.grid == cv::Point(13, 15));
}

TEST(PatternDecoder, FlatAndColourAndSixteenBitImages) {
  const Pattern& p = test_pattern();
  const DecodeResult flat = decode(cv::Mat(100, 100, CV_8UC1, cv::Scalar(128)), p);
  EXPECT_EQ(flat.windows_decoded, 0U);
  EXPECT_EQ(flat.windows_matched, 0U);
  cv::Mat colour;
  cv::cvtColor(render(p.cells), colour, cv::COLOR_GRAY2BGR);
  cv::Mat sixteen;
  render(p.cells).convertTo(sixteen, CV_16U, 257.0);
  cv::Mat real;
  render(p.cells).convertTo(real, CV_32F, 1.0 / 255.0);
  const std::size_t expected = decode(render(p.cells), p).windows_decoded;
  EXPECT_EQ(decode(colour, p).windows_decoded, expected);
  EXPECT_EQ(decode(sixteen, p).windows_decoded, expected);
  EXPECT_EQ(decode(real, p).windows_decoded, expected);
}

void expect_same_result(const DecodeResult& a, const DecodeResult& b) {
  ASSERT_EQ(a.cells.size(), b.cells.size());
  EXPECT_EQ(cv::norm(a.cells, b.cells, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.confidence, b.confidence, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.grid_cells, b.grid_cells, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.binary, b.binary, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.windows_total, b.windows_total);
  EXPECT_EQ(a.windows_matched, b.windows_matched);
  EXPECT_EQ(a.windows_decoded, b.windows_decoded);
  ASSERT_EQ(a.windows.size(), b.windows.size());
  for (std::size_t i = 0; i < a.windows.size(); ++i) {
    EXPECT_EQ(a.windows[i].cell, b.windows[i].cell);
    EXPECT_EQ(a.windows[i].grid, b.windows[i].grid);
    EXPECT_EQ(a.windows[i].distance, b.windows[i].distance);
    EXPECT_EQ(a.windows[i].confidence, b.windows[i].confidence);
  }
}

TEST(PatternDecoder, ReusedWorkspaceGivesTheFreshResults) {
  const Pattern& p = test_pattern();
  const PatternDecoder decoder(p, {.alpha = 0.5});
  // Frames of different content, size and type through one workspace and one result.
  cv::Mat colour;
  cv::cvtColor(render(p.cells, 0.6, 0.03), colour, cv::COLOR_GRAY2BGR);
  const std::vector<cv::Mat> frames = {render(p.cells), render(p.cells, 0.8, 0.05, 2.0),
                                       render(p.cells)(cv::Rect(10, 6, 80, 70)).clone(), colour,
                                       render(p.cells)};
  DecodeWorkspace workspace;
  DecodeResult reused;
  for (const cv::Mat& frame : frames) {
    decoder.decode(frame, reused, workspace);
    const DecodeResult fresh = decoder.decode(frame);
    SCOPED_TRACE(::testing::Message() << frame.cols << "x" << frame.rows);
    expect_same_result(reused, fresh);
  }
  EXPECT_EQ(reused.windows_decoded, reused.windows_total);  // the last frame is the clean one
}

TEST(PatternDecoder, BadInputGivesClearErrors) {
  const Pattern& p = test_pattern();
  EXPECT_THROW(static_cast<void>(decode(cv::Mat(), p)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(cv::Mat::zeros(50, 50, CV_64F), p)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(cv::Mat::zeros(50, 50, CV_8UC2), p)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(cv::Mat::zeros(10, 10, CV_8U), p)),
               InvalidArgument);  // 5×5 < 7×7
  cv::Mat nan(50, 50, CV_32F, cv::Scalar(0.5));
  nan.at<float>(3, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(static_cast<void>(decode(nan, p)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(p.cells, p, {.alpha = 0.0})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(p.cells, p, {.alpha = 1.5})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(p.cells, p, {.threshold_window = 4})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(decode(p.cells, p, {.correction_radius = 50})), InvalidArgument);
  Pattern grey = p;
  grey.cells = p.cells.clone();
  grey.cells.at<std::uint8_t>(0, 0) = 7;
  EXPECT_THROW(PatternDecoder(grey, {}), InvalidArgument);
}

TEST(PatternDecoder, AlphaRangeAndPixelBudgetAreCheckedFirst) {
  const Pattern& p = test_pattern();
  // (1/α)² phases in decode_all_phases: 1e-9 looped forever; one range for every caller.
  for (const double alpha : {1e-9, 0.001, kMinDecoderAlpha * 0.99})
    EXPECT_FALSE((DecoderOptions{.alpha = alpha}).is_valid(nullptr)) << alpha;
  EXPECT_TRUE((DecoderOptions{.alpha = kMinDecoderAlpha}).is_valid(nullptr));
  const cv::Mat image = cv::Mat::zeros(100, 100, CV_8U);
  const PatternDecoder small_budget(p, {.alpha = 1.0, .max_pixels = 9999});
  try {
    (void)small_budget.decode(image);
    ADD_FAILURE() << "10,000 px decoded with a budget of 9,999";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_pixels"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW((void)PatternDecoder(p, {.alpha = 1.0, .max_pixels = 10000}).decode(image));
}

}  // namespace
}  // namespace onlinesurg::pattern
