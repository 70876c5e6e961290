// Property test of the instrument tracker on hostile input (issue 14): predictions with NaN,
// ±Inf, ±1e300 or far-away corners, time going backwards or jumping by years, degenerate
// corners, frames that are empty, of the wrong type or size, black, saturated or noise. The
// tracker never throws, everything it reports is finite, and it tracks again within a few frames
// once valid input returns (its Kalman filter refuses the non-finite updates).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>

#include "onlinesurg/core/random.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "onlinesurg/tracking/tracker.hpp"
#include "test_scenes.hpp"

namespace onlinesurg::tracking {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<double, 9> kHostile = {kNaN, kInf, -kInf, 1e300, -1e300,
                                            1e7,  -1e7, 0.0,   5e-324};

double hostile(Random& rng) { return kHostile[rng.index(kHostile.size())]; }

/// The prediction of a valid frame with one to three fields replaced by hostile values.
KinematicPrediction corrupt(KinematicPrediction p, Random& rng) {
  const int fields = 1 + static_cast<int>(rng.index(3));
  for (int n = 0; n < fields; ++n) {
    switch (rng.index(7)) {
      case 0:
        p.k1[static_cast<int>(rng.index(2))] = hostile(rng);
        break;
      case 1:
        p.k2[static_cast<int>(rng.index(2))] = hostile(rng);
        break;
      case 2:
        p.k3[static_cast<int>(rng.index(2))] = hostile(rng);
        break;
      case 3:
        p.tip[static_cast<int>(rng.index(2))] = hostile(rng);
        break;
      case 4:
        p.position_mm[static_cast<int>(rng.index(3))] = hostile(rng);
        break;
      case 5:
        p.time_s = rng.uniform() < 0.5 ? hostile(rng) : p.time_s - rng.uniform(0, 10);
        break;
      default:
        p.k2 = p.k3 = p.k1;
        break;  // degenerate shaft
    }
  }
  return p;
}

/// A frame that is not a clean image of the instrument.
cv::Mat hostile_frame(const cv::Mat& good, Random& rng) {
  switch (rng.index(7)) {
    case 0:
      return {};
    case 1:
      return cv::Mat(1, 1, CV_8UC3, cv::Scalar(7, 7, 7));
    case 2:
      return cv::Mat(good.size(), CV_8UC1, cv::Scalar(128));
    case 3:
      return cv::Mat(good.size(), CV_8UC3, cv::Scalar(0, 0, 0));
    case 4:
      return cv::Mat(good.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    case 5:
      return cv::Mat(good.rows / 3, good.cols / 5, CV_8UC3, cv::Scalar(40, 60, 200));
    default: {
      cv::Mat noise(good.size(), CV_8UC3);
      cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
      return noise;
    }
  }
}

void expect_finite(const FrameResult& r, int step) {
  ASSERT_TRUE(r.state.finite()) << step;
  ASSERT_TRUE(r.corrected.finite()) << step;
  ASSERT_TRUE(r.tip.allFinite()) << step;
  ASSERT_TRUE(std::isfinite(r.coherence) && std::isfinite(r.contrast)) << step;
  ASSERT_GT(r.state.hx, 0.0) << step;
}

TEST(InstrumentTrackerProperty, HostileInputNeverThrowsStaysFiniteAndTrackingResumes) {
  const SyntheticSequence seq(test::always_visible(120));
  InstrumentTracker tracker;
  Random rng(2026);
  int step = 0, bursts = 0;
  for (int i = 0; i < seq.size();) {
    // A few valid frames, then a burst of hostile ones at the same video time.
    const int valid = 6 + static_cast<int>(rng.index(6));
    int first_good = -1;
    for (int k = 0; k < valid && i < seq.size(); ++k, ++i, ++step) {
      FrameResult r;
      ASSERT_NO_THROW(r = tracker.track(seq.render(i), seq.prediction(i))) << step;
      expect_finite(r, step);
      if (r.good() && first_good < 0) first_good = k;
      if (r.good()) {
        EXPECT_LT((r.tip - seq.truth(i).tip).norm(), 5.0) << "frame " << i;
      }
    }
    // Tracking resumes within five valid frames of each burst (Fig. 3.23's recovery).
    if (bursts > 0 && i < seq.size()) {
      EXPECT_GE(first_good, 0) << "frame " << i;
      EXPECT_LE(first_good, 5) << "frame " << i;
    }
    const int burst = 1 + static_cast<int>(rng.index(5));
    for (int k = 0; k < burst && i < seq.size(); ++k, ++step) {
      const int frame = std::min(i, seq.size() - 1);
      const bool bad_frame = rng.uniform() < 0.5;
      const cv::Mat image = bad_frame ? hostile_frame(seq.render(frame), rng) : seq.render(frame);
      const KinematicPrediction p = bad_frame && rng.uniform() < 0.5
                                        ? seq.prediction(frame)
                                        : corrupt(seq.prediction(frame), rng);
      FrameResult r;
      ASSERT_NO_THROW(r = tracker.track(image, p)) << step;
      expect_finite(r, step);
    }
    ++bursts;
  }
  EXPECT_GE(bursts, 8);
  EXPECT_GE(tracker.losses(), 1);
}

}  // namespace
}  // namespace onlinesurg::tracking
