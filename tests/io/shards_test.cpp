#include "onlinesurg/io/shards.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::io {
namespace {
namespace fs = std::filesystem;

TEST(Shards, ParseShardTakesKOfNAndRefusesTheRest) {
  const ShardSpec s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 5u);
  EXPECT_TRUE(s.active());
  EXPECT_EQ(s.folder_name(), "shard-2-of-5");
  EXPECT_EQ(parse_shard("99999/100000").index, 99999u);
  for (const char* bad : {"", "/", "3", "5/5", "6/5", "0/0", "-1/3", "1/-3", "01/3", "1/03", "1/3/",
                          "a/3", "1/100001", "1 /3", "1/3 "}) {
    try {
      (void)parse_shard(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InvalidArgument& e) {
      EXPECT_TRUE(std::string(e.what()).starts_with("shard ")) << e.what();
    }
  }
}

TEST(Shards, PositionsPartitionTheInputsRoundRobin) {
  for (std::size_t items : {0u, 1u, 7u, 100u}) {
    for (std::size_t n : {1u, 2u, 3u, 8u, 150u}) {
      std::set<std::size_t> seen;
      for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t i : shard_positions(items, {k, n, true})) {
          EXPECT_EQ(i % n, k);
          EXPECT_TRUE(seen.insert(i).second) << "input " << i << " twice";
        }
      }
      EXPECT_EQ(seen.size(), items);  // every input once
    }
  }
  EXPECT_THROW((void)shard_positions(3, {3, 3, true}), InvalidArgument);
}

TEST(Shards, ShardRecordDigestIsFnv1aOfTheNames) {
  // FNV-1a 64 of "pair0\npair1\n", computed independently (Python, the published constants).
  const Json j = shard_json({1, 2, true}, "stereo", {"pair0", "pair1"}, Json{{"a", 1}});
  EXPECT_EQ(j.at("inputs_digest"), "dabd562ac3d4902c");
  EXPECT_EQ(j.at("input_items"), 2);
  EXPECT_EQ(j.at("index"), 1);
  EXPECT_EQ(j.at("count"), 2);
  EXPECT_EQ(j.at("command"), "stereo");
  EXPECT_EQ(j.at("settings"), (Json{{"a", 1}}));
}

/// Shard k of n of a run over `names`, holding the results of the names given.
ShardSummary shard(std::size_t k, std::size_t n, const std::vector<std::string>& names,
                   const std::vector<std::string>& held, Json settings = Json{{"d", 16}}) {
  Json results = Json::array();
  for (const std::string& name : held) results.push_back({{"name", name}, {"value", name.size()}});
  return {
      "shard-" + std::to_string(k) + "/summary.json", k, n,
      Json{{"shard", shard_json({k, n, true}, "track", names, settings)}, {"results", results}}};
}

const std::vector<std::string> kNames = {"a", "b", "c", "d", "e"};

TEST(Shards, MergeGivesTheResultsOfAllShardsSortedByName) {
  const MergedShards m = merge_shard_summaries(
      {shard(1, 2, kNames, {"d", "b"}), shard(0, 2, kNames, {"e", "a", "c"})});
  EXPECT_EQ(m.command, "track");
  EXPECT_EQ(m.count, 2u);
  EXPECT_EQ(m.input_items, 5u);
  ASSERT_EQ(m.results.size(), 5u);
  for (std::size_t i = 0; i < kNames.size(); ++i) EXPECT_EQ(m.results[i].at("name"), kNames[i]);
  EXPECT_EQ(m.sources, (std::vector<std::string>{"shard-0/summary.json", "shard-1/summary.json"}));
}

/// The message of the InvalidArgument (or InputError) `merge` throws.
std::string merge_error(std::vector<ShardSummary> shards) {
  try {
    (void)merge_shard_summaries(std::move(shards));
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "no error";
}

TEST(Shards, MergeRefusesShardsThatDoNotBelongTogether) {
  EXPECT_NE(merge_error({shard(0, 3, kNames, {"a", "d"}), shard(2, 3, kNames, {"c"})})
                .find("missing shard(s) 1 of 3"),
            std::string::npos);
  EXPECT_NE(merge_error({shard(0, 2, kNames, {"a", "c", "e"}), shard(1, 2, kNames, {"a", "b"})})
                .find("'a' is in shard 0 and in shard 1"),
            std::string::npos);
  EXPECT_NE(merge_error({shard(0, 2, kNames, {"a", "c", "e"}),
                         shard(1, 2, kNames, {"b", "d"}, Json{{"d", 32}})})
                .find("shards differ in settings"),
            std::string::npos);
  EXPECT_NE(merge_error({shard(0, 2, kNames, {"a", "c", "e"}),
                         shard(1, 2, {"a", "b", "c", "d", "f"}, {"b", "d"})})
                .find("shards differ in inputs_digest"),
            std::string::npos);
  EXPECT_NE(merge_error({shard(0, 2, kNames, {"a", "c"}), shard(1, 2, kNames, {"b", "d"})})
                .find("hold 4 of the 5 inputs"),
            std::string::npos);
  ShardSummary liar = shard(1, 2, kNames, {"b", "d"});
  liar.folder_index = 0;  // the folder says shard 0, the record says shard 1
  EXPECT_NE(merge_error({shard(0, 2, kNames, {"a", "c", "e"}), liar}).find("its folder shard 0"),
            std::string::npos);
  ShardSummary no_record = shard(0, 1, kNames, kNames);
  no_record.summary.erase("shard");
  EXPECT_NE(merge_error({no_record}).find("shard"), std::string::npos);
  ShardSummary bad_results = shard(0, 1, kNames, kNames);
  bad_results.summary["results"] = 3;
  EXPECT_NE(merge_error({bad_results}).find("'results' must be an array"), std::string::npos);
  EXPECT_EQ(merge_error({}), "merge: no shard summaries");
}

TEST(Shards, ReadFindsShardFoldersAndRefusesUnfinishedOrMixedRuns) {
  const testing::TempDir dir;
  const fs::path out = dir.path();
  for (std::size_t k = 0; k < 2; ++k) {
    fs::create_directories(out / ShardSpec{k, 2, true}.folder_name());
    write_json(
        out / ShardSpec{k, 2, true}.folder_name() / "summary.json",
        shard(k, 2, kNames,
              k == 0 ? std::vector<std::string>{"a", "c", "e"} : std::vector<std::string>{"b", "d"})
            .summary);
  }
  fs::create_directories(out / "shard-x-of-2");  // not a shard folder: ignored
  write_json(out / "summary.json", Json::object());
  const auto shards = read_shard_summaries(out);
  ASSERT_EQ(shards.size(), 2u);
  EXPECT_EQ(merge_shard_summaries(shards).results.size(), 5u);
  fs::create_directories(out / "shard-0-of-3");
  EXPECT_THROW((void)read_shard_summaries(out), InvalidArgument);  // two runs mixed
  fs::remove_all(out / "shard-0-of-3");
  fs::remove(out / "shard-1-of-2" / "summary.json");
  try {
    (void)read_shard_summaries(out);
    ADD_FAILURE() << "an unfinished shard was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("shard 1 of 2 has no summary.json"), std::string::npos);
  }
  const testing::TempDir empty;
  EXPECT_THROW((void)read_shard_summaries(empty.path()), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::io
