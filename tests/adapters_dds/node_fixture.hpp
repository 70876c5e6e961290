#pragma once
/// Test helpers for the fixtures of the processing nodes (stereo_node_test, tracking_test): a fresh
/// topic namespace, and the node's run() on a thread of its own until the test stops it.

#include <atomic>
#include <functional>
#include <string>
#include <thread>
#include <utility>

#include "adapters_dds/dds_test_env.hpp"

namespace onlinesurg::adapters_dds::testing {

/// A namespace "/onlinesurg_test_<pid>_<n>" no other test uses, for one test's topics.
inline std::string unique_namespace() {
  const std::string topic = unique_topic("x");
  return topic.substr(0, topic.size() - 2);  // without the "/x"
}

/// Runs `node.run` on a thread from start() until finish() or destruction; declare it after the
/// node, so that the run has returned before the node is destroyed.
template <typename Node>
class NodeRunner {
 public:
  using Result = decltype(std::declval<Node&>().run(std::function<bool()>{}));

  NodeRunner() = default;
  NodeRunner(const NodeRunner&) = delete;
  NodeRunner& operator=(const NodeRunner&) = delete;
  ~NodeRunner() { finish(); }

  void start(Node& node) {
    loop_ = std::thread([this, &node] { result_ = node.run([this] { return stop_.load(); }); });
  }
  /// Stops the run and returns its result (a later call returns the same result).
  Result finish() {
    stop_ = true;
    if (loop_.joinable()) loop_.join();
    return result_;
  }

 private:
  std::atomic<bool> stop_{false};
  Result result_;
  std::thread loop_;
};

}  // namespace onlinesurg::adapters_dds::testing
