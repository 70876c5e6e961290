// The shard summaries `onlinesurg merge` reads (io::merge_shard_summaries) and the K/N shard spec
// (io::parse_shard). The input is up to four summary.json texts separated by lines "---"; the
// i-th is shard i of their number, as the folders shard-i-of-N would say.
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/io/shards.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const std::string_view text = fuzz::text(data, size);
  fuzz::expect_only_input_errors([&] { (void)io::parse_shard(text.substr(0, text.find('\n'))); });
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (parts.size() < 4) {
    const std::size_t sep = text.find("\n---\n", start);
    parts.push_back(text.substr(start, sep == std::string_view::npos ? sep : sep - start));
    if (sep == std::string_view::npos) break;
    start = sep + 5;
  }
  fuzz::expect_only_input_errors([&] {
    std::vector<io::ShardSummary> shards;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string source = "shard-" + std::to_string(i) + "/summary.json";
      shards.push_back({source, i, parts.size(), io::parse_json(parts[i], source)});
    }
    (void)io::merge_shard_summaries(std::move(shards));
  });
  return 0;
}
