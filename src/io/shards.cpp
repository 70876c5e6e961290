#include "onlinesurg/io/shards.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::io {
namespace fs = std::filesystem;

namespace {

/// A decimal number without sign or leading zeros (nullopt otherwise).
std::optional<std::size_t> decimal(std::string_view text) {
  std::size_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || (text.size() > 1 && text[0] == '0'))
    return std::nullopt;
  return value;
}

/// K and N of a folder named shard-K-of-N (nullopt for any other name).
std::optional<std::pair<std::size_t, std::size_t>> folder_shard(std::string_view name) {
  if (!name.starts_with("shard-")) return std::nullopt;
  const std::size_t of = name.find("-of-");
  if (of == std::string_view::npos) return std::nullopt;
  const auto k = decimal(name.substr(6, of - 6));
  const auto n = decimal(name.substr(of + 4));
  if (!k || !n) return std::nullopt;
  return std::pair{*k, *n};
}

/// Every summary records the shard its folder says, and the same command, inputs and settings as
/// the first; returns the shard numbers present.
std::set<std::size_t> check_shards_agree(const std::vector<ShardSummary>& shards,
                                         std::size_t count) {
  const std::string& first_source = shards.front().source;
  const Json& first = json_at(shards.front().summary, "shard", first_source);
  std::set<std::size_t> present;
  for (const ShardSummary& s : shards) {
    const Json& info = json_at(s.summary, "shard", s.source);
    const auto index = json_get<std::size_t>(info, "index", s.source);
    const auto n = json_get<std::size_t>(info, "count", s.source);
    if (index != s.folder_index || n != count)
      throw InputError(s.source,
                       detail::concat("says shard ", index, " of ", n, ", its folder shard ",
                                      s.folder_index, " of ", count));
    for (const char* key : {"command", "input_items", "inputs_digest", "settings"}) {
      const Json& here = json_at(info, key, s.source);
      const Json& there = json_at(first, key, first_source);
      if (here == there) continue;
      throw InvalidArgument(detail::concat(
          "merge: shards differ in ", key, ": ", first_source, " has ", there.dump(), ", ",
          s.source, " has ", here.dump(),
          key == std::string("settings") ? " (every shard must run with the same options)"
                                         : " (the shards were run on different inputs)"));
    }
    if (!present.insert(index).second)
      throw InvalidArgument(
          detail::concat("merge: shard ", index, " of ", count, " twice (", s.source, ")"));
  }
  return present;
}

/// The results of all shards, sorted by name; refuses an input in two shards.
Json merged_results(const std::vector<ShardSummary>& shards) {
  std::map<std::string, std::size_t> shard_of;
  std::vector<Json> results;
  for (const ShardSummary& s : shards) {
    const Json& list = json_at(s.summary, "results", s.source);
    if (!list.is_array()) throw InputError(s.source, "'results' must be an array");
    for (const Json& r : list) {
      const auto name = json_get<std::string>(r, "name", s.source);
      const auto [it, inserted] = shard_of.emplace(name, s.folder_index);
      check_argument(inserted, "merge: '", name, "' is in shard ", it->second, " and in shard ",
                     s.folder_index, ": overlapping shards (were they run with different N?)");
      results.push_back(r);
    }
  }
  std::sort(results.begin(), results.end(), [](const Json& a, const Json& b) {
    return a.at("name").get_ref<const std::string&>() < b.at("name").get_ref<const std::string&>();
  });
  return results;
}

}  // namespace

std::string ShardSpec::folder_name() const {
  return "shard-" + std::to_string(index) + "-of-" + std::to_string(count);
}

ShardSpec parse_shard(std::string_view text) {
  const std::size_t slash = text.find('/');
  const auto k = slash == std::string_view::npos ? std::nullopt : decimal(text.substr(0, slash));
  const auto n = slash == std::string_view::npos ? std::nullopt : decimal(text.substr(slash + 1));
  check_argument(k && n, "shard must be K/N (shard K of N, K = 0..N-1), got '", text, "'");
  check_argument(*n >= 1 && *n <= kMaxShards, "shard ", text, ": N must be in [1, ", kMaxShards,
                 "], got ", *n);
  check_argument(*k < *n, "shard ", text, ": K counts from 0 and must be in [0, ", *n - 1,
                 "] (Slurm: --array=0-", *n - 1, ", $SLURM_ARRAY_TASK_ID), got ", *k);
  return ShardSpec{.index = *k, .count = *n, .given = true};
}

std::vector<std::size_t> shard_positions(std::size_t items, const ShardSpec& s) {
  check_argument(s.count >= 1 && s.index < s.count, "shard ", s.index, "/", s.count,
                 ": K must be in [0, N)");
  std::vector<std::size_t> positions;
  for (std::size_t i = s.index; i < items; i += s.count) positions.push_back(i);
  return positions;
}

nlohmann::json shard_json(const ShardSpec& s, const std::string& command,
                          const std::vector<std::string>& all_names,
                          const nlohmann::json& settings) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64
  for (const std::string& name : all_names) {
    for (const char c : name + '\n') {
      hash ^= static_cast<unsigned char>(c);
      hash *= 1099511628211ULL;
    }
  }
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(hash));
  return {{"index", s.index},        {"count", s.count},
          {"command", command},      {"input_items", all_names.size()},
          {"inputs_digest", digest}, {"settings", settings}};
}

std::vector<ShardSummary> read_shard_summaries(const fs::path& folder) {
  std::vector<ShardSummary> shards;
  std::size_t count = 0;
  std::error_code ec;
  for (const auto& entry : list_folder(folder)) {
    const std::string name = entry.path().filename().string();
    const auto kn = folder_shard(name);
    if (!entry.is_directory(ec) || !kn) continue;
    const auto [k, n] = *kn;
    check_argument(count == 0 || n == count, "merge: '", folder.string(), "' holds shards of ",
                   count, " and of ", n, " (", name, "): one run's shards only");
    count = n;
    const fs::path file = entry.path() / "summary.json";
    check_argument(fs::exists(file, ec), "merge: shard ", k, " of ", n, " has no summary.json ('",
                   file.string(), "'): the shard did not finish (rerun it)");
    shards.push_back({file.string(), k, n, read_json(file)});
  }
  check_argument(!shards.empty(), "merge: no shard folders (shard-K-of-N/summary.json) in '",
                 folder.string(), "'");
  return shards;
}

MergedShards merge_shard_summaries(std::vector<ShardSummary> shards) {
  check_argument(!shards.empty(), "merge: no shard summaries");
  std::sort(shards.begin(), shards.end(), [](const ShardSummary& x, const ShardSummary& y) {
    return x.folder_index < y.folder_index;
  });
  const std::size_t count = shards.front().folder_count;
  for (const ShardSummary& s : shards)
    check_argument(s.folder_count == count && s.folder_index < count, "merge: ", s.source,
                   " is shard ", s.folder_index, " of ", s.folder_count, ", not of ", count);
  const std::set<std::size_t> present = check_shards_agree(shards, count);
  std::string missing;
  for (std::size_t k = 0; k < count; ++k)
    if (!present.contains(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  check_argument(missing.empty(), "merge: missing shard(s) ", missing, " of ", count,
                 " (no shard-K-of-", count, "/summary.json for them)");
  MergedShards merged;
  const Json& info = shards.front().summary.at("shard");
  merged.command = json_get<std::string>(info, "command", shards.front().source);
  merged.input_items = json_get<std::size_t>(info, "input_items", shards.front().source);
  merged.settings = info.at("settings");
  merged.count = count;
  merged.results = merged_results(shards);
  check_argument(merged.results.size() == merged.input_items, "merge: the shards hold ",
                 merged.results.size(), " of the ", merged.input_items, " inputs");
  for (const ShardSummary& s : shards) merged.sources.push_back(s.source);
  return merged;
}

}  // namespace onlinesurg::io
