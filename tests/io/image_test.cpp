#include "onlinesurg/io/image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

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

// Hostile input (issue 14): each of these crashed, hung, wrapped a value or gave a message without
// the file before its fix; now each is an InputError naming the file.
using namespace test;  // helpers of hostile.hpp

TEST(ReadImage, HugePngHeaderIsRefusedBeforeDecoding) {
  // IHDR of a 12000×12000 grey PNG (a 140 KB file of this size drove decoders to bad_alloc).
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x2e\xe0\0\0\x2e\xe0\x08\0\0\0\0", 29);
  const fs::path file = write(testing::make_temp_dir(), "huge.png", png);
  const ScopedLimits limits({.max_image_pixels = 100'000'000});
  const std::string message = input_error([&] { (void)read_image(file); });
  EXPECT_NE(message.find("huge.png"), std::string::npos);
  EXPECT_NE(message.find("image pixels 144000000 exceed the limit max_image_pixels"),
            std::string::npos);
}

TEST(ReadImage, HeadersOfOtherFormatsAreCheckedToo) {
  EXPECT_EQ(peek_image_size("P5\n# c\n40000 2\n255\n")->width, 40000u);
  const std::string bmp = std::string("BM") + std::string(16, '\0') +
                          std::string("\x10\x27\0\0\xf0\xd8\xff\xff", 8) + std::string(4, '\0');
  const auto bmp_size = peek_image_size(bmp);
  ASSERT_TRUE(bmp_size);
  EXPECT_EQ(bmp_size->width, 10000u);
  EXPECT_EQ(bmp_size->height, 10000u);  // negative height: top-down rows
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", cv::Mat(3, 7, CV_8UC3, cv::Scalar(1, 2, 3)), jpeg);
  const auto jpeg_size = peek_image_size({reinterpret_cast<char*>(jpeg.data()), jpeg.size()});
  ASSERT_TRUE(jpeg_size);
  EXPECT_EQ(jpeg_size->width, 7u);
  EXPECT_EQ(jpeg_size->height, 3u);
  std::vector<uchar> tiff;
  cv::imencode(".tif", cv::Mat(5, 9, CV_8UC1, cv::Scalar(1)), tiff);
  const auto tiff_size = peek_image_size({reinterpret_cast<char*>(tiff.data()), tiff.size()});
  ASSERT_TRUE(tiff_size);
  EXPECT_EQ(tiff_size->width, 9u);
  EXPECT_EQ(tiff_size->height, 5u);
  EXPECT_THROW((void)decode_image("P5\n40000 40000\n255\n", "wide.pgm"), InputError);
}

TEST(ReadImage, FormatsWithoutACheckedHeaderAreNotDecoded) {
  // Fuzzer finding (tests/fuzz/regressions/image/): a malformed DICOM file made GDCM, behind
  // cv::imdecode, abort the process.
  const fs::path file =
      fs::path(ONLINESURG_DATA_DIR) / "../tests/fuzz/regressions/image/abort-gdcm-dicom.bin";
  EXPECT_NE(input_error([&] { (void)read_image(file); }).find("not a PNG, JPEG, TIFF, BMP or PNM"),
            std::string::npos);
  EXPECT_THROW((void)decode_image(std::string(132, '\0') + "DICM", "x.dcm"), InputError);
}

TEST(Pfm, HeaderSizeIsCheckedAgainstLimitsBeforeAllocating) {
  const std::string message =
      input_error([] { (void)parse_pfm("Pf\n100000 100000\n-1\n", "huge.pfm"); });
  EXPECT_NE(message.find("max_image_side"), std::string::npos);
  EXPECT_NE(input_error([] {
              (void)parse_pfm("Pf\n1000 1000\n-1\n1234", "short.pfm");
            }).find("truncated"),
            std::string::npos);
}

TEST(Pfm, HeaderAtTheEndOfTheFileIsTruncatedData) {
  // Fuzzer finding (tests/fuzz/regressions/pfm/): tellg() of -1 overflowed the data pointer.
  EXPECT_NE(input_error([] { (void)parse_pfm("Pf\n3 \n01-.01", "end.pfm"); }).find("truncated"),
            std::string::npos);
}

}  // namespace
}  // namespace onlinesurg::io
