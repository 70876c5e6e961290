#pragma once
/// Test helper: readers of the stereo node's two outputs (stereo_node_test, node_stereo_test).

#include <algorithm>
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include "onlinesurg/adapters/dds/messages.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"

namespace onlinesurg::adapters_dds::testing {

/// What arrived on the stereo node's outputs, in order.
struct StereoOutputs {
  std::mutex mutex;
  std::vector<FloatImage> disparities;
  std::vector<PointCloud2> clouds;
  std::size_t disparity_count() {
    const std::scoped_lock lock(mutex);
    return disparities.size();
  }
  std::size_t cloud_count() {
    const std::scoped_lock lock(mutex);
    return clouds.size();
  }
  /// The complete outputs: as many as the fewer of disparities and clouds.
  std::size_t size() {
    const std::scoped_lock lock(mutex);
    return std::min(disparities.size(), clouds.size());
  }
};

/// A reader of the disparity topic and one of the cloud topic, each appending to `out`.
struct StereoOutputReaders {
  StereoOutputReaders(const Participant& participant, const std::string& disparity_topic,
                      const std::string& points_topic, StereoOutputs& out,
                      const EndpointOptions& options = {})
      : disparity(
            participant, disparity_topic,
            [&out](const FloatImage& m) {
              const std::scoped_lock lock(out.mutex);
              out.disparities.push_back(m);
            },
            options),
        points(
            participant, points_topic,
            [&out](const PointCloud2& m) {
              const std::scoped_lock lock(out.mutex);
              out.clouds.push_back(m);
            },
            options) {}
  Subscriber<FloatImage> disparity;
  Subscriber<PointCloud2> points;
};

}  // namespace onlinesurg::adapters_dds::testing
