#include "onlinesurg/core/error.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace onlinesurg {
namespace {

/// An Options-like struct with one rule, for check_options.
struct PositiveOptions {
  double value = 1.0;
  [[nodiscard]] bool is_valid(std::string* why) const {
    if (!(value > 0)) return invalid(why, detail::concat("value must be > 0, got ", value));
    return true;
  }
};

TEST(Errors, HierarchyMatchesTheExitCodePolicy) {
  // InvalidArgument and InputError are std::invalid_argument (CLI exit 2); IoError is not.
  static_assert(std::is_base_of_v<std::invalid_argument, InvalidArgument>);
  static_assert(std::is_base_of_v<InvalidArgument, InputError>);
  static_assert(std::is_base_of_v<std::runtime_error, IoError>);
  static_assert(!std::is_base_of_v<std::invalid_argument, IoError>);
  const InputError e("data/scene.yaml", "line 3: expected a mapping");
  EXPECT_EQ(e.path(), "data/scene.yaml");
  EXPECT_STREQ(e.what(), "'data/scene.yaml': line 3: expected a mapping");
}

TEST(Errors, ConcatKeepsFullDoublePrecision) {
  EXPECT_EQ(detail::concat("a", 1, ' ', 2.5, "x"), "a1 2.5x");
  EXPECT_EQ(detail::concat(0.1), "0.10000000000000001");  // 17 significant digits round-trip
}

TEST(Errors, CheckArgumentThrowsTheConcatenatedMessageOnlyWhenFalse) {
  EXPECT_NO_THROW(check_argument(true, "never built"));
  try {
    check_argument(false, "width must be > 0, got ", -3);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "width must be > 0, got -3");
  }
}

TEST(Errors, CheckFiniteNamesTheField) {
  EXPECT_NO_THROW(check_finite(1e300, "x"));
  try {
    check_finite(std::numeric_limits<double>::infinity(), "depth_mm");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "depth_mm must be finite, got inf");
  }
  EXPECT_THROW(check_finite(std::numeric_limits<double>::quiet_NaN(), "x"), InvalidArgument);
}

TEST(Errors, InvalidStoresTheReasonAndCheckOptionsPrefixesIt) {
  std::string why = "untouched";
  EXPECT_FALSE(invalid(nullptr, "ignored"));
  EXPECT_FALSE(invalid(&why, "because"));
  EXPECT_EQ(why, "because");
  EXPECT_NO_THROW(check_options(PositiveOptions{}, "PositiveOptions"));
  try {
    check_options(PositiveOptions{.value = -2}, "PositiveOptions");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "PositiveOptions: value must be > 0, got -2");
  }
}

}  // namespace
}  // namespace onlinesurg
