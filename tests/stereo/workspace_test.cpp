/// StereoWorkspace / BpWorkspace reuse and the row-band threads: results bit-equal to the fresh,
/// one-thread paths (and to the reference BP kernel), and no allocation growth over 100 frames.
#include "onlinesurg/stereo/workspace.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/testing/counting_new.hpp"
#include "test_util.hpp"

namespace onlinesurg::stereo {
namespace {

struct Scene {
  cv::Mat left, right;
};

/// A textured slanted plane (disparity 3..3 + slope·w across the image).
Scene slanted(int w, int h, unsigned seed, double base = 3.0, double slope = 8.0) {
  Scene s;
  s.left = test::texture(w, h, seed);
  s.right = test::warp_right(s.left, [&](int x, int) { return base + slope * x / w; });
  return s;
}

StereoOptions options_for(int labels, int threads) {
  StereoOptions o;
  o.cost.num_disparities = labels;
  o.threads = threads;
  return o;
}

/// Bytes equal (NaN patterns included), same type and size.
bool bit_equal(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type() || !a.isContinuous() || !b.isContinuous())
    return false;
  return std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

void expect_same(const StereoResult& a, const StereoResult& b, const char* what) {
  EXPECT_TRUE(bit_equal(a.disparity, b.disparity)) << what;
  EXPECT_TRUE(bit_equal(a.raw_disparity, b.raw_disparity)) << what;
  EXPECT_EQ(a.left.labels, b.left.labels) << what;
  EXPECT_EQ(a.energy, b.energy) << what;
  EXPECT_EQ(a.left.iteration_energies, b.left.iteration_energies) << what;
  EXPECT_EQ(a.invalid_pixels, b.invalid_pixels) << what;
}

TEST(StereoWorkspace, ReusedAcrossFramesAndSizesEqualsTheFreshPath) {
  StereoWorkspace ws;
  const StereoOptions o = options_for(16, 1);
  // A large frame, a smaller one (buffers larger than needed), then a large one again.
  const int sizes[][2] = {{96, 64}, {61, 37}, {96, 64}, {80, 50}};
  unsigned seed = 1;
  for (const auto& sz : sizes) {
    const Scene s = slanted(sz[0], sz[1], seed++);
    StereoWorkspace fresh_ws;
    const StereoResult fresh = compute_disparity({s.left, s.right, {}}, o, fresh_ws);
    const StereoResult reused = compute_disparity({s.left, s.right, {}}, o, ws);
    expect_same(fresh, reused, "workspace vs fresh");
    expect_same(fresh, compute_disparity({s.left, s.right, {}}, o), "per-thread vs fresh");
    // The scene is solved, not just reproduced: most pixels with a match in the right image
    // (x >= 16) near the true slanted disparity.
    int close = 0, counted = 0;
    for (int y = 0; y < sz[1]; ++y) {
      for (int x = 16; x < sz[0]; ++x) {
        // d = 3 + 8 (x - d) / w at the right pixel x - d that warp_right sampled.
        const double truth = (3.0 + 8.0 * x / sz[0]) / (1.0 + 8.0 / sz[0]);
        close += std::abs(fresh.raw_disparity.at<float>(y, x) - truth) <= 1.0;
        ++counted;
      }
    }
    EXPECT_GT(close, counted * 8 / 10);
  }
}

TEST(StereoWorkspace, ThreadCountDoesNotChangeAnyResult) {
  // Heights with bands of 4..5 rows at 3 threads; both smoothness models; the wavefront
  // (record_energies off) and the iteration-by-iteration schedule (on), and 1 and 3 BP levels.
  for (const int h : {13, 40}) {
    for (const auto model :
         {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
      for (const bool record : {false, true}) {
        for (const int levels : {1, 3}) {
          const Scene s = slanted(72, h, 11 + static_cast<unsigned>(h));
          StereoOptions o = options_for(20, 1);
          o.smoothness.model = model;
          if (model == SmoothnessModel::kTruncatedQuadratic) o.smoothness.lambda = 2;
          o.bp.record_energies = record;
          o.bp.levels = levels;
          const StereoResult one = compute_disparity({s.left, s.right, {}}, o);
          for (const int t : {2, 3, 5}) {
            o.threads = t;
            StereoWorkspace ws;
            const StereoResult many = compute_disparity({s.left, s.right, {}}, o, ws);
            SCOPED_TRACE(::testing::Message() << "h " << h << " threads " << t << " quadratic "
                                              << (model == SmoothnessModel::kTruncatedQuadratic)
                                              << " record " << record << " levels " << levels);
            expect_same(one, many, "threads vs one thread");
          }
        }
      }
    }
  }
}

TEST(StereoWorkspace, ThreadedFastKernelEqualsTheReferenceKernel) {
  // The 8-bit kernels on bands against the int16 reference (one pixel at a time, serial), with
  // and without the per-iteration energies (one thread records them in a single lag-2 pass);
  // heights down to one row (the pass's first and last rows).
  BpWorkspace ws;
  for (const int h : {1, 2, 3, 31}) {
    for (const bool record : {true, false}) {
      const Scene s = slanted(90, h, 5);
      StereoOptions o = options_for(24, 1);
      o.bp.record_energies = record;
      const MrfProblem problem = build_problem({s.left, s.right, {}}, o);
      BeliefPropagationOptions ref_options = o.bp;
      ref_options.kernel = BpKernel::kReference;
      const OptimizerResult ref = BeliefPropagation(ref_options).minimize(problem);
      const BeliefPropagation fast(o.bp);
      ASSERT_NE(fast.kernel_for(problem), BpKernel::kReference);
      for (const int t : {1, 2, 3}) {
        const OptimizerResult r = fast.minimize(problem, ws, t);
        SCOPED_TRACE(::testing::Message() << "h " << h << " record " << record << " threads " << t);
        EXPECT_EQ(r.labels, ref.labels);
        EXPECT_EQ(r.energy, ref.energy);
        EXPECT_EQ(r.iteration_energies, ref.iteration_energies);
        EXPECT_EQ(r.iteration_energies.size(), record ? static_cast<size_t>(o.bp.iterations) : 0u);
      }
    }
  }
}

TEST(StereoWorkspace, CostVolumeIntoAReusedBufferEqualsTheFreshOneForAnyThreadCount) {
  const Scene s = slanted(70, 23, 9);
  CostOptions co;
  co.num_disparities = 12;
  const CostVolume fresh = compute_cost_volume(s.left, s.right, co);
  CostVolume reused = compute_cost_volume(s.right, s.left, co);  // other contents first
  for (const int t : {1, 2, 3}) {
    compute_cost_volume(s.left, s.right, co, reused, t);
    EXPECT_EQ(reused.cost, fresh.cost) << t;
    EXPECT_EQ(reused.width, fresh.width);
    EXPECT_EQ(reused.height, fresh.height);
    EXPECT_EQ(reused.labels, fresh.labels);
  }
}

/// 100 frames alternating b, a through `ws` (sized by a first frame already): every one ok and
/// allocating the same (count and bytes: no growth); returns the largest single allocation.
long long expect_hundred_frames_alike(const Scene& a, const Scene& b, const StereoOptions& o,
                                      StereoWorkspace& ws) {
  std::vector<long long> bytes, counts;
  long long largest = 0;
  for (int frame = 0; frame < 100; ++frame) {
    const Scene& s = frame % 2 == 0 ? b : a;
    testing::AllocationCounter counter;
    const StereoResult r = compute_disparity({s.left, s.right, {}}, o, ws);
    const testing::AllocationCount seen = counter.count();
    bytes.push_back(seen.bytes);
    counts.push_back(seen.allocations);
    largest = std::max(largest, seen.largest);
    EXPECT_EQ(r.status, StereoStatus::kOk);
  }
  EXPECT_EQ(*std::min_element(bytes.begin(), bytes.end()),
            *std::max_element(bytes.begin(), bytes.end()));
  EXPECT_EQ(*std::min_element(counts.begin(), counts.end()),
            *std::max_element(counts.begin(), counts.end()));
  return largest;
}

TEST(StereoWorkspace, HundredFramesAllocateNoLargeBufferAndDoNotGrow) {
  const int w = 128, h = 96, labels = 32;
  const StereoOptions o = options_for(labels, 1);
  const Scene a = slanted(w, h, 21), b = slanted(w, h, 22, 4.0, 6.0);
  StereoWorkspace ws;
  (void)compute_disparity({a.left, a.right, {}}, o, ws);  // first frame: the buffers are sized
  const std::size_t reserved = ws.reserved_bytes();
  const long long volume_bytes = static_cast<long long>(w) * h * labels * 2;
  ASSERT_GE(static_cast<long long>(reserved), volume_bytes);  // the volume lives in it
  const long long largest = expect_hundred_frames_alike(a, b, o, ws);
  EXPECT_EQ(ws.reserved_bytes(), reserved);
  // None of the allocations a volume- or message-sized buffer: what remains are the per-frame
  // outputs (labels: 4 bytes a pixel) and small scratch.
  EXPECT_LE(largest, static_cast<long long>(w) * h * 8);
  EXPECT_LT(largest, volume_bytes / 4);
  // A fresh workspace, by contrast, allocates the volume (the counter sees it).
  StereoWorkspace fresh;
  testing::AllocationCounter counter;
  (void)compute_disparity({a.left, a.right, {}}, o, fresh);
  EXPECT_GE(counter.count().largest, volume_bytes);
}

TEST(StereoWorkspace, PrunedPathHundredFramesDoNotGrow) {
  // The label-pruned path (pruned_bp.hpp) in the workspace: after the first frame the same
  // allocations every frame, none larger than the census descriptors (8 bytes a pixel), and the
  // reserved buffers are constant.
  const int w = 160, h = 96, labels = 48;
  StereoOptions o = options_for(labels, 1);
  o.pruning.mode = LabelPruningMode::kOn;
  const Scene a = slanted(w, h, 23, 12.0, 20.0), b = slanted(w, h, 24, 14.0, 16.0);
  StereoWorkspace ws;
  (void)compute_disparity({a.left, a.right, {}}, o, ws);
  const std::size_t reserved = ws.reserved_bytes();
  const long long largest = expect_hundred_frames_alike(a, b, o, ws);
  EXPECT_EQ(ws.reserved_bytes(), reserved);
  EXPECT_LE(largest, static_cast<long long>(w) * h * 8);
  // Far below the full path's volume (w h L int16) and its 8-bit messages.
  EXPECT_LT(static_cast<long long>(reserved), static_cast<long long>(w) * h * labels * 2 * 3);
}

TEST(StereoWorkspace, ThreadsOptionIsValidated) {
  StereoOptions o;
  std::string why;
  o.threads = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("threads"), std::string::npos);
  o.threads = 1025;
  EXPECT_FALSE(o.is_valid(&why));
  o.threads = 0;
  EXPECT_TRUE(o.is_valid(&why));
}

}  // namespace
}  // namespace onlinesurg::stereo
