#include <algorithm>
#include <map>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/jigsaws.hpp"

namespace onlinesurg::gesture {
namespace {

using TrialFeatures = std::vector<Eigen::MatrixXd>;  ///< one matrix per trial of the data set

/// Features of every trial for one spacing. They do not depend on the fold: normalisation uses
/// the trial's (or the user's) frames, never labels.
TrialFeatures trial_features(const JigsawsDataset& data, const JigsawsKinematicOptions& o,
                             int decimation) {
  KinematicFeatureOptions f = o.features;
  f.decimation = decimation;
  TrialFeatures out(data.trials.size());
  if (o.normalization == KinematicNormalization::kPerTrial) {
    for (std::size_t k = 0; k < data.trials.size(); ++k) {
      const Eigen::MatrixXd& c = data.trials[k].columns;
      out[k] = KinematicNormalizer::fit(c, f).apply(c);
    }
    return out;
  }
  std::map<std::string, std::vector<const Eigen::MatrixXd*>> by_user;
  for (const JigsawsTrial& t : data.trials) by_user[t.user].push_back(&t.columns);
  std::map<std::string, KinematicNormalizer> normalizers;
  for (const auto& [user, trials] : by_user)
    normalizers[user] = KinematicNormalizer::fit(trials, f);
  for (std::size_t k = 0; k < data.trials.size(); ++k) {
    out[k] = normalizers[data.trials[k].user].apply(data.trials[k].columns);
  }
  return out;
}

Eigen::MatrixXd segment_rows(const Eigen::MatrixXd& features, const JigsawsSegment& s, int d) {
  const Eigen::Index a = (s.start_frame - 1) / d;
  const Eigen::Index b = std::min<Eigen::Index>((s.end_frame - 1) / d, features.rows() - 1);
  return features.middleRows(a, b - a + 1);
}

struct FoldModels {
  GaussianGestureSet set;
  std::vector<std::vector<std::string>> transcriptions;
  std::size_t segments = 0;
};

FoldModels train_fold(const JigsawsDataset& data, const TrialFeatures& features,
                      const std::vector<std::size_t>& trials, int d,
                      const JigsawsKinematicOptions& o, const std::vector<std::string>& labels) {
  FoldModels f;
  std::vector<LabeledObservations> train;
  for (const std::size_t k : trials) {
    std::vector<std::string> seq;
    for (const JigsawsSegment& s : data.trials[k].segments) {
      train.push_back({s.gesture, segment_rows(features[k], s, d)});
      seq.push_back(s.gesture);
    }
    f.transcriptions.push_back(seq);
  }
  f.segments = train.size();
  f.set = train_gaussian_gestures(train, o.model, labels);
  return f;
}

Eigen::Index column_of(const std::vector<std::string>& labels, const std::string& label) {
  return static_cast<Eigen::Index>(std::find(labels.begin(), labels.end(), label) - labels.begin());
}

/// Given segments of the test trials, classified; frames weighted.
void score_given(const JigsawsDataset& data, const TrialFeatures& features,
                 const GaussianGestureSet& set, const std::vector<std::size_t>& trials, int d,
                 JigsawsKinematicUserResult* r, ConfusionMatrix* confusion) {
  for (const std::size_t k : trials) {
    for (const JigsawsSegment& s : data.trials[k].segments) {
      const auto frames = static_cast<std::size_t>(s.end_frame - s.start_frame + 1);
      ++r->given.segments;
      r->given.frames += frames;
      if (set.index_of(s.gesture) < 0) ++r->unseen_label_segments;
      const int g = classify(set, segment_rows(features[k], s, d));
      if (g < 0) ++r->too_short_segments;
      const std::string predicted = g < 0 ? "" : set.labels[static_cast<std::size_t>(g)];
      if (predicted == s.gesture) {
        ++r->given.correct_segments;
        r->given.correct_frames += frames;
      }
      if (confusion != nullptr) {
        const Eigen::Index row = column_of(confusion->labels, s.gesture);
        const Eigen::Index col = g < 0 ? static_cast<Eigen::Index>(confusion->labels.size())
                                       : column_of(confusion->labels, predicted);
        confusion->counts(row, col) += static_cast<int>(frames);
      }
    }
  }
}

/// Whole test trials decoded by the network; every labelled frame scored.
void score_unsegmented(const JigsawsDataset& data, const TrialFeatures& features,
                       const GaussianGestureSet& set, const GestureNetwork& network,
                       const std::vector<std::size_t>& trials, int d, JigsawsKinematicUserResult* r,
                       ConfusionMatrix* confusion) {
  for (const std::size_t k : trials) {
    std::vector<int> label(static_cast<std::size_t>(features[k].rows()), -1);
    for (const NetworkSegment& seg : network.decode(features[k])) {
      for (int f = seg.start; f <= seg.end; ++f) label[static_cast<std::size_t>(f)] = seg.model;
    }
    for (const JigsawsSegment& s : data.trials[k].segments) {
      ++r->unsegmented.segments;
      for (int f = s.start_frame - 1; f < s.end_frame; ++f) {
        const int g = label[std::min(static_cast<std::size_t>(f / d), label.size() - 1)];
        const std::string predicted = set.labels[static_cast<std::size_t>(g)];
        ++r->unsegmented.frames;
        if (predicted == s.gesture) ++r->unsegmented.correct_frames;
        if (confusion != nullptr) {
          ++confusion->counts(column_of(confusion->labels, s.gesture),
                              column_of(confusion->labels, predicted));
        }
      }
    }
  }
}

std::vector<std::size_t> trials_of(const JigsawsDataset& data,
                                   const std::vector<std::string>& users) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < data.trials.size(); ++k) {
    if (std::find(users.begin(), users.end(), data.trials[k].user) != users.end()) out.push_back(k);
  }
  return out;
}

/// Mean given-segment frame accuracy over folds of the training users, for one spacing.
double cross_validate(const JigsawsDataset& data, const TrialFeatures& features, int d,
                      const std::vector<std::string>& users, const JigsawsKinematicOptions& o,
                      const std::vector<std::string>& labels) {
  const std::size_t folds =
      std::min<std::size_t>(static_cast<std::size_t>(o.cv_folds), users.size());
  double sum = 0;
  for (std::size_t f = 0; f < folds; ++f) {
    std::vector<std::string> train_users;
    std::vector<std::string> test_users;
    for (std::size_t u = 0; u < users.size(); ++u) {
      (u % folds == f ? test_users : train_users).push_back(users[u]);
    }
    const FoldModels m = train_fold(data, features, trials_of(data, train_users), d, o, labels);
    JigsawsKinematicUserResult r;
    score_given(data, features, m.set, trials_of(data, test_users), d, &r, nullptr);
    sum += r.given.frame_accuracy();
  }
  return sum / static_cast<double>(folds);
}

}  // namespace

bool JigsawsKinematicOptions::is_valid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!features.is_valid(why) || !model.is_valid(why)) return false;
  if (decimation_candidates.empty() || decimation_candidates.size() > 8) {
    return fail("decimation_candidates: 1 to 8 values");
  }
  for (const int d : decimation_candidates) {
    if (d < 1 || d > 60) return fail("decimation_candidates in [1, 60]");
  }
  if (cv_folds < 2 || cv_folds > 20) return fail("cv_folds in [2, 20]");
  if (!(grammar_smoothing > 0)) return fail("grammar_smoothing > 0");
  return true;
}

double JigsawsSettingResult::segment_accuracy() const {
  return segments > 0 ? static_cast<double>(correct_segments) / static_cast<double>(segments) : 0;
}

double JigsawsSettingResult::frame_accuracy() const {
  return frames > 0 ? static_cast<double>(correct_frames) / static_cast<double>(frames) : 0;
}

double JigsawsKinematicEvaluation::mean_given_frame_accuracy() const {
  double s = 0;
  for (const auto& u : users) s += u.given.frame_accuracy();
  return users.empty() ? 0 : s / static_cast<double>(users.size());
}

double JigsawsKinematicEvaluation::mean_given_segment_accuracy() const {
  double s = 0;
  for (const auto& u : users) s += u.given.segment_accuracy();
  return users.empty() ? 0 : s / static_cast<double>(users.size());
}

double JigsawsKinematicEvaluation::mean_unsegmented_frame_accuracy() const {
  double s = 0;
  for (const auto& u : users) s += u.unsegmented.frame_accuracy();
  return users.empty() ? 0 : s / static_cast<double>(users.size());
}

JigsawsKinematicEvaluation evaluate_jigsaws_kinematic_louo(const JigsawsDataset& data,
                                                           const JigsawsKinematicOptions& options,
                                                           const ProgressCallback& progress) {
  check_options(options, "JigsawsKinematicOptions");
  const std::vector<std::string> users = data.users();
  check_argument(users.size() >= 2, "evaluate_jigsaws_kinematic_louo: leave-one-user-out needs ",
                 "at least two users, got ", users.size());
  for (const JigsawsTrial& t : data.trials) {
    check_argument(t.columns.cols() == kJigsawsColumns && t.columns.rows() >= 1,
                   "evaluate_jigsaws_kinematic_louo: trial ", t.name,
                   " has no 76-column kinematics");
  }
  Stopwatch watch;
  JigsawsKinematicEvaluation e;
  e.task = data.task;
  const std::vector<std::string> labels = jigsaws_labels(data);
  const auto g = static_cast<Eigen::Index>(labels.size());
  e.given_confusion = {labels, Eigen::MatrixXi::Zero(g + 1, g + 1)};
  e.unsegmented_confusion = {labels, Eigen::MatrixXi::Zero(g + 1, g + 1)};
  std::map<int, TrialFeatures> features;
  for (const int d : options.decimation_candidates) features[d] = trial_features(data, options, d);
  for (std::size_t u = 0; u < users.size(); ++u) {
    JigsawsKinematicUserResult r;
    r.user = users[u];
    std::vector<std::string> train_users = users;
    train_users.erase(train_users.begin() + static_cast<std::ptrdiff_t>(u));
    r.decimation = options.decimation_candidates.front();
    // Cross-validation needs two training users at least; otherwise the first candidate.
    if (options.decimation_candidates.size() > 1 && train_users.size() >= 2) {
      double best = -1;
      for (const int d : options.decimation_candidates) {
        const double score = cross_validate(data, features[d], d, train_users, options, labels);
        if (score > best) {
          best = score;
          r.decimation = d;
        }
      }
      r.cv_frame_accuracy = best;
    }
    const int d = r.decimation;
    const FoldModels m =
        train_fold(data, features[d], trials_of(data, train_users), d, options, labels);
    r.training_segments = m.segments;
    const std::vector<std::size_t> test = trials_of(data, {r.user});
    score_given(data, features[d], m.set, test, d, &r, &e.given_confusion);
    const GestureNetwork network =
        recognition_network(m.set, m.transcriptions, options.grammar_smoothing);
    score_unsegmented(data, features[d], m.set, network, test, d, &r, &e.unsegmented_confusion);
    e.users.push_back(r);
    report_progress(progress, u + 1, users.size(), "leave-one-user-out (kinematic)");
  }
  e.seconds = watch.seconds();
  return e;
}

}  // namespace onlinesurg::gesture
