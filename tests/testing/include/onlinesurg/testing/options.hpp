#pragma once
/// The typed test "every Options default is valid" (STYLE.md: Options with documented defaults +
/// is_valid, as Ceres' Solver::Options::IsValid): a default-constructed Options passes is_valid,
/// and spoiling one field makes it fail with a reason that names the field.
///
/// tests/all/options_defaults_test.cpp specialises InvalidField for every Options type (the macro
/// below) and instantiates the suite once with `INSTANTIATE_TYPED_TEST_SUITE_P(All,
/// OptionsDefaults, ::testing::Types<...>, onlinesurg::testing::OptionsName)`.
#include <gtest/gtest.h>

#include <string>

namespace onlinesurg::testing {

/// Specialised per Options type: kName (test name), kReason (what the reason must contain) and
/// spoil(options) (sets one field out of its documented range).
template <typename Options>
struct InvalidField;

template <typename Options>
class OptionsDefaults : public ::testing::Test {};
TYPED_TEST_SUITE_P(OptionsDefaults);

TYPED_TEST_P(OptionsDefaults, DefaultIsValid) {
  const TypeParam options{};
  std::string why;
  EXPECT_TRUE(options.is_valid(&why)) << InvalidField<TypeParam>::kName << ": " << why;
  EXPECT_TRUE(options.is_valid(nullptr));
}

TYPED_TEST_P(OptionsDefaults, OneInvalidFieldIsRefusedWithItsName) {
  TypeParam options{};
  InvalidField<TypeParam>::spoil(options);
  std::string why;
  EXPECT_FALSE(options.is_valid(&why)) << InvalidField<TypeParam>::kName;
  EXPECT_FALSE(options.is_valid(nullptr)) << "a null reason pointer is allowed";
  EXPECT_NE(why.find(InvalidField<TypeParam>::kReason), std::string::npos)
      << InvalidField<TypeParam>::kName << ": the reason \"" << why << "\" does not name \""
      << InvalidField<TypeParam>::kReason << "\"";
}

REGISTER_TYPED_TEST_SUITE_P(OptionsDefaults, DefaultIsValid, OneInvalidFieldIsRefusedWithItsName);

/// Names the instantiations after the Options type (ctest -R GazeFilterOptions).
struct OptionsName {
  template <typename Options>
  static std::string GetName(int) {
    return InvalidField<Options>::kName;
  }
};

}  // namespace onlinesurg::testing

/// Declares the invalid field of `Type`, inside `namespace onlinesurg::testing` (with the
/// component's namespace made visible there): `reason` is the text the reason must contain, the
/// remaining arguments a statement spoiling `options`.
#define ONLINESURG_INVALID_FIELD(Type, reason, ...)   \
  template <>                                         \
  struct InvalidField<Type> {                         \
    static constexpr const char* kName = #Type;       \
    static constexpr const char* kReason = reason;    \
    static void spoil(Type& options) { __VA_ARGS__; } \
  }
