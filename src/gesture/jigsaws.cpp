#include "onlinesurg/gesture/jigsaws.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/features.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::gesture {
namespace {

namespace fs = std::filesystem;

/// "<task>_<user><trial>" -> user, trial; false when the stem does not name a trial of `task`.
bool split_trial_name(const std::string& stem, const std::string& task, std::string* user,
                      std::string* trial) {
  const std::string prefix = task + "_";
  if (stem.size() <= prefix.size() || stem.compare(0, prefix.size(), prefix) != 0) return false;
  const std::string rest = stem.substr(prefix.size());
  std::size_t digits = rest.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(rest[digits - 1]))) --digits;
  if (digits == 0 || digits == rest.size()) return false;
  for (std::size_t k = 0; k < digits; ++k) {
    if (!std::isalpha(static_cast<unsigned char>(rest[k]))) return false;
  }
  *user = rest.substr(0, digits);
  *trial = rest.substr(digits);
  return true;
}

/// Trial stems of `task` in `folder` -> file path.
std::map<std::string, fs::path> list_trials(const fs::path& folder, const std::string& task) {
  std::map<std::string, fs::path> out;
  std::error_code ec;
  for (const auto& entry : io::list_folder(folder)) {
    if (!entry.is_regular_file(ec) || entry.path().extension() != ".txt") continue;
    std::string user;
    std::string trial;
    const std::string stem = entry.path().stem().string();
    if (split_trial_name(stem, task, &user, &trial)) out[stem] = entry.path();
  }
  return out;
}

/// G-labels ordered by their number ("G2" before "G10"); other labels after, by name.
bool label_less(const std::string& a, const std::string& b) {
  auto number = [](const std::string& s) {
    if (s.size() < 2 || s[0] != 'G') return -1;
    int v = 0;
    for (std::size_t k = 1; k < s.size(); ++k) {
      if (!std::isdigit(static_cast<unsigned char>(s[k]))) return -1;
      v = v * 10 + (s[k] - '0');
      if (v > 1000000) return -1;
    }
    return v;
  };
  const int na = number(a);
  const int nb = number(b);
  if (na >= 0 && nb >= 0) return na != nb ? na < nb : a < b;
  if ((na >= 0) != (nb >= 0)) return na >= 0;
  return a < b;
}

}  // namespace

std::vector<std::string> JigsawsDataset::users() const {
  std::set<std::string> set;
  for (const JigsawsTrial& t : trials) set.insert(t.user);
  return {set.begin(), set.end()};
}

JigsawsDataset read_jigsaws_task(const fs::path& dir, const std::string& task,
                                 const JigsawsOptions& options) {
  check_options(options, "JigsawsOptions");
  check_argument(!task.empty(), "read_jigsaws_task: empty task name");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string(),
                     "not a folder (expected a JIGSAWS task folder with "
                     "kinematics/AllGestures/ and transcriptions/)");
  }
  const fs::path kin_dir = dir / "kinematics" / "AllGestures";
  const fs::path tr_dir = dir / "transcriptions";
  if (!fs::is_directory(kin_dir, ec)) {
    throw InputError(kin_dir.string(),
                     "missing folder (JIGSAWS layout: DIR/kinematics/AllGestures)");
  }
  if (!fs::is_directory(tr_dir, ec)) {
    throw InputError(tr_dir.string(), "missing folder (JIGSAWS layout: DIR/transcriptions)");
  }
  const auto kinematics = list_trials(kin_dir, task);
  const auto transcriptions = list_trials(tr_dir, task);
  JigsawsDataset data;
  data.task = task;
  for (const auto& [stem, path] : kinematics) {
    const auto it = transcriptions.find(stem);
    if (it == transcriptions.end()) {
      ++data.kinematics_without_transcription;
      continue;
    }
    JigsawsTrial trial;
    trial.name = stem;
    (void)split_trial_name(stem, task, &trial.user, &trial.trial);
    trial.columns = read_jigsaws_columns(path);
    trial.kinematics = jigsaws_trajectory(trial.columns, options);
    for (std::size_t n = 0; n < trial.kinematics.size(); ++n) {
      for (const InstrumentState& st : trial.kinematics.samples[n].instrument) {
        if (!st.position_mm.allFinite()) {  // e.g. 1e308 x position_scale
          throw InputError(path.string(), detail::concat("line ", n + 1,
                                                         ": a slave position is not finite after "
                                                         "scaling by ",
                                                         options.position_scale));
        }
      }
    }
    trial.segments = read_jigsaws_transcription(it->second);
    for (const JigsawsSegment& s : trial.segments) {
      if (static_cast<std::size_t>(s.end_frame) > trial.kinematics.size()) {
        throw InputError(it->second.string(),
                         detail::concat("segment ", s.start_frame, "..", s.end_frame, " (",
                                        s.gesture, ") ends after the last of the ",
                                        trial.kinematics.size(), " frames of ", path.string()));
      }
    }
    data.trials.push_back(std::move(trial));
  }
  for (const auto& [stem, path] : transcriptions) {
    if (kinematics.find(stem) == kinematics.end()) ++data.transcription_without_kinematics;
  }
  if (data.trials.empty()) {
    throw InputError(
        dir.string(),
        detail::concat("no trial of task '", task, "' with both kinematics/AllGestures/", task,
                       "_<User><Trial>.txt and transcriptions/", task, "_<User><Trial>.txt (",
                       kinematics.size(), " kinematics files, ", transcriptions.size(),
                       " transcriptions)"));
  }
  std::sort(data.trials.begin(), data.trials.end(), [](const auto& a, const auto& b) {
    return a.user != b.user ? a.user < b.user : a.trial < b.trial;
  });
  return data;
}

std::vector<std::string> jigsaws_labels(const JigsawsDataset& data) {
  std::set<std::string> label_set;
  for (const JigsawsTrial& t : data.trials) {
    for (const JigsawsSegment& s : t.segments) label_set.insert(s.gesture);
  }
  std::vector<std::string> labels(label_set.begin(), label_set.end());
  std::sort(labels.begin(), labels.end(), label_less);
  return labels;
}

bool JigsawsEvaluationOptions::is_valid(std::string* why) const { return recognizer.is_valid(why); }

double JigsawsUserResult::segment_accuracy() const {
  return segments > 0 ? static_cast<double>(correct_segments) / static_cast<double>(segments) : 0;
}

double JigsawsUserResult::frame_accuracy() const {
  return frames > 0 ? static_cast<double>(correct_frames) / static_cast<double>(frames) : 0;
}

double JigsawsEvaluation::mean_segment_accuracy() const {
  double sum = 0;
  for (const auto& u : users) sum += u.segment_accuracy();
  return users.empty() ? 0 : sum / static_cast<double>(users.size());
}

double JigsawsEvaluation::mean_frame_accuracy() const {
  double sum = 0;
  for (const auto& u : users) sum += u.frame_accuracy();
  return users.empty() ? 0 : sum / static_cast<double>(users.size());
}

double JigsawsEvaluation::pooled_frame_accuracy() const {
  std::size_t frames = 0;
  std::size_t correct = 0;
  for (const auto& u : users) {
    frames += u.frames;
    correct += u.correct_frames;
  }
  return frames > 0 ? static_cast<double>(correct) / static_cast<double>(frames) : 0;
}

JigsawsEvaluation evaluate_jigsaws_louo(const JigsawsDataset& data,
                                        const JigsawsEvaluationOptions& options,
                                        const ProgressCallback& progress) {
  check_options(options, "JigsawsEvaluationOptions");
  const std::vector<std::string> users = data.users();
  check_argument(users.size() >= 2, "evaluate_jigsaws_louo: leave-one-user-out needs at least two ",
                 "users, got ", users.size());
  Stopwatch watch;
  JigsawsEvaluation result;
  result.task = data.task;
  const std::vector<std::string> labels = jigsaws_labels(data);
  auto index_of = [&labels](const std::string& label) {
    return static_cast<Eigen::Index>(std::find(labels.begin(), labels.end(), label) -
                                     labels.begin());
  };
  const auto g = static_cast<Eigen::Index>(labels.size());
  result.confusion.labels = labels;
  result.confusion.counts = Eigen::MatrixXi::Zero(g + 1, g + 1);
  const RecognizerOptions& ro = options.recognizer;
  for (std::size_t u = 0; u < users.size(); ++u) {
    JigsawsUserResult r;
    r.user = users[u];
    std::vector<LabeledTrajectory> train;
    for (const JigsawsTrial& t : data.trials) {
      if (t.user == r.user) continue;
      for (LabeledTrajectory& seg : jigsaws_labeled_segments(t.kinematics, t.segments)) {
        if (extract_features(seg.trajectory, ro.features).rows() < ro.min_symbols) {
          ++r.skipped_training_segments;
          continue;
        }
        train.push_back(std::move(seg));
        ++r.training_segments;
      }
    }
    check_argument(!train.empty(), "evaluate_jigsaws_louo: without user ", r.user,
                   " no segment is long enough to train on (spacing ", ro.features.spacing_mm,
                   " mm, min_symbols ", ro.min_symbols, ")");
    const GestureRecognizer recognizer = GestureRecognizer::train(train, ro).recognizer;
    for (const JigsawsTrial& t : data.trials) {
      if (t.user != r.user) continue;
      const std::vector<LabeledTrajectory> segments =
          jigsaws_labeled_segments(t.kinematics, t.segments);
      for (const LabeledTrajectory& seg : segments) {
        const std::size_t frames = seg.trajectory.size();
        ++r.segments;
        r.frames += frames;
        Eigen::Index column = g;  // no prediction
        const bool known = std::any_of(recognizer.gestures().begin(), recognizer.gestures().end(),
                                       [&](const auto& m) { return m.name == seg.label; });
        if (!known) ++r.unseen_label_segments;
        const RecognitionResult rec = recognizer.recognize(seg.trajectory);
        if (rec.status == RecognitionStatus::kTooShort) {
          ++r.too_short_segments;
        } else {
          // Classification by maximum likelihood; the rejection rule is not used (no null class).
          column = index_of(rec.gesture);
          if (rec.gesture == seg.label) {
            ++r.correct_segments;
            r.correct_frames += frames;
          }
        }
        ++result.confusion.counts(index_of(seg.label), column);
      }
    }
    result.users.push_back(r);
    report_progress(progress, u + 1, users.size(), "leave-one-user-out");
  }
  result.seconds = watch.seconds();
  return result;
}

}  // namespace onlinesurg::gesture
