#include "onlinesurg/pattern/phase_decoding.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/generator.hpp"

namespace onlinesurg::pattern {
namespace {

Pattern phase_test_pattern() {
  const GeneratorResult g =
      generate_pattern({.width = 48, .height = 40, .word_size = 7, .min_distance = 8, .seed = 9});
  EXPECT_TRUE(g.ok());
  return g.pattern;
}

// The pattern imaged at 2 px per cell, its cell borders `shift` px right of and below the
// decoder's 2×2 blocks (a half-cell phase error when shift = 1).
cv::Mat shifted_image(const cv::Mat& cells, int shift) {
  cv::Mat big;
  cv::resize(cells, big, {}, 2.0, 2.0, cv::INTER_NEAREST);
  cv::Mat image(big.rows + 2, big.cols + 2, CV_8UC1, cv::Scalar(128));
  big.copyTo(image(cv::Rect(shift, shift, big.cols, big.rows)));
  return image;
}

// A decoded window is right when the cell it names is the one imaged at its centre.
std::size_t wrong_windows(const DecodeResult& r, int shift) {
  std::size_t wrong = 0;
  for (const DecodedWindow& w : r.windows) {
    const int u = static_cast<int>(std::lround(w.image_px.x - 0.5F)) - shift;
    const int v = static_cast<int>(std::lround(w.image_px.y - 0.5F)) - shift;
    if (w.cell != cv::Point(u / 2, v / 2)) ++wrong;
  }
  return wrong;
}

TEST(PhaseDecoding, HalfCellPhaseErrorDefeatsOnePhaseButNotAll) {
  const Pattern p = phase_test_pattern();
  const PatternDecoder decoder(p, {.alpha = 0.5});
  const std::size_t windows = (48 - 6) * (40 - 6);

  // Aligned: both decode (nearly) every window, and all correctly.
  const cv::Mat aligned = shifted_image(p.cells, 0);
  const DecodeResult one_aligned = decoder.decode(aligned);
  EXPECT_GE(one_aligned.windows_decoded, windows - 10);
  // Shifted by one pixel: every 2×2 block mixes neighbouring cells; the plain decoder loses
  // most windows, decoding at all phases finds them all again.
  const cv::Mat shifted = shifted_image(p.cells, 1);
  const DecodeResult one = decoder.decode(shifted);
  const DecodeResult all = decode_all_phases(decoder, shifted);
  EXPECT_LT(one.windows_decoded, windows / 2);
  EXPECT_GE(all.windows_decoded, windows - 10);
  EXPECT_EQ(wrong_windows(all, 1), 0U);
  // One entry per pattern cell, sorted row-major.
  for (std::size_t i = 1; i < all.windows.size(); ++i) {
    const cv::Point a = all.windows[i - 1].cell;
    const cv::Point b = all.windows[i].cell;
    EXPECT_TRUE(a.y < b.y || (a.y == b.y && a.x < b.x));
  }
  // The per-pixel map names the imaged cell at window centres.
  for (const DecodedWindow& w : all.windows) {
    const int u = static_cast<int>(std::lround(w.image_px.x - 0.5F));
    const int v = static_cast<int>(std::lround(w.image_px.y - 0.5F));
    EXPECT_EQ(all.cells.at<cv::Vec2i>(v, u), cv::Vec2i(w.cell.x, w.cell.y));
  }
  // Summed over the four phases; the shifted ones lose the last incomplete block.
  EXPECT_GT(all.windows_total, 3 * one.windows_total);
  EXPECT_LE(all.windows_total, 4 * one.windows_total);
}

TEST(PhaseDecoding, AlphaOneEqualsThePlainDecoder) {
  const Pattern p = phase_test_pattern();
  const PatternDecoder decoder(p, {.alpha = 1.0});
  const DecodeResult one = decoder.decode(p.cells);
  const DecodeResult all = decode_all_phases(decoder, p.cells);
  ASSERT_EQ(all.windows.size(), one.windows.size());
  EXPECT_EQ(cv::norm(all.cells.reshape(1), one.cells.reshape(1), cv::NORM_INF), 0.0);
  EXPECT_EQ(all.windows_matched, one.windows_matched);
}

TEST(PhaseDecoding, RejectsAlphaThatIsNotOneOverAnInteger) {
  const Pattern p = phase_test_pattern();
  const PatternDecoder decoder(p, {.alpha = 0.4});
  EXPECT_THROW((void)decode_all_phases(decoder, shifted_image(p.cells, 0)), InvalidArgument);
  const PatternDecoder half(p, {.alpha = 0.5});
  EXPECT_THROW((void)decode_all_phases(half, cv::Mat()), InvalidArgument);
}

TEST(PhaseDecoding, ImageSmallerThanOneBlockIsRefusedNotEmpty) {
  // At α = 1/64 a 50-px image has no whole 64-px block: it used to give 0 windows silently
  // (stereo: 0 GCPs) where decode() refuses the image.
  const PatternDecoder decoder(phase_test_pattern(), {.alpha = kMinDecoderAlpha});
  const cv::Mat image(50, 50, CV_8UC1, cv::Scalar(100));
  EXPECT_THROW((void)decoder.decode(image), InvalidArgument);
  EXPECT_THROW((void)decode_all_phases(decoder, image), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::pattern
