#include "onlinesurg/io/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

TEST(Pfm, RoundTripsGreyAndColourWithNaN) {
  const fs::path dir = testing::make_temp_dir();
  cv::Mat grey(7, 5, CV_32F);
  cv::randu(grey, -10, 10);
  grey.at<float>(2, 3) = std::nanf("");
  write_pfm(dir / "g.pfm", grey);
  cv::Mat back = read_pfm(dir / "g.pfm");
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_TRUE(std::isnan(back.at<float>(2, 3)));
  back.at<float>(2, 3) = grey.at<float>(2, 3) = 0;
  EXPECT_EQ(cv::norm(back, grey, cv::NORM_INF), 0.0);

  cv::Mat colour(3, 4, CV_32FC3);
  cv::randu(colour, 0, 1);
  write_pfm(dir / "c.pfm", colour);
  EXPECT_EQ(cv::norm(read_pfm(dir / "c.pfm"), colour, cv::NORM_INF), 0.0);
}

TEST(Pfm, ReadsBigEndianBottomRowFirst) {
  const fs::path dir = testing::make_temp_dir();
  // 2×2 big-endian: rows stored bottom first, values 1 2 / 3 4 from the top.
  std::string bytes = "Pf\n2 2\n1.0\n";
  for (const float v : {3.0f, 4.0f, 1.0f, 2.0f}) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u = __builtin_bswap32(u);
    bytes.append(reinterpret_cast<const char*>(&u), 4);
  }
  write_file_atomic(dir / "be.pfm", bytes);
  const cv::Mat m = read_pfm(dir / "be.pfm");
  EXPECT_EQ(m.at<float>(0, 0), 1.0f);
  EXPECT_EQ(m.at<float>(0, 1), 2.0f);
  EXPECT_EQ(m.at<float>(1, 0), 3.0f);
}

TEST(Pfm, TruncatedAndMalformedFilesAreInputErrors) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "short.pfm", std::string_view("Pf\n4 4\n-1\nabc"));
  EXPECT_THROW((void)read_pfm(dir / "short.pfm"), InputError);
  write_file_atomic(dir / "bad.pfm", std::string_view("P6\n4 4\n255\n"));
  EXPECT_THROW((void)read_pfm(dir / "bad.pfm"), InputError);
  write_file_atomic(dir / "size.pfm", std::string_view("Pf\n-4 4\n-1\n"));
  EXPECT_THROW((void)read_pfm(dir / "size.pfm"), InputError);
}

TEST(ReadImage, CorruptFileIsAnInputErrorNamingIt) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "broken.png", std::string_view("\x89PNG\r\n\x1a\n garbage"));
  try {
    (void)read_image(dir / "broken.png");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.png"), std::string::npos);
  }
  write_file_atomic(dir / "empty.png", std::string_view(""));
  EXPECT_THROW((void)read_image(dir / "empty.png"), InputError);
}

TEST(WriteImage, PngRoundTrip16Bit) {
  const fs::path dir = testing::make_temp_dir();
  cv::Mat image(6, 9, CV_16U);
  cv::randu(image, 0, 65535);
  write_image(dir / "a.png", image);
  EXPECT_EQ(cv::norm(read_image(dir / "a.png"), image, cv::NORM_INF), 0.0);
}

TEST(Colorize, NaNIsBlackAndRangeIsMonotonic) {
  cv::Mat values(1, 4, CV_32F);
  values.at<float>(0) = 0.f;
  values.at<float>(1) = 5.f;
  values.at<float>(2) = std::nanf("");
  values.at<float>(3) = 10.f;
  const cv::Mat colour = colorize(values);
  ASSERT_EQ(colour.type(), CV_8UC3);
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
  EXPECT_NE(colour.at<cv::Vec3b>(0, 0), colour.at<cv::Vec3b>(0, 3));
  const cv::Mat legend = colorize_with_legend(values, "disparity [px]");
  EXPECT_GT(legend.cols, colour.cols);
}

}  // namespace
}  // namespace onlinesurg::io
