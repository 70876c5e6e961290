#pragma once
/// The hybrid instrument tracker of Sec. 3.2.2 (Fig. 3.2): kinematic prediction s̃ → space-time
/// correction (3.7)-(3.8) → Kalman prior with Brownian motion (3.9)-(3.11) → CCD (3.12)-(3.25) →
/// shaft end (3.26)-(3.29) → Kalman correction → coherence check (3.31) → (re-)initialisation from
/// the octree of corrections or a global search; the tip follows (3.30).
///
/// Per frame the tracker reuses its buffers (CCD samples, shaft-end ROI, histograms, features,
/// the correction ring buffer): once they have grown, a tracked frame allocates nothing
/// (bench_tracking_allocation counts it); re-initialisation (global search) still allocates.
/// Thread safety: one tracker per image stream; distinct trackers may run in distinct threads.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/core/kalman.hpp"
#include "onlinesurg/tracking/ccd.hpp"
#include "onlinesurg/tracking/coherence.hpp"
#include "onlinesurg/tracking/reinit.hpp"
#include "onlinesurg/tracking/shaft_end.hpp"
#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

/// Brownian motion of (3.9)-(3.11) and the measurement noise of the CCD + shaft-end measurement.
struct MotionOptions {
  double sigma_position_px = 2.0;  ///< default 2 px; σ_tx = σ_ty per frame (3.10), > 0
  double sigma_theta_rad = 0.01;   ///< default 0.01 rad; σ_θ per frame (3.10), > 0
  double sigma_scale = 0.03;  ///< default 0.03; σ_s of the scale factor s ~ N(1, σ_s²) (3.11), > 0
  double measurement_px = 0.7;           ///< default 0.7 px; σ of the measured tx, ty, > 0
  double measurement_width_px = 0.7;     ///< default 0.7 px; σ of the measured hx, > 0
  double measurement_theta_rad = 0.004;  ///< default 0.004 rad; σ of the measured θ, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct TrackerOptions {
  CcdOptions ccd;
  ShaftEndOptions shaft_end;
  MotionOptions motion;
  HistogramOptions histogram;
  OctreeOptions octree;
  GlobalSearchOptions global_search;
  int correction_frames = 8;          ///< default 8; k of (3.7), frames averaged, ≥ 1
  double coherence_threshold = 0.45;  ///< default 0.45; φ_H of (3.31), in (0, 1]
  double min_contrast = 1.5;  ///< default 1.5; CCD F/B Mahalanobis separation for a good frame, ≥ 0
  double min_visible_fraction =
      0.25;  ///< default 0.25; of the first 140 px of the model in view, [0, 1]
  double max_axial_jump_px = 30.0;  ///< default 30 px; larger shaft-end moves are ignored, > 0
  /// default 6 px; while tracking with a full correction window (correction_frames good frames
  /// since the last (re-)initialisation), a shaft end farther than this along the axis from the
  /// prior (the corrected prediction after the Kalman prediction, good to ~2 px) is
  /// taken for a foreign edge (a second instrument across the distal end: its silhouette is
  /// the strongest transition the end rays meet) and ignored: the position along the axis stays
  /// the prior's, whose kinematic correction the accepted frames keep, > 0
  double max_axial_innovation_px = 6.0;
  /// default 3; a larger innovation that stays the same (within half max_axial_innovation_px)
  /// for this many tracked frames in a row is believed: not a foreign edge, which moves with the
  /// other instrument, but a prior that drifted (a kinematic error that changed faster than the
  /// correction follows, a re-initialisation on a poor end); the correction restarts from that
  /// frame, as after a re-initialisation, ≥ 1
  int axial_innovation_frames = 3;
  double max_correction_px = 70.0;  ///< default 70 px; a kinematic error |s̃ − s| above this is not
                                    ///< believed (the frame counts as lost), > 0
  double max_prediction_px = 1e6;  ///< default 1e6 px; a predicted corner or tip farther from the
                                   ///< image origin is invalid input (kinematics gone wrong), > 0
  double max_position_mm = 1e5;    ///< default 1e5 mm; likewise for the predicted 3D position, > 0
  int time_reset_frames = 3;       ///< default 3; after this many frames in a row whose time is not
                              ///< after the last accepted one, the clock is taken as restarted (or
                              ///< the last time as bogus) and the tracker re-initialises there, ≥ 1

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class TrackStatus {
  kTracking,      ///< measured and coherent
  kRecovered,     ///< measured and coherent after a loss (first good frame)
  kLost,          ///< measurement failed or incoherent; the corrected prediction is reported
  kOutOfView,     ///< the corrected prediction is outside the image
  kInvalidInput,  ///< empty/wrong-type frame, NaN prediction or time not increasing
};
[[nodiscard]] const char* to_string(TrackStatus status);

/// How the state of a frame was initialised.
enum class InitSource { kPrediction, kOctree, kGlobalSearch };
[[nodiscard]] const char* to_string(InitSource source);

struct FrameResult {
  TrackStatus status = TrackStatus::kInvalidInput;
  ShaftState state;      ///< s: tracked (or corrected prediction when not good)
  ShaftState predicted;  ///< s̃: kinematic prediction
  ShaftState corrected;  ///< ŝ of (3.8)
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();            ///< x_e of (3.30)
  Eigen::Vector2d predicted_tip = Eigen::Vector2d::Zero();  ///< (g ∘ f_e)(q)
  double coherence = 1.0;  ///< D_BHA against the model histogram (0 on the first frame)
  double contrast = 0.0;   ///< CCD F/B separation
  CcdStatus ccd = CcdStatus::kTooFewSamples;
  int ccd_iterations = 0;
  bool shaft_end_found = false;
  InitSource init = InitSource::kPrediction;
  const char* reason = "";  ///< why a frame was not good (static string)
  double seconds = 0.0;
  [[nodiscard]] bool good() const {
    return status == TrackStatus::kTracking || status == TrackStatus::kRecovered;
  }
};

/// Space-time correction (3.7)-(3.8) with the ERRATA average over the last k good frames, on
/// (tx, ty, θ).
class SpaceTimeCorrection {
 public:
  explicit SpaceTimeCorrection(int frames);
  void push(const ShaftState& predicted, const ShaftState& tracked);
  /// ē = (1/k) Σ (s̃ − s) over the stored frames; zero when empty.
  [[nodiscard]] Eigen::Vector3d error() const;
  /// ŝ = s̃ − ē (3.8) on tx, ty, θ.
  [[nodiscard]] ShaftState correct(const ShaftState& predicted) const;
  void reset(const Eigen::Vector3d& error);
  void clear() { count_ = next_ = 0; }
  [[nodiscard]] int size() const { return count_; }

 private:
  int frames_;
  std::vector<Eigen::Vector3d> errors_;  // ring buffer of capacity k, allocated once
  int count_ = 0, next_ = 0;
};

class InstrumentTracker {
 public:
  /// Throws InvalidArgument for invalid options.
  explicit InstrumentTracker(const TrackerOptions& options = {});
  /// Tracks one frame (CV_8UC3 BGR) with its kinematic prediction. Never throws for bad frames
  /// or predictions: those give kInvalidInput, the last reported estimate held (always finite),
  /// and a re-initialisation on the next good frame.
  [[nodiscard]] FrameResult track(const cv::Mat& frame, const KinematicPrediction& prediction);
  /// Forgets everything (the octree too).
  void reset();
  [[nodiscard]] int losses() const { return losses_; }
  [[nodiscard]] int recoveries() const { return recoveries_; }
  [[nodiscard]] const CorrectionOctree& octree() const { return octree_; }
  [[nodiscard]] const TrackerOptions& options() const { return options_; }

 private:
  struct Measurement {
    bool good = false;
    ShaftState state;
    double coherence = 1.0, contrast = 0.0;
    CcdStatus ccd = CcdStatus::kTooFewSamples;
    int iterations = 0;
    bool end_found = false;
    bool reanchor = false;  // a persistent innovation was believed: the correction restarts
    const char* reason = "";
    Eigen::Matrix<double, 5, 5> covariance;
    InitSource source = InitSource::kPrediction;  // the hypothesis it started from
  };
  Measurement measure(const cv::Mat& frame, const ShaftState& prior,
                      const Eigen::Matrix<double, 5, 5>& covariance, const ShaftState& predicted,
                      bool need_end);
  void mark_lost();
  /// max_axial_innovation_px and axial_innovation_frames: whether a found shaft end `along` px
  /// along the axis from the prior is believed; `reanchor` is set when it is for persisting.
  [[nodiscard]] bool believe_end(double along, bool need_end, bool& reanchor);
  /// input_problem, counting frames refused for their time (time_reset_frames).
  [[nodiscard]] const char* check_input(const cv::Mat& frame, const KinematicPrediction& prediction,
                                        const ShaftState& s_tilde);
  /// Why the frame or prediction cannot be tracked (nullptr: they can).
  [[nodiscard]] const char* input_problem(const cv::Mat& frame,
                                          const KinematicPrediction& prediction,
                                          const ShaftState& s_tilde) const;
  /// The tracked scale follows the depth change the kinematics report.
  void follow_scale(const ShaftState& s_tilde);
  /// (Re-)initialisation: octree recall, the current correction, the global search, in turn.
  Measurement reinitialise(const cv::Mat& frame, const KinematicPrediction& prediction,
                           const ShaftState& s_hat, const ShaftState& s_tilde);
  /// A good measurement updates the correction, the octree, the model histogram and the scale.
  void accept(const Measurement& m, const ShaftState& s_tilde,
              const KinematicPrediction& prediction, FrameResult& result);

  TrackerOptions options_;
  CcdFitter ccd_;
  CorrectionOctree octree_;
  SpaceTimeCorrection correction_;
  KalmanFilter<5, 5> kalman_;
  Eigen::Matrix<double, 5, 5> covariance_;
  cv::Mat model_histogram_;
  cv::Mat observed_histogram_;  // H_O of the last measurement
  ShaftEndWorkspace end_workspace_;
  HistogramWorkspace histogram_workspace_;
  bool lost_ = true;
  bool ever_tracked_ = false;
  bool has_time_ = false;
  double last_time_ = 0.0;
  int stale_time_frames_ = 0;  // frames in a row refused for their time
  ShaftState last_state_;      // reported for invalid input (a hold, never the invalid values)
  Eigen::Vector2d last_tip_ = Eigen::Vector2d::Zero();
  bool has_scale_ = false;
  double hx_ = 0.0, hy_ = 0.0;                      // tracked scale
  double taper_ = 0.0;                              // tracked perspective taper (1/px)
  double predicted_hx_ = 0.0, predicted_hy_ = 0.0;  // s̃ scale of the previous frame
  int losses_ = 0, recoveries_ = 0;
  double rejected_innovation_ = 0.0;  // px along the axis, of the last shaft end not believed
  int rejected_run_ = 0;  // frames in a row whose shaft end was not believed, same innovation
};

}  // namespace onlinesurg::tracking
