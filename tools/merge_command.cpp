/// `--shard K/N` and `merge`: batch jobs over several machines (issue 12; shard.hpp).
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"
#include "shard.hpp"

namespace onlinesurg::cli {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxShards = 100000;

/// A decimal number without sign or leading zeros (nullopt otherwise).
std::optional<std::size_t> decimal(std::string_view text) {
  std::size_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || (text.size() > 1 && text[0] == '0'))
    return std::nullopt;
  return value;
}

}  // namespace

std::string ShardSpec::folder_name() const {
  return "shard-" + std::to_string(index) + "-of-" + std::to_string(count);
}

ShardSpec parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const auto k = slash == std::string::npos ? std::nullopt : decimal(text.substr(0, slash));
  const auto n = slash == std::string::npos ? std::nullopt : decimal(text.substr(slash + 1));
  check_argument(k && n, "--shard must be K/N (shard K of N, K = 0..N-1), got '", text, "'");
  check_argument(*n >= 1 && *n <= kMaxShards, "--shard ", text, ": N must be in [1, ", kMaxShards,
                 "], got ", *n);
  check_argument(*k < *n, "--shard ", text, ": K counts from 0 and must be in [0, ", *n - 1,
                 "] (Slurm: --array=0-", *n - 1, ", $SLURM_ARRAY_TASK_ID), got ", *k);
  return ShardSpec{.index = *k, .count = *n, .given = true};
}

void add_shard_option(CLI::App& command, std::string& text) {
  command
      .add_option("--shard", text,
                  "Process only shard K of N (K = 0..N-1): the inputs sorted by name, input i in "
                  "shard i mod N; writes OUT/shard-K-of-N/ (summary.json with the shard's "
                  "settings), which `onlinesurg merge OUT` combines")
      ->type_name("K/N")
      ->check(CLI::Validator(  // refused while parsing, also an empty K/N
          [](std::string& value) -> std::string {
            try {
              (void)parse_shard(value);
              return {};
            } catch (const InvalidArgument& e) {  // CLI11 puts "--shard: " before it
              const std::string why = e.what();
              return why.starts_with("--shard ") ? why.substr(8) : why;
            }
          },
          "", "SHARD"));
}

std::vector<std::size_t> shard_positions(std::size_t items, const ShardSpec& s) {
  std::vector<std::size_t> positions;
  for (std::size_t i = s.index; i < items; i += s.count) positions.push_back(i);
  return positions;
}

nlohmann::json shard_json(const ShardSpec& s, const std::string& command,
                          const std::vector<std::string>& all_names,
                          const nlohmann::json& settings) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64 of the names, each ended by '\n'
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

namespace {

struct ShardFile {
  fs::path path;
  nlohmann::json summary;
  std::size_t index = 0;
};

/// The shard summaries in OUT (folders shard-K-of-N with a summary.json), all of one N.
std::vector<ShardFile> read_shards(const fs::path& out, std::size_t* count) {
  std::vector<ShardFile> shards;
  std::error_code ec;
  for (const auto& entry : io::list_folder(out)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory(ec) || !name.starts_with("shard-")) continue;
    const std::size_t of = name.find("-of-");
    if (of == std::string::npos) continue;
    const auto k = decimal(std::string_view(name).substr(6, of - 6));
    const auto n = decimal(std::string_view(name).substr(of + 4));
    if (!k || !n) continue;
    check_argument(*count == 0 || *n == *count, "merge: '", out.string(), "' holds shards of ",
                   *count, " and of ", *n, " (", name, "): one run's shards only");
    *count = *n;
    const fs::path file = entry.path() / "summary.json";
    check_argument(fs::exists(file, ec), "merge: shard ", *k, " of ", *n, " has no summary.json ('",
                   file.string(), "'): the shard did not finish (rerun it)");
    shards.push_back({file, io::read_json(file), *k});
  }
  check_argument(!shards.empty(), "merge: no shard folders (shard-K-of-N/summary.json) in '",
                 out.string(), "'");
  return shards;
}

/// Refuses shards of different commands, inputs or settings, and reports missing ones.
void check_shards_match(const std::vector<ShardFile>& shards, std::size_t count) {
  const std::string first_path = shards.front().path.string();
  const nlohmann::json& first = io::json_at(shards.front().summary, "shard", first_path);
  std::set<std::size_t> present;
  for (const ShardFile& s : shards) {
    const nlohmann::json& info = io::json_at(s.summary, "shard", s.path.string());
    const auto index = io::json_get<std::size_t>(info, "index", s.path.string());
    const auto n = io::json_get<std::size_t>(info, "count", s.path.string());
    if (index != s.index || n != count)
      throw InputError(s.path.string(),
                       detail::concat("says shard ", index, " of ", n, ", its folder shard ",
                                      s.index, " of ", count));
    for (const char* key : {"command", "input_items", "inputs_digest", "settings"}) {
      const nlohmann::json& here = io::json_at(info, key, s.path.string());
      if (here == io::json_at(first, key, first_path)) continue;
      throw InvalidArgument(detail::concat(
          "merge: shards differ in ", key, ": ", first_path, " has ", first.at(key).dump(), ", ",
          s.path.string(), " has ", here.dump(),
          key == std::string("settings") ? " (every shard must run with the same options)"
                                         : " (the shards were run on different inputs)"));
    }
    present.insert(index);
  }
  std::string missing;
  for (std::size_t k = 0; k < count; ++k)
    if (!present.contains(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  check_argument(missing.empty(), "merge: missing shard(s) ", missing, " of ", count,
                 " (no shard-K-of-", count, "/summary.json for them)");
}

/// The results of all shards, sorted by name; refuses an item in two shards.
nlohmann::json merged_results(const std::vector<ShardFile>& shards) {
  std::map<std::string, std::size_t> shard_of;
  std::vector<nlohmann::json> results;
  for (const ShardFile& s : shards) {
    for (const nlohmann::json& r : io::json_at(s.summary, "results", s.path.string())) {
      const auto name = io::json_get<std::string>(r, "name", s.path.string());
      const auto [it, inserted] = shard_of.emplace(name, s.index);
      check_argument(inserted, "merge: '", name, "' is in shard ", it->second, " and in shard ",
                     s.index, ": overlapping shards (were they run with different N?)");
      results.push_back(r);
    }
  }
  std::sort(results.begin(), results.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a.at("name").get<std::string>() < b.at("name").get<std::string>();
  });
  return results;
}

struct MergeArgs {
  std::string folder;
  std::string output;
};

void run_merge(const Context& context, const MergeArgs& a) {
  const fs::path out = a.folder;
  std::size_t count = 0;
  std::vector<ShardFile> shards = read_shards(out, &count);
  std::sort(shards.begin(), shards.end(),
            [](const ShardFile& x, const ShardFile& y) { return x.index < y.index; });
  check_shards_match(shards, count);
  const nlohmann::json& info = shards.front().summary.at("shard");
  const auto command = io::json_get<std::string>(info, "command", shards.front().path.string());
  if (command != "stereo" && command != "track")
    throw InputError(shards.front().path.string(), "shard of an unknown command '" + command + "'");
  nlohmann::json results = merged_results(shards);
  const auto items = info.at("input_items").get<std::size_t>();
  check_argument(results.size() == items, "merge: the shards hold ", results.size(), " of the ",
                 items, " inputs");
  const nlohmann::json summary = command == "stereo" ? stereo_batch_summary(std::move(results))
                                                     : track_batch_summary(std::move(results));
  const fs::path file = a.output.empty() ? out / "summary.json" : fs::path(a.output);
  OutputGuard guard;
  for (const ShardFile& s : shards) guard.read(s.path);
  guard.check(file);
  io::write_json(file, summary);
  const auto failed = summary.at("failed").get<int>();
  emit(context, summary, [&] {
    std::printf("merged %zu shard(s) of %s: %zu %s, %d failed; wrote %s\n", shards.size(),
                command.c_str(), items, command == "stereo" ? "pair(s)" : "sequence(s)", failed,
                file.string().c_str());
    print_pooled(summary);
  });
  if (failed > 0)
    throw std::runtime_error(detail::concat(failed, " of ", items, " input(s) failed"));
}

}  // namespace

void print_pooled(const nlohmann::json& summary) {
  if (summary.contains("metrics")) {
    const nlohmann::json& m = summary["metrics"];
    std::printf(
        "all pairs: bad > %.2g px %.4f %%, invalid %.4f %%, RMS %s px over %lld px of %d "
        "pair(s) with ground truth\n",
        m["threshold_px"].get<double>(), m["bad_percent"].get<double>(),
        m["invalid_percent"].get<double>(), m["rms_px"].dump().c_str(),
        m["evaluated"].get<long long>(), m["pairs"].get<int>());
  }
  if (summary.contains("totals")) {
    const nlohmann::json& t = summary["totals"];
    std::printf("all sequences: %lld frames (%lld missing), %lld losses, %lld recoveries",
                t["frames"].get<long long>(), t["missing_frames"].get<long long>(),
                t["losses"].get<long long>(), t["recoveries"].get<long long>());
    if (t.contains("tip_error"))
      std::printf("; tip error mean %.3f px, max %.3f px over %lld frames",
                  t["tip_error"]["mean_px"].get<double>(), t["tip_error"]["max_px"].get<double>(),
                  t["tip_error"]["frames"].get<long long>());
    std::printf("\n");
  }
}

void add_merge_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Combine the shards of `stereo --pairs DIR -o OUT --shard K/N` or `track --sequences DIR -o "
      "OUT --shard K/N` (OUT/shard-K-of-N/summary.json, K = 0..N-1) into OUT/summary.json, the "
      "summary the unsharded run writes (pooled metrics recomputed from the per-item values). "
      "Refuses missing shards (named), an input in two shards, and shards run with different "
      "settings or inputs (exit 2)");
  cmd->add_option("folder", args->folder, "The OUT folder the shards wrote into")->required();
  cmd->add_option("-o,--output", args->output, "Merged summary (default OUT/summary.json)");
  add_json_flag(*cmd, context);
  cmd->callback([args, &context] { run_merge(context, *args); });
}

}  // namespace onlinesurg::cli
