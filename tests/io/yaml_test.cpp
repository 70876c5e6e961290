#include "onlinesurg/io/yaml.hpp"

#include <gtest/gtest.h>

#include <string>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

TEST(Yaml, ReadsMatricesAndReportsMissingOrWrongSizedKeys) {
  const fs::path dir = testing::make_temp_dir();
  write_storage(dir / "c.yaml", [](cv::FileStorage& fs) {
    fs << "K" << cv::Mat::eye(3, 3, CV_64F) << "n" << 5 << "v"
       << cv::Mat(1, 4, CV_64F, cv::Scalar(2));
  });
  const cv::FileStorage fs = open_storage(dir / "c.yaml");
  EXPECT_EQ(read_matrix(fs, "K", 3, 3, "c.yaml").at<double>(1, 1), 1.0);
  EXPECT_EQ(read_int(fs, "n", "c.yaml"), 5);
  EXPECT_THROW((void)read_matrix(fs, "K", 3, 4, "c.yaml"), InputError);
  EXPECT_THROW((void)read_matrix(fs, "missing", 3, 3, "c.yaml"), InputError);
  EXPECT_THROW((void)read_int(fs, "K", "c.yaml"), InputError);
}

TEST(Yaml, MalformedYamlIsAnInputError) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "bad.yaml", std::string_view("%YAML:1.0\nK: [1, 2\n  : : :\n"));
  EXPECT_THROW((void)open_storage(dir / "bad.yaml"), InputError);
}

// Hostile input (issue 14): each of these crashed, hung, wrapped a value or gave a message without
// the file before its fix; now each is an InputError naming the file.
using namespace test;  // helpers of hostile.hpp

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

TEST(Yaml, ContentAfterTheDocumentMarkerIsRefused) {
  // Fuzzer finding (tests/fuzz/regressions/handeye/hang-content-after-document-marker.yaml):
  // OpenCV 4.6's parser looped forever on "---  tati%YAML:1.0" followed by an open quote.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/handeye/hang-content-after-document-marker.yaml";
  const std::string message = input_error([&] { (void)open_storage(file); });
  EXPECT_NE(message.find("content after the '---' document marker (line 2)"), std::string::npos)
      << message;
  for (const char* ok : {"%YAML:1.0\n---\na: 1\n", "%YAML:1.0\n---   # comment\na: 1\n",
                         "%YAML:1.0\n--- \r\na: 1\n"})
    EXPECT_NO_THROW((void)parse_storage(ok, StorageFormat::kYaml, "ok.yaml")) << ok;
  EXPECT_THROW((void)parse_storage("%YAML:1.0\n--- a: 1\n", StorageFormat::kYaml, "bad.yaml"),
               InputError);
}

TEST(Yaml, LinesStartingLikeADocumentMarkerAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/handeye/hang-dashes-then-quoted-marker.yaml): OpenCV
  // 4.6's parser looped forever on "-----  tati" followed by a line '"---'.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/handeye/hang-dashes-then-quoted-marker.yaml";
  const std::string message = input_error([&] { (void)open_storage(file); });
  EXPECT_NE(message.find("a line starting with '--' that is no '---' document marker (line 2)"),
            std::string::npos)
      << message;
  // Negative numbers inside a flow sequence and sequence items are no such line.
  EXPECT_NO_THROW((void)parse_storage("%YAML:1.0\n---\nd: [ -0.45, 0.18,\n  -0.02 ]\ns:\n  - -1\n",
                                      StorageFormat::kYaml, "ok.yaml"));
}

TEST(Yaml, FlowsNeverClosedAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/handeye/hang-flow-never-closed.yaml): OpenCV 4.6's
  // parser looped forever on an unclosed '[' followed by a non-ASCII byte.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/handeye/hang-flow-never-closed.yaml";
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("is never closed"),
            std::string::npos);
  EXPECT_THROW((void)parse_storage("a: {b: 1\n", StorageFormat::kYaml, "bad.yaml"), InputError);
  EXPECT_NO_THROW(
      (void)parse_storage("a: [1,\n  2]\nb: {c: 1}\n", StorageFormat::kYaml, "ok.yaml"));
}

TEST(Yaml, XmlOtherThanOpenCvsDeclarationAndRootIsRefused) {
  // Fuzzer finding (tests/fuzz/regressions/storage/segv-xml-bad-declaration.xml): OpenCV 4.6's
  // XML parser crashed (SEGV) on "<?xml on=".
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/storage/segv-xml-bad-declaration.xml";
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("not an OpenCV XML document"),
            std::string::npos);
  EXPECT_THROW((void)parse_storage("<opencv_storage><a>1</a></opencv_storage>", StorageFormat::kXml,
                                   "bad.xml"),
               InputError);
  // What cv::FileStorage writes is read.
  cv::FileStorage out(".xml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "a" << 1 << "m" << cv::Mat::eye(2, 2, CV_64F);
  const std::string written = out.releaseAndGetString();
  const cv::FileStorage in = parse_storage(written, StorageFormat::kXml, "ok.xml");
  EXPECT_EQ(static_cast<int>(in["a"]), 1);
  EXPECT_NO_THROW((void)parse_storage(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<opencv_storage>\n<a>1</a>\n</opencv_storage>\n",
      StorageFormat::kXml, "ok.xml"));
}

TEST(Yaml, OneDocumentAFile) {
  // Fuzzer finding (tests/fuzz/regressions/storage/hang-second-document.yaml): OpenCV 4.6's
  // parser looped forever on a stream of several documents.
  const fs::path file =
      fs::path(ONLINESURG_DATA_DIR) / "../tests/fuzz/regressions/storage/hang-second-document.yaml";
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("a second '---' document marker"),
            std::string::npos);
  EXPECT_THROW(
      (void)parse_storage("%YAML:1.0\n---\na: 1\n---\nb: 2\n", StorageFormat::kYaml, "two.yaml"),
      InputError);
  EXPECT_NO_THROW(
      (void)parse_storage("%YAML:1.0\n# a comment\n---\na: 1\n", StorageFormat::kYaml, "one.yaml"));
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
              (void)parse_storage("ma: 0\nmatrix: 1\n% ", StorageFormat::kYaml, "d.yaml");
            }).find("directive after the content (line 3)"),
            std::string::npos);
  // The fuzzer's original ("----ma.0\n----matrix\">\n% ") is refused at its first line now.
  EXPECT_THROW((void)parse_storage("----ma.0\n----matrix\">\n% ", StorageFormat::kYaml, "d.yaml"),
               InputError);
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

}  // namespace
}  // namespace onlinesurg::io
