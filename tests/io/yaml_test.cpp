#include "onlinesurg/io/yaml.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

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
  // The strict reader (storage_tree.hpp) refuses it as no `key: value` line; OpenCV never sees it.
  EXPECT_NE(message.find("expected 'key: value'"), std::string::npos) << message;
  EXPECT_NE(message.find("(line 2)"), std::string::npos) << message;
  // Negative numbers inside a flow sequence and sequence items are no such line.
  EXPECT_NO_THROW((void)parse_storage("%YAML:1.0\n---\nd: [ -0.45, 0.18,\n  -0.02 ]\ns:\n  - -1\n",
                                      StorageFormat::kYaml, "ok.yaml"));
}

TEST(Yaml, FlowsNeverClosedAreRefused) {
  // Fuzzer finding (tests/fuzz/regressions/handeye/hang-flow-never-closed.yaml): OpenCV 4.6's
  // parser looped forever on an unclosed '[' followed by a non-ASCII byte.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/handeye/hang-flow-never-closed.yaml";
  // Refused by the strict reader at its first unreadable line (the non-ASCII byte of line 3).
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("(line "), std::string::npos);
  EXPECT_NE(input_error([&] {
              (void)parse_storage("a: {b: 1\n", StorageFormat::kYaml, "bad.yaml");
            }).find("is never closed"),
            std::string::npos);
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

// The strict reader (src/io/storage_tree.cpp): YAML and JSON are parsed by the project, and
// OpenCV parses only its own emitter's text of the result. The reference is OpenCV's parser on
// text OpenCV wrote: both must give the same nodes.
namespace onlinesurg::io {
namespace {

bool same_nodes(const cv::FileNode& a, const cv::FileNode& b, std::string& where) {
  if (a.type() != b.type()) {
    where += " (type " + std::to_string(a.type()) + " vs " + std::to_string(b.type()) + ")";
    return false;
  }
  if (a.isInt()) return static_cast<int>(a) == static_cast<int>(b);
  if (a.isReal()) {
    const double x = static_cast<double>(a);
    const double y = static_cast<double>(b);
    return (std::isnan(x) && std::isnan(y)) || x == y;
  }
  if (a.isString()) return static_cast<std::string>(a) == static_cast<std::string>(b);
  if (a.isMap()) {
    // Key order is not content (the JSON route sorts keys), nor is OpenCV's JSON spelling of a
    // matrix tag as a "type_id" key.
    const auto content_keys = [](const cv::FileNode& node) {
      std::vector<std::string> keys = node.keys();
      keys.erase(std::remove(keys.begin(), keys.end(), "type_id"), keys.end());
      std::sort(keys.begin(), keys.end());
      return keys;
    };
    if (content_keys(a) != content_keys(b)) {
      where += " (keys differ)";
      return false;
    }
    for (const std::string& key : content_keys(a)) {
      std::string inner = where + "." + key;
      if (!same_nodes(a[key], b[key], inner)) {
        where = inner;
        return false;
      }
    }
    return true;
  }
  if (a.isSeq()) {
    if (a.size() != b.size()) {
      where += " (sizes differ)";
      return false;
    }
    for (int i = 0; i < static_cast<int>(a.size()); ++i) {
      std::string inner = where + "[" + std::to_string(i) + "]";
      if (!same_nodes(a[i], b[i], inner)) {
        where = inner;
        return false;
      }
    }
    return true;
  }
  return a.isNone() == b.isNone();
}

/// A document with every kind of node OpenCV writes (NaN and infinity only in YAML: OpenCV writes
/// them as .Nan/.Inf into JSON too, which no JSON parser reads).
std::string written_by_opencv(int format) {
  const bool yaml = format == cv::FileStorage::FORMAT_YAML;
  cv::FileStorage out(".txt", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
  cv::Mat m64(4, 4, CV_64F);
  cv::randu(m64, -1e3, 1e3);
  m64.at<double>(0, 1) = 1.0 / 3.0;
  m64.at<double>(2, 2) = -2.5e300;
  cv::Mat m32(3, 5, CV_32F);
  cv::randu(m32, -1, 1);
  cv::Mat m8(2, 3, CV_8UC3, cv::Scalar(1, 2, 255));
  out << "image_width" << 640 << "negative" << -7 << "third" << 1.0 / 3.0 << "tiny" << 1e-300
      << "nan" << (yaml ? std::numeric_limits<double>::quiet_NaN() : 0.5) << "inf"
      << (yaml ? -std::numeric_limits<double>::infinity() : 1.5) << "name"
      << "camera left"
      << "dashed"
      << "-x"
      << "hash"
      << "#x"
      << "colon"
      << "a:b"
      << "K" << m64 << "m32" << m32 << "m8" << m8 << "v" << std::vector<int>{1, 2, 3};
  out << "nested"
      << "{"
      << "a" << 1 << "b"
      << "{"
      << "c"
      << "text"
      << "}"
      << "}";
  out << "stations"
      << "[";
  for (int i = 0; i < 3; ++i)
    out << "{"
        << "T" << m64 * i << "i" << i << "}";
  out << "]";
  out << "grid"
      << "["
      << "[" << 1 << 2 << "]"
      << "[" << 3.5 << "]"
      << "]";
  return out.releaseAndGetString();
}

TEST(StorageReader, ReadsWhatOpenCvWritesAsOpenCvDoes) {
  for (const auto& [format, storage_format] :
       {std::pair{cv::FileStorage::FORMAT_YAML, StorageFormat::kYaml},
        std::pair{cv::FileStorage::FORMAT_JSON, StorageFormat::kJson}}) {
    const std::string text = written_by_opencv(format);
    const cv::FileStorage reference(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | format);
    const cv::FileStorage read = parse_storage(text, storage_format, "written");
    std::string where = "root";
    EXPECT_TRUE(same_nodes(reference.root(), read.root(), where)) << where << "\n" << text;
    cv::Mat expected, got;
    reference["K"] >> expected;
    got = read_matrix(read, "K", 4, 4, "written");
    EXPECT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0);
    reference["m8"] >> expected;
    read["m8"] >> got;
    EXPECT_EQ(got.type(), CV_8UC3);
    EXPECT_EQ(cv::norm(expected, got, cv::NORM_INF), 0.0);
  }
}

TEST(StorageReader, ReadsTheFormsPeopleWriteByHand) {
  const std::string text =
      "%YAML:1.0\r\n---\r\n"
      "# a calibration written by hand\n"
      "camera_matrix: !!opencv-matrix   # the tag, then the map below\n"
      "  rows: 2\n  cols: 2\n  dt: d\n"
      "  data: [ 1, 0x10,\n"
      "          -.inf, 2.5e-3 ]   # spans two lines\n"
      "names:\n"
      "- left\n"
      "- 'it''s right'\n"
      "points:\n"
      "  - x: 1\n"
      "    y: [1, 2]\n"
      "  - - 3\n"
      "    - 4\n"
      "flow: {a: 1, b: [x, y], c: {d: 2.}}\n"
      "tabbed:\t7\n"
      "...\n";
  const cv::FileStorage fs = parse_storage(text, StorageFormat::kYaml, "hand.yaml");
  cv::Mat k;
  fs["camera_matrix"] >> k;
  ASSERT_EQ(k.size(), cv::Size(2, 2));
  EXPECT_EQ(k.at<double>(0, 1), 16.0);
  EXPECT_EQ(k.at<double>(1, 0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(k.at<double>(1, 1), 2.5e-3);
  EXPECT_EQ(static_cast<std::string>(fs["names"][1]), "it's right");
  EXPECT_EQ(static_cast<int>(fs["points"][0]["y"][1]), 2);
  EXPECT_EQ(static_cast<int>(fs["points"][1][1]), 4);
  EXPECT_EQ(static_cast<std::string>(fs["flow"]["b"][0]), "x");
  EXPECT_EQ(static_cast<double>(fs["flow"]["c"]["d"]), 2.0);
  EXPECT_EQ(static_cast<int>(fs["tabbed"]), 7);
}

TEST(StorageReader, RefusesWhatItDoesNotReadNamingTheLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"a: 1\nb: &anchor 2\n", "'&' (anchors, aliases, tags, block scalars) (line 2)"},
      {"a: *alias\n", "(line 1)"},
      {"a: !!str x\n", "unsupported tag '!!str'"},
      {"a: |\n  text\n", "block scalars"},
      {"a: one\n  two\n", "unexpected indentation (line 2)"},
      {"a: b: c\n", "a ': ' inside a value"},
      {"a:\n\tb: 1\n", "a tab in the indentation (line 2)"},
      {"a: x\x01y\n", "a control character (line 1)"},
      {"a: caf\xc3\xa9\n", "not printable ASCII"},
      {"a: 1e400\n", "outside the range of double"},
      {"a: 010\n", "integer 010 has a leading zero"},
      {"a: 'open\n", "not closed"},
      {"a key: 1\n", "expected 'key: value'"},
      {"a:\n  -\nb: 1\n", "an empty sequence item (line 2)"},
      {"a:\nb: 1\n", "key 'a' has no value (line 1)"},
      {"a: [1] x\n", "content after the closing bracket"},
      {"a: [1 [2]]\n", "expected ',' or ']'"},
      {"a: {b 1}\n", "expected ':' after the key 'b'"},
      {"a: 1\n...\nb: 2\n", "content after the '...' document end (line 3)"},
      {"a: [1,\n", "never closed"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string message =
        input_error([&] { (void)parse_storage(text, StorageFormat::kYaml, "bad.yaml"); });
    EXPECT_NE(message.find(expected), std::string::npos) << text << " -> " << message;
    EXPECT_NE(message.find("bad.yaml"), std::string::npos) << message;
  }
  EXPECT_NE(input_error([] {
              (void)parse_storage("{\"a\": true}", StorageFormat::kJson, "bad.json");
            }).find("JSON boolean has no FileStorage equivalent"),
            std::string::npos);
  EXPECT_THROW((void)parse_storage("a: " + std::string(70, '[') + std::string(70, ']'),
                                   StorageFormat::kYaml, "deep.yaml"),
               InputError);
}

TEST(StorageReader, TheParserHangOfTheLastStorageFuzzRunIsRefused) {
  // OpenCV 4.6's YAML parser looped forever on this (storage fuzzer, 600 s run of issue 14);
  // the strict reader refuses it before OpenCV sees any of it.
  const fs::path file = fs::path(ONLINESURG_DATA_DIR) /
                        "../tests/fuzz/regressions/storage/hang-bracket-lines-after-marker.yaml";
  EXPECT_NE(input_error([&] { (void)open_storage(file); }).find("hang-bracket-lines"),
            std::string::npos);
}

}  // namespace
}  // namespace onlinesurg::io
