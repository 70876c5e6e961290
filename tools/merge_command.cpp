/// `--shard K/N` and `merge`: batch jobs over several machines (shard.hpp, io/shards.hpp).
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/io/shards.hpp"
#include "shard.hpp"

namespace onlinesurg::cli {
namespace fs = std::filesystem;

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
              return e.what();
            }
          },
          "", "SHARD"));
}

namespace {

struct MergeArgs {
  std::string folder;
  std::string output;
};

void run_merge(const Context& context, const MergeArgs& a) {
  const fs::path out = a.folder;
  const io::MergedShards merged = io::merge_shard_summaries(io::read_shard_summaries(out));
  if (merged.command != "stereo" && merged.command != "track")
    throw InputError(merged.sources.front(),
                     "shard of an unknown command '" + merged.command + "'");
  const std::size_t items = merged.input_items;
  const nlohmann::json summary = merged.command == "stereo" ? stereo_batch_summary(merged.results)
                                                            : track_batch_summary(merged.results);
  const fs::path file = a.output.empty() ? out / "summary.json" : fs::path(a.output);
  OutputGuard guard;
  for (const std::string& source : merged.sources) guard.read(source);
  guard.check(file);
  io::write_json(file, summary);
  const auto failed = summary.at("failed").get<int>();
  emit(context, summary, [&] {
    std::printf("merged %zu shard(s) of %s: %zu %s, %d failed; wrote %s\n", merged.sources.size(),
                merged.command.c_str(), items,
                merged.command == "stereo" ? "pair(s)" : "sequence(s)", failed,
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
