#include "onlinesurg/gesture/study.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::gesture {
namespace {

// The size of the CLI test's study: fast enough to train in a unit test.
SyntheticStudyOptions small_study() {
  return {.seed = 4, .users = 2, .teacher_demos = 6, .teacher_null_demos = 12, .user_demos = 2};
}

TEST(SyntheticStudy, SetsHaveTheDesignedCounts) {
  const SyntheticStudyOptions o = small_study();
  const SyntheticStudySets s = synthesize_study(o);
  EXPECT_EQ(s.teacher.size(), 6U * kGestureKinds + 12U);
  EXPECT_EQ(s.users.size(), 2U * 2U * (kGestureKinds + 1));
  EXPECT_EQ(o.demonstrations(), s.teacher.size() + s.users.size());
  for (const SyntheticDemo& d : s.teacher) EXPECT_EQ(d.user, "teacher");
  EXPECT_EQ(s.users.front().user, "user01");
  EXPECT_EQ(s.users.back().user, "user02");
  // The teacher is teacher_user(seed), user k is random_user(seed·1000 + k).
  EXPECT_EQ(
      s.teacher[0].trajectory.samples.size(),
      synthesize_demo(s.teacher[0].kind, teacher_user(4), s.teacher[0].repetition).samples.size());
  const SyntheticDemo& u = s.users.front();
  const Trajectory again = synthesize_demo(u.kind, random_user(4001, "user01"), u.repetition);
  ASSERT_EQ(u.trajectory.samples.size(), again.samples.size());
  EXPECT_EQ(u.trajectory.samples.back().instrument[0].position_mm,
            again.samples.back().instrument[0].position_mm);
}

TEST(SyntheticStudy, RefusesInvalidDesigns) {
  SyntheticStudyOptions o;
  EXPECT_TRUE(o.is_valid(nullptr));
  o.teacher_demos = 0;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.users = 20000;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("kMaxSyntheticDemos"), std::string::npos);
  EXPECT_THROW((void)synthesize_study(o), InvalidArgument);
  o = {};
  o.users = 0;
  EXPECT_NO_THROW(
      (void)synthesize_study({.users = 0, .teacher_demos = 1, .teacher_null_demos = 0}));
  EXPECT_THROW((void)synthetic_study(o), InvalidArgument);  // nobody to test on
}

// The study is train on the teacher, recognise every user demonstration: recomputed by hand.
TEST(SyntheticStudy, IsTrainOnTheTeacherTestOnTheUsers) {
  const SyntheticStudyOptions o = small_study();
  const StudyResult r = synthetic_study(o);
  ASSERT_TRUE(r.training.has_value());
  const SyntheticStudySets s = synthesize_study(o);
  const RecognizerTrainingResult trained =
      GestureRecognizer::train(labeled(s.teacher), o.recognizer);
  const ConfusionMatrix m = evaluate(trained.recognizer, labeled(s.users));
  EXPECT_EQ(r.confusion.counts, m.counts);
  EXPECT_EQ(r.confusion.total(), s.users.size());
  // With a given model nothing is trained and the same counts come out.
  const StudyResult given = synthetic_study(o, &trained.recognizer);
  EXPECT_FALSE(given.training.has_value());
  EXPECT_EQ(given.confusion.counts, m.counts);
  const nlohmann::json j = to_json(r);
  EXPECT_EQ(j["test_demonstrations"], s.users.size());
  EXPECT_EQ(j["rows"].back(), kNullLabel);
  EXPECT_EQ(j["columns"].back(), "rejected");
  EXPECT_EQ(j["training"]["demonstrations"], s.teacher.size());
  EXPECT_TRUE(to_json(given)["training"].is_null());
}

TEST(SyntheticStudy, FolderRoundTrip) {
  const SyntheticStudySets s = synthesize_study(small_study());
  const auto dir = std::filesystem::temp_directory_path() / "onlinesurg_study_test";
  std::filesystem::remove_all(dir);
  (void)write_synthetic_set(dir, s.teacher);
  (void)write_synthetic_set(dir, s.users);
  const LabeledStudySets read = read_study_folder(dir, "teacher");
  EXPECT_EQ(read.train.size(), s.teacher.size());
  EXPECT_EQ(read.test.size(), s.users.size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace onlinesurg::gesture
