#include <gtest/gtest.h>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/io/yaml.hpp"
#include "temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

TEST(Json, RoundTripAndTypedFieldAccess) {
  const fs::path dir = testing::make_temp_dir();
  write_json(dir / "a.json", Json{{"states", 3}, {"name", "knot"}});
  const Json j = read_json(dir / "a.json");
  EXPECT_EQ(json_get<int>(j, "states", "a.json"), 3);
  EXPECT_EQ(json_get_or<double>(j, "missing", 2.5, "a.json"), 2.5);
  EXPECT_THROW((void)json_get<int>(j, "name", "a.json"), InputError);
  EXPECT_THROW((void)json_get<int>(j, "absent", "a.json"), InputError);
}

TEST(Json, MalformedFileNamesFileAndPosition) {
  const fs::path dir = testing::make_temp_dir();
  write_file_atomic(dir / "bad.json", std::string_view("{\"a\": [1, 2,}"));
  try {
    (void)read_json(dir / "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos);
  }
}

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

}  // namespace
}  // namespace onlinesurg::io
