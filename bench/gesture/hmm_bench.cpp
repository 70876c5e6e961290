/// Discrete HMM speed: forward, Viterbi, Baum-Welch, ours side by side with GHMM (when built with
/// it) on the same models and data, plus the recognition of one gesture. Counters `diff` report the
/// largest absolute difference of the results between the two libraries.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "onlinesurg/core/random.hpp"
#include "onlinesurg/gesture.hpp"

#ifdef ONLINESURG_HAVE_GHMM
#include <ghmm/foba.h>
#include <ghmm/ghmm.h>
#include <ghmm/model.h>
#include <ghmm/reestimate.h>
#include <ghmm/sequence.h>
#include <ghmm/viterbi.h>
#endif

namespace {

using onlinesurg::Random;
using namespace onlinesurg::gesture;

/// Left-right (jump 1) with random emissions, or ergodic with random everything.
DiscreteHmm make_model(int n, int m, bool left_right, std::uint64_t seed) {
  Random rng(seed);
  auto dist = [&](int size) {
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = 0.05 + rng.uniform();
    return Eigen::VectorXd(v / v.sum());
  };
  Eigen::MatrixXd b(n, m);
  for (int i = 0; i < n; ++i) b.row(i) = dist(m).transpose();
  if (left_right) {
    const DiscreteHmm lr = DiscreteHmm::left_right(n, m);
    Eigen::MatrixXd a = lr.transition();
    for (int i = 0; i + 1 < n; ++i) {
      const double stay = rng.uniform(0.6, 0.9);
      a(i, i) = stay;
      a(i, i + 1) = 1 - stay;
    }
    return {lr.initial(), a, b};
  }
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i) a.row(i) = dist(n).transpose();
  return {dist(n), a, b};
}

std::vector<Sequence> make_data(int m, int length, int count, std::uint64_t seed) {
  Random rng(seed);
  std::vector<Sequence> s(static_cast<std::size_t>(count));
  for (auto& q : s) {
    q.resize(static_cast<std::size_t>(length));
    for (auto& o : q) o = static_cast<int>(rng.index(static_cast<std::uint64_t>(m)));
  }
  return s;
}

struct Case {
  int n;
  int m;
  bool left_right;
};
// 0: the recogniser's shape (5 states, 24 symbols, left-right); 1: ergodic 16 x 32.
const Case kCases[] = {{5, 24, true}, {16, 32, false}};

/// The case's shape and the sequence length as counters and label, for the report.
void describe(benchmark::State& state, const Case& c) {
  state.counters["states"] = c.n;
  state.counters["symbols"] = c.m;
  state.counters["T"] = static_cast<double>(state.range(1));
  state.SetLabel(c.left_right ? "left-right" : "ergodic");
}

/// The benchmark's case (arg 0), described in its counters, and its model.
DiscreteHmm case_model(benchmark::State& state) {
  const Case c = kCases[state.range(0)];
  describe(state, c);
  return make_model(c.n, c.m, c.left_right, 1);
}

/// `count` observation sequences over the case's alphabet, of the benchmark's length (arg 1).
std::vector<Sequence> case_data(const benchmark::State& state, int count, std::uint64_t seed) {
  return make_data(kCases[state.range(0)].m, static_cast<int>(state.range(1)), count, seed);
}

#ifdef ONLINESURG_HAVE_GHMM
/// Our model as a GHMM discrete model (sparse in/out arcs, the non-zero transitions only).
struct GhmmModel {
  ghmm_dmodel* model = nullptr;
  explicit GhmmModel(const DiscreteHmm& h) {
    const int n = h.states();
    std::vector<int> in(static_cast<std::size_t>(n), 0);
    std::vector<int> out(static_cast<std::size_t>(n), 0);
    for (const auto& arc : h.arcs()) {
      ++out[static_cast<std::size_t>(arc.from)];
      ++in[static_cast<std::size_t>(arc.to)];
    }
    model = ghmm_dmodel_calloc(h.symbols(), n, GHMM_kDiscreteHMM, in.data(), out.data());
    std::vector<int> in_fill(static_cast<std::size_t>(n), 0);
    std::vector<int> out_fill(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      model->s[i].out_states = out[static_cast<std::size_t>(i)];
      model->s[i].in_states = in[static_cast<std::size_t>(i)];
      model->s[i].pi = h.initial()[i];
      for (int k = 0; k < h.symbols(); ++k) model->s[i].b[k] = h.emission()(i, k);
    }
    for (const auto& arc : h.arcs()) {
      ghmm_dstate& from = model->s[arc.from];
      ghmm_dstate& to = model->s[arc.to];
      from.out_id[out_fill[static_cast<std::size_t>(arc.from)]] = arc.to;
      from.out_a[out_fill[static_cast<std::size_t>(arc.from)]++] = arc.probability;
      to.in_id[in_fill[static_cast<std::size_t>(arc.to)]] = arc.from;
      to.in_a[in_fill[static_cast<std::size_t>(arc.to)]++] = arc.probability;
    }
  }
  ~GhmmModel() { ghmm_dmodel_free(&model); }
  GhmmModel(const GhmmModel&) = delete;
  GhmmModel& operator=(const GhmmModel&) = delete;
};

ghmm_dseq* make_ghmm_sequences(const std::vector<Sequence>& data) {
  ghmm_dseq* sq = ghmm_dseq_calloc(static_cast<long>(data.size()));
  sq->total_w = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    sq->seq[k] = static_cast<int*>(std::malloc(data[k].size() * sizeof(int)));
    std::copy(data[k].begin(), data[k].end(), sq->seq[k]);
    sq->seq_len[k] = static_cast<int>(data[k].size());
    sq->seq_w[k] = 1.0;
    sq->total_w += 1.0;
  }
  return sq;
}
#endif

void BM_Hmm_Forward_onlinesurg(benchmark::State& state) {
  const DiscreteHmm h = case_model(state);
  const Sequence o = case_data(state, 1, 2)[0];
  double ll = 0;
  for (auto _ : state) {
    ll = h.log_likelihood(o);
    benchmark::DoNotOptimize(ll);
  }
  state.counters["log_likelihood"] = h.log_likelihood(o);
  state.SetItemsProcessed(state.iterations() * state.range(1));
}

void BM_Hmm_Viterbi_onlinesurg(benchmark::State& state) {
  const DiscreteHmm h = case_model(state);
  const Sequence o = case_data(state, 1, 2)[0];
  double lp = 0;
  for (auto _ : state) {
    const ViterbiResult v = h.viterbi(o);
    lp = v.log_probability;
    benchmark::DoNotOptimize(lp);
  }
  // DoNotOptimize may clobber a double held in a register (GCC): recompute for the counter.
  state.counters["log_probability"] = h.viterbi(o).log_probability;
  state.SetItemsProcessed(state.iterations() * state.range(1));
}

constexpr int kBaumWelchIterations = 10;

void BM_Hmm_BaumWelch_onlinesurg(benchmark::State& state) {
  const DiscreteHmm h = case_model(state);
  const auto data = case_data(state, 25, 3);
  double ll = 0;
  for (auto _ : state) {
    const BaumWelchResult r = baum_welch(
        h, data, {.max_iterations = kBaumWelchIterations, .tolerance = 0, .probability_floor = 0});
    ll = r.summary.final_log_likelihood;
    benchmark::DoNotOptimize(ll);
  }
  state.counters["log_likelihood"] =
      baum_welch(h, data,
                 {.max_iterations = kBaumWelchIterations, .tolerance = 0, .probability_floor = 0})
          .summary.final_log_likelihood;
  state.SetItemsProcessed(state.iterations() * 25 * state.range(1) * kBaumWelchIterations);
}

#ifdef ONLINESURG_HAVE_GHMM
void BM_Hmm_Forward_ghmm(benchmark::State& state) {
  const DiscreteHmm h = case_model(state);
  GhmmModel g(h);
  const Sequence o = case_data(state, 1, 2)[0];
  double ll = 0;
  for (auto _ : state) {
    if (ghmm_dmodel_forward_lean(g.model, o.data(), static_cast<int>(o.size()), &ll) != 0) {
      state.SkipWithError("ghmm forward failed");
      break;
    }
    benchmark::DoNotOptimize(ll);
  }
  double check = 0;
  ghmm_dmodel_forward_lean(g.model, o.data(), static_cast<int>(o.size()), &check);
  state.counters["log_likelihood"] = check;
  state.counters["diff"] = std::abs(check - h.log_likelihood(o));
  state.SetItemsProcessed(state.iterations() * state.range(1));
}

void BM_Hmm_Viterbi_ghmm(benchmark::State& state) {
  const DiscreteHmm h = case_model(state);
  GhmmModel g(h);
  Sequence o = case_data(state, 1, 2)[0];
  double lp = 0;
  int path_length = 0;
  std::vector<int> path;
  for (auto _ : state) {
    int* p = ghmm_dmodel_viterbi(g.model, o.data(), static_cast<int>(o.size()), &path_length, &lp);
    benchmark::DoNotOptimize(p);
    if (p == nullptr) {
      state.SkipWithError("ghmm viterbi failed");
      break;
    }
    path.assign(p, p + path_length);
    std::free(p);
  }
  const ViterbiResult ours = h.viterbi(o);
  state.counters["log_probability"] = lp;
  state.counters["diff"] = std::abs(lp - ours.log_probability);
  state.counters["path_equal"] = path == ours.path ? 1 : 0;
  state.SetItemsProcessed(state.iterations() * state.range(1));
}

void BM_Hmm_BaumWelch_ghmm(benchmark::State& state) {
  const DiscreteHmm h = case_model(state);
  const auto data = case_data(state, 25, 3);
  ghmm_dseq* sq = make_ghmm_sequences(data);
  double ll = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto g = std::make_unique<GhmmModel>(h);
    state.ResumeTiming();
    // likelihood_delta 0: runs all the steps unless the likelihood stops improving.
    if (ghmm_dmodel_baum_welch_nstep(g->model, sq, kBaumWelchIterations, 0.0) != 0) {
      state.SkipWithError("ghmm baum-welch failed");
      break;
    }
    state.PauseTiming();
    ll = 0;
    for (const auto& s : data) {
      double v = 0;
      ghmm_dmodel_forward_lean(g->model, s.data(), static_cast<int>(s.size()), &v);
      ll += v;
    }
    g.reset();
    state.ResumeTiming();
  }
  ghmm_dseq_free(&sq);
  const BaumWelchResult ours = baum_welch(
      h, data, {.max_iterations = kBaumWelchIterations, .tolerance = 0, .probability_floor = 0});
  state.counters["log_likelihood"] = ll;
  state.counters["diff"] = std::abs(ll - ours.summary.final_log_likelihood);
  state.SetItemsProcessed(state.iterations() * 25 * state.range(1) * kBaumWelchIterations);
}
#endif

void Args(benchmark::internal::Benchmark* b) {
  for (const int c : {0, 1}) {
    for (const int t : {100, 10000}) b->Args({c, t});
  }
  b->ArgNames({"case", "T"});
}

BENCHMARK(BM_Hmm_Forward_onlinesurg)->Apply(Args);
BENCHMARK(BM_Hmm_Viterbi_onlinesurg)->Apply(Args);
BENCHMARK(BM_Hmm_BaumWelch_onlinesurg)
    ->Args({0, 100})
    ->Args({1, 100})
    ->ArgNames({"case", "T"})
    ->Unit(benchmark::kMillisecond);
#ifdef ONLINESURG_HAVE_GHMM
BENCHMARK(BM_Hmm_Forward_ghmm)->Apply(Args);
BENCHMARK(BM_Hmm_Viterbi_ghmm)->Apply(Args);
BENCHMARK(BM_Hmm_BaumWelch_ghmm)
    ->Args({0, 100})
    ->Args({1, 100})
    ->ArgNames({"case", "T"})
    ->Unit(benchmark::kMillisecond);
#endif

/// The recogniser of `gesture eval`: 25 teacher demonstrations per gesture + 100 of manipulation
/// (null model, likelihood-ratio threshold calibrated by 5-fold cross-validation). Trained once.
const GestureRecognizer& bench_recognizer() {
  static const GestureRecognizer r = [] {
    std::vector<LabeledTrajectory> train;
    for (const auto& d : synthesize_set({teacher_user(1)}, 25, false))
      train.push_back({to_string(d.kind), d.trajectory});
    for (int k = 0; k < 100; ++k)
      train.push_back({kNullLabel, synthesize_demo(GestureKind::kNull, teacher_user(1), k)});
    return GestureRecognizer::train(train).recognizer;
  }();
  return r;
}

/// One demonstration end to end: resampling, features, quantisation, 4 HMMs + null model and the
/// likelihood-ratio test. Argument 4 is a manipulation (null) demonstration: correct = rejected.
void BM_Gesture_Recognize(benchmark::State& state) {
  const GestureRecognizer& r = bench_recognizer();
  const auto kind = static_cast<GestureKind>(state.range(0));
  const Trajectory demo = synthesize_demo(kind, random_user(77, "bench"), 0);
  int correct = 0;
  for (auto _ : state) {
    const RecognitionResult res = r.recognize(demo);
    correct = kind == GestureKind::kNull ? !res.recognized()
                                         : res.recognized() && res.gesture == to_string(kind);
    benchmark::DoNotOptimize(correct);
  }
  state.counters["samples"] = static_cast<double>(demo.size());
  state.counters["correct"] = correct;
  state.SetLabel(to_string(kind));
}
BENCHMARK(BM_Gesture_Recognize)
    ->DenseRange(0, 4)
    ->ArgName("gesture")
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
