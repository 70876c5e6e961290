#include "onlinesurg/pattern/generator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/pattern/bound.hpp"
#include "onlinesurg/pattern/checker.hpp"

namespace onlinesurg::pattern {

bool GeneratorOptions::is_valid(std::string* why) const {
  if (word_size < 1 || word_size > kMaxWordSize) {
    return invalid(why,
                   detail::concat("word_size must be in [1, ", kMaxWordSize, "], got ", word_size));
  }
  if (width < word_size || height < word_size || width > 4096 || height > 4096) {
    return invalid(why, detail::concat("pattern size ", width, "x", height,
                                       " must be in [n, 4096] = [", word_size, ", 4096]"));
  }
  if (min_distance < 1 || min_distance > word_size * word_size) {
    return invalid(why, detail::concat("min_distance must be in [1, n²] = [1, ",
                                       word_size * word_size, "], got ", min_distance));
  }
  if (index_substrings < 0 || index_substrings > 64) {
    return invalid(why,
                   detail::concat("index_substrings must be in [0, 64], got ", index_substrings));
  }
  if (tries_per_step < 1)
    return invalid(why, detail::concat("tries_per_step must be >= 1, got ", tries_per_step));
  if (max_backjump < 0)
    return invalid(why, detail::concat("max_backjump must be >= 0, got ", max_backjump));
  if (method == GeneratorMethod::kPseudoRandomArray && word_size > 8) {
    return invalid(why, detail::concat("the pseudo-random array method needs n*n <= 64 (n <= 8), "
                                       "got n = ",
                                       word_size));
  }
  if (max_backtracks < 0) {
    return invalid(why, detail::concat("max_backtracks must be >= 0, got ", max_backtracks));
  }
  if (!(time_limit_s >= 0.0)) {
    return invalid(why, detail::concat("time_limit_s must be >= 0, got ", time_limit_s));
  }
  return true;
}

const char* to_string(GeneratorStatus status) {
  return enum_name(status, {"ok", "backtrack_limit", "time_limit", "no_code"});
}

namespace {

// One step of Fig. 3.15: the window it completes and the cells it assigns (bit positions in the
// window of those cells).
struct StepShape {
  int x = 0;
  int y = 0;
  std::vector<int> free_bits;  // bit index j*n + i within the window
};

constexpr std::size_t kEscalate = 64;

// The generator's index. For the multi-index hash, substrings about 5 bits shorter than Norouzi's
// log2(N): the generator's queries are at radius d − 1 ≥ 7 and almost all of them find nothing, so
// fewer, fuller buckets (fewer random memory accesses, longer contiguous popcount runs) win.
// Measured with bench_pattern_generator (BM_Pattern_GenerateSubstrings): m = 6 for 125² / 7×7, m =
// 5 for 250², against Norouzi's m = 4, 1.3× to 2× faster for d = 8..11.
std::unique_ptr<CodewordIndex> make_generator_index(IndexKind kind, int bits, std::size_t words,
                                                    int substrings) {
  if (kind != IndexKind::kMultiIndexHash) return make_index(kind, bits, words);
  if (substrings > 0) {
    return std::make_unique<MultiIndexHash>(
        bits, MultiIndexHashOptions{.substrings = substrings,
                                    .expected_size = std::max<std::size_t>(words, 1)});
  }
  const int target = std::max(4, static_cast<int>(std::lround(std::log2(
                                     static_cast<double>(std::max<std::size_t>(words, 1))))) -
                                     5);
  return std::make_unique<MultiIndexHash>(
      bits, MultiIndexHashOptions{.substrings = (bits + target - 1) / target,
                                  .expected_size = std::max<std::size_t>(words, 1)});
}

// Where a step is in its list of values to try.
struct StepState {
  std::uint64_t options = 0;
  std::uint64_t offset = 0;
  std::uint64_t next = 0;
  bool reverse = false;
  bool fresh = true;
  /// The t-th value tried when the values are enumerated: a random rotation, maybe reversed.
  [[nodiscard]] std::uint64_t value(std::uint64_t t) const {
    return (offset + (reverse ? options - t : t)) % options;
  }
};

/// What begin_step tells a step's search: whether its values are enumerated, and how many.
struct StepCandidates {
  bool enumerate = false;
  std::uint64_t options = 0;
};

class Generator {
 public:
  Generator(const GeneratorOptions& o, const ProgressCallback& progress)
      : o_(o),
        n_(o.word_size),
        cols_(o.width - o.word_size + 1),
        rows_(o.height - o.word_size + 1),
        steps_(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_)),
        cells_(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height), 0),
        words_(steps_),
        state_(steps_),
        random_(o.seed),
        index_(
            make_generator_index(o.index, o.word_size * o.word_size, steps_, o.index_substrings)),
        progress_(progress) {
    const int n = n_;
    for (int i = 0; i < n * n; ++i) seed_bits_.push_back(i);
    for (int j = 0; j < n; ++j) column_bits_.push_back(j * n + n - 1);
    for (int i = 0; i < n; ++i) row_bits_.push_back((n - 1) * n + i);
    cell_bits_.push_back(n * n - 1);
    max_backjump_ = o.max_backjump > 0 ? o.max_backjump : 2 * cols_;
    if (n * n <= 64) {
      mih_ = dynamic_cast<const MultiIndexHash*>(index_.get());
      brute_ = dynamic_cast<const BruteForceIndex*>(index_.get());
      for (int j = 0; j < n; ++j) last_column_mask_ |= std::uint64_t{1} << (j * n + n - 1);
    }
  }

  GeneratorResult run() {
    GeneratorResult result;
    result.windows = steps_;
    Stopwatch clock;
    std::size_t step = 0;
    std::size_t deepest_dead_end = 0;
    std::size_t failures = 0;
    const std::size_t report_every = std::max<std::size_t>(steps_ / 100, 1);
    std::size_t next_report = 0;
    result.status = GeneratorStatus::kOk;
    while (step < steps_) {
      if (o_.time_limit_s > 0 && (result.tries & 1023U) == 0 && clock.seconds() > o_.time_limit_s) {
        result.status = GeneratorStatus::kTimeLimit;
        break;
      }
      if (place(step, result.tries)) {
        ++step;
        result.max_placed = std::max(result.max_placed, step);
        if (step >= next_report) {
          report_progress(progress_, result.max_placed, steps_, "generate");
          next_report = result.max_placed + report_every;
        }
        continue;
      }
      // Dead end: no value of this step's free cells gives a valid word.
      ++result.backtracks;
      if (result.backtracks > static_cast<std::uint64_t>(o_.max_backtracks)) {
        result.status = GeneratorStatus::kBacktrackLimit;
        break;
      }
      // Chronological backtracking: the previous step resumes with its next untried value. After
      // every kEscalate dead ends short of the deepest one, jump back a random number of steps in
      // [1, max_backjump] and redo them with fresh random values.
      state_[step].fresh = true;
      if (step > deepest_dead_end) {
        deepest_dead_end = step;
        failures = 0;
      }
      ++failures;
      const bool jump = failures % kEscalate == 0;
      const std::size_t undo =
          std::min(jump ? 1 + random_.index(static_cast<std::size_t>(max_backjump_)) : 1, step);
      for (std::size_t k = 0; k < undo; ++k) {
        --step;
        const bool erased = index_->erase(words_[step], static_cast<std::int32_t>(step));
        ONLINESURG_ASSERT(erased);
        static_cast<void>(erased);
        if (jump || k + 1 < undo) state_[step].fresh = true;
      }
      result.undone += undo;
    }
    result.seconds = clock.seconds();
    result.placed = step;
    result.pattern.cells = cv::Mat(o_.height, o_.width, CV_8UC1);
    for (int y = 0; y < o_.height; ++y) {
      auto* row = result.pattern.cells.ptr<std::uint8_t>(y);
      for (int x = 0; x < o_.width; ++x) row[x] = cell(x, y) != 0 ? 255 : 0;
    }
    result.pattern.info = PatternInfo{.width = o_.width,
                                      .height = o_.height,
                                      .word_size = n_,
                                      .min_distance = o_.min_distance,
                                      .achieved_min_distance = -1,
                                      .seed = o_.seed,
                                      .generator = kGeneratorVersion};
    if (result.ok()) {
      result.message = detail::concat("placed all ", steps_,
                                      " windows with minimum distance >= ", o_.min_distance, " in ",
                                      result.seconds, " s");
    } else {
      result.message = detail::concat("gave up (", to_string(result.status), ") after ",
                                      result.backtracks, " dead ends: at most ", result.max_placed,
                                      " of ", steps_, " windows placed");
    }
    report_progress(progress_, result.ok() ? steps_ : result.max_placed, steps_, "generate");
    return result;
  }

 private:
  std::uint8_t& cell(int x, int y) {
    return cells_[static_cast<std::size_t>(y) * static_cast<std::size_t>(o_.width) +
                  static_cast<std::size_t>(x)];
  }

  [[nodiscard]] bool conflicts_u64(std::uint64_t word) const {
    const int radius = o_.min_distance - 1;
    if (mih_ != nullptr) return mih_->contains_within_u64(word, radius);
    if (brute_ != nullptr) return brute_->contains_within_u64(word, radius);
    return index_->contains_within(Codeword::from_u64(word, n_ * n_), radius);
  }

  // place() for n² ≤ 64 on plain integers: the fixed cells of the window are shifted in from the
  // windows to the left (x − 1, y) and above (x, y − 1) instead of being read cell by cell. Tries
  // the values in exactly the order of the general path, so both give the same pattern.
  bool place_u64(std::size_t step, std::uint64_t& tries) {
    const auto cols = static_cast<std::size_t>(cols_);
    const int x = static_cast<int>(step % cols);
    const int y = static_cast<int>(step / cols);
    const int n = n_;
    const std::vector<int>& free_bits = free_bits_at(step, x, y);
    std::uint64_t base = 0;
    if (step != 0) {
      if (x > 0) base = (words_[step - 1].block(0) >> 1) & ~last_column_mask_;
      if (y > 0) {
        const std::uint64_t up = words_[step - cols].block(0) >> n;  // bottom row now clear
        base = x > 0 ? base | (up & last_column_mask_) : up;
      }
    }
    const int k = static_cast<int>(free_bits.size());
    const auto [enumerate, options] = begin_step(step, k);
    StepState& st = state_[step];
    while (st.next < options) {
      const std::uint64_t t = st.next++;
      std::uint64_t word = base;
      if (enumerate) {
        const std::uint64_t value = st.value(t);
        for (int b = 0; b < k; ++b) {
          word |= ((value >> b) & 1U) << free_bits[static_cast<std::size_t>(b)];
        }
      } else {
        std::uint64_t value = 0;
        for (int b = 0; b < k; ++b) {
          if (b % 64 == 0) value = random_.bits();
          word |= ((value >> (b % 64)) & 1U) << free_bits[static_cast<std::size_t>(b)];
        }
      }
      ++tries;
      if (conflicts_u64(word)) continue;
      for (const int b : free_bits) cell(x + b % n, y + b / n) = ((word >> b) & 1U) != 0 ? 1 : 0;
      words_[step] = Codeword::from_u64(word, n * n);
      index_->insert(words_[step], static_cast<std::int32_t>(step));
      return true;
    }
    return false;
  }

  // The cells of the window at `step` (corner x, y) that the windows before it leave free.
  [[nodiscard]] const std::vector<int>& free_bits_at(std::size_t step, int x, int y) const {
    return step == 0 ? seed_bits_ : (y == 0 ? column_bits_ : (x == 0 ? row_bits_ : cell_bits_));
  }

  // Sets up a step's candidate values on its first visit: all 2^k values of its k free cells in
  // random order when few, else tries_per_step random values. Returns whether they are enumerated
  // and how many there are.
  StepCandidates begin_step(std::size_t step, int k) {
    const bool enumerate =
        k < 31 && (std::uint64_t{1} << k) <= static_cast<std::uint64_t>(o_.tries_per_step);
    StepState& st = state_[step];
    if (st.fresh) {
      st.options =
          enumerate ? (std::uint64_t{1} << k) : static_cast<std::uint64_t>(o_.tries_per_step);
      st.offset = enumerate ? random_.index(st.options) : 0;
      st.reverse = enumerate && (random_.bits() & 1U) != 0;
      st.next = 0;
      st.fresh = false;
    }
    return {enumerate, st.options};
  }

  // Tries values of the step's free cells; on success the window is stored and true returned.
  bool place(std::size_t step, std::uint64_t& tries) {
    if (n_ * n_ <= 64) return place_u64(step, tries);
    const int x = static_cast<int>(step % static_cast<std::size_t>(cols_));
    const int y = static_cast<int>(step / static_cast<std::size_t>(cols_));
    const std::vector<int>& free_bits = free_bits_at(step, x, y);
    const int n = n_;
    // The word with the free cells cleared.
    Codeword base(n * n);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (cell(x + i, y + j) != 0) base.set(j * n + i, true);
      }
    }
    for (const int b : free_bits) base.set(b, false);
    const int k = static_cast<int>(free_bits.size());
    const auto [enumerate, options] = begin_step(step, k);
    StepState& st = state_[step];
    while (st.next < options) {
      const std::uint64_t t = st.next++;
      std::uint64_t value = 0;
      Codeword word = base;
      if (enumerate) {
        value = st.value(t);
        for (int b = 0; b < k; ++b) {
          if (((value >> b) & 1U) != 0) word.set(free_bits[static_cast<std::size_t>(b)], true);
        }
      } else {
        for (int b = 0; b < k; ++b) {
          if (b % 64 == 0) value = random_.bits();
          if (((value >> (b % 64)) & 1U) != 0)
            word.set(free_bits[static_cast<std::size_t>(b)], true);
        }
      }
      ++tries;
      if (index_->contains_within(word, o_.min_distance - 1)) continue;
      for (const int b : free_bits) cell(x + b % n, y + b / n) = word.bit(b) ? 1 : 0;
      index_->insert(word, static_cast<std::int32_t>(step));
      words_[step] = word;
      return true;
    }
    return false;
  }

  const GeneratorOptions& o_;
  int n_;
  int cols_;
  int rows_;
  std::size_t steps_;
  std::vector<std::uint8_t> cells_;
  std::vector<Codeword> words_;  // the word stored for each placed step
  std::vector<StepState> state_;
  Random random_;
  std::unique_ptr<CodewordIndex> index_;
  const ProgressCallback& progress_;
  std::vector<int> seed_bits_, column_bits_, row_bits_, cell_bits_;
  int max_backjump_ = 1;
  const MultiIndexHash* mih_ = nullptr;  // fast paths for n² ≤ 64
  const BruteForceIndex* brute_ = nullptr;
  std::uint64_t last_column_mask_ = 0;
};

Pattern make_pattern(cv::Mat cells, const GeneratorOptions& o, const char* generator) {
  Pattern p;
  p.cells = std::move(cells);
  p.info = PatternInfo{.width = o.width,
                       .height = o.height,
                       .word_size = o.word_size,
                       .min_distance = o.min_distance,
                       .achieved_min_distance = -1,
                       .seed = o.seed,
                       .generator = generator};
  return p;
}

// GeneratorMethod::kPseudoRandomArray.
GeneratorResult generate_pseudo_random_array(const GeneratorOptions& o,
                                             const ProgressCallback& progress) {
  GeneratorResult result;
  Stopwatch clock;
  const int cols = o.width - o.word_size + 1;
  const int rows = o.height - o.word_size + 1;
  result.windows = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  result.status = GeneratorStatus::kNoCode;
  const std::vector<FoldedSequence> splits = folding_candidates(cols, rows);
  const int n2 = o.word_size * o.word_size;
  std::uint64_t total = 0;
  for (const FoldedSequence& split : splits) total += std::uint64_t{1} << (split.degree - 1);
  std::uint64_t done = 0;
  for (const FoldedSequence& split : splits) {
    const int k = split.degree;
    if (k > n2) continue;  // the window code cannot have dimension k: windows would repeat
    const std::uint64_t lower_count = std::uint64_t{1} << (k - 1);  // odd polynomials
    const std::uint64_t start = (o.seed * 0x9E3779B97F4A7C15ULL) % lower_count;
    for (std::uint64_t j = 0; j < lower_count; ++j, ++done) {
      if ((j & 255U) == 0) {
        report_progress(progress, done, total, "search polynomials");
        if (o.time_limit_s > 0 && clock.seconds() > o.time_limit_s) {
          result.status = GeneratorStatus::kTimeLimit;
          break;
        }
      }
      FoldedSequence seq = split;
      seq.polynomial = static_cast<std::uint32_t>((std::uint64_t{1} << k) |
                                                  (((start + j) % lower_count) << 1) | 1U);
      if (!is_primitive_polynomial(seq.polynomial)) continue;
      const std::vector<std::uint64_t> code = window_code_rows(seq, o.word_size);
      if (gf2_rank(code) < k) continue;
      ++result.tries;
      const int weight = code_min_weight(code, o.min_distance);
      if (weight < o.min_distance) continue;
      result.status = GeneratorStatus::kOk;
      result.sequence = seq;
      result.code_min_weight = code_min_weight(code);
      break;
    }
    if (result.status != GeneratorStatus::kNoCode) break;
  }
  result.seconds = clock.seconds();
  if (result.ok()) {
    result.pattern = make_pattern(folded_sequence_cells(result.sequence, o.width, o.height), o,
                                  kPseudoRandomArrayVersion);
    result.placed = result.max_placed = result.windows;
    result.message = detail::concat(
        "pseudo-random array: m-sequence of degree ", result.sequence.degree, ", polynomial ",
        result.sequence.polynomial, ", torus ", result.sequence.rows, "x", result.sequence.columns,
        ", window code minimum weight ", result.code_min_weight, " >= ", o.min_distance, " (",
        result.tries, " codes tried)");
  } else if (splits.empty()) {
    result.message = detail::concat(
        "pseudo-random array: no m-sequence of degree <= 24 folds "
        "into a torus holding the ",
        cols, "x", rows, " windows");
  } else {
    result.message = detail::concat("pseudo-random array: none of the ", result.tries,
                                    " window codes of degree ", splits.front().degree,
                                    " reaches minimum weight ", o.min_distance, " (",
                                    to_string(result.status), ")");
  }
  report_progress(progress, total, total, "search polynomials");
  return result;
}

}  // namespace

GeneratorResult generate_pattern(const GeneratorOptions& options,
                                 const ProgressCallback& progress) {
  check_options(options, "GeneratorOptions");
  check_pattern_request(options.width, options.height, options.word_size, options.min_distance);
  GeneratorResult result;
  if (options.method == GeneratorMethod::kPseudoRandomArray) {
    result = generate_pseudo_random_array(options, progress);
  } else {
    Generator generator(options, progress);
    result = generator.run();
  }
  if (result.ok() && options.verify) {
    const CheckResult check = check_pattern(result.pattern.cells, {.word_size = options.word_size});
    result.achieved_min_distance = check.min_distance;
    result.pattern.info.achieved_min_distance = check.min_distance;
  }
  return result;
}

}  // namespace onlinesurg::pattern
