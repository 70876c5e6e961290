// Reproductions of issue 14 against the io readers: each input crashed, hung, wrapped a value or
// gave a message without the file before the fix; now each is an InputError naming the file.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/io/yaml.hpp"
#include "temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

/// Sets input_limits() for one test and restores the defaults afterwards.
struct ScopedLimits {
  explicit ScopedLimits(const InputLimits& limits) { input_limits() = limits; }
  ~ScopedLimits() { input_limits() = InputLimits{}; }
};

/// Runs `read` and returns the InputError's message; fails the test when nothing is thrown.
template <typename Read>
std::string input_error(Read read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  write_file_atomic(dir / name, text);
  return dir / name;
}

std::string nested(const std::string& open, const std::string& close, int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open;
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

TEST(ReadFile, RefusesDevicesInsteadOfReadingForever) {
  const std::string message = input_error([] { (void)read_file("/dev/zero"); });
  EXPECT_NE(message.find("/dev/zero"), std::string::npos);
  EXPECT_NE(message.find("not a regular file"), std::string::npos);
}

TEST(ReadFile, RefusesFilesAboveMaxFileBytesNamingTheLimit) {
  const fs::path file = write(testing::make_temp_dir(), "big.csv", std::string(100, '1'));
  const ScopedLimits limits({.max_file_bytes = 99});
  const std::string message = input_error([&] { (void)read_file(file); });
  EXPECT_NE(message.find("big.csv"), std::string::npos);
  EXPECT_NE(message.find("max_file_bytes = 99"), std::string::npos);
}

TEST(Json, NestingBeyondTheLimitIsRefusedWhileParsing) {
  // 150,000 deep crashed (stack overflow) when the parsed tree was copied.
  const std::string message =
      input_error([] { (void)parse_json(nested("[", "]", 150000), "deep.json"); });
  EXPECT_NE(message.find("deep.json"), std::string::npos);
  EXPECT_NE(message.find("max_nesting_depth = 64"), std::string::npos);
  EXPECT_NO_THROW((void)parse_json(nested("[", "]", 64), "ok.json"));
  EXPECT_THROW((void)parse_json(nested("{\"a\":", "}", 65), "deep.json"), InputError);
}

TEST(Json, NumberOverflowNamesTheFile) {
  const fs::path file = write(testing::make_temp_dir(), "big.json", "{\"x\": 1e400}");
  const std::string message = input_error([&] { (void)read_json(file); });
  EXPECT_NE(message.find("big.json"), std::string::npos);
  EXPECT_NE(message.find("number overflow"), std::string::npos);
}

TEST(Json, DuplicateKeysAreRefusedNamingTheKey) {
  const std::string message =
      input_error([] { (void)parse_json(R"({"a": 1, "b": {"seed": 1, "seed": 2}})", "dup.json"); });
  EXPECT_NE(message.find("duplicate key 'seed'"), std::string::npos);
  EXPECT_NO_THROW((void)parse_json(R"({"a": {"seed": 1}, "b": {"seed": 2}})", "ok.json"));
}

TEST(Json, EmptyFileGivesTheRealReason) {
  const fs::path file = write(testing::make_temp_dir(), "empty.json", "  \n");
  EXPECT_NE(input_error([&] { (void)read_json(file); }).find("empty"), std::string::npos);
}

TEST(Json, IntegerFieldsRefuseFractionsNegativesAndOverflow) {
  const Json j = parse_json(
      R"({"word_size": 7.9, "seed": -1, "n": 99999999999, "w": 7.0, "u": 18446744073709551615})",
      "p.json");
  EXPECT_NE(input_error([&] {
              (void)json_get<int>(j, "word_size", "p.json");
            }).find("'word_size' must be an integer, got 7.9"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              (void)json_get<std::uint64_t>(j, "seed", "p.json");
            }).find("'seed' must not be negative, got -1"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              (void)json_get<int>(j, "n", "p.json");
            }).find("'n' is out of range, got 99999999999"),
            std::string::npos);
  EXPECT_EQ(json_get<int>(j, "w", "p.json"), 7);
  EXPECT_EQ(json_get<std::uint64_t>(j, "u", "p.json"), 18446744073709551615u);
  EXPECT_THROW((void)json_get<std::int64_t>(j, "u", "p.json"), InputError);
  EXPECT_THROW((void)json_get<unsigned>(j, "seed", "p.json"), InputError);
  EXPECT_EQ(json_get<std::int64_t>(j, "seed", "p.json"), -1);
}

TEST(Yaml, DeepFlowNestingIsRefusedBeforeOpenCvParses) {
  const fs::path dir = testing::make_temp_dir();
  // 40,000 deep crashed inside cv::FileStorage (stack overflow).
  const fs::path yaml = write(dir, "deep.yaml", "a: " + nested("[", "]", 40000) + "\n");
  EXPECT_NE(input_error([&] { (void)open_storage(yaml); }).find("max_nesting_depth"),
            std::string::npos);
  const fs::path json = write(dir, "deep.json", "{\"a\": " + nested("[", "]", 40000) + "}");
  EXPECT_NE(input_error([&] { (void)open_storage(json); }).find("deep.json"), std::string::npos);
  const fs::path xml = write(dir, "deep.xml",
                             "<?xml version=\"1.0\"?>\n<opencv_storage>" +
                                 nested("<a>", "</a>", 40000) + "</opencv_storage>\n");
  EXPECT_NE(input_error([&] { (void)open_storage(xml); }).find("max_nesting_depth"),
            std::string::npos);
}

TEST(Yaml, DeepBlockNestingIsRefused) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += std::string(static_cast<std::size_t>(i), ' ') + "a:\n";
  EXPECT_THROW((void)parse_storage(text, StorageFormat::kYaml, "block.yaml"), InputError);
  std::string items = "a:\n";
  for (int i = 0; i < 100; ++i) items += "- ";
  EXPECT_THROW((void)parse_storage(items + "1\n", StorageFormat::kYaml, "items.yaml"), InputError);
}

TEST(Yaml, EmptyFileGivesTheRealReason) {
  const fs::path dir = testing::make_temp_dir();
  for (const char* name : {"empty.yaml", "empty.json", "empty.xml"}) {
    const fs::path file = write(dir, name, "");
    const std::string message = input_error([&] { (void)open_storage(file); });
    EXPECT_NE(message.find("empty"), std::string::npos) << message;
    EXPECT_EQ(message.find("buf"), std::string::npos) << message;
  }
}

TEST(Yaml, IntegersOutsideIntAreRefusedNotWrapped) {
  // 99999999999999 was read as 276447231.
  const std::string message = input_error(
      [] { (void)parse_storage("image_width: 99999999999999\n", StorageFormat::kYaml, "c.yaml"); });
  EXPECT_NE(message.find("99999999999999"), std::string::npos);
  EXPECT_NE(message.find("c.yaml"), std::string::npos);
  EXPECT_THROW(
      (void)parse_storage("{\"image_width\": -99999999999}", StorageFormat::kJson, "c.json"),
      InputError);
  EXPECT_THROW((void)parse_storage("<?xml version=\"1.0\"?>\n<opencv_storage><w>4294967296</w>"
                                   "</opencv_storage>",
                                   StorageFormat::kXml, "c.xml"),
               InputError);
  const cv::FileStorage ok =
      parse_storage("image_width: 2147483647\nname: \"cam 99999999999\"\nv: [1.5e300, -3]\n",
                    StorageFormat::kYaml, "ok.yaml");
  EXPECT_EQ(read_int(ok, "image_width", "ok.yaml"), 2147483647);
}

TEST(Yaml, DuplicateKeysAreRefusedNamingTheKey) {
  EXPECT_NE(input_error([] {
              (void)parse_storage("image_width: 640\nimage_width: 320\n", StorageFormat::kYaml,
                                  "dup.yaml");
            }).find("duplicate key 'image_width'"),
            std::string::npos);
  EXPECT_THROW((void)parse_storage("s:\n  - { a: 1, a: 2 }\n", StorageFormat::kYaml, "d.yaml"),
               InputError);
  EXPECT_NO_THROW(
      (void)parse_storage("s:\n  - { a: 1 }\n  - { a: 2 }\n", StorageFormat::kYaml, "ok.yaml"));
}

TEST(Yaml, DocumentsThatAreNoMappingAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/storage/): a top-level sequence or scalar made
  // cv::FileNode::keys() throw an assertion.
  EXPECT_NE(input_error([] {
              (void)parse_storage("- 1\n- 2\n", StorageFormat::kYaml, "s.yaml");
            }).find("not a mapping"),
            std::string::npos);
  EXPECT_THROW((void)parse_storage("# only a comment\n", StorageFormat::kYaml, "c.yaml"),
               InputError);
}

TEST(Yaml, GarbageAfterTheYamlDirectiveIsAnInputError) {
  // Fuzzer finding: OpenCV's parser threw std::length_error out of cv::FileStorage::open.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/storage/length-error-bad-yaml-header.yaml";
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("unsupported directive"),
            std::string::npos);
}

TEST(Yaml, DirectivesOtherThanTheYamlVersionAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/calibration/hang-unsupported-directive.yaml): OpenCV
  // 4.6's parser looped forever on a '%' line that is no version directive.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/calibration/hang-unsupported-directive.yaml";
  const std::string message = input_error([&] { (void)open_storage(file); });
  EXPECT_NE(message.find("unsupported directive (only %YAML:1.x is read) (line 1)"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("hang-unsupported-directive.yaml"), std::string::npos) << message;
  for (const char* ok : {"%YAML:1.0\na: 1\n", "%YAML 1.2\n---\na: 1\n", "%YAML:1.0  \r\na: 1\n"})
    EXPECT_NO_THROW((void)parse_storage(ok, StorageFormat::kYaml, "ok.yaml")) << ok;
  for (const char* bad : {"%TAG ! tag:x\na: 1\n", "%YAML:1.\na: 1\n", "%YAML:2.0\na: 1\n"})
    EXPECT_THROW((void)parse_storage(bad, StorageFormat::kYaml, "bad.yaml"), InputError) << bad;
}

TEST(Yaml, LinesIndentedLessThanTheFirstKeyAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/storage/hang-dedent-below-first-key.yaml): OpenCV's
  // parser looped forever on this.
  const std::string message = input_error([] {
    (void)parse_storage("   cols: 3\nD1: -6,\n    image_--", StorageFormat::kYaml, "h.yaml");
  });
  EXPECT_NE(message.find("indented less than the first key (line 2)"), std::string::npos)
      << message;
  EXPECT_NO_THROW((void)parse_storage("%YAML:1.0\n---\na: 1\nb:\n  c: 2\nd: 3\n",
                                      StorageFormat::kYaml, "ok.yaml"));
}

TEST(Yaml, NulBytesAreRefusedBeforeOpenCvParses) {
  // Fuzzer finding (tests/fuzz/regressions/storage/segv-xml-nul-bytes.xml): SEGV in OpenCV's XML
  // parser.
  const fs::path file =
      fs::path(ONLINESURG_DATA_DIR) / "../tests/fuzz/regressions/storage/segv-xml-nul-bytes.xml";
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("NUL byte at offset 14"),
            std::string::npos);
}

TEST(Yaml, DirectivesAfterTheContentAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/storage/hang-directive-after-content.yaml): OpenCV's
  // parser looped forever on this.
  EXPECT_NE(input_error([] {
              (void)parse_storage("----ma.0\n----matrix\">\n% ", StorageFormat::kYaml, "d.yaml");
            }).find("directive after the content (line 3)"),
            std::string::npos);
  EXPECT_NO_THROW((void)parse_storage("%YAML:1.0\n---\na: 1\n", StorageFormat::kYaml, "ok.yaml"));
}

TEST(Yaml, MatrixSizeClaimsAreCheckedBeforeOpenCvAllocates) {
  // Fuzzer finding (tests/fuzz/regressions/calibration/oom-matrix-cols-not-an-int.yaml):
  // `cols: z` made OpenCV allocate 51 GB.
  for (const char* claim :
       {"rows: 3\n  cols: z", "rows: 100000\n  cols: 100000", "rows: -3\n  cols: 3"}) {
    const cv::FileStorage fs =
        parse_storage(std::string("K: !!opencv-matrix\n  ") + claim + "\n  dt: d\n  data: [1, 2]\n",
                      StorageFormat::kYaml, "m.yaml");
    EXPECT_NE(input_error([&] { (void)read_matrix(fs, "K", 0, 0, "m.yaml"); }).find("'K'"),
              std::string::npos)
        << claim;
  }
}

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

TEST(Csv, RowCountIsLimitedAndTheMessageNamesTheFile) {
  const ScopedLimits limits({.max_items = 3});
  EXPECT_EQ(parse_csv("1\n2\n3\n", "ok.csv").rows.size(), 3u);
  const std::string message = input_error([] { (void)parse_csv("1\n2\n3\n4\n", "rows.csv"); });
  EXPECT_NE(message.find("rows.csv"), std::string::npos);
  EXPECT_NE(message.find("max_items = 3"), std::string::npos);
}

}  // namespace
}  // namespace onlinesurg::io
