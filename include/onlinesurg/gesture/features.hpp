#pragma once
/// Preprocessing and features of Sec. 4.2.1: position-equidistant resampling (4.1), the feature
/// vector f_1…f_12 ((4.2)-(4.8), with ERRATA: f1 = cos α is the dot product, f2 = sin α the norm
/// of the cross product; the same for β in f3, f4) and normalisation over the training range.
///
/// Interpretation (documented, not in the text):
/// - Both instruments share one set of sampling points, so features that pair them (f3, f4, f7,
///   f8) compare the same instant. (4.1) is applied to the stacked position (p_left, p_right) ∈ R⁶:
///   consecutive new points are exactly `spacing_mm` apart in R⁶; when one hand rests this is the
///   spacing of the moving hand. Pauses produce no points, tremor below the spacing is removed.
/// - "Instrument i" of f1-f4 is the dominant instrument of the demonstration (the longer path),
///   and the per-instrument pairs are ordered (i, j): f5 = speed of i, f6 = speed of j, f9/f10 and
///   f11/f12 likewise. This makes a left-handed execution look like the right-handed one. Set
///   `order_by_activity = false` for i = left, j = right.
/// - f5/f6 = ‖Δp_i,n-1‖ / (t_n − t_n-1) (4.4), the speed of each instrument in mm/s (equal to
///   l / Δt when only that instrument moves).
/// - A direction that is undefined (an instrument that did not move in a step) gives cos = sin = 0.

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {

inline constexpr int kFeatureCount = 12;
/// Short names of f1…f12, for reports.
inline constexpr std::array<const char*, kFeatureCount> kFeatureNames = {
    "cos_alpha", "sin_alpha",       "cos_beta",  "sin_beta",  "speed_i", "speed_j",
    "distance",  "distance_change", "gripper_i", "gripper_j", "force_i", "force_j"};

/// Position-equidistant resampling (4.1) in the stacked position space R⁶: the first sample is
/// kept, each new sample lies on the recorded polyline at Euclidean distance `spacing_mm` from the
/// previous new one; time, forces and positions are interpolated linearly along the segment, the
/// gripper state is taken from the segment's start. Throws InvalidArgument for a spacing outside
/// [kMinSpacingMm, kMaxSpacingMm], a trajectory that check_trajectory rejects, or more resampled
/// points (path length / spacing) than input_limits().max_items, checked before allocating; an
/// empty input gives an empty output.
[[nodiscard]] Trajectory resample_equidistant(const Trajectory& trajectory, double spacing_mm);

/// Range of the resampling distance l: 1 µm .. 1 m (1e-300 would allocate without bound).
inline constexpr double kMinSpacingMm = 1e-3;
inline constexpr double kMaxSpacingMm = 1e3;

struct FeatureOptions {
  /// default 4 mm; resampling distance l of (4.1), [kMinSpacingMm, kMaxSpacingMm] = [1e-3, 1e3]
  double spacing_mm = 4.0;
  bool order_by_activity = true;  ///< default true; i = instrument with the longer path
  double min_step_mm = 1e-6;      ///< default 1e-6 mm; shorter steps count as "did not move", ≥ 0
  double min_time_step_s = 1e-3;  ///< default 1 ms; lower bound of t_n − t_n-1 in (4.4), > 0
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Features of a resampled trajectory: one row f_n = (f1…f12) for n = 1 … K−1 of the K+1 points
/// (the first point has no Δp_n-1). Fewer than 3 points give 0 rows.
[[nodiscard]] Eigen::MatrixXd compute_features(const Trajectory& resampled,
                                               const FeatureOptions& options = {});

/// Resampling + features in one call.
[[nodiscard]] Eigen::MatrixXd extract_features(const Trajectory& raw,
                                               const FeatureOptions& options = {});

/// Min-max normalisation over the training range: f' = (f − min) / (max − min); a feature that is
/// constant over the training data maps to 0 (it carries no information).
class FeatureNormalizer {
 public:
  FeatureNormalizer();
  /// Fits over all rows of all matrices (each N_k × kFeatureCount). Throws when there are none.
  [[nodiscard]] static FeatureNormalizer fit(const std::vector<Eigen::MatrixXd>& features);
  [[nodiscard]] Eigen::MatrixXd apply(const Eigen::MatrixXd& features) const;
  [[nodiscard]] const Eigen::VectorXd& minimum() const { return minimum_; }
  [[nodiscard]] const Eigen::VectorXd& maximum() const { return maximum_; }
  [[nodiscard]] nlohmann::json to_json() const;
  [[nodiscard]] static FeatureNormalizer from_json(const nlohmann::json& json,
                                                   const std::string& source);

 private:
  Eigen::VectorXd minimum_;
  Eigen::VectorXd maximum_;
};

}  // namespace onlinesurg::gesture
