#include "onlinesurg/pattern/codeword_index.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#ifdef __linux__
#include <sys/mman.h>
#endif
#include <limits>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "popcount.hpp"

namespace onlinesurg::pattern {
namespace {

constexpr std::int32_t kNoId = std::numeric_limits<std::int32_t>::max();

// Keeps the lexicographically smallest (distance, id).
void keep_best(int distance, std::int32_t id, int& best_distance, std::int32_t& best_id) {
  if (distance < best_distance || (distance == best_distance && id < best_id)) {
    best_distance = distance;
    best_id = id;
  }
}

std::optional<IndexMatch> to_match(int best_distance, std::int32_t best_id) {
  if (best_id == kNoId) return std::nullopt;
  return IndexMatch{best_id, best_distance};
}

// Number of keys within Hamming distance r of a key of `length` bits: Σ_{i ≤ r} C(length, i).
double ball_size(int length, int r) {
  if (r < 0) return 0.0;
  double sum = 0.0;
  double term = 1.0;
  for (int i = 0; i <= std::min(r, length); ++i) {
    sum += term;
    term = term * (length - i) / (i + 1);
  }
  return sum;
}

// Calls visit(key') for every key' within distance r of `key` (`length` bits): masks of weight
// 0..r in increasing order by Gosper's hack. Iterative and always inlined, so the visitor is
// compiled with the caller's target (POPCNT). Stops and returns false as soon as visit does.
template <typename Visit>
[[gnu::always_inline]] inline bool enumerate_ball(std::uint32_t key, int length, int r,
                                                  Visit& visit) {
  if (!visit(key)) return false;
  const std::uint64_t limit = std::uint64_t{1} << length;
  for (int weight = 1; weight <= std::min(r, length); ++weight) {
    std::uint64_t mask = (std::uint64_t{1} << weight) - 1;
    while (mask < limit) {
      if (!visit(key ^ static_cast<std::uint32_t>(mask))) return false;
      const std::uint64_t c = mask & (~mask + 1);
      const std::uint64_t next = mask + c;
      mask = (((next ^ mask) >> 2) >> std::countr_zero(c)) | next;  // Gosper, no division
    }
  }
  return true;
}

}  // namespace

CodewordIndex::CodewordIndex(int bits) : bits_(bits) {
  check_argument(bits >= 1 && bits <= Codeword::kMaxBits, "codeword index: bits must be in [1, ",
                 Codeword::kMaxBits, "], got ", bits);
}

void CodewordIndex::check_word(const Codeword& word) const {
  check_argument(word.size() == bits_, "codeword index of ", bits_, "-bit words: got a word of ",
                 word.size(), " bits");
}

// ---------------------------------------------------------------- TrieIndex (Algorithm 1)

TrieIndex::TrieIndex(int bits) : CodewordIndex(bits) { clear(); }

void TrieIndex::clear() {
  child_.assign(1, {-1, -1});
  count_.assign(1, 0);
  leaf_of_.assign(1, -1);
  leaf_ids_.clear();
  size_ = 0;
}

void TrieIndex::insert(const Codeword& word, std::int32_t id) {
  check_word(word);
  check_argument(id >= 0, "codeword index: id must be >= 0, got ", id);
  std::int32_t node = 0;
  ++count_[0];
  for (int depth = 0; depth < bits_; ++depth) {
    const int letter = word.bit(depth) ? 1 : 0;
    std::int32_t next = child_[static_cast<std::size_t>(node)][static_cast<std::size_t>(letter)];
    if (next < 0) {
      next = static_cast<std::int32_t>(child_.size());
      child_.push_back({-1, -1});
      count_.push_back(0);
      leaf_of_.push_back(-1);
      child_[static_cast<std::size_t>(node)][static_cast<std::size_t>(letter)] = next;
    }
    node = next;
    ++count_[static_cast<std::size_t>(node)];
  }
  auto& leaf = leaf_of_[static_cast<std::size_t>(node)];
  if (leaf < 0) {
    leaf = static_cast<std::int32_t>(leaf_ids_.size());
    leaf_ids_.emplace_back();
  }
  leaf_ids_[static_cast<std::size_t>(leaf)].push_back(id);
  ++size_;
}

bool TrieIndex::erase(const Codeword& word, std::int32_t id) {
  check_word(word);
  std::vector<std::int32_t> path;
  path.reserve(static_cast<std::size_t>(bits_) + 1);
  std::int32_t node = 0;
  path.push_back(node);
  for (int depth = 0; depth < bits_; ++depth) {
    node = child_[static_cast<std::size_t>(node)][word.bit(depth) ? 1U : 0U];
    if (node < 0 || count_[static_cast<std::size_t>(node)] == 0) return false;
    path.push_back(node);
  }
  auto& ids = leaf_ids_[static_cast<std::size_t>(leaf_of_[static_cast<std::size_t>(node)])];
  const auto it = std::find(ids.begin(), ids.end(), id);
  if (it == ids.end()) return false;
  *it = ids.back();
  ids.pop_back();
  for (const std::int32_t n : path) --count_[static_cast<std::size_t>(n)];
  --size_;
  return true;
}

bool TrieIndex::contains(std::int32_t node, const Codeword& word, int depth, int budget) const {
  if (node < 0 || count_[static_cast<std::size_t>(node)] == 0) return false;  // no such word
  if (budget >= bits_ - depth) return true;  // every word below is within the budget (incl. leaf)
  const int letter = word.bit(depth) ? 1 : 0;
  const auto& children = child_[static_cast<std::size_t>(node)];
  if (contains(children[static_cast<std::size_t>(letter)], word, depth + 1, budget)) return true;
  if (budget == 0) return false;
  return contains(children[static_cast<std::size_t>(1 - letter)], word, depth + 1, budget - 1);
}

bool TrieIndex::contains_within(const Codeword& word, int radius) const {
  check_word(word);
  if (radius < 0) return false;
  return contains(0, word, 0, radius);
}

void TrieIndex::nearest(std::int32_t node, const Codeword& word, int depth, int used,
                        int& best_distance, std::int32_t& best_id) const {
  if (node < 0 || count_[static_cast<std::size_t>(node)] == 0 || used > best_distance) return;
  if (depth == bits_) {
    const auto& ids = leaf_ids_[static_cast<std::size_t>(leaf_of_[static_cast<std::size_t>(node)])];
    keep_best(used, *std::min_element(ids.begin(), ids.end()), best_distance, best_id);
    return;
  }
  const int letter = word.bit(depth) ? 1 : 0;
  const auto& children = child_[static_cast<std::size_t>(node)];
  nearest(children[static_cast<std::size_t>(letter)], word, depth + 1, used, best_distance,
          best_id);
  nearest(children[static_cast<std::size_t>(1 - letter)], word, depth + 1, used + 1, best_distance,
          best_id);
}

std::optional<IndexMatch> TrieIndex::nearest(const Codeword& word, int radius) const {
  check_word(word);
  if (radius < 0) return std::nullopt;
  int best_distance = radius;
  std::int32_t best_id = kNoId;
  nearest(0, word, 0, 0, best_distance, best_id);
  return to_match(best_distance, best_id);
}

std::size_t TrieIndex::count(std::int32_t node, const Codeword& word, int depth, int budget) const {
  if (node < 0) return 0;
  const auto here = static_cast<std::size_t>(count_[static_cast<std::size_t>(node)]);
  if (here == 0 || budget >= bits_ - depth) return here;
  const int letter = word.bit(depth) ? 1 : 0;
  const auto& children = child_[static_cast<std::size_t>(node)];
  std::size_t total = count(children[static_cast<std::size_t>(letter)], word, depth + 1, budget);
  if (budget > 0) {
    total += count(children[static_cast<std::size_t>(1 - letter)], word, depth + 1, budget - 1);
  }
  return total;
}

std::size_t TrieIndex::count_within(const Codeword& word, int radius) const {
  check_word(word);
  if (radius < 0) return 0;
  return count(0, word, 0, radius);
}

// ---------------------------------------------------------------- BruteForceIndex

BruteForceIndex::BruteForceIndex(int bits) : CodewordIndex(bits), blocks_((bits + 63) / 64) {}

void BruteForceIndex::clear() {
  words_.clear();
  ids_.clear();
}

void BruteForceIndex::insert(const Codeword& word, std::int32_t id) {
  check_word(word);
  check_argument(id >= 0, "codeword index: id must be >= 0, got ", id);
  for (int b = 0; b < blocks_; ++b) words_.push_back(word.block(b));
  ids_.push_back(id);
}

bool BruteForceIndex::erase(const Codeword& word, std::int32_t id) {
  check_word(word);
  const auto stride = static_cast<std::size_t>(blocks_);
  for (std::size_t i = ids_.size(); i-- > 0;) {  // newest first: the generator undoes the latest
    if (ids_[i] != id) continue;
    bool same = true;
    for (int b = 0; b < blocks_; ++b)
      same = same && words_[i * stride + static_cast<std::size_t>(b)] == word.block(b);
    if (!same) continue;
    const std::size_t last = ids_.size() - 1;
    for (std::size_t b = 0; b < stride; ++b) words_[i * stride + b] = words_[last * stride + b];
    ids_[i] = ids_[last];
    ids_.pop_back();
    words_.resize(words_.size() - stride);
    return true;
  }
  return false;
}

bool BruteForceIndex::contains_within(const Codeword& word, int radius) const {
  check_word(word);
  return contains_within_impl(word, radius);
}

bool BruteForceIndex::contains_within_u64(std::uint64_t word, int radius) const {
  ONLINESURG_ASSERT(blocks_ == 1);
  return contains_within_impl(Codeword::from_u64(word, bits_), radius);
}

ONLINESURG_POPCNT_CLONES
bool BruteForceIndex::contains_within_impl(const Codeword& word, int radius) const {
  if (radius < 0) return false;
  const std::size_t n = ids_.size();
  const std::uint64_t* w = words_.data();
  if (blocks_ == 1) {
    const std::uint64_t q = word.block(0);
    for (std::size_t i = 0; i < n; ++i) {
      if (std::popcount(w[i] ^ q) <= radius) return true;
    }
    return false;
  }
  const auto stride = static_cast<std::size_t>(blocks_);
  for (std::size_t i = 0; i < n; ++i) {
    int d = 0;
    for (std::size_t b = 0; b < stride; ++b) {
      d += std::popcount(w[i * stride + b] ^ word.block(static_cast<int>(b)));
    }
    if (d <= radius) return true;
  }
  return false;
}

std::optional<IndexMatch> BruteForceIndex::nearest(const Codeword& word, int radius) const {
  check_word(word);
  return nearest_impl(word, radius);
}

ONLINESURG_POPCNT_CLONES
std::optional<IndexMatch> BruteForceIndex::nearest_impl(const Codeword& word, int radius) const {
  if (radius < 0) return std::nullopt;
  int best_distance = radius;
  std::int32_t best_id = kNoId;
  const auto stride = static_cast<std::size_t>(blocks_);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    int d = 0;
    for (std::size_t b = 0; b < stride; ++b) {
      d += std::popcount(words_[i * stride + b] ^ word.block(static_cast<int>(b)));
    }
    if (d <= best_distance) keep_best(d, ids_[i], best_distance, best_id);
  }
  return to_match(best_distance, best_id);
}

std::size_t BruteForceIndex::count_within(const Codeword& word, int radius) const {
  check_word(word);
  return count_within_impl(word, radius);
}

ONLINESURG_POPCNT_CLONES
std::size_t BruteForceIndex::count_within_impl(const Codeword& word, int radius) const {
  if (radius < 0) return 0;
  std::size_t total = 0;
  const auto stride = static_cast<std::size_t>(blocks_);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    int d = 0;
    for (std::size_t b = 0; b < stride; ++b) {
      d += std::popcount(words_[i * stride + b] ^ word.block(static_cast<int>(b)));
    }
    total += d <= radius ? 1U : 0U;
  }
  return total;
}

// ---------------------------------------------------------------- MultiIndexHash

bool MultiIndexHashOptions::is_valid(std::string* why) const {
  if (substrings < 0 || substrings > 64) {
    return invalid(why, detail::concat("substrings must be in [0, 64], got ", substrings));
  }
  if (expected_size < 1) return invalid(why, "expected_size must be >= 1");
  return true;
}

MultiIndexHash::MultiIndexHash(int bits, const MultiIndexHashOptions& options)
    : CodewordIndex(bits) {
  check_options(options, "MultiIndexHashOptions");
  constexpr int kMaxLength = 16;
  int m = options.substrings;
  if (m == 0) {
    const int target = std::clamp(
        static_cast<int>(std::lround(std::log2(static_cast<double>(options.expected_size)))), 4,
        kMaxLength);
    m = (bits + target - 1) / target;
  }
  m = std::clamp(m, (bits + kMaxLength - 1) / kMaxLength, bits);
  int first = 0;
  tables_.resize(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    Table& t = tables_[static_cast<std::size_t>(k)];
    t.first = first;
    t.length = bits / m + (k < bits % m ? 1 : 0);
    first += t.length;
    // Inline capacity: mean load λ plus two standard deviations plus one (Poisson), so that
    // about 1 % of the buckets of random words overflow (duplicates and skewed sets use the
    // overflow lists). The table takes about (λ + 2√λ + 2) · 8 bytes per key, a few times the
    // expected words; buckets are whole half cache lines (32 bytes) so small ones never straddle.
    const std::size_t keys = std::size_t{1} << t.length;
    const double load = static_cast<double>(options.expected_size) / static_cast<double>(keys);
    t.capacity = std::clamp<std::size_t>(
        static_cast<std::size_t>(std::ceil(load + 2.0 * std::sqrt(load))) + 1, 2, 4095);
    t.stride = (t.capacity + 1 + 3) / 4 * 4;
    t.capacity = t.stride - 1;  // the rest of the last half line is free anyway
    t.slot.assign(keys * t.capacity, -1);
    arena_words_ += keys * t.stride;
  }
  // One allocation for all buckets. From 1 MiB on, aligned to 2 MiB and (Linux) marked for
  // transparent huge pages: a fresh index is touched all over, and 4 KiB page faults cost as much
  // as the generator's queries. Smaller arenas are cache-line aligned.
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t used = arena_words_ * sizeof(std::uint64_t);
  const bool huge = used >= kHuge / 2;
  const std::size_t alignment = huge ? kHuge : 64;
  const std::size_t bytes = (used + alignment - 1) / alignment * alignment;
  arena_.reset(static_cast<std::uint64_t*>(std::aligned_alloc(alignment, bytes)));
  if (!arena_) throw std::bad_alloc();
#ifdef __linux__
  if (huge) madvise(arena_.get(), bytes, MADV_HUGEPAGE);  // a hint; ignored where unsupported
#endif
  std::memset(arena_.get(), 0, arena_words_ * sizeof(std::uint64_t));
  std::size_t offset = 0;
  for (Table& t : tables_) {
    t.buckets = arena_.get() + offset;
    offset += (std::size_t{1} << t.length) * t.stride;
  }
  single_block_ = bits <= 64;
  probes_.resize(static_cast<std::size_t>(bits) + 1);
  for (int r = 0; r <= bits; ++r) {
    const int q = r / m;
    const int s = r % m;
    double probes = 0.0;
    for (int k = 0; k < m; ++k)
      probes += ball_size(tables_[static_cast<std::size_t>(k)].length, k <= s ? q : q - 1);
    probes_[static_cast<std::size_t>(r)] = probes;
  }
}

void MultiIndexHash::ArenaFree::operator()(std::uint64_t* p) const { std::free(p); }

void MultiIndexHash::clear() {
  for (Table& t : tables_) {
    for (std::size_t key = 0; key < (std::size_t{1} << t.length); ++key)
      t.bucket(static_cast<std::uint32_t>(key))[0] = 0;
    t.overflow.clear();
  }
  entries_.clear();
  free_.clear();
  size_ = 0;
}

std::uint32_t MultiIndexHash::key(std::size_t k, const Codeword& word) const {
  return word.bits(tables_[k].first, tables_[k].length);
}

bool MultiIndexHash::scan_instead(int radius) const {
  return probes_[static_cast<std::size_t>(std::min(radius, bits_))] >= static_cast<double>(size_);
}

void MultiIndexHash::insert(const Codeword& word, std::int32_t id) {
  check_word(word);
  check_argument(id >= 0, "codeword index: id must be >= 0, got ", id);
  std::int32_t slot = 0;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
    entries_[static_cast<std::size_t>(slot)] = {word, id};
  } else {
    slot = static_cast<std::int32_t>(entries_.size());
    entries_.push_back({word, id});
  }
  const std::uint64_t head = word.block(0);
  for (std::size_t k = 0; k < tables_.size(); ++k) {
    Table& t = tables_[k];
    const std::uint32_t key_k = key(k, word);
    std::uint64_t* bucket = t.bucket(key_k);
    const std::uint64_t c = bucket[0]++;
    if (c < t.capacity) {
      bucket[1 + c] = head;
      t.slot[key_k * t.capacity + c] = slot;
      continue;
    }
    t.overflow[key_k].push_back({head, slot});
  }
  ++size_;
}

bool MultiIndexHash::erase(const Codeword& word, std::int32_t id) {
  check_word(word);
  // Find the slot through the first table.
  std::int32_t slot = -1;
  {
    const Table& t = tables_[0];
    const std::uint32_t key0 = key(0, word);
    const std::uint64_t c = t.bucket(key0)[0];
    const std::size_t inline_count = std::min<std::size_t>(c, t.capacity);
    auto matches = [&](std::int32_t s) {
      const Entry& e = entries_[static_cast<std::size_t>(s)];
      return e.id == id && e.word == word;
    };
    for (std::size_t i = 0; i < inline_count && slot < 0; ++i) {
      if (matches(t.slot[key0 * t.capacity + i])) slot = t.slot[key0 * t.capacity + i];
    }
    if (slot < 0 && c > t.capacity) {
      for (const Bucketed& b : t.overflow.at(key0)) {
        if (matches(b.slot)) {
          slot = b.slot;
          break;
        }
      }
    }
  }
  if (slot < 0) return false;
  for (std::size_t k = 0; k < tables_.size(); ++k) {
    Table& t = tables_[k];
    const std::uint32_t key_k = key(k, word);
    std::uint64_t* bucket = t.bucket(key_k);
    const std::uint64_t c = bucket[0];
    const std::size_t base = key_k * t.capacity;
    const std::size_t inline_count = std::min<std::size_t>(c, t.capacity);
    std::vector<Bucketed>* overflow = c > t.capacity ? &t.overflow.at(key_k) : nullptr;
    // The bucket's last entry (overflow first) fills the hole.
    Bucketed last{};
    if (overflow != nullptr) {
      last = overflow->back();
    } else {
      last = {bucket[inline_count], t.slot[base + inline_count - 1]};
    }
    bool done = false;
    for (std::size_t i = 0; i < inline_count && !done; ++i) {
      if (t.slot[base + i] == slot) {
        bucket[1 + i] = last.head;
        t.slot[base + i] = last.slot;
        done = true;
      }
    }
    if (!done && overflow != nullptr) {
      const auto it = std::find_if(overflow->begin(), overflow->end(),
                                   [slot](const Bucketed& b) { return b.slot == slot; });
      ONLINESURG_ASSERT(it != overflow->end());
      *it = last;
      done = true;
    }
    ONLINESURG_ASSERT(done);
    if (overflow != nullptr) {
      overflow->pop_back();  // its last entry moved into the hole
      if (overflow->empty()) t.overflow.erase(key_k);
    }
    --bucket[0];
  }
  entries_[static_cast<std::size_t>(slot)].id = -1;
  free_.push_back(slot);
  --size_;
  return true;
}

template <typename Visit>
[[gnu::always_inline]] inline void MultiIndexHash::for_candidates(const Codeword& word,
                                                                  std::uint64_t head, int radius,
                                                                  Visit&& visit) const {
  if (scan_instead(radius)) {  // cheaper to scan everything
    for (std::size_t slot = 0; slot < entries_.size(); ++slot) {
      if (entries_[slot].id >= 0 &&
          !visit(static_cast<std::int32_t>(slot), entries_[slot].word.block(0), -1)) {
        return;
      }
    }
    return;
  }
  const int m = substrings();
  const int q = radius / m;
  const int s = radius % m;
  for (int k = 0; k < m; ++k) {  // the query's own buckets first, so that the loads overlap
    const Table& t = tables_[static_cast<std::size_t>(k)];
    __builtin_prefetch(t.bucket(
        single_block_
            ? static_cast<std::uint32_t>((head >> t.first) & ((std::uint64_t{1} << t.length) - 1))
            : key(static_cast<std::size_t>(k), word)));
  }
  for (int k = 0; k < m; ++k) {
    const int rk = k <= s ? q : q - 1;
    if (rk < 0) continue;
    const Table& t = tables_[static_cast<std::size_t>(k)];
    const std::uint32_t key_k =
        single_block_
            ? static_cast<std::uint32_t>((head >> t.first) & ((std::uint64_t{1} << t.length) - 1))
            : key(static_cast<std::size_t>(k), word);
    const std::int32_t* slots = t.slot.data();
    const std::size_t capacity = t.capacity;
    auto probe = [&](std::uint32_t probe_key) {
      const std::uint64_t* bucket = t.bucket(probe_key);
      const std::uint64_t c = bucket[0];
      if (c == 0) return true;
      const std::size_t base = probe_key * capacity;
      const std::size_t inline_count = std::min<std::size_t>(c, capacity);
      for (std::size_t i = 0; i < inline_count; ++i) {
        if (!visit(slots[base + i], bucket[1 + i], k)) return false;
      }
      if (c > capacity) {
        for (const Bucketed& b : t.overflow.at(probe_key)) {
          if (!visit(b.slot, b.head, k)) return false;
        }
      }
      return true;
    };
    if (!enumerate_ball(key_k, t.length, rk, probe)) return;
  }
}

bool MultiIndexHash::contains_within(const Codeword& word, int radius) const {
  check_word(word);
  if (single_block_) return contains_u64_impl(word.block(0), radius);
  return contains_within_impl(word, radius);
}

bool MultiIndexHash::contains_within_u64(std::uint64_t word, int radius) const {
  ONLINESURG_ASSERT(single_block_ && (bits_ == 64 || (word >> bits_) == 0));
  return contains_u64_impl(word, radius);
}

ONLINESURG_POPCNT_CLONES
bool MultiIndexHash::contains_u64_impl(std::uint64_t word, int radius) const {
  if (radius < 0 || size_ == 0) return false;
  if (scan_instead(radius)) {
    for (const Entry& e : entries_) {
      if (e.id >= 0 && std::popcount(e.word.block(0) ^ word) <= radius) return true;
    }
    return false;
  }
  // Only the buckets are read: the count and the heads in one contiguous run. The query's own
  // bucket of every table is prefetched first, so that those memory accesses overlap.
  const int m = substrings();
  const int q = radius / m;
  const int s = radius % m;
  for (int k = 0; k < m; ++k) {
    const Table& t = tables_[static_cast<std::size_t>(k)];
    const auto key_k =
        static_cast<std::uint32_t>((word >> t.first) & ((std::uint64_t{1} << t.length) - 1));
    __builtin_prefetch(t.bucket(key_k));
    if ((k <= s ? q : q - 1) == 1) {
      for (int b = 0; b < t.length; ++b) __builtin_prefetch(t.bucket(key_k ^ (1U << b)));
    }
  }
  for (int k = 0; k < m; ++k) {
    const int rk = k <= s ? q : q - 1;
    if (rk < 0) continue;
    const Table& t = tables_[static_cast<std::size_t>(k)];
    const auto key_k =
        static_cast<std::uint32_t>((word >> t.first) & ((std::uint64_t{1} << t.length) - 1));
    const std::size_t capacity = t.capacity;
    auto probe = [&](std::uint32_t probe_key) {
      const std::uint64_t* bucket = t.bucket(probe_key);
      const std::uint64_t c = bucket[0];
      const std::size_t inline_count = std::min<std::size_t>(c, capacity);
      for (std::size_t i = 1; i <= inline_count; ++i) {
        if (std::popcount(bucket[i] ^ word) <= radius) return false;
      }
      if (c > capacity) [[unlikely]] {
        for (const Bucketed& b : t.overflow.at(probe_key)) {
          if (std::popcount(b.head ^ word) <= radius) return false;
        }
      }
      return true;
    };
    if (!enumerate_ball(key_k, t.length, rk, probe)) return true;
  }
  return false;
}

ONLINESURG_POPCNT_CLONES
bool MultiIndexHash::contains_within_impl(const Codeword& word, int radius) const {
  if (radius < 0 || size_ == 0) return false;
  bool found = false;
  for_candidates(word, word.block(0), radius, [&](std::int32_t slot, std::uint64_t, int) {
    found = entries_[static_cast<std::size_t>(slot)].word.distance(word) <= radius;
    return !found;
  });
  return found;
}

std::optional<IndexMatch> MultiIndexHash::nearest(const Codeword& word, int radius) const {
  check_word(word);
  return nearest_impl(word, radius);
}

ONLINESURG_POPCNT_CLONES
std::optional<IndexMatch> MultiIndexHash::nearest_impl(const Codeword& word, int radius) const {
  if (radius < 0 || size_ == 0) return std::nullopt;
  int best_distance = radius;
  std::int32_t best_id = kNoId;
  const std::uint64_t q0 = word.block(0);
  // Exact matches all share the first substring's bucket: when there is one, it is the answer.
  {
    const Table& t = tables_[0];
    const std::uint32_t key0 = key(0, word);
    const std::uint64_t* bucket = t.bucket(key0);
    const std::uint64_t c = bucket[0];
    const std::size_t base = key0 * t.capacity;
    auto exact = [&](std::uint64_t head, std::int32_t slot) {
      if (head != q0) return;
      const Entry& e = entries_[static_cast<std::size_t>(slot)];
      if (single_block_ || e.word == word) keep_best(0, e.id, best_distance, best_id);
    };
    for (std::size_t i = 0; i < std::min<std::size_t>(c, t.capacity); ++i)
      exact(bucket[1 + i], t.slot[base + i]);
    if (c > t.capacity) {
      for (const Bucketed& b : t.overflow.at(key0)) exact(b.head, b.slot);
    }
  }
  if (best_id != kNoId) return IndexMatch{best_id, 0};
  for_candidates(word, q0, radius, [&](std::int32_t slot, std::uint64_t head, int) {
    if (single_block_) {
      const int d = std::popcount(head ^ q0);
      if (d <= best_distance)
        keep_best(d, entries_[static_cast<std::size_t>(slot)].id, best_distance, best_id);
      return true;
    }
    const Entry& e = entries_[static_cast<std::size_t>(slot)];
    const int d = e.word.distance(word);
    if (d <= best_distance) keep_best(d, e.id, best_distance, best_id);
    return true;
  });
  return to_match(best_distance, best_id);
}

std::size_t MultiIndexHash::count_within(const Codeword& word, int radius) const {
  check_word(word);
  return count_within_impl(word, radius);
}

ONLINESURG_POPCNT_CLONES
std::size_t MultiIndexHash::count_within_impl(const Codeword& word, int radius) const {
  if (radius < 0 || size_ == 0) return 0;
  const int m = substrings();
  const int q = radius / m;
  const int s = radius % m;
  std::size_t total = 0;
  for_candidates(word, word.block(0), radius, [&](std::int32_t slot, std::uint64_t, int k) {
    const Codeword& other = entries_[static_cast<std::size_t>(slot)].word;
    if (other.distance(word) > radius) return true;
    // Found through substring k: count it only there, not again through a later substring.
    for (int j = 0; j < k; ++j) {
      const Table& t = tables_[static_cast<std::size_t>(j)];
      const int dj = std::popcount(other.bits(t.first, t.length) ^ word.bits(t.first, t.length));
      if (dj <= (j <= s ? q : q - 1)) return true;
    }
    ++total;
    return true;
  });
  return total;
}

// ---------------------------------------------------------------- factory

const char* to_string(IndexKind kind) {
  return enum_name(kind, {"trie", "brute-force", "multi-index-hash"});
}

IndexKind parse_index_kind(std::string_view name) {
  for (const IndexKind kind :
       {IndexKind::kTrie, IndexKind::kBruteForce, IndexKind::kMultiIndexHash}) {
    if (name == to_string(kind)) return kind;
  }
  throw InvalidArgument(detail::concat("unknown codeword index '", name,
                                       "' (expected trie, brute-force or multi-index-hash)"));
}

std::unique_ptr<CodewordIndex> make_index(IndexKind kind, int bits, std::size_t expected_size) {
  switch (kind) {
    case IndexKind::kTrie:
      return std::make_unique<TrieIndex>(bits);
    case IndexKind::kBruteForce:
      return std::make_unique<BruteForceIndex>(bits);
    case IndexKind::kMultiIndexHash:
      return std::make_unique<MultiIndexHash>(
          bits, MultiIndexHashOptions{.expected_size = std::max<std::size_t>(expected_size, 1)});
  }
  throw InvalidArgument("make_index: unknown kind");
}

}  // namespace onlinesurg::pattern
