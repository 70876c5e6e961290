#include "onlinesurg/io/json.hpp"

#include <gtest/gtest.h>

#include <string>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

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

// Hostile input (issue 14): each of these crashed, hung, wrapped a value or gave a message without
// the file before its fix; now each is an InputError naming the file.
using namespace test;  // helpers of hostile.hpp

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

}  // namespace
}  // namespace onlinesurg::io
