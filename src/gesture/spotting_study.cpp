#include "onlinesurg/gesture/spotting_study.hpp"

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/gesture/jigsaws_synthetic.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kRateHz = 30.0;

SyntheticSurgeon surgeon(const SpottingStudyOptions& o, int k) {
  return random_surgeon(o.seed + static_cast<std::uint64_t>(k), std::string(1, 'B' + k));
}

std::vector<TrueCommand> commands_of(const SyntheticKinematics& k) {
  std::vector<TrueCommand> out;
  for (const JigsawsSegment& s : k.segments) {
    if (std::stoi(s.gesture.substr(1)) >= kSyntheticCommandFirst) {
      out.push_back({s.gesture, s.start_frame - 1, s.end_frame - 1});
    }
  }
  return out;
}

}  // namespace

bool SpottingStudyOptions::is_valid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (training_users < 1 || training_users > 20) return fail("training_users in [1, 20]");
  if (test_users < 1 || test_users > 20) return fail("test_users in [1, 20]");
  if (demos_per_command < 1 || demos_per_command > 100)
    return fail("demos_per_command in [1, 100]");
  if (manipulation_cycles < 1 || manipulation_cycles > 10000) return fail("manipulation_cycles");
  if (calibration_cycles < 1 || calibration_cycles > 10000) return fail("calibration_cycles");
  if (stream_cycles < 1 || stream_cycles > 100000) return fail("stream_cycles");
  if (min_gap_cycles < 1 || max_gap_cycles < min_gap_cycles) return fail("1 <= min_gap <= max_gap");
  if (!(max_delay_s >= 0)) return fail("max_delay_s >= 0");
  return features.is_valid(why) && model.is_valid(why) && network.is_valid(why);
}

std::vector<SpottedCommand> spot_stream(GestureSpotter& spotter,
                                        const KinematicNormalizer& normalizer,
                                        const Eigen::MatrixXd& columns, double* seconds) {
  const int d = normalizer.options().decimation;
  Eigen::RowVectorXd frame(normalizer.options().dimension());
  Eigen::RowVectorXd block = Eigen::RowVectorXd::Zero(frame.size());
  std::vector<SpottedCommand> out;
  spotter.reset();
  Stopwatch watch;
  int in_block = 0;
  for (Eigen::Index t = 0; t < columns.rows(); ++t) {
    normalizer.frame_features(columns.row(t), frame);
    block += frame;
    if (++in_block < d && t + 1 < columns.rows()) continue;
    block /= static_cast<double>(in_block);
    normalizer.standardize(block);
    if (auto c = spotter.push(block)) out.push_back(*c);
    block.setZero();
    in_block = 0;
  }
  if (seconds != nullptr) *seconds += watch.seconds();
  return out;
}

GestureNetwork train_spotting_network(const SpottingStudyOptions& o) {
  check_options(o, "SpottingStudyOptions");
  std::vector<LabeledObservations> demos;
  std::vector<ObservationMatrix> manipulation;
  for (int u = 0; u < o.training_users; ++u) {
    const SyntheticSurgeon s = surgeon(o, u);
    const SyntheticKinematics manip = synthesize_jigsaws_trial(s, 1, o.manipulation_cycles);
    const KinematicNormalizer n = KinematicNormalizer::fit(manip.columns, o.features);
    manipulation.push_back(n.apply(manip.columns));
    for (int c = kSyntheticCommandFirst; c <= kSyntheticGestureCount; ++c) {
      for (int r = 0; r < o.demos_per_command; ++r) {
        const SyntheticKinematics demo =
            synthesize_gesture_sequence(s, {c}, static_cast<std::uint64_t>(100 * c + r));
        demos.push_back({demo.segments[0].gesture, n.apply(demo.columns)});
      }
    }
  }
  const GaussianGestureSet set = train_gaussian_gestures(demos, o.model);
  return spotting_network(set, manipulation, o.model, o.network);
}

SpottingStudyResult run_spotting_study(const SpottingStudyOptions& options) {
  check_options(options, "SpottingStudyOptions");
  SpottingStudyResult result;
  Stopwatch training;
  SpotterOptions so = options.spotter;
  so.frame_s = options.features.decimation / kRateHz;
  GestureSpotter spotter(train_spotting_network(options), so);
  result.training_seconds = training.seconds();
  const SpottingScoreOptions score_options{.decimation = options.features.decimation,
                                           .rate_hz = kRateHz,
                                           .max_delay_s = options.max_delay_s};
  std::vector<SpottedCommand> all_reports;
  double online = 0;
  double manipulation_s = 0;
  double delay_sum = 0;
  for (int k = 0; k < options.test_users; ++k) {
    const SyntheticSurgeon s = surgeon(options, options.training_users + k);
    const SyntheticKinematics calibration =
        synthesize_jigsaws_trial(s, 900, options.calibration_cycles);
    const KinematicNormalizer n = KinematicNormalizer::fit(calibration.columns, options.features);
    const SyntheticKinematics stream = synthesize_command_stream(
        s, options.stream_cycles, options.min_gap_cycles, options.max_gap_cycles, 7);
    const std::vector<SpottedCommand> reports = spot_stream(spotter, n, stream.columns, &online);
    SpottingStudyUser u;
    u.name = s.name;
    u.stream_s = static_cast<double>(stream.columns.rows()) / kRateHz;
    u.score = score_spotting(reports, commands_of(stream), static_cast<int>(stream.columns.rows()),
                             score_options);
    result.samples += static_cast<std::size_t>(stream.columns.rows());
    result.total.commands += u.score.commands;
    result.total.detected += u.score.detected;
    result.total.false_alarms += u.score.false_alarms;
    manipulation_s += u.score.manipulation_s;
    delay_sum += u.score.mean_delay_s * static_cast<double>(u.score.detected);
    result.total.max_delay_s = std::max(result.total.max_delay_s, u.score.max_delay_s);
    result.users.push_back(u);
  }
  result.total.manipulation_s = manipulation_s;
  result.total.mean_delay_s =
      result.total.detected > 0 ? delay_sum / static_cast<double>(result.total.detected) : 0;
  result.seconds_per_sample = result.samples > 0 ? online / static_cast<double>(result.samples) : 0;
  return result;
}

}  // namespace onlinesurg::gesture
