// Radius queries over the 14,161 codewords of a 125×125 / 7×7 / d = 8 pattern: the trie of
// Algorithm 1, brute-force XOR + popcount, multi-index hashing (several m), and the naive
// per-pixel comparison of the text as the baseline.
#include <benchmark/benchmark.h>

#include <vector>

#include "onlinesurg/pattern/codeword_index.hpp"
#include "onlinesurg/pattern/generator.hpp"

namespace {
using namespace onlinesurg::pattern;

struct Fixture {
  std::vector<Codeword> stored;
  std::vector<Codeword> queries;  // pattern windows with a few random bit flips (decoder-like)
  Fixture() {
    const GeneratorResult g = generate_pattern({});
    const cv::Mat& cells = g.pattern.cells;
    for (int y = 0; y + 7 <= cells.rows; ++y) {
      for (int x = 0; x + 7 <= cells.cols; ++x) stored.push_back(window_codeword(cells, x, y, 7));
    }
    std::uint64_t state = 12345;
    auto next = [&state] {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return state >> 33;
    };
    for (int i = 0; i < 4096; ++i) {
      Codeword q = stored[next() % stored.size()];
      const int flips = static_cast<int>(next() % 6);
      for (int f = 0; f < flips; ++f) q.flip(static_cast<int>(next() % 49));
      if (i % 2 == 1) q = Codeword::from_u64((next() << 31) ^ next(), 49);  // unrelated word
      queries.push_back(q);
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

std::unique_ptr<CodewordIndex> build(int kind, int substrings) {
  std::unique_ptr<CodewordIndex> index;
  if (kind == 2 && substrings > 0) {
    index = std::make_unique<MultiIndexHash>(49, MultiIndexHashOptions{.substrings = substrings});
  } else {
    index = make_index(static_cast<IndexKind>(kind), 49, fixture().stored.size());
  }
  for (std::size_t i = 0; i < fixture().stored.size(); ++i) {
    index->insert(fixture().stored[i], static_cast<std::int32_t>(i));
  }
  return index;
}

// Args: index kind (0 trie, 1 brute force, 2 MIH), radius, MIH substrings (0 = auto).
void BM_Pattern_IndexNearest(benchmark::State& state) {
  const auto index = build(static_cast<int>(state.range(0)), static_cast<int>(state.range(2)));
  const int radius = static_cast<int>(state.range(1));
  const auto& queries = fixture().queries;
  std::size_t i = 0;
  std::size_t found = 0;
  for (auto _ : state) {
    const auto m = index->nearest(queries[i++ % queries.size()], radius);
    found += m ? 1 : 0;
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel(std::string(index->name()));
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
  state.counters["radius"] = radius;
  state.counters["m"] = static_cast<double>(state.range(2));
}

void BM_Pattern_IndexContains(benchmark::State& state) {
  const auto index = build(static_cast<int>(state.range(0)), static_cast<int>(state.range(2)));
  const int radius = static_cast<int>(state.range(1));
  const auto& queries = fixture().queries;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(index->contains_within(queries[i++ % queries.size()], radius));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel(std::string(index->name()));
  state.counters["radius"] = radius;
  state.counters["m"] = static_cast<double>(state.range(2));
}

void index_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"index", "radius", "m"});
  for (const int radius : {7, 3}) {
    for (const int kind : {0, 1, 2}) b->Args({kind, radius, 0});
    for (const int m : {3, 5, 8}) b->Args({2, radius, m});
  }
}
BENCHMARK(BM_Pattern_IndexNearest)->Apply(index_args);
BENCHMARK(BM_Pattern_IndexContains)->Apply(index_args);

// The text's naive check: every stored word compared cell by cell (no packing, no popcount).
void BM_Pattern_IndexNaivePerPixel(benchmark::State& state) {
  const int radius = static_cast<int>(state.range(0));
  const auto& stored = fixture().stored;
  std::vector<std::uint8_t> cells(stored.size() * 49);
  for (std::size_t i = 0; i < stored.size(); ++i) {
    for (int b = 0; b < 49; ++b)
      cells[i * 49 + static_cast<std::size_t>(b)] = stored[i].bit(b) ? 1 : 0;
  }
  const auto& queries = fixture().queries;
  std::size_t qi = 0;
  std::uint8_t q[49];
  for (auto _ : state) {
    const Codeword& w = queries[qi++ % queries.size()];
    for (int b = 0; b < 49; ++b) q[b] = w.bit(b) ? 1 : 0;
    int best = radius + 1;
    for (std::size_t i = 0; i < stored.size(); ++i) {
      int d = 0;
      for (std::size_t b = 0; b < 49; ++b) d += cells[i * 49 + b] != q[b] ? 1 : 0;
      best = d < best ? d : best;
    }
    benchmark::DoNotOptimize(best);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel("naive-per-pixel");
  state.counters["radius"] = radius;
}
BENCHMARK(BM_Pattern_IndexNaivePerPixel)->ArgNames({"radius"})->Arg(7)->Arg(3);

}  // namespace

BENCHMARK_MAIN();
