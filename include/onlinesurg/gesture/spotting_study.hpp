#pragma once
/// Spotting commands in a continuous stream, measured on synthetic surgeons
/// (jigsaws_synthetic.hpp): commands G7-G9 embedded at known times in long manipulation (trial
/// cycles G1-G6). Training users give isolated command demonstrations and manipulation streams
/// (the null model); every held-out user's stream is processed online, one 30 Hz line at a time
/// (features, block average, standardisation, GestureSpotter), with a normaliser fitted on an
/// unlabelled calibration recording of that user (no labels of the test user are used).

#include <cstdint>
#include <string>
#include <vector>

#include "onlinesurg/gesture/gaussian_gestures.hpp"
#include "onlinesurg/gesture/kinematics.hpp"
#include "onlinesurg/gesture/network.hpp"

namespace onlinesurg::gesture {

struct SpottingStudyOptions {
  std::uint64_t seed = 500;          ///< default 500; surgeons are random_surgeon(seed + k)
  int training_users = 4;            ///< default 4; [1, 20]
  int test_users = 3;                ///< default 3; [1, 20]
  int demos_per_command = 8;         ///< default 8 per training user and command; [1, 100]
  int manipulation_cycles = 20;      ///< default 20 cycles (~4 min) per training user; [1, 10000]
  int calibration_cycles = 10;       ///< default 10 cycles per test user, unlabelled; [1, 10000]
  int stream_cycles = 100;           ///< default 100 cycles (~20 min) per test user; [1, 100000]
  int min_gap_cycles = 2;            ///< default 2; commands every 2-4 cycles
  int max_gap_cycles = 4;            ///< default 4
  KinematicFeatureOptions features;  ///< default: slave arms, decimation 3 (10 Hz)
  GaussianGestureOptions model;
  SpottingNetworkOptions network;
  SpotterOptions spotter;    ///< frame_s is set from the decimation (decimation / 30 Hz)
  double max_delay_s = 0.5;  ///< default 0.5 s; detections later than this after the end miss
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct SpottingStudyUser {
  std::string name;
  SpottingScore score;
  double stream_s = 0;  ///< length of the stream
};

struct SpottingStudyResult {
  std::vector<SpottingStudyUser> users;
  SpottingScore total;  ///< pooled over test users
  double training_seconds = 0;
  double seconds_per_sample = 0;  ///< online cost per 30 Hz line, features + spotter
  std::size_t samples = 0;        ///< 30 Hz lines processed online
};

/// Runs the study (see the file comment). Throws InvalidArgument on invalid options.
[[nodiscard]] SpottingStudyResult run_spotting_study(const SpottingStudyOptions& options = {});

/// The study's command models and null model, trained on its training users: the network
/// run_spotting_study spots with (deterministic in the options). Throws InvalidArgument on
/// invalid options.
[[nodiscard]] GestureNetwork train_spotting_network(const SpottingStudyOptions& options);

/// Online processing of one stream (T×76) by a trained spotter: returns its reports. Adds the
/// processing time to `*seconds` when given.
[[nodiscard]] std::vector<SpottedCommand> spot_stream(GestureSpotter& spotter,
                                                      const KinematicNormalizer& normalizer,
                                                      const Eigen::MatrixXd& columns,
                                                      double* seconds = nullptr);

}  // namespace onlinesurg::gesture
