#pragma once
/// Batch jobs split over machines (a Slurm array job, a Kubernetes indexed Job): a deterministic
/// partition of a batch's inputs into N shards, the "shard" record each shard writes beside its
/// results, and the merge of the shards' summaries into the results of the unsharded run, with
/// every inconsistency refused (missing or overlapping shards, shards run on different inputs
/// or with different settings). No component logic: names, counts and JSON bookkeeping.
///
/// Partition: the inputs sorted by name, input i (0-based) in shard i mod N (round robin, so
/// neighbouring names, often similar in size, spread over the shards). K is 0-based, 0..N-1, as
/// Slurm's SLURM_ARRAY_TASK_ID with --array=0-(N-1) and a Kubernetes JOB_COMPLETION_INDEX.
/// Layout: shard K of N writes into OUT/shard-K-of-N/ a summary.json that holds
/// {"shard": shard_json(...), "results": [{"name": ..., ...}, ...], ...}.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace onlinesurg::io {

/// The largest N of K/N.
inline constexpr std::size_t kMaxShards = 100000;

/// Shard K of N (count 1: the whole input, no shard).
struct ShardSpec {
  std::size_t index = 0;
  std::size_t count = 1;
  bool given = false;  ///< a shard was asked for (also 0/1 writes a shard folder and summary)
  [[nodiscard]] bool active() const { return given; }
  /// "shard-K-of-N", the shard's folder in OUT.
  [[nodiscard]] std::string folder_name() const;
};

/// Parses "K/N" (0 <= K < N <= kMaxShards, decimal without sign or leading zeros); throws
/// InvalidArgument saying what is wrong (the message starts with "shard ").
[[nodiscard]] ShardSpec parse_shard(std::string_view text);

/// The positions 0..items-1 shard `s` holds: i with i mod N = K.
[[nodiscard]] std::vector<std::size_t> shard_positions(std::size_t items, const ShardSpec& s);

/// The "shard" record of a shard's summary.json: {index, count, command, input_items,
/// inputs_digest (FNV-1a 64 of all sorted names, each ended by '\n', 16 hex digits), settings}.
[[nodiscard]] nlohmann::json shard_json(const ShardSpec& s, const std::string& command,
                                        const std::vector<std::string>& all_names,
                                        const nlohmann::json& settings);

/// One shard's summary as read, with the shard number its folder name gives.
struct ShardSummary {
  std::string source;  ///< the file, for errors
  std::size_t folder_index = 0;
  std::size_t folder_count = 0;
  nlohmann::json summary;
};

/// The shards of a run, merged.
struct MergedShards {
  std::string command;               ///< the "command" every shard recorded
  std::size_t count = 0;             ///< N
  std::size_t input_items = 0;       ///< inputs of the whole run
  nlohmann::json settings;           ///< the settings every shard recorded
  nlohmann::json results;            ///< every shard's results, sorted by "name"
  std::vector<std::string> sources;  ///< the summaries merged, by shard number
};

/// The shard summaries in `folder` (sub-folders shard-K-of-N with a summary.json; other entries
/// ignored). Throws InvalidArgument when there are none, when folders of different N are mixed,
/// or when a shard folder has no summary.json (it did not finish); InputError for a malformed one.
[[nodiscard]] std::vector<ShardSummary> read_shard_summaries(const std::filesystem::path& folder);

/// Merges the summaries of one run: each records the shard its folder says, all the same command,
/// inputs and settings, none missing, no input name in two shards, and together exactly
/// input_items results. Throws InputError naming the file for a malformed or inconsistent
/// summary, InvalidArgument for shards that do not belong together (different runs, missing ones).
[[nodiscard]] MergedShards merge_shard_summaries(std::vector<ShardSummary> shards);

}  // namespace onlinesurg::io
