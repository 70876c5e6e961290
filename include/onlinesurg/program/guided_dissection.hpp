#pragma once
/// The reference surgical program "guided dissection" (dissertation Sec. 1.2, Fig. 1.6; Sec.
/// 5.2.4: a surgical program is a state machine whose transitions are events), run in closed
/// loop on device interfaces (adapters::ArmInterface, HapticInterface, StereoCameraInterface), so
/// the same program drives simulated devices now and DDS devices later.
///
/// Steps (states in parentheses):
///  1. (await_gesture) the operator's manipulation is classified by the gesture recogniser with
///     rejection; only the configured command gesture starts the program, anything else ends in
///     "rejected" (nothing moved);
///  2. (follow, follow_hold) the laparoscope follows the instrument for `follow.frames` frames:
///     the operator moves the instrument (the harness drives its arm), each frame is ray traced
///     by sim::LaparoscopeSequence::render_view from the laparoscope arm's pose (PAL), the hybrid
///     tracker (tracking::InstrumentTracker, Sec. 3.2.2) refines the kinematic prediction of both
///     arms' readings (measured_cp, through a base-to-base calibration error), and the camera
///     servo (4.21)–(4.24) moves the laparoscope arm so the tracked tip goes to the image centre.
///     A frame the tracker does not trust fires vision_lost: the camera holds (zero velocity)
///     until a trusted frame fires vision_regained. After the last frame the step ends (done when
///     tracking with the true tip within centre_tolerance_px of the centre, else failed: the
///     camera just stays where it is) and the program goes on to step 3 either way. Without a
///     laparoscope arm the step is skipped;
///  3. (servo) image-based visual servoing of the instrument to the marked incision point under
///     the trocar constraint (control::InstrumentServo, position-based until the tip is in both
///     laparoscope images), closed loop through ArmInterface::servo_cv;
///  4. (depth) the micro stereo depth chain (experiment::evaluate_simulated_pair: projector,
///     pattern decoding, GCP stereo) scored on the simulator's disparity, then the structure to
///     cut extracted from the rectified left micro image (control::extract_structure: the
///     marking of the tissue, depth.scene.marking, segmented and traced, triangulated with the
///     step's disparity, a cut plane fitted): the cut plane frame K and the path step 5 follows.
///     The extracted path and plane are scored against the marking's exact curve
///     (sim::marking_curve). No structure found (nothing marked, or not usable) fires
///     vision_lost: the safe state, the reason in GuidedDissectionResult::extraction_message
///     (the cut never starts without a path). Skipped without a pattern: step 5 then follows
///     the planned path (path_amplitude, ...), which is also its truth;
///  5. (cutting, cut_hold, cut_paused) guided cutting along the extracted path at the haptic rate:
///     control::HapticGuide (virtual fixture, Kalman bridge between vision frames), its force sent
///     through HapticInterface::servo_cf; the operator's pedal pauses (zero force), lost vision
///     lets the fixture fade to a hold;
///  6. (done) the cut deviation from the true curve (the marking's, in K; the planned path when
///     step 4 was skipped) and the time of every step.
/// Both devices are read in every active step (servo and cut). Faults (device not answering,
/// non-finite measurement, abort) enter the safe state "safe" from
/// anywhere: zero force to the master, zero velocity to the arm, nothing else is commanded.
///
/// Frames: W is the instrument arm's base and the laparoscope arm's base (hand-eye identity in
/// truth; the tracker's prediction believes a slightly wrong one, FollowOptions), the left
/// laparoscope camera at its home pose. Step 3 works in the laparoscope's pose at its start.
///
/// Simplifications of this slice (honest list): the blade is a planar kinematic model of the
/// cut plane (the guide's v, ω integrated), not moved through the arm; the blade measurement of a
/// micro-camera frame is the true blade plus Gaussian noise (the frame only clocks it); the path
/// is extracted once in step 4 (the micro camera does not move with the blade), and the cut is
/// planar in K (the true curve is the marking's orthogonal projection into K); the arm's own
/// reading is the truth of step 3 (exact for SimulatedArm). In step
/// 2 the rendered monocular view (FollowOptions::render, PAL) and the stereo calibration of step
/// 3 are two camera models at the same pose; the instrument's wrist joints, which the 4-joint
/// RCM arm lacks, are held (FollowOptions); the feature depth of (4.24) is the kinematic one.
///
/// Time: step(now) is called at the haptic rate (1 kHz by default: one guide step per call
/// while cutting); every device shares the clock that gives `now`. A frame of step 2 blocks its
/// tick while the simulator renders it (the renderer stands in for the laparoscope; tens to
/// hundreds of ms of wall time), as step 4 blocks for the depth chain.
/// Thread safety: one program per thread; the devices must outlive it.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/structure_extraction.hpp"
#include "onlinesurg/experiment/simulated_pair.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/program/state_machine.hpp"
#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg::program {

/// The program's calibration, as data: the trocars, the incision point and the laparoscope, in W:
/// the left laparoscope camera at its home pose, which is also the base frame of the instrument
/// arm and of the laparoscope arm (hand-eye identity in this slice).
struct GuidedDissectionCalibration {
  /// default (90, −40, −10) (Fig. 4.7's set-up); trocar point of the instrument, mm
  Eigen::Vector3d instrument_trocar{90.0, -40.0, -10.0};
  /// default (0, 0, −40): the laparoscope's trocar, 40 mm behind its home pose on its axis, mm
  Eigen::Vector3d laparoscope_trocar{0.0, 0.0, -40.0};
  /// default (2, −3, 92); the marked incision point (laser spot), mm
  Eigen::Vector3d incision_point{2.0, -3.0, 92.0};
  double focal_px = 800.0;  ///< default 800; laparoscope focal length, px, > 0
  int width = 640;          ///< default 640; laparoscope image width, px, ≥ 16
  int height = 480;         ///< default 480; laparoscope image height, px, ≥ 16
  double baseline = 5.0;    ///< default 5; stereo baseline (right camera at x = −b), mm, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Step 2: the laparoscope following the instrument.
struct FollowOptions {
  int frames = 20;  ///< default 20 (0.8 s at 25 Hz); laparoscope frames of step 2, [1, 10000]
  /// default: PAL 720×576 with the sequence's wide-angle lens, 1 ray per pixel (render cost),
  /// no blur, no smoke; `frames`, `motion` and the fold effect are not used (the program poses
  /// each view; its trocar is the calibration's instrument trocar)
  sim::LaparoscopeSequenceOptions render = [] {
    sim::LaparoscopeSequenceOptions o;
    o.frames = 1;
    o.samples_per_side = 1;
    return o;
  }();
  tracking::TrackerOptions tracker{};  ///< default: the tracker's defaults (tuned at PAL)
  /// default λ0 = 40 mm/s, a = 2 mm (control::GazeSimulationOptions' camera gains); focal_px is
  /// the rendered camera's
  control::ServoOptions camera_servo{.lambda0 = 40.0, .threshold = 2.0};
  double centre_tolerance_px = 20.0;  ///< default 20; final centring error for "done", px, > 0
  /// default 1.5°, 4 mm: the error of the base-to-base calibration the kinematic prediction uses
  /// (as sim::LaparoscopeSequenceOptions' prediction error), ≥ 0, < 90° and < 1000 mm
  double prediction_rotation_error_deg = 1.5;
  double prediction_translation_error_mm = 4.0;
  double wrist_pitch_rad = 0.2;  ///< default 0.2; the held wrist pitch, rad, |·| ≤ 1.5
  double clasper_rad = 0.3;      ///< default 0.3; the held jaw opening, rad, [0, 1.5]
  /// Fault injection (default none): frames [occlude_from, occlude_from + occlude_frames) of the
  /// step get a tissue fold (radius 0.25 of the tip's distance, halfway) over the distal end.
  int occlude_from = 0;    ///< default 0, ≥ 0
  int occlude_frames = 0;  ///< default 0 (none), ≥ 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct GuidedDissectionOptions {
  GuidedDissectionCalibration calibration{};
  FollowOptions follow{};                   ///< step 2
  std::string command_gesture = "retract";  ///< default "retract"; the gesture that starts it
  control::ServoOptions servo{};            ///< default gains; focal_px is the calibration's
  double vision_rate_hz = 25.0;     ///< default 25; laparoscope and micro-camera rate, Hz, > 0
  double servo_tolerance_px = 1.0;  ///< default 1; image error that ends step 3, px, > 0
  double servo_timeout_s = 30.0;    ///< default 30; step 3 longer than this aborts, s, > 0
  double feature_noise_px = 0.0;    ///< default 0; noise on the tracked tip pixels, px, ≥ 0
  /// default: the tissue scene at 8 mm with its marking (sim::SurfaceMarking's defaults: a
  /// 6.8 mm sine of amplitude 0.8 mm across the micro view), one run (census + BP with GCPs, the
  /// demo's setting)
  experiment::SimulatedPairOptions depth = [] {
    experiment::SimulatedPairOptions o;
    o.runs = {experiment::depth_chain_runs().front()};
    o.scene.marking.enabled = true;
    return o;
  }();
  control::StructureExtractionOptions extraction{};  ///< step 4's structure extraction
  /// default 3; step 4's tissue point cloud (GuidedDissectionResult::depth_points) keeps every
  /// n-th row and column of the disparity (3: about 5000 points of the NanEye's 250 × 250), [1, 64]
  int point_cloud_stride = 3;
  /// The planned cut (Fig. 4.11's sine) in the cut plane, mm: amplitude, wavelength, length;
  /// followed when step 4 does not run (no pattern).
  double path_amplitude = 7.0;    ///< default 7, mm, finite
  double path_wavelength = 60.0;  ///< default 60, mm, > 0
  double path_length = 60.0;      ///< default 60 (one wavelength); extent along x, mm, > 0
  double start_offset = 0.0;  ///< default 0; lateral offset of the blade at the start, mm, finite
  control::HapticGuideOptions guide{};  ///< default: Sec. 4.4's gains, 1 kHz
  double blade_vision_noise = 0.01;     ///< default 0.01; σ of the blade measurement, mm, ≥ 0
  double cut_timeout_s = 90.0;          ///< default 90; step 5 longer than this aborts, s, > 0
  int trace_every = 10;  ///< default 10; keep every n-th cut step in the trace, ≥ 1
  unsigned seed = 1;     ///< default 1; vision noise seed

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The devices the program runs on (not owned; they must outlive the program).
struct GuidedDissectionDevices {
  adapters::ArmInterface* instrument = nullptr;  ///< required: RCM instrument, base = left camera
  adapters::HapticInterface* master = nullptr;   ///< required: the operator's haptic master
  /// optional: the micro stereo camera; each new frame with status ok gives one blade measurement
  /// (none, not ok: vision lost). Null: measurements at vision_rate_hz from the clock.
  adapters::StereoCameraInterface* micro_camera = nullptr;
  /// optional: the laparoscope arm (ECM; measured_cp = the left camera in W, z the viewing
  /// direction); null: step 2 skipped, the laparoscope stays at its home pose
  adapters::ArmInterface* laparoscope = nullptr;
};

/// What the operator and the plan bring.
struct GuidedDissectionInputs {
  std::shared_ptr<const gesture::GestureRecognizer> recognizer;  ///< required
  gesture::Trajectory operator_motion;  ///< the manipulation of step 1 (pedal press to release)
  std::shared_ptr<const pattern::Pattern> pattern;  ///< optional: step 4 runs when set
};

/// One step's outcome, timed on the program's clock.
struct StepReport {
  int number = 0;
  std::string name;
  std::string outcome = "not_reached";  ///< "done", "skipped", "failed", "not_reached"
  double start_s = 0.0;
  double end_s = 0.0;
  /// wall time of the step, s (the program clock of a simulation does not run during a blocking
  /// step such as 4)
  double wall_s = 0.0;
  double error = 0.0;  ///< the step's error against the truth (unit below), 0 when none
  std::string error_unit;
};

/// One kept sample of the cut (every trace_every-th haptic step).
struct CutTraceSample {
  double time_s = 0.0;
  Eigen::Vector2d blade = Eigen::Vector2d::Zero();   ///< true blade tip, cut plane, mm
  Eigen::Vector2d device = Eigen::Vector2d::Zero();  ///< stylus, mm
  double lateral_error = 0.0;  ///< signed distance of the blade to the true path, mm
  double force = 0.0;          ///< ‖f‖ commanded, N
};

/// One laparoscope frame of step 2, scored on the renderer's truth.
struct FollowSample {
  double time_s = 0.0;
  tracking::TrackStatus status = tracking::TrackStatus::kInvalidInput;
  bool tracked = false;                              ///< the tracker trusted the frame (good())
  Eigen::Vector2d tip_px = Eigen::Vector2d::Zero();  ///< tracked tip (undistorted image), px
  Eigen::Vector2d true_tip_px = Eigen::Vector2d::Zero();  ///< the renderer's tip, same image
  double tip_error_px = 0.0;  ///< ‖tracked − true‖ (NaN when not tracked or not visible), px
  double centre_error_px = 0.0;  ///< ‖true tip − image centre‖ at this frame, px
  double camera_speed = 0.0;     ///< ‖v‖ commanded to the laparoscope after the frame, mm/s
};

struct GuidedDissectionResult {
  std::vector<StepReport> steps;  ///< steps 1–6, in order
  gesture::RecognitionResult gesture;
  std::vector<FollowSample> follow;     ///< step 2, per frame
  int follow_tracked_frames = 0;        ///< frames the tracker trusted
  double follow_tip_rms_px = 0.0;       ///< tracked tip error, RMS over trusted visible frames, px
  double follow_tip_max_px = 0.0;       ///< ... largest, px
  double follow_final_centre_px = 0.0;  ///< true tip ↔ image centre after the last frame, px
  double follow_render_seconds = 0.0;   ///< wall time of rendering, s
  double follow_track_seconds = 0.0;    ///< wall time of tracking, s
  /// a trusted frame of step 2 (the last), undistorted, with the tracker's overlay
  /// (tracking::draw_overlay: prediction blue, tracked yellow) and the true tip (green cross)
  cv::Mat follow_overlay;
  int servo_frames = 0;                ///< vision frames of step 3
  double servo_final_error_px = 0.0;   ///< max over both images, px
  double servo_final_error_mm = 0.0;   ///< tip ↔ incision point, mm
  std::vector<double> servo_error_px;  ///< per vision frame
  bool depth_ran = false;
  stereo::DisparityMetrics depth_metrics{};  ///< the run's score on the simulator's truth
  double depth_seconds = 0.0;
  cv::Mat depth_left;  ///< the micro camera's left sensor image of step 4 (CV_8UC1/3)
  cv::Mat
      depth_disparity;  ///< step 4's disparity on the rectified left grid, CV_32FC1, NaN invalid
  cv::Mat depth_truth;  ///< the simulator's exact disparity on that grid, CV_32FC1
  cv::Mat depth_rectified_left;  ///< the rectified left image the structure is extracted from
  /// step 4's tissue surface: depth_disparity triangulated (control::disparity_points, every
  /// point_cloud_stride-th pixel), rectified left micro camera frame, mm
  std::vector<Eigen::Vector3d> depth_points;
  /// step 4's structure extraction (kNoStructure also when it did not run)
  control::StructureStatus extraction_status = control::StructureStatus::kNoStructure;
  std::string extraction_message;             ///< why, when not ok
  std::vector<Eigen::Vector2d> extracted_px;  ///< centre line on depth_rectified_left, px
  /// that centre line triangulated (StructureExtractionResult::points_cam), same frame as
  /// depth_points, mm
  std::vector<Eigen::Vector3d> extracted_points_cam;
  std::vector<Eigen::Vector2d> extracted_path_mm;  ///< the path step 5 follows, K, mm
  std::vector<Eigen::Vector2d> true_path_mm;       ///< the marking's true curve in K, mm
  Eigen::Isometry3d T_cam_cut = Eigen::Isometry3d::Identity();  ///< K in the left micro camera
  /// extracted path ↔ true curve in K (each extracted point's closest distance), mm; NaN when
  /// there is no truth (marking disabled)
  double extraction_rms_mm = 0.0;
  double extraction_max_mm = 0.0;
  double plane_rms_mm = 0.0;      ///< the true 3D curve's distance to the fitted plane, mm RMS
  double plane_max_mm = 0.0;      ///< ... largest, mm
  double plane_fit_rms_mm = 0.0;  ///< the fit's own residual (triangulated points), mm RMS
  double extraction_seconds = 0.0;
  bool path_extracted = false;  ///< step 5 followed the extracted path (else the planned one)
  std::vector<CutTraceSample> cut_trace;
  double cut_rms_mm = 0.0;     ///< lateral deviation from the true path, whole cut, mm RMS
  double cut_max_mm = 0.0;     ///< ... largest |deviation|, mm
  double cut_length_mm = 0.0;  ///< planned path covered (arc length), mm
  double cut_max_force = 0.0;  ///< largest ‖f‖ sent to the master, N
  std::size_t cut_steps = 0;   ///< haptic steps while cutting (not paused)
  std::size_t vision_frames = 0;
  bool commands_finite = true;  ///< every command sent was finite
};

/// The planned cut the options describe (Fig. 4.11's sine in the cut plane, mm): what the program
/// guides along and what a report draws.
[[nodiscard]] control::PlanarPath make_planned_path(const GuidedDissectionOptions& options);

/// The program. Construction checks everything (InvalidArgument for invalid options, missing
/// devices or recogniser, an unknown command gesture, an instrument start at the trocar).
class GuidedDissection {
 public:
  GuidedDissection(const GuidedDissectionOptions& options, GuidedDissectionDevices devices,
                   GuidedDissectionInputs inputs);
  /// Not copyable or movable: the guide refers to the program's own planned path.
  GuidedDissection(const GuidedDissection&) = delete;
  GuidedDissection& operator=(const GuidedDissection&) = delete;

  /// The program's clock starts at `now`; fires kStart (idle → await_gesture).
  void start(adapters::TimePoint now);
  /// Operator abort: the safe state.
  void stop(adapters::TimePoint now);
  /// One tick (call at the haptic rate); does the current state's work and fires its events.
  void step(adapters::TimePoint now);
  /// The operator's dead-man pedal (default pressed); read by the next step().
  void set_pedal(bool pressed) { pedal_ = pressed; }

  [[nodiscard]] const StateMachine& machine() const noexcept { return machine_; }
  [[nodiscard]] const std::string& state() const noexcept { return machine_.state(); }
  /// done, rejected or safe: nothing more will happen.
  [[nodiscard]] bool finished() const;
  [[nodiscard]] const GuidedDissectionResult& result() const noexcept { return result_; }
  /// The path step 5 follows: the planned one until step 4 extracts one.
  [[nodiscard]] const control::PlanarPath& planned_path() const noexcept { return path_; }
  /// The path the cut is scored against: the marking's true curve in K after an extraction,
  /// else the planned path.
  [[nodiscard]] const control::PlanarPath& true_path() const noexcept {
    return truth_ ? *truth_ : path_;
  }
  [[nodiscard]] const GuidedDissectionOptions& options() const noexcept { return options_; }

 private:
  void fire(Event event, double t);
  void step_gesture(double t);
  void begin_follow(double t);
  void step_follow(double t);
  bool follow_frame(double t);
  void score_follow(double t, const sim::LaparoscopeTruth& truth,
                    const tracking::FrameResult& tracked);
  void end_follow(double t);
  void begin_servo(double t);
  void step_servo(double t);
  void step_depth(double t);
  bool extract_path(double t, const experiment::SimulatedPairResult& depth);
  void score_extraction(const control::StructureExtractionResult& e);
  void step_cut(double t, adapters::TimePoint now);
  void engage_cut();
  void enter_safe(adapters::TimePoint now);
  bool read_devices(double t);
  bool vision_frame(double t);
  void score_cut_step(double t, const Eigen::Vector2d& device, double force);
  void send_force(const Eigen::Vector2d& force, adapters::TimePoint now);
  void begin_step(int number, double t);
  void end_step(int number, double t, const std::string& outcome);

  GuidedDissectionOptions options_;
  GuidedDissectionDevices devices_;
  GuidedDissectionInputs inputs_;
  StateMachine machine_;
  control::PlanarPath path_;
  std::optional<control::PlanarPath> truth_;  // the true curve in K, after an extraction
  control::InstrumentServo servo_;
  control::HapticGuide guide_;
  Eigen::Isometry3d T_right_left_ = Eigen::Isometry3d::Identity();
  Eigen::Vector4d s_goal_ = Eigen::Vector4d::Zero();
  adapters::TimePoint start_{};
  adapters::TimePoint now_{};
  bool started_ = false;
  bool pedal_ = true;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  // step 2
  std::unique_ptr<sim::LaparoscopeSequence> scene_;
  std::unique_ptr<tracking::InstrumentTracker> tracker_;
  std::function<std::optional<cv::Mat>(std::size_t)> undistort_;  // of frame_
  cv::Mat frame_;                               // the rendered frame being undistorted
  std::optional<camera::PinholeCamera> ideal_;  // the rendered camera without its lens
  control::CameraServo camera_servo_;
  Eigen::Isometry3d T_error_ = Eigen::Isometry3d::Identity();  // believed ← true base-to-base
  Vector6d camera_twist_ = Vector6d::Zero();                   // base frame, re-sent every tick
  int follow_frame_ = 0;
  double sum_tip2_ = 0.0;
  int n_tip_ = 0;
  // step 3: the left camera's pose in W while servoing
  Eigen::Isometry3d T_C_W_ = Eigen::Isometry3d::Identity();
  Vector6d servo_twist_ = Vector6d::Zero();  // base frame, re-sent every tick
  double next_frame_s_ = 0.0;
  bool image_based_ = false;
  // step 5
  bool cut_engaged_ = false;
  Eigen::Vector2d blade_ = Eigen::Vector2d::Zero();
  double theta_m_ = 0.0;
  Eigen::Vector2d device_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_seen_ = Eigen::Vector2d::Zero();
  double last_vision_s_ = 0.0;
  std::uint64_t camera_sequence_ = 0;
  double r_track_ = 0.0;  // blade's closest point on the followed path
  double r_score_ = 0.0;  // ... on the true path
  double sum_y2_ = 0.0;
  std::size_t n_scored_ = 0;
  std::chrono::steady_clock::time_point step_wall_start_[6]{};
  GuidedDissectionResult result_;
};

/// A SimulatedArm holding an RCM instrument (robot::make_rcm_instrument) through the
/// calibration's trocar, its shaft end E at `tip_start` (left camera frame, mm), joint speed
/// limit `max_joint_speed` (rad/s, mm/s). Throws InvalidArgument for a start at the trocar.
[[nodiscard]] std::unique_ptr<adapters::SimulatedArm> simulated_instrument_arm(
    const GuidedDissectionCalibration& calibration, const Eigen::Vector3d& tip_start,
    std::shared_ptr<const adapters::Clock> clock, double max_joint_speed = 20.0);

/// A SimulatedArm "ECM" holding the laparoscope (robot::make_rcm_instrument) through the
/// calibration's laparoscope trocar, its tool frame (the left camera, z the viewing direction)
/// at W's origin: for a trocar on W's −z axis (the default) that is W itself.
[[nodiscard]] std::unique_ptr<adapters::SimulatedArm> simulated_laparoscope_arm(
    const GuidedDissectionCalibration& calibration, std::shared_ptr<const adapters::Clock> clock,
    double max_joint_speed = 2.0);

/// The recogniser the demo and the tests use: trained on `per_gesture` synthetic teacher
/// demonstrations of every gesture and of ordinary manipulation (the null class), seed `seed`.
[[nodiscard]] std::shared_ptr<const gesture::GestureRecognizer> train_synthetic_recognizer(
    int per_gesture = 10, std::uint64_t seed = 1);

}  // namespace onlinesurg::program
