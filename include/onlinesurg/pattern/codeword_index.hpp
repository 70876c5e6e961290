#pragma once
/// Radius search over a set of codewords: the validator of the pattern generator and the lookup of
/// the decoder. Three implementations behind one interface, equivalent by test:
/// - TrieIndex: the binary tree of Algorithm 1 (Sec. 3.3.4), the design's validator;
/// - BruteForceIndex: XOR + popcount over every stored word;
/// - MultiIndexHash: the multi-index hashing of Norouzi, Punjani & Fleet (CVPR 2012): the word is
/// cut
///   into m substrings, and by the pigeonhole principle a word within radius r agrees with the
///   query within ⌊r/m⌋ bits on at least one substring, so only those buckets are scanned.
///
/// Thread safety: const member functions may run concurrently; insert/erase/clear may not.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "onlinesurg/pattern/codeword.hpp"

namespace onlinesurg::pattern {

/// A stored word found by a query: its id and its Hamming distance to the query.
struct IndexMatch {
  std::int32_t id = -1;
  int distance = 0;
  friend bool operator==(const IndexMatch&, const IndexMatch&) = default;
};

/// A set of codewords of one size with radius queries. Ids are caller-chosen, ≥ 0; the same word
/// may be stored several times under different ids.
class CodewordIndex {
 public:
  virtual ~CodewordIndex() = default;
  /// Stores `word` (of `bits()` bits) under `id`; throws InvalidArgument on a size mismatch or id <
  /// 0.
  virtual void insert(const Codeword& word, std::int32_t id) = 0;
  /// Removes one stored copy of (`word`, `id`); returns false when it is not stored.
  virtual bool erase(const Codeword& word, std::int32_t id) = 0;
  /// Is a stored word within Hamming distance `radius` of `word`? Algorithm 1's `contains`; call it
  /// with radius d − 1 to enforce a minimum distance d (ERRATA). radius < 0 is always false.
  [[nodiscard]] virtual bool contains_within(const Codeword& word, int radius) const = 0;
  /// The stored word nearest to `word` within `radius`: smallest distance, ties to the smallest id;
  /// nullopt when none is that close.
  [[nodiscard]] virtual std::optional<IndexMatch> nearest(const Codeword& word,
                                                          int radius) const = 0;
  /// Number of stored words within `radius` of `word`.
  [[nodiscard]] virtual std::size_t count_within(const Codeword& word, int radius) const = 0;
  [[nodiscard]] virtual std::size_t size() const = 0;
  virtual void clear() = 0;
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Word length N in bits.
  [[nodiscard]] int bits() const { return bits_; }

 protected:
  explicit CodewordIndex(int bits);
  void check_word(const Codeword& word) const;
  int bits_;
};

/// Algorithm 1: a binary tree with one level per bit, left child for 0 and right child for 1.
/// `contains` descends into the matching child with the same budget and into the other child with
/// budget − 1. Nodes carry subtree counts so erase() is O(N).
class TrieIndex final : public CodewordIndex {
 public:
  explicit TrieIndex(int bits);
  void insert(const Codeword& word, std::int32_t id) override;
  bool erase(const Codeword& word, std::int32_t id) override;
  [[nodiscard]] bool contains_within(const Codeword& word, int radius) const override;
  [[nodiscard]] std::optional<IndexMatch> nearest(const Codeword& word, int radius) const override;
  [[nodiscard]] std::size_t count_within(const Codeword& word, int radius) const override;
  [[nodiscard]] std::size_t size() const override { return size_; }
  void clear() override;
  [[nodiscard]] std::string_view name() const override { return "trie"; }
  /// Number of tree nodes allocated (for memory statistics).
  [[nodiscard]] std::size_t nodes() const { return child_.size(); }

 private:
  bool contains(std::int32_t node, const Codeword& word, int depth, int budget) const;
  void nearest(std::int32_t node, const Codeword& word, int depth, int used, int& best_distance,
               std::int32_t& best_id) const;
  std::size_t count(std::int32_t node, const Codeword& word, int depth, int budget) const;

  std::vector<std::array<std::int32_t, 2>> child_;   // child_[node][letter], -1 = none
  std::vector<std::int32_t> count_;                  // words stored below each node
  std::vector<std::vector<std::int32_t>> leaf_ids_;  // per leaf (depth N) node: the ids stored
  std::vector<std::int32_t> leaf_of_;                // node -> index into leaf_ids_, -1 for inner
  std::size_t size_ = 0;
};

/// Linear scan with XOR + popcount (runtime-dispatched POPCNT on x86-64, portable fallback).
class BruteForceIndex final : public CodewordIndex {
 public:
  explicit BruteForceIndex(int bits);
  void insert(const Codeword& word, std::int32_t id) override;
  bool erase(const Codeword& word, std::int32_t id) override;
  [[nodiscard]] bool contains_within(const Codeword& word, int radius) const override;
  [[nodiscard]] std::optional<IndexMatch> nearest(const Codeword& word, int radius) const override;
  [[nodiscard]] std::size_t count_within(const Codeword& word, int radius) const override;
  [[nodiscard]] std::size_t size() const override { return ids_.size(); }
  void clear() override;
  [[nodiscard]] std::string_view name() const override { return "brute-force"; }
  /// contains_within for words of bits() ≤ 64 given as an integer (as in MultiIndexHash).
  [[nodiscard]] bool contains_within_u64(std::uint64_t word, int radius) const;

 private:
  // Popcount loops, compiled with runtime CPU dispatch (virtual functions cannot be).
  [[nodiscard]] bool contains_within_impl(const Codeword& word, int radius) const;
  [[nodiscard]] std::optional<IndexMatch> nearest_impl(const Codeword& word, int radius) const;
  [[nodiscard]] std::size_t count_within_impl(const Codeword& word, int radius) const;
  int blocks_;
  std::vector<std::uint64_t> words_;  // blocks_ per stored word, contiguous
  std::vector<std::int32_t> ids_;
};

struct MultiIndexHashOptions {
  /// Number of substrings m; default 0 = automatic, substrings of about log2(expected_size) bits
  /// (Norouzi et al.), clamped to [4, 20] bits. Range [0, 64].
  int substrings = 0;
  /// Expected number of stored words for the automatic m; default 16384, ≥ 1.
  std::size_t expected_size = 16384;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Multi-index hashing (Norouzi et al. 2012) with the tight pigeonhole split: for radius r = q·m +
/// s, the first s + 1 substrings are searched within q bits and the others within q − 1. When the
/// buckets to probe outnumber the stored words it scans linearly instead.
///
/// Memory layout: each substring table is a flat array of 2^length buckets with a fixed inline
/// capacity (sized from expected_size so that overflow is rare), the first 64 bits of every entry
/// stored in the bucket itself, and a per-bucket count; entries past the capacity go to an
/// overflow list of that bucket. A probe of an empty bucket touches only the count array.
class MultiIndexHash final : public CodewordIndex {
 public:
  explicit MultiIndexHash(int bits, const MultiIndexHashOptions& options = {});
  void insert(const Codeword& word, std::int32_t id) override;
  bool erase(const Codeword& word, std::int32_t id) override;
  [[nodiscard]] bool contains_within(const Codeword& word, int radius) const override;
  [[nodiscard]] std::optional<IndexMatch> nearest(const Codeword& word, int radius) const override;
  [[nodiscard]] std::size_t count_within(const Codeword& word, int radius) const override;
  [[nodiscard]] std::size_t size() const override { return size_; }
  void clear() override;
  [[nodiscard]] std::string_view name() const override { return "multi-index-hash"; }
  [[nodiscard]] int substrings() const { return static_cast<int>(tables_.size()); }
  /// contains_within for words of bits() ≤ 64 given as an integer (bit k of `word` = bit k of the
  /// codeword; higher bits must be zero): the generator's fast path, no Codeword, no virtual call.
  /// Precondition (asserted in debug builds): bits() ≤ 64.
  [[nodiscard]] bool contains_within_u64(std::uint64_t word, int radius) const;

 private:
  // Popcount loops, compiled with runtime CPU dispatch (virtual functions cannot be).
  [[nodiscard]] bool contains_within_impl(const Codeword& word, int radius) const;
  [[nodiscard]] bool contains_u64_impl(std::uint64_t word, int radius) const;
  [[nodiscard]] std::optional<IndexMatch> nearest_impl(const Codeword& word, int radius) const;
  [[nodiscard]] std::size_t count_within_impl(const Codeword& word, int radius) const;
  struct Entry {
    Codeword word;
    std::int32_t id;
  };
  struct Bucketed {
    std::uint64_t head;  // first 64 bits of the word (all of it for N ≤ 64)
    std::int32_t slot;
  };
  // Bucket `key` of a table is one run of `stride` 64-bit words in the arena: word 0 the number
  // of entries (inline + overflow), words 1..capacity the heads, so that a probe of a small
  // bucket reads one cache line.
  struct Table {
    int first = 0;                     // first bit of the substring
    int length = 0;                    // its length in bits (the key)
    std::size_t capacity = 1;          // inline entries per bucket
    std::size_t stride = 8;            // capacity + 1 rounded up to whole cache lines (8 words)
    std::uint64_t* buckets = nullptr;  // into arena_
    std::vector<std::int32_t> slot;    // [key * capacity + i]
    std::unordered_map<std::uint32_t, std::vector<Bucketed>> overflow;  // entries past capacity
    [[nodiscard]] std::uint64_t* bucket(std::uint32_t key) const {
      return buckets + static_cast<std::size_t>(key) * stride;
    }
  };
  struct ArenaFree {
    void operator()(std::uint64_t* p) const;
  };
  // Calls visit(slot, head, k) for every candidate within `radius` (possibly repeated; k is the
  // substring it was found through, -1 for a linear scan); visit returns false to stop.
  template <typename Visit>
  void for_candidates(const Codeword& word, std::uint64_t head, int radius, Visit&& visit) const;
  [[nodiscard]] std::uint32_t key(std::size_t k, const Codeword& word) const;
  [[nodiscard]] bool scan_instead(int radius) const;

  std::vector<Table> tables_;
  std::unique_ptr<std::uint64_t[], ArenaFree> arena_;  // all buckets, cache-line aligned
  std::size_t arena_words_ = 0;
  std::vector<double> probes_;  // [radius] buckets a query probes
  bool single_block_ = true;
  std::vector<Entry> entries_;  // slot -> entry (id -1 = free)
  std::vector<std::int32_t> free_;
  std::size_t size_ = 0;
};

enum class IndexKind {
  kTrie,            ///< TrieIndex (Algorithm 1)
  kBruteForce,      ///< BruteForceIndex
  kMultiIndexHash,  ///< MultiIndexHash
};

/// "trie", "brute-force", "multi-index-hash".
[[nodiscard]] const char* to_string(IndexKind kind);
/// Parses an index name; throws InvalidArgument for an unknown one.
[[nodiscard]] IndexKind parse_index_kind(std::string_view name);
/// A new empty index of `kind` for words of `bits` bits.
[[nodiscard]] std::unique_ptr<CodewordIndex> make_index(IndexKind kind, int bits,
                                                        std::size_t expected_size = 16384);

}  // namespace onlinesurg::pattern
