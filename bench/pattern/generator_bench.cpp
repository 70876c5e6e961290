// Pattern generation (Sec. 3.3.4) with each codeword index, and the independent checker.
#include <benchmark/benchmark.h>

#include "onlinesurg/pattern/checker.hpp"
#include "onlinesurg/pattern/generator.hpp"

namespace {
using namespace onlinesurg::pattern;

/// Generates with `o` once per iteration; the last result, with its "ok" counter set.
GeneratorResult generate_timed(benchmark::State& state, const GeneratorOptions& o) {
  GeneratorResult r;
  for (auto _ : state) {
    r = generate_pattern(o);
    benchmark::DoNotOptimize(r.placed);
  }
  state.counters["ok"] = r.ok() ? 1 : 0;
  return r;
}

// Args: size, n, d, index kind.
void BM_Pattern_Generate(benchmark::State& state) {
  GeneratorOptions o;
  o.width = o.height = static_cast<int>(state.range(0));
  o.word_size = static_cast<int>(state.range(1));
  o.min_distance = static_cast<int>(state.range(2));
  o.index = static_cast<IndexKind>(state.range(3));
  o.seed = 1;
  const GeneratorResult r = generate_timed(state, o);
  state.counters["tries"] = static_cast<double>(r.tries);
  state.counters["backtracks"] = static_cast<double>(r.backtracks);
  state.counters["size"] = o.width;
  state.counters["n"] = o.word_size;
  state.counters["d"] = o.min_distance;
  state.SetLabel(std::string(to_string(o.index)));
}
BENCHMARK(BM_Pattern_Generate)
    ->ArgNames({"size", "n", "d", "index"})
    ->Args({125, 7, 8, static_cast<int>(IndexKind::kMultiIndexHash)})
    ->Args({125, 7, 8, static_cast<int>(IndexKind::kBruteForce)})
    ->Args({250, 7, 8, static_cast<int>(IndexKind::kMultiIndexHash)})
    ->Args({250, 7, 8, static_cast<int>(IndexKind::kBruteForce)})
    ->Args({125, 7, 10, static_cast<int>(IndexKind::kMultiIndexHash)})
    ->Args({125, 7, 11, static_cast<int>(IndexKind::kMultiIndexHash)})
    ->Args({125, 7, 11, static_cast<int>(IndexKind::kBruteForce)})
    ->Unit(benchmark::kMillisecond);

// Args: size, d, substrings m of the generator's multi-index hash (0 = the automatic choice).
void BM_Pattern_GenerateSubstrings(benchmark::State& state) {
  GeneratorOptions o;
  o.width = o.height = static_cast<int>(state.range(0));
  o.min_distance = static_cast<int>(state.range(1));
  o.index_substrings = static_cast<int>(state.range(2));
  const GeneratorResult r = generate_timed(state, o);
  state.counters["size"] = o.width;
  state.counters["d"] = o.min_distance;
  state.counters["m"] = o.index_substrings;
}
BENCHMARK(BM_Pattern_GenerateSubstrings)
    ->ArgNames({"size", "d", "m"})
    ->ArgsProduct({{125}, {8, 11}, {0, 4, 5, 6, 7}})
    ->Args({250, 8, 0})
    ->Args({250, 8, 4})
    ->Args({250, 8, 6})
    ->Unit(benchmark::kMillisecond);

// The pseudo-random array method (folded m-sequences). Args: size, d. d = 15 on 125² has no
// code of degree 14: the run is the full search over the 1,512 (polynomial, torus) pairs.
void BM_Pattern_GeneratePseudoRandomArray(benchmark::State& state) {
  GeneratorOptions o;
  o.width = o.height = static_cast<int>(state.range(0));
  o.min_distance = static_cast<int>(state.range(1));
  o.method = GeneratorMethod::kPseudoRandomArray;
  const GeneratorResult r = generate_timed(state, o);
  state.counters["codes"] = static_cast<double>(r.tries);
  state.counters["code_min_weight"] = r.code_min_weight;
  state.counters["size"] = static_cast<double>(state.range(0));
  state.counters["d"] = static_cast<double>(state.range(1));
}
BENCHMARK(BM_Pattern_GeneratePseudoRandomArray)
    ->ArgNames({"size", "d"})
    ->Args({125, 8})
    ->Args({125, 12})
    ->Args({125, 14})
    ->Args({125, 15})
    ->Args({250, 8})
    ->Args({250, 12})
    ->Args({250, 13})
    ->Unit(benchmark::kMillisecond);

void BM_Pattern_Check(benchmark::State& state) {
  GeneratorOptions o;
  o.width = o.height = static_cast<int>(state.range(0));
  const GeneratorResult g = generate_pattern(o);
  for (auto _ : state) {
    const CheckResult c = check_pattern(g.pattern.cells, {.word_size = 7});
    benchmark::DoNotOptimize(c.min_distance);
  }
}
BENCHMARK(BM_Pattern_Check)->ArgNames({"size"})->Arg(125)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
