#pragma once
/// Guided cutting, dissertation Sec. 4.4: the Serret–Frenet path-following law (4.33)–(4.39) with
/// the ERRATA corrections ((4.37): ω = θ̇ + κṡ; (4.38): odd, bounded approach angle
/// δ(y1) = −θ_a·tanh(k3·y1), Lapierre, Soetanto & Pascoal 2006), the haptic damping envelope
/// (4.40)–(4.41), the proxy-based PD fixture (4.42), the total force (4.43), and the 1 kHz haptic
/// step that bridges 25 frames/s vision with a Kalman predictor and tremor-filters the input.
///
/// Units: mm, s, rad, N. Real-time: HapticGuide::step() allocates nothing (tested with a
/// counting allocator) and its outputs are always finite and bounded. Thread safety: one
/// HapticGuide per haptic thread; the PlanarPath it references must outlive it.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "onlinesurg/control/path.hpp"
#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/tremor_filter.hpp"

namespace onlinesurg::control {

/// Gains of the path-following law (4.38)–(4.39).
struct PathFollowingOptions {
  double k1 = 2.0;     ///< default 2; gain of the virtual-target abscissa (4.39), 1/s, > 0
  double k2 = 4.0;     ///< default 4; heading gain (4.38), 1/s, > 0
  double k3 = 1.5;     ///< default 1.5; approach-angle slope (δ = −θ_a tanh(k3 y1)), 1/mm, > 0
  double gamma = 1.0;  ///< default 1; cross-coupling γ of (4.38), 1/mm², > 0
  double theta_a = 0.8;    ///< default 0.8; largest approach angle θ_a, rad, in (0, π/2)
  double max_omega = 3.0;  ///< default 3; angular-velocity saturation of the blade, rad/s, > 0
  /// default 50; saturation of the virtual-target speed ṡ (4.39), mm/s, > 0 (5× the default
  /// max_speed: only errors far beyond a real cut reach it)
  double max_s_dot = 50.0;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Output of the law for one step.
struct PathFollowingCommand {
  double omega = 0.0;  ///< blade angular velocity ω (4.37), rad/s, saturated
  double s_dot = 0.0;  ///< virtual target speed ṡ (4.39), mm/s, |ṡ| ≤ max_s_dot (0 for NaN input)
  double delta = 0.0;  ///< approach angle δ(y1), rad
  bool saturated = false;
};

/// The approach angle δ(y1) = −θ_a tanh(k3 y1) (ERRATA (4.38)); odd and bounded by θ_a.
[[nodiscard]] double approach_angle(double y1, const PathFollowingOptions& options);

/// (4.37)–(4.39) for the errors `e` and forward speed v ≥ 0.
[[nodiscard]] PathFollowingCommand path_following_law(const PathErrors& e, double v,
                                                      const PathFollowingOptions& options);

/// Haptic force parameters (4.40)–(4.43).
struct HapticForceOptions {
  double damping_max_force = 1.5;  ///< default 1.5; f_max of the envelope (4.40), N, ≥ 0
  double damping_speed =
      20.0;          ///< default 20; stylus speed at which s_d = (1 − e⁻¹) f_max, mm/s, > 0
  double kp = 0.6;   ///< default 0.6; fixture stiffness k_p (4.42), N/mm, ≥ 0
  double kd = 0.02;  ///< default 0.02; fixture damping k_d (4.42), N·s/mm, ≥ 0
  double max_force = 3.0;  ///< default 3; saturation of the total force (4.43), N, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Damping force (4.40)–(4.41): opposite to the stylus motion from q_prev to q, magnitude
/// (1 − exp(−a l²)) f_max with l = ‖q_prev − q‖; a = 1/(damping_speed·dt)². Zero for l = 0.
[[nodiscard]] Eigen::Vector2d damping_force(const Eigen::Vector2d& q_prev, const Eigen::Vector2d& q,
                                            double dt, const HapticForceOptions& options);

/// Proxy-based PD fixture (4.42): f_g = k_p (p − q) + k_d (ṗ − q̇).
[[nodiscard]] Eigen::Vector2d fixture_force(const Eigen::Vector2d& proxy, const Eigen::Vector2d& q,
                                            const Eigen::Vector2d& proxy_velocity,
                                            const Eigen::Vector2d& q_velocity,
                                            const HapticForceOptions& options);

/// Everything the 1 kHz guidance loop needs.
struct HapticGuideOptions {
  PathFollowingOptions law{};
  HapticForceOptions force{};
  PredictorOptions predictor{
      .acceleration_noise = 20.0, .measurement_noise = 1e-4, .max_horizon = 0.2};  ///< mm
  TremorFilterOptions tremor{};
  double rate_hz =
      1000.0;  ///< default 1000; haptic loop rate, Hz (tremor.sample_rate_hz is set to it), > 0
  double max_speed = 10.0;   ///< default 10; saturation of the forward blade speed v, mm/s, > 0
  double stale_after = 0.2;  ///< default 0.2; vision older than this stops the blade, s, > 0
  /// default 0.5; once vision is stale the fixture force (4.42) fades linearly to zero within this
  /// time, so the stylus is no longer pulled towards a blade position nobody sees: a hold, the
  /// blade stopped and only the damping (4.40) of the stylus's own motion left (≤
  /// damping_max_force, 0 at rest). Fresh vision brings the fixture back at the same rate (no
  /// force step), s, > 0
  double stale_fade = 0.5;
  /// default 1000; device positions and vision samples with a coordinate beyond ±this are
  /// rejected like NaN (flags kHapticDeviceRejected / kHapticVisionRejected): no real stylus or
  /// micro-camera reports them, and accepting one would hold the filters far off for seconds, mm,
  /// > 0
  double max_position = 1000.0;
  double motion_scale = 1.0;  ///< default 1; device mm per blade mm, > 0
  /// default true; between vision frames use the Kalman prediction of the blade (false: hold the
  /// last measurement, zero-order, for comparison)
  bool predict_between_frames = true;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Bits of HapticOutput::flags: why the step did what it did.
enum HapticFlag : std::uint32_t {
  kHapticOk = 0,
  kHapticDeviceRejected = 1u << 0,  ///< device position not finite or beyond max_position: held
  kHapticVisionRejected = 1u << 1,  ///< vision sample not finite or beyond max_position: ignored
  kHapticVisionStale = 1u << 2,     ///< no vision for longer than stale_after: blade stopped,
                                    ///< fixture fading out (stale_fade)
  kHapticForceSaturated = 1u << 3,  ///< ‖f‖ clipped to max_force
  kHapticOmegaSaturated = 1u << 4,  ///< ω clipped to max_omega
  kHapticEndOfPath = 1u << 5,       ///< virtual target reached the end of the path: blade stopped
  kHapticNotEngaged = 1u << 6,      ///< engage() not called yet: zero output
};

/// One haptic-loop input sample.
struct HapticInput {
  Eigen::Vector2d device_position =
      Eigen::Vector2d::Zero();  ///< stylus position in the cut plane, device mm
  bool has_vision = false;      ///< a new micro-camera measurement arrived
  Eigen::Vector2d vision_blade = Eigen::Vector2d::Zero();  ///< blade tip in the path frame I, mm
};

/// One haptic-loop output sample.
struct HapticOutput {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< f = f_d + f_g (4.43), N, ‖f‖ ≤ max_force
  double v = 0.0;            ///< forward blade speed, mm/s, in [0, max_speed]
  double omega = 0.0;        ///< blade angular velocity, rad/s, |ω| ≤ max_omega
  double blade_angle = 0.0;  ///< commanded blade orientation θ_m, rad
  Eigen::Vector2d blade_estimate =
      Eigen::Vector2d::Zero();  ///< predicted blade tip, path frame, mm
  PathErrors errors{};          ///< Serret–Frenet errors at the virtual target
  std::uint32_t flags = kHapticOk;
};

/// Hybrid control of Sec. 4.4: the operator sets the forward speed through the device, the system
/// sets the blade orientation and pulls the stylus to the proxy (the blade position).
class HapticGuide {
 public:
  HapticGuide(const PlanarPath& path, const HapticGuideOptions& options = {});

  /// Starts guidance: blade at `blade` (path frame) with orientation θ_m, stylus at `device`.
  /// Throws InvalidArgument for non-finite arguments (not called in the loop).
  void engage(const Eigen::Vector2d& blade, double blade_angle, const Eigen::Vector2d& device);

  /// One 1 kHz step: tremor filter → Kalman predict (and correct) → Serret–Frenet errors →
  /// ω (4.37) → forces (4.40)–(4.43). Allocation free, never throws, finite bounded output:
  /// ‖f‖ ≤ max_force, v ∈ [0, max_speed], |ω| ≤ max_omega, whatever the input.
  HapticOutput step(const HapticInput& input) noexcept;

  /// Replaces the path (e.g. re-extracted from the micro-camera image at the vision rate; the
  /// caller keeps it alive) and re-seeds the virtual target at the closest point (4.28) of the
  /// current blade estimate. Allocation free; not meant for the 1 kHz loop itself.
  void set_path(const PlanarPath& path) noexcept;
  [[nodiscard]] const HapticGuideOptions& options() const noexcept { return options_; }
  [[nodiscard]] double abscissa() const noexcept { return s_; }

 private:
  const PlanarPath* path_;
  HapticGuideOptions options_;
  FeaturePredictor<2> predictor_;
  TremorFilter<2> tremor_;
  bool engaged_ = false;
  double dt_ = 1e-3;
  double s_ = 0.0;
  double theta_m_ = 0.0;
  double fixture_weight_ = 1.0;  // 1: fresh vision; fades to 0 while vision is stale
  Eigen::Vector2d device_prev_ = Eigen::Vector2d::Zero();  // filtered
  Eigen::Vector2d device_raw_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d device_origin_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d blade_origin_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d held_ = Eigen::Vector2d::Zero();  // last accepted vision sample
};

}  // namespace onlinesurg::control
