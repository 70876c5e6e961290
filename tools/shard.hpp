#pragma once
/// Batch jobs split over machines (issue 12): `--shard K/N` of `stereo --pairs` and
/// `track --sequences`, and `merge`, which combines the shards' summaries into the summary of the
/// unsharded run. No algorithm here: a partition of sorted names and bookkeeping.
///
/// Partition: the inputs sorted by name (the order of the unsharded run), input i (0-based) goes
/// to shard i mod N (round robin, so neighbouring names, often similar in size, spread over the
/// shards). K is 0-based, 0..N-1, as Slurm's SLURM_ARRAY_TASK_ID with --array=0-(N-1) and a
/// Kubernetes indexed Job's JOB_COMPLETION_INDEX. A shard writes into OUT/shard-K-of-N/ (its own
/// folder, so shards on different machines never touch each other's files) the files the
/// unsharded run writes into OUT, and its summary.json, which adds a "shard" object: index, count,
/// the number and a digest of all inputs' names, and the settings that shape the results.

#include <CLI/CLI.hpp>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"

namespace onlinesurg::cli {

/// Shard K of N (count 1: the whole input, no shard).
struct ShardSpec {
  std::size_t index = 0;
  std::size_t count = 1;
  bool given = false;  ///< --shard was given (also 0/1 writes a shard folder and summary)
  [[nodiscard]] bool active() const { return given; }
  /// "shard-K-of-N", the shard's folder in OUT.
  [[nodiscard]] std::string folder_name() const;
};

/// Parses "K/N" (0 <= K < N <= 100000, decimal); throws InvalidArgument naming --shard (exit 2).
[[nodiscard]] ShardSpec parse_shard(const std::string& text);

/// Adds --shard K/N to a batch command, bound to `text` (parsed by parse_shard when run).
void add_shard_option(CLI::App& command, std::string& text);

/// The positions 0..items-1 shard `s` holds: i with i mod N = K.
[[nodiscard]] std::vector<std::size_t> shard_positions(std::size_t items, const ShardSpec& s);

/// The "shard" object of a shard's summary.json: {index, count, command, input_items,
/// inputs_digest (FNV-1a 64 of the sorted names, hex), settings}.
[[nodiscard]] nlohmann::json shard_json(const ShardSpec& s, const std::string& command,
                                        const std::vector<std::string>& all_names,
                                        const nlohmann::json& settings);

/// The summary of `stereo --pairs` from its per-pair results (sorted by name; entries with
/// "error" are failed pairs): {pairs, failed, results, metrics (pooled over all pixels with
/// ground truth; only when a pair has one)}. The unsharded run and merge both build it here.
[[nodiscard]] nlohmann::json stereo_batch_summary(nlohmann::json results);
/// The summary of `track --sequences` from its per-sequence results, the same way.
[[nodiscard]] nlohmann::json track_batch_summary(nlohmann::json results);

/// Prints the pooled figures of a batch summary (stereo `metrics`, track `totals`), a line each.
void print_pooled(const nlohmann::json& summary);

/// `merge OUT`: the shards OUT/shard-*-of-N/summary.json into OUT/summary.json.
void add_merge_command(CLI::App& app, Context& context);

}  // namespace onlinesurg::cli
