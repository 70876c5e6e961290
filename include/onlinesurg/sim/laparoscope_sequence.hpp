#pragma once
/// Ray-traced monocular laparoscope sequences of an EndoWrist-like instrument over tissue, with
/// exact ground truth, for the instrument tracker (issue 17).
///
/// Geometry (camera frame C = world frame, mm, x right, y down, z forward): a textured tissue
/// height field; the instrument as triangle meshes — a dark-plastic shaft cylinder through a fixed
/// trocar point, a metallic wrist link and two metallic jaws posed by robot::endowrist_chain with
/// the conventions of tracking::HybridKinematics (frames M, E, W; tip = jaw_length/2 along the mean
/// jaw direction from W). Perspective (the shaft's taper towards the trocar) comes from the ray
/// tracer. Every camera ray goes through the inverted lens model (camera::undistort_points), so the
/// images are distorted exactly as camera().project() predicts.
///
/// Shading of a hit point p with normal n̂, light at the laparoscope tip (the camera centre), r =
/// |p|:
///   L = c·ρ(p)·(a + I·cos θ/r²) + [specular] k_s·I·max(0, r̂ᵣ·v̂)^s / r²,
/// c the object's colour, ρ the (textured) albedo, a the ambient level, I = light·d_ref², θ the
/// angle between n̂ and the light, r̂ᵣ the mirrored light direction, v̂ the view direction (Phong).
/// Effects: motion blur averages sub-frame renders over the shutter; smoke blends a drifting
/// low-frequency haze in screen space; occlusion moves a tissue fold over the distal end; an
/// optional second instrument of the same kind crosses in front of the tracked one.
///
/// The tissue never moves: its Embree acceleration structure is built once (construction) and
/// instanced in every frame's scene, which then builds only the instrument meshes
/// (LaparoscopeSequenceOptions::cache_tissue).
///
/// Thread safety: immutable after construction; render() and render_view() are const and
/// reentrant.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/robot/instrument.hpp"
#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim {

/// The instrument's motion: the distal shaft end moves on a Lissajous curve about `centre_mm`, the
/// shaft always passes through `trocar_mm`; the wrist pitches, rolls and the jaws open and close.
struct LaparoscopeMotion {
  Eigen::Vector3d trocar_mm = {70.0, -90.0, 20.0};    ///< default; in the camera frame, mm
  Eigen::Vector3d centre_mm = {-5.0, 10.0, 85.0};     ///< default; mean distal end, mm
  Eigen::Vector3d amplitude_mm = {30.0, 20.0, 12.0};  ///< default; Lissajous amplitudes, mm, ≥ 0
  double period_s = 7.0;                              ///< default 7 s; period of the x motion, > 0
  double pitch_amplitude_rad = 0.5;  ///< default 0.5 rad; wrist pitch amplitude, [0, 1.5]
  double roll_amplitude_rad = 0.8;   ///< default 0.8 rad; roll amplitude, [0, π]
  double clasper_max_rad = 0.7;      ///< default 0.7 rad; largest jaw opening, [0, 1.5]
};

/// The effects of the four evaluation variants (plain, specular + blur, smoke, occlusion).
struct LaparoscopeEffects {
  bool specular = true;           ///< default true; Phong highlights on metal and moist tissue
  int motion_blur_subframes = 1;  ///< default 1 (no blur); sub-frames averaged, [1, 16]
  double shutter = 0.6;    ///< default 0.6; open fraction of the frame interval (blur), (0, 1]
  double smoke = 0.0;      ///< default 0 (none); peak haze opacity, [0, 1)
  bool occlusion = false;  ///< default false; a tissue fold passes over the distal end once
};

/// A second instrument of the tracked one's kind (an assistant's grasper through its own
/// trocar) that crosses once in front of the tracked tip: its shaft passes the tip's line of sight
/// at `depth_fraction` of the tip's distance, `offset_mm` to one side of it before the crossing
/// and to the other side after; during the crossing it pivots about its trocar at constant speed
/// across the line of sight. Its wrist moves like the tracked one's, `phase_s` later.
struct SecondInstrument {
  /// default below the view: its shaft enters from the bottom of the image, in front of the
  /// tracked one (trocar, camera frame, mm)
  Eigen::Vector3d trocar_mm = {-10.0, 95.0, 15.0};
  /// default 0.55; where its shaft meets the tip's line of sight, fraction of the tip's
  /// distance from the camera, [0.3, 0.95]. Nothing keeps the two instruments from
  /// interpenetrating: the defaults do not (tested over 250 frames), other values may.
  double depth_fraction = 0.55;
  /// default 0 mm; its distal end lies this far beyond the line of sight along its shaft, [0, 200]
  double reach_mm = 0.0;
  /// default 20 mm; distance of the line-of-sight point from its shaft axis at rest, (0, 500]
  double offset_mm = 20.0;
  /// default 0.5; middle of the crossing, fraction of the sequence, [0, 1]
  double crossing_at = 0.5;
  /// default 1.6 s; duration of the sweep from one side to the other, > 0
  double crossing_s = 1.6;
  /// default 2.3 s; its wrist motion is the tracked one's this much later, finite
  double phase_s = 2.3;
  /// default 0 (off: the trocar is `trocar_mm`). In (0, 180) deg: the trocar is `trocar_mm`
  /// turned about the tip's line of sight (same distance from the line-of-sight point, same
  /// elevation towards the camera) so that, at the middle of the crossing, the image angle from
  /// the tracked shaft's direction (distal end → trocar) to the second shaft's is this (measured
  /// x → y in the undistorted image). The defaults meet at 140-150° (the shafts nearly
  /// collinear, only the second's jaws pass over the tip); 90° with reach_mm > 0 is an
  /// X-crossing, the second shaft sweeping along the tracked one across it.
  double crossing_angle_deg = 0.0;
};

struct LaparoscopeSequenceOptions {
  int width = 720;   ///< default 720 (PAL); [16, 4096]
  int height = 576;  ///< default 576 (PAL); [16, 4096]
  /// default 0.62·width; focal length in px (≈ 72° horizontal field of view at PAL), > 0
  double focal_px = 0.0;
  /// default k1 = −0.22, k2 = 0.05: the barrel distortion of a wide-angle laparoscope; must be
  /// invertible over the image (PinholeCamera::distortion_invertible_over_image)
  camera::Distortion distortion{-0.22, 0.05, 0.0, 0.0, 0.0};
  int frames = 250;                        ///< default 250; ≥ 1
  double fps = 25.0;                       ///< default 25 frames/s; > 0
  int samples_per_side = 2;                ///< default 2 (2×2 jittered samples per pixel); [1, 8]
  robot::InstrumentGeometry instrument{};  ///< default: the tracker's needle driver (r = 4 mm)
  LaparoscopeMotion motion{};
  LaparoscopeEffects effects{};
  double tissue_distance_mm = 130.0;  ///< default 130 mm; mean depth of the tissue, [20, 1000]
  double light = 0.9;                 ///< default 0.9; radiance of white albedo 1 at d_ref, (0, 10]
  double light_reference_mm = 100.0;  ///< default 100 mm; d_ref of the light falloff, > 0
  double ambient = 0.04;              ///< default 0.04; [0, 1]
  double noise_sigma = 2.0;           ///< default 2 grey levels; sensor noise σ, [0, 50]
  /// default 1.5°; rotation error (about a random axis through the camera centre) of the
  /// kinematic prediction, as a base-to-base calibration error gives it, ≥ 0
  double prediction_rotation_error_deg = 1.5;
  double prediction_translation_error_mm = 4.0;  ///< default 4 mm; its translation error, ≥ 0
  /// default 0 (off). For validation: > 0 hides the instrument and puts a sphere of this radius
  /// (mm) at the true tip (part kMarker), so the tip can be found in the image independently.
  double tip_marker_radius_mm = 0.0;
  /// default none; a second instrument that crosses in front of the tracked tip once
  std::optional<SecondInstrument> second_instrument;
  std::uint64_t seed = 7;  ///< default 7; same seed, same sequence
  int threads = 0;         ///< default 0 = hardware concurrency; [0, 256]
  /// default true: the tissue's acceleration structure is built once and instanced in every
  /// frame's scene; false builds the whole scene per frame (the reference the cache is tested
  /// against; the images are the same bytes)
  bool cache_tissue = true;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What a pixel-centre ray hits first.
enum class LaparoscopePart : std::uint8_t {
  kNone = 0,
  kTissue = 1,
  kShaft = 2,
  kWrist = 3,
  kJaw = 4,
  kOccluder = 5,
  kMarker = 6,
  kSecondShaft = 7,  ///< the second instrument (LaparoscopeSequenceOptions::second_instrument)
  kSecondWrist = 8,
  kSecondJaw = 9,
};

/// The instrument's joint-level posture of one instant.
struct InstrumentPosture {
  Eigen::Isometry3d T_C_M = Eigen::Isometry3d::Identity();  ///< mount in the camera frame
  double roll_rad = 0.0, pitch_rad = 0.0, jaw1_rad = 0.0, jaw2_rad = 0.0;
};

/// The instrument's frames and points of one posture (same conventions as
/// tracking::InstrumentPose).
struct InstrumentFrames {
  Eigen::Isometry3d T_C_E = Eigen::Isometry3d::Identity();   ///< distal end, z along the shaft
  Eigen::Isometry3d T_C_W = Eigen::Isometry3d::Identity();   ///< yaw axis, x mean jaw direction
  Eigen::Isometry3d T_C_J1 = Eigen::Isometry3d::Identity();  ///< jaw 1 (x along the jaw)
  Eigen::Isometry3d T_C_J2 = Eigen::Isometry3d::Identity();  ///< jaw 2
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();          ///< jaw_length/2 along x_W from W
};

/// Forward kinematics of the wrist chain (robot::endowrist_chain) for a posture.
[[nodiscard]] InstrumentFrames instrument_frames(const robot::InstrumentGeometry& geometry,
                                                 const InstrumentPosture& posture);

/// Ground truth of one frame (at the frame's mid-exposure time).
struct LaparoscopeTruth {
  double time_s = 0.0;
  InstrumentPosture posture;
  /// The same posture with the kinematic prediction's calibration error applied to T_C_M.
  InstrumentPosture predicted_posture;
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d distal_end_mm = Eigen::Vector3d::Zero();  ///< centre of the shaft's distal end
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();      ///< unit, distal end → trocar
  Eigen::Vector3d predicted_tip_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_distal_end_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_direction = Eigen::Vector3d::Zero();
  double clasper_rad = 0.0;  ///< |jaw1 − jaw2|
  /// Image positions (px) in the rendered (distorted) image: camera().project().
  Eigen::Vector2d tip_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d shaft_end_px = Eigen::Vector2d::Zero();
  /// The same in the undistorted image of the same intrinsics (what a tracker on undistorted
  /// frames sees), and the shaft direction there (rad, distal end → trocar).
  Eigen::Vector2d tip_ideal_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d shaft_end_ideal_px = Eigen::Vector2d::Zero();
  double rotation_ideal_rad = 0.0;
  /// the tip's line of sight is blocked by the tissue fold or the second instrument
  bool occluded = false;
  bool visible = true;  ///< tip and shaft end inside the image and the tip not occluded
  /// The second instrument's posture (camera frame) when the scene has one.
  std::optional<InstrumentPosture> second_posture;
  /// the tip's line of sight is blocked by the second instrument's meshes (ray cast)
  bool occluded_by_instrument = false;
};

/// One rendered frame.
struct LaparoscopeFrame {
  cv::Mat image;  ///< CV_8UC3, BGR, the sensor output
  /// CV_8UC1: 255 where the pixel-centre ray (at mid exposure) hits the tracked instrument first
  /// (not where the second instrument is in front of it)
  cv::Mat mask;
  /// CV_8UC1: 255 where that ray hits the second instrument first (all 0 without one)
  cv::Mat second_mask;
  cv::Mat parts;  ///< CV_8UC1: the LaparoscopePart of that ray
  LaparoscopeTruth truth;
  std::size_t rays = 0;  ///< camera rays traced
  double seconds = 0.0;  ///< wall time of the render
};

/// One instant posed by the caller instead of the scripted motion (a closed loop that moves the
/// laparoscope and the instrument, program::GuidedDissection's step 2). World frame W: the
/// sequence's camera frame at home, in which the tissue lies and `motion.trocar_mm` is given.
struct LaparoscopeView {
  double time_s = 0.0;        ///< s; selects the sensor noise of frame round(time_s·fps), ≥ 0
  InstrumentPosture posture;  ///< the instrument in W (its T_C_M read as T_W_M)
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();  ///< the laparoscope's pose in W
  /// optional occluder injected by the caller: a tissue fold (centre in W, radius), mm
  std::optional<std::pair<Eigen::Vector3d, double>> occluder;
  /// optional second instrument in W; its shaft enters through the trocar of
  /// options().second_instrument (the default SecondInstrument's when the options have none)
  std::optional<InstrumentPosture> second;
};

/// A deterministic sequence. Construction computes the lens inversion and the motion; render()
/// traces one frame.
class LaparoscopeSequence {
 public:
  /// Throws InvalidArgument for invalid options.
  explicit LaparoscopeSequence(const LaparoscopeSequenceOptions& options = {});
  ~LaparoscopeSequence();
  LaparoscopeSequence(LaparoscopeSequence&&) noexcept;
  LaparoscopeSequence& operator=(LaparoscopeSequence&&) noexcept;

  [[nodiscard]] int size() const noexcept { return static_cast<int>(truth_.size()); }
  [[nodiscard]] const camera::PinholeCamera& camera() const noexcept { return camera_; }
  [[nodiscard]] const LaparoscopeSequenceOptions& options() const noexcept { return options_; }
  /// Throws InvalidArgument for a frame out of range.
  [[nodiscard]] const LaparoscopeTruth& truth(int frame) const;
  [[nodiscard]] LaparoscopeFrame render(int frame) const;
  /// Renders a caller-posed view (one exposure: no motion blur, no scripted fold); the truth is
  /// in the view's camera frame (tip_px etc. as seen from T_W_C). Throws InvalidArgument for a
  /// non-finite pose or posture or a negative time.
  [[nodiscard]] LaparoscopeFrame render_view(const LaparoscopeView& view) const;
  /// The instrument meshes (shaft, wrist, jaw 1, jaw 2) of a posture, in the camera frame.
  [[nodiscard]] std::vector<TriangleMesh> instrument_meshes(const InstrumentPosture& posture) const;
  /// The same for the second instrument (its shaft ends at its own trocar).
  [[nodiscard]] std::vector<TriangleMesh> second_instrument_meshes(
      const InstrumentPosture& posture) const;
  /// [first, last) frames in which the second instrument hides the tip.
  [[nodiscard]] std::vector<std::pair<int, int>> crossing_intervals() const;
  /// Unit camera-frame ray of pixel centre (col, row) (NaN when the lens inversion failed).
  [[nodiscard]] Eigen::Vector3d centre_ray(int col, int row) const;
  /// [first, last) frames in which the tip is hidden (by the tissue fold or the second
  /// instrument).
  [[nodiscard]] std::vector<std::pair<int, int>> occluded_intervals() const;

 private:
  struct Assets;
  using Fold = std::optional<std::pair<Eigen::Vector3d, double>>;
  /// What the scene holds at one instant, in W.
  struct Instant {
    InstrumentPosture posture;
    Fold fold;
    std::optional<InstrumentPosture> second;
  };
  [[nodiscard]] InstrumentPosture posture_at(double time_s) const;
  /// The tissue fold (centre, radius mm) at a time; nullopt when it is not in the scene.
  [[nodiscard]] Fold occluder(double time_s) const;
  /// The second instrument's posture at a time; nullopt when the options have none.
  [[nodiscard]] std::optional<InstrumentPosture> second_posture_at(double time_s) const;
  [[nodiscard]] Instant instant_at(double time_s) const;
  [[nodiscard]] std::vector<TriangleMesh> meshes_of(const InstrumentPosture& posture,
                                                    const Eigen::Vector3d& trocar_mm) const;
  [[nodiscard]] const Eigen::Vector3d& second_trocar() const;
  /// SecondInstrument::crossing_angle_deg: the turned trocar (construction).
  [[nodiscard]] Eigen::Vector3d turned_second_trocar(const SecondInstrument& s) const;
  /// Radiance seen from the camera at T_W_C (the light at its centre). With one sample per
  /// pixel (the pixel-centre rays) `part_out`, when given, gets the part image of the same hits.
  [[nodiscard]] cv::Mat render_radiance(const Scene& scene,
                                        const std::vector<LaparoscopePart>& parts,
                                        const Eigen::Isometry3d& T_W_C, std::size_t& rays,
                                        cv::Mat* part_out = nullptr) const;
  /// LaparoscopePart of every pixel-centre ray from T_W_C (a pass of its own when the radiance
  /// takes several samples per pixel).
  [[nodiscard]] cv::Mat part_image(const Scene& scene, const std::vector<LaparoscopePart>& parts,
                                   const Eigen::Isometry3d& T_W_C) const;
  /// The masks of out.parts, smoke, the sensor image and the render time.
  void finish_frame(LaparoscopeFrame& out, cv::Mat& radiance, double time_s, int noise_frame,
                    std::chrono::steady_clock::time_point start) const;
  void apply_smoke(cv::Mat& radiance, double time_s) const;
  [[nodiscard]] cv::Mat sensor(const cv::Mat& radiance, int frame) const;
  void build_scene(Scene& scene, const Instant& instant, std::vector<LaparoscopePart>& parts) const;
  LaparoscopeTruth make_truth(double time_s) const;
  /// The truth of an instant given in W, seen from the camera T_C_W.
  LaparoscopeTruth truth_of(double time_s, const Instant& instant,
                            const Eigen::Isometry3d& T_C_W) const;

  LaparoscopeSequenceOptions options_;
  camera::PinholeCamera camera_;
  std::unique_ptr<Assets> assets_;
  std::vector<LaparoscopeTruth> truth_;
  Eigen::Isometry3d T_error_ = Eigen::Isometry3d::Identity();
  double occlusion_start_s_ = -1.0;
  double occlusion_duration_s_ = 0.0;
  Eigen::Vector3d second_trocar_mm_ = Eigen::Vector3d::Zero();  ///< the second instrument's
};

}  // namespace onlinesurg::sim
