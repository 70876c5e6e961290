#include "onlinesurg/stereo/matcher.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "onlinesurg/stereo/workspace.hpp"

namespace onlinesurg::stereo {

OptimizerType parse_optimizer_type(const std::string& name) {
  if (name == "bp") return OptimizerType::kBeliefPropagation;
  if (name == "gc") return OptimizerType::kAlphaExpansion;
  if (name == "wta") return OptimizerType::kWinnerTakesAll;
  throw InvalidArgument("optimizer must be bp, gc or wta, got '" + name + "'");
}

std::string to_string(OptimizerType type) { return enum_name(type, {"bp", "gc", "wta"}); }

bool StereoOptions::is_valid(std::string* why) const {
  std::string sub;
  auto fail = [&](const char* part) {
    if (why) *why = std::string(part) + ": " + sub;
    return false;
  };
  if (!cost.is_valid(&sub)) return fail("cost");
  if (!smoothness.is_valid(&sub)) return fail("smoothness");
  if (!bp.is_valid(&sub)) return fail("bp");
  if (!expansion.is_valid(&sub)) return fail("expansion");
  if (!gcp.is_valid(&sub)) return fail("gcp");
  if (!refinement.is_valid(&sub)) return fail("refinement");
  if (!pruning.is_valid(&sub)) return fail("pruning");
  if (max_cost_volume < 1) {
    sub = "must be >= 1";
    return fail("max_cost_volume");
  }
  if (threads < 0 || threads > 1024) {
    sub = onlinesurg::detail::concat("must be in [0, 1024], got ", threads);
    return fail("threads");
  }
  return true;
}

bool uses_label_pruning(const StereoOptions& o, bool has_gcps) {
  const LabelPruningMode mode = o.pruning.mode;
  if (mode == LabelPruningMode::kOff) return false;
  if (mode == LabelPruningMode::kAuto && o.cost.num_disparities < o.pruning.auto_min_labels)
    return false;
  std::string why = pruning_unsupported_reason(o.cost, o.smoothness);
  if (why.empty() && o.optimizer != OptimizerType::kBeliefPropagation)
    why = "the pruned path is BP's (optimizer " + to_string(o.optimizer) + ")";
  if (why.empty() && has_gcps) why = "the pruned path does not take GCPs";
  if (mode == LabelPruningMode::kOn)
    check_argument(why.empty(), "StereoOptions::pruning on: ", why);
  return why.empty();
}

void check_cost_volume_budget(int width, int height, const StereoOptions& options) {
  const auto entries = static_cast<std::uint64_t>(std::max(width, 0)) *
                       static_cast<std::uint64_t>(std::max(height, 0)) *
                       static_cast<std::uint64_t>(std::max(options.cost.num_disparities, 0));
  check_argument(entries <= options.max_cost_volume, "stereo: ", width, "x", height, " px x ",
                 options.cost.num_disparities, " labels = ", entries,
                 " cost-volume entries exceed the limit StereoOptions::max_cost_volume = ",
                 options.max_cost_volume, " (--max-cost-volume)");
}

namespace {

/// The problem of one view into `problem` (its buffers reused), the cost rows on `threads`.
void problem_into(const cv::Mat& left, const cv::Mat& right,
                  const std::vector<GroundControlPoint>& gcps, const StereoOptions& o, int threads,
                  MrfProblem& problem, int* clusters) {
  check_cost_volume_budget(left.cols, left.rows, o);
  CostVolume& vol = problem.unary;
  compute_cost_volume(left, right, o.cost, vol, threads);
  if (!gcps.empty()) {
    const GcpPrior prior = propagate_gcps(gcps, vol.width, vol.height, o.gcp);
    add_gcp_energy(vol, prior, o.gcp);
    if (clusters) *clusters = prior.clusters;
  }
  // Moves keep the vectors' storage: the volume stays where it is.
  problem =
      make_problem(std::move(vol), o.smoothness.model, image_edge_weights(left, o.smoothness));
}

OptimizerResult optimise(const MrfProblem& problem, const StereoOptions& o, BpWorkspace& bp,
                         int threads) {
  switch (o.optimizer) {
    case OptimizerType::kBeliefPropagation:
      return BeliefPropagation(o.bp).minimize(problem, bp, threads);
    case OptimizerType::kAlphaExpansion:
      return AlphaExpansion(o.expansion).minimize(problem);
    case OptimizerType::kWinnerTakesAll:
      break;
  }
  OptimizerResult r;
  r.labels = winner_takes_all(problem.unary);
  r.energy = energy(problem, r.labels);
  r.status = OptimizerStatus::kConverged;
  return r;
}

cv::Mat to_map(const std::vector<int>& labels, int w, int h) {
  cv::Mat m(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<float>(y, x) = static_cast<float>(labels[static_cast<size_t>(y) * w + x]);
  return m;
}

/// One view (left image the reference): the optimiser's summary in `r`, the sub-pixel map
/// returned; the pruned path or cost volume + optimiser in `problem` / `bp`.
cv::Mat solve_view(const cv::Mat& left, const cv::Mat& right,
                   const std::vector<GroundControlPoint>& gcps, const StereoOptions& o, int threads,
                   MrfProblem& problem, BpWorkspace& bp, detail::PrunedWorkspace& pruned,
                   int* clusters, OptimizerResult& r) {
  if (uses_label_pruning(o, !gcps.empty())) {
    check_cost_volume_budget(left.cols, left.rows, o);
    return detail::pruned_view(left, right, o.cost, o.smoothness, o.bp, o.pruning,
                               o.refinement.subpixel, threads, bp, pruned, r);
  }
  problem_into(left, right, gcps, o, threads, problem, clusters);
  r = optimise(problem, o, bp, threads);
  return subpixel_disparity(problem.unary, r.labels, o.refinement.subpixel);
}

}  // namespace

MrfProblem build_problem(const StereoInput& input, const StereoOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("StereoOptions: " + why);
  MrfProblem problem;
  problem_into(input.left, input.right, input.gcps, options, resolve_thread_count(options.threads),
               problem, nullptr);
  return problem;
}

std::size_t StereoWorkspace::reserved_bytes() const {
  std::size_t n = problem_.unary.cost.capacity() * sizeof(int16_t) + bp_.reserved_bytes() +
                  detail::pruned_workspace_bytes(*pruned_);
  const EdgeWeights& e = problem_.edges;
  for (const auto* v : {&e.right_slope, &e.right_trunc, &e.down_slope, &e.down_trunc})
    n += v->capacity() * sizeof(int16_t);
  return n;
}

StereoResult compute_disparity(const StereoInput& input, const StereoOptions& options,
                               const ProgressCallback& progress) {
  // Per-thread workspace, as BP's before it: repeated calls on one thread (the experiments, a
  // batch worker) reuse the buffers instead of faulting fresh ones in for every frame (at
  // 250x250x64 that quadrupled the CPU time of a frame); the memory stays with the thread.
  thread_local StereoWorkspace workspace;
  return compute_disparity(input, options, workspace, progress);
}

StereoResult compute_disparity(const StereoInput& input, const StereoOptions& options,
                               StereoWorkspace& ws, const ProgressCallback& progress) {
  Stopwatch clock;
  StereoResult result;
  const int steps = options.refinement.left_right_check ? 3 : 2;
  report_progress(progress, 0, steps, "left view");
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("StereoOptions: " + why);
  const int threads = resolve_thread_count(options.threads);
  // One problem buffer for both views (peak memory: one volume).
  cv::Mat disparity = solve_view(input.left, input.right, input.gcps, options, threads, ws.problem_,
                                 ws.bp_, *ws.pruned_, &result.gcp_clusters, result.left);
  const int w = input.left.cols, h = input.left.rows;
  result.raw_disparity = to_map(result.left.labels, w, h);
  result.energy = result.left.energy;
  int done = 1;
  report_progress(progress, done, steps, "right view");
  if (options.refinement.left_right_check) {
    // The right view as a left-reference problem of the mirrored pair; GCPs move to x - d,
    // mirrored.
    cv::flip(input.right, ws.flipped_left_, 1);
    cv::flip(input.left, ws.flipped_right_, 1);
    std::vector<GroundControlPoint> mirrored;
    for (const auto& g : input.gcps) {
      const double xr = g.x - g.disparity;
      if (xr >= 0 && xr <= w - 1) mirrored.push_back({w - 1 - xr, g.y, g.disparity, g.confidence});
    }
    OptimizerResult r;
    cv::Mat right_map;
    cv::flip(solve_view(ws.flipped_left_, ws.flipped_right_, mirrored, options, threads,
                        ws.problem_, ws.bp_, *ws.pruned_, nullptr, r),
             right_map, 1);
    disparity = left_right_check(disparity, right_map, options.refinement.lr_tolerance);
    report_progress(progress, ++done, steps, "refinement");
  }
  const RefinementOptions& ro = options.refinement;
  if (ro.speckle_max_size > 0) remove_speckles(disparity, ro.speckle_max_size, ro.speckle_max_diff);
  if (ro.fill_gaps) fill_gaps(disparity);
  if (ro.bilateral_radius > 0)
    disparity = bilateral_filter(disparity, ro.bilateral_radius, ro.bilateral_sigma_space,
                                 ro.bilateral_sigma_disparity);
  result.invalid_pixels = w * h - cv::countNonZero(disparity == disparity);
  result.status = result.invalid_pixels == w * h ? StereoStatus::kNoValidPixels : StereoStatus::kOk;
  result.disparity = disparity;
  result.seconds = clock.seconds();
  report_progress(progress, steps, steps, "done");
  return result;
}

}  // namespace onlinesurg::stereo

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/camera/stereo_rig.hpp"

namespace onlinesurg::stereo {

namespace {
cv::Mat undistort_one(const camera::PinholeCamera& cam, const cv::Mat& image, const char* name) {
  check_argument(!image.empty(), name, " image is empty");
  check_argument(image.cols == cam.width() && image.rows == cam.height(), name, " image is ",
                 image.cols, "x", image.rows, " but the calibration is ", cam.width(), "x",
                 cam.height());
  const Eigen::Matrix3d k = cam.K();
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = k(r, c);
  const auto co = cam.distortion().coefficients();
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << co[0], co[1], co[2], co[3], co[4]);
  cv::Mat mx, my, out;
  cv::initUndistortRectifyMap(K, dist, cv::Mat(), K, image.size(), CV_32FC1, mx, my);
  cv::remap(image, out, mx, my, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}
}  // namespace

StereoInput undistort_pair(const camera::StereoRig& rig, const StereoInput& input) {
  return {undistort_one(rig.left, input.left, "left"),
          undistort_one(rig.right, input.right, "right"), input.gcps};
}

}  // namespace onlinesurg::stereo
