#pragma once
/// Batch jobs split over machines: `--shard K/N` of `stereo --pairs` and `track --sequences`,
/// and `merge`, which combines the shards' summaries into the summary of the unsharded run. The
/// partition, the shard record and the merge are io::shards (onlinesurg/io/shards.hpp); a shard
/// writes into OUT/shard-K-of-N/ the files the unsharded run writes into OUT, and its summary.json
/// adds the "shard" record.

#include <CLI/CLI.hpp>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "onlinesurg/io/shards.hpp"

namespace onlinesurg::cli {

// The partition and the shard record are the library's (onlinesurg/io/shards.hpp).
using io::parse_shard;
using io::shard_json;
using io::shard_positions;
using io::ShardSpec;

/// Adds --shard K/N to a batch command, bound to `text` (parsed by parse_shard when run).
void add_shard_option(CLI::App& command, std::string& text);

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
