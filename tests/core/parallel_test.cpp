#include "onlinesurg/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "onlinesurg/core/random.hpp"

namespace onlinesurg {
namespace {

// A per-index result that depends on the index only: a few draws of a stream seeded by it.
double index_value(std::size_t i) {
  Random r(1000 + i);
  double sum = 0.0;
  for (int k = 0; k < 50; ++k) sum += r.normal();
  return sum;
}

TEST(ParallelFor, EveryIndexExactlyOnceForAnyThreadCountAndGrain) {
  for (int threads : {0, 1, 2, 3, 8}) {
    for (std::size_t grain : {1u, 2u, 7u, 100u}) {
      std::vector<std::atomic<int>> visits(37);
      parallel_for(
          5, 42, threads, [&](std::size_t i) { visits[i - 5].fetch_add(1); }, grain);
      for (std::size_t i = 0; i < visits.size(); ++i)
        EXPECT_EQ(visits[i].load(), 1) << "threads " << threads << " grain " << grain << " i " << i;
    }
  }
}

TEST(ParallelFor, ResultsBitIdenticalToTheSerialLoop) {
  std::vector<double> serial(200);
  for (std::size_t i = 0; i < serial.size(); ++i) serial[i] = index_value(i);
  for (int threads : {1, 2, 4}) {
    std::vector<double> out(serial.size(), -1.0);
    parallel_for(
        0, out.size(), threads, [&](std::size_t i) { out[i] = index_value(i); }, 3);
    EXPECT_EQ(out, serial) << threads;
  }
}

TEST(ParallelFor, UsesAtMostTheRequestedThreadsIncludingTheCaller) {
  std::mutex mutex;
  std::set<std::thread::id> ids;
  parallel_for(0, 64, 2, [&](std::size_t) {
    const std::lock_guard lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_LE(ids.size(), 2u);
  ids.clear();
  parallel_for(0, 64, 1, [&](std::size_t) { ids.insert(std::this_thread::get_id()); });
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(*ids.begin(), std::this_thread::get_id());
}

TEST(ParallelFor, EmptyRangeCallsNothingAndBadArgumentsThrow) {
  int calls = 0;
  parallel_for(3, 3, 4, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  EXPECT_THROW(parallel_for(4, 3, 1, [](std::size_t) {}), InvalidArgument);
  EXPECT_THROW(parallel_for(
                   0, 3, 1, [](std::size_t) {}, 0),
               InvalidArgument);
}

TEST(ParallelFor, ExceptionOfTheLowestFailingChunkReachesTheCaller) {
  for (int threads : {1, 3}) {
    try {
      parallel_for(0, 100, threads, [](std::size_t i) {
        if (i == 90) throw std::runtime_error("ninety");
        if (i == 10) throw std::runtime_error("ten");
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "ten");
    }
  }
}

TEST(ResolveThreadCount, ZeroMeansHardwareConcurrency) {
  EXPECT_EQ(resolve_thread_count(3), 3);
  EXPECT_GE(resolve_thread_count(0), 1);
  EXPECT_EQ(resolve_thread_count(0),
            std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
}

}  // namespace
}  // namespace onlinesurg
