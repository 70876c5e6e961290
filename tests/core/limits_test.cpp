#include "onlinesurg/core/limits.hpp"

#include <gtest/gtest.h>

namespace onlinesurg {
namespace {

TEST(InputLimits, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(InputLimits{}.is_valid(&why)) << why;
  InputLimits bad;
  bad.max_nesting_depth = 1;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("max_nesting_depth"), std::string::npos);
}

TEST(InputLimits, CheckLimitNamesTheFileTheCountAndTheLimit) {
  EXPECT_NO_THROW(check_limit(10, 10, "a.csv", "CSV rows", "max_items"));
  try {
    check_limit(11, 10, "a.csv", "CSV rows", "max_items");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "a.csv");
    const std::string message = e.what();
    EXPECT_NE(message.find("CSV rows 11"), std::string::npos) << message;
    EXPECT_NE(message.find("max_items = 10"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace onlinesurg
