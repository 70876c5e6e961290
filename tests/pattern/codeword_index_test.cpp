#include "onlinesurg/pattern/codeword_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::pattern {
namespace {
Codeword random_word(std::mt19937_64& rng, int bits) {
  Codeword w(bits);
  for (int b = 0; b < bits; ++b) w.set(b, (rng() & 1U) != 0);
  return w;
}

// Reference answers by an explicit scan over a plain list.
struct Reference {
  std::vector<std::pair<Codeword, std::int32_t>> words;
  std::optional<IndexMatch> nearest(const Codeword& q, int radius) const {
    std::optional<IndexMatch> best;
    for (const auto& [w, id] : words) {
      int d = 0;
      for (int b = 0; b < q.size(); ++b) d += w.bit(b) != q.bit(b) ? 1 : 0;
      if (d > radius) continue;
      if (!best || d < best->distance || (d == best->distance && id < best->id))
        best = IndexMatch{id, d};
    }
    return best;
  }
  std::size_t count(const Codeword& q, int radius) const {
    std::size_t c = 0;
    for (const auto& [w, id] : words) c += hamming_distance(w, q) <= radius ? 1U : 0U;
    return c;
  }
};

void expect_equivalent(int bits, int stored, int max_radius, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::unique_ptr<CodewordIndex>> indexes;
  for (const IndexKind k : {IndexKind::kTrie, IndexKind::kBruteForce, IndexKind::kMultiIndexHash}) {
    indexes.push_back(make_index(k, bits, static_cast<std::size_t>(stored)));
  }
  indexes.push_back(std::make_unique<MultiIndexHash>(bits, MultiIndexHashOptions{.substrings = 3}));
  Reference ref;
  for (int i = 0; i < stored; ++i) {
    Codeword w = random_word(rng, bits);
    if (i % 10 == 3) w = ref.words[rng() % ref.words.size()].first;  // duplicates
    ref.words.emplace_back(w, i);
    for (auto& index : indexes) index->insert(w, i);
  }
  // Erase a few, as the generator does when it backtracks.
  for (int e = 0; e < stored / 10; ++e) {
    const std::size_t k = rng() % ref.words.size();
    for (auto& index : indexes) ASSERT_TRUE(index->erase(ref.words[k].first, ref.words[k].second));
    ref.words.erase(ref.words.begin() + static_cast<std::ptrdiff_t>(k));
  }
  for (auto& index : indexes) ASSERT_EQ(index->size(), ref.words.size()) << index->name();
  for (int qi = 0; qi < 60; ++qi) {
    Codeword q = random_word(rng, bits);
    if (qi % 2 == 0) {  // near a stored word
      q = ref.words[rng() % ref.words.size()].first;
      const int flips = static_cast<int>(rng() % static_cast<std::uint64_t>(max_radius + 2));
      for (int f = 0; f < flips; ++f)
        q.flip(static_cast<int>(rng() % static_cast<std::uint64_t>(bits)));
    }
    for (int radius = 0; radius <= max_radius; ++radius) {
      const auto expected = ref.nearest(q, radius);
      const std::size_t expected_count = ref.count(q, radius);
      for (const auto& index : indexes) {
        SCOPED_TRACE(::testing::Message()
                     << index->name() << " bits " << bits << " radius " << radius);
        EXPECT_EQ(index->nearest(q, radius), expected);
        EXPECT_EQ(index->contains_within(q, radius), expected.has_value());
        EXPECT_EQ(index->count_within(q, radius), expected_count);
      }
    }
  }
}

TEST(CodewordIndex, ThreeIndexesAgreeWithScanOn49BitWords) { expect_equivalent(49, 600, 12, 1); }
TEST(CodewordIndex, ThreeIndexesAgreeOnShortWords) { expect_equivalent(9, 200, 9, 2); }
TEST(CodewordIndex, ThreeIndexesAgreeOnMultiBlockWords) { expect_equivalent(100, 300, 30, 3); }

// Clustered words (all share their low 24 bits) overflow the inline capacity of every bucket of
// the first substrings; erasing in random order exercises the overflow lists down to empty.
TEST(MultiIndexHash, OverflowingBucketsGiveTheScanAnswers) {
  std::mt19937_64 rng(11);
  const int bits = 49;
  std::vector<std::unique_ptr<MultiIndexHash>> indexes;
  for (const int m : {0, 4, 6}) {
    indexes.push_back(std::make_unique<MultiIndexHash>(
        bits, MultiIndexHashOptions{.substrings = m, .expected_size = 1}));
  }
  Reference ref;
  const std::uint64_t common = rng() & 0xFFFFFFU;
  for (int i = 0; i < 400; ++i) {
    std::uint64_t v = (rng() & ~std::uint64_t{0xFFFFFF}) | common;
    if (i % 7 == 0) v = common | (std::uint64_t{1} << 30);  // many copies of one word
    const Codeword w = Codeword::from_u64(v, bits);
    ref.words.emplace_back(w, i);
    for (auto& index : indexes) index->insert(w, i);
  }
  for (int round = 0; round < 3; ++round) {
    for (int qi = 0; qi < 40; ++qi) {
      Codeword q = ref.words[rng() % ref.words.size()].first;
      for (int f = 0; f < qi % 9; ++f) q.flip(static_cast<int>(rng() % bits));
      for (int radius = 0; radius <= 10; ++radius) {
        const auto expected = ref.nearest(q, radius);
        for (const auto& index : indexes) {
          SCOPED_TRACE(::testing::Message() << "m " << index->substrings() << " radius " << radius);
          EXPECT_EQ(index->nearest(q, radius), expected);
          EXPECT_EQ(index->contains_within(q, radius), expected.has_value());
          EXPECT_EQ(index->contains_within_u64(q.block(0), radius), expected.has_value());
          EXPECT_EQ(index->count_within(q, radius), ref.count(q, radius));
        }
      }
    }
    // Erase about half of what is left, in random order.
    for (std::size_t e = ref.words.size() / 2; e > 0; --e) {
      const std::size_t k = rng() % ref.words.size();
      for (auto& index : indexes)
        ASSERT_TRUE(index->erase(ref.words[k].first, ref.words[k].second));
      ref.words.erase(ref.words.begin() + static_cast<std::ptrdiff_t>(k));
    }
    for (auto& index : indexes) ASSERT_EQ(index->size(), ref.words.size());
  }
  for (auto& index : indexes) {
    index->clear();
    EXPECT_EQ(index->size(), 0U);
    EXPECT_FALSE(index->contains_within_u64(common, 49));
  }
}

TEST(CodewordIndex, EraseOfAbsentWordReturnsFalse) {
  for (const IndexKind k : {IndexKind::kTrie, IndexKind::kBruteForce, IndexKind::kMultiIndexHash}) {
    auto index = make_index(k, 16);
    const Codeword a = Codeword::from_u64(0x1234, 16);
    index->insert(a, 7);
    EXPECT_FALSE(index->erase(a, 8)) << index->name();
    EXPECT_FALSE(index->erase(Codeword::from_u64(0x1235, 16), 7)) << index->name();
    EXPECT_TRUE(index->erase(a, 7)) << index->name();
    EXPECT_EQ(index->size(), 0U);
    EXPECT_FALSE(index->contains_within(a, 16)) << index->name();
    EXPECT_FALSE(index->nearest(a, 16).has_value()) << index->name();
  }
}

TEST(CodewordIndex, NegativeRadiusFindsNothing) {
  for (const IndexKind k : {IndexKind::kTrie, IndexKind::kBruteForce, IndexKind::kMultiIndexHash}) {
    auto index = make_index(k, 8);
    index->insert(Codeword::from_u64(3, 8), 0);
    EXPECT_FALSE(index->contains_within(Codeword::from_u64(3, 8), -1));
    EXPECT_EQ(index->count_within(Codeword::from_u64(3, 8), -1), 0U);
  }
}

TEST(CodewordIndex, RejectsWrongWordSizeAndNegativeId) {
  for (const IndexKind k : {IndexKind::kTrie, IndexKind::kBruteForce, IndexKind::kMultiIndexHash}) {
    auto index = make_index(k, 49);
    EXPECT_THROW(index->insert(Codeword(48), 0), InvalidArgument);
    EXPECT_THROW(index->insert(Codeword(49), -1), InvalidArgument);
    EXPECT_THROW(static_cast<void>(index->contains_within(Codeword(25), 2)), InvalidArgument);
  }
  EXPECT_THROW(static_cast<void>(make_index(IndexKind::kTrie, 0)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(make_index(IndexKind::kTrie, 257)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(parse_index_kind("kd-tree")), InvalidArgument);
  EXPECT_EQ(parse_index_kind("trie"), IndexKind::kTrie);
}

}  // namespace
}  // namespace onlinesurg::pattern
