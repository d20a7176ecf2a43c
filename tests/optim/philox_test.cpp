// optim_math.h's Philox4x32-10 against Debian's Random123 (bit for bit), the documented counter
// layout and the uniform conversions.
#include <Random123/philox.h>
#include <gtest/gtest.h>

#include <random>

#include "kernels_cl/optim_math.h"

namespace {

std::array<evorec_u32, 4> Ours(std::array<evorec_u32, 4> c, std::array<evorec_u32, 2> k) {
  std::array<evorec_u32, 4> out;
  evorec_philox4x32_10(c.data(), k.data(), out.data());
  return out;
}

std::array<evorec_u32, 4> Theirs(std::array<evorec_u32, 4> c, std::array<evorec_u32, 2> k) {
  r123::Philox4x32_R<10> rng;
  r123::Philox4x32_R<10>::ctr_type ctr = {{c[0], c[1], c[2], c[3]}};
  r123::Philox4x32_R<10>::key_type key = {{k[0], k[1]}};
  const auto r = rng(ctr, key);
  return {r.v[0], r.v[1], r.v[2], r.v[3]};
}

TEST(Philox, MatchesRandom123KnownAnswers) {
  // Random123's kat_vectors for philox4x32 with 10 rounds.
  EXPECT_EQ(Ours({0, 0, 0, 0}, {0, 0}),
            (std::array<evorec_u32, 4>{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(Ours({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
            (std::array<evorec_u32, 4>{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(Ours({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (std::array<evorec_u32, 4>{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

TEST(Philox, MatchesRandom123ForManyKeysAndCounters) {
  std::mt19937_64 rng(42);
  for (int n = 0; n < 100000; ++n) {
    std::array<evorec_u32, 4> c;
    std::array<evorec_u32, 2> k;
    for (auto& v : c) v = static_cast<evorec_u32>(rng());
    for (auto& v : k) v = static_cast<evorec_u32>(rng());
    if (n % 4 == 1) c = {static_cast<evorec_u32>(n), 0, 0, 0};  // small counters, as used
    if (n % 4 == 2) k = {static_cast<evorec_u32>(n), 0};
    ASSERT_EQ(Ours(c, k), Theirs(c, k)) << "case " << n;
  }
}

TEST(Philox, DrawFollowsTheDocumentedCounterLayout) {
  const uint64_t seed = 0x123456789abcdef0ull;
  for (evorec_u32 dim = 0; dim < 6; ++dim) {
    const evorec_u32 swarm = 3, gen = 17, particle = 11, purpose = EVOREC_RNG_PSO_R2;
    const auto expect =
        Theirs({swarm, gen, particle, (purpose << 16) | (dim >> 2)}, {0x9abcdef0u, 0x12345678u});
    EXPECT_EQ(evorec_draw(seed, swarm, gen, particle, purpose, dim), expect[dim & 3]);
  }
}

TEST(Philox, UniformsAreInsideTheOpenIntervalAndAgreeAcrossPrecisions) {
  for (evorec_u32 w : {0u, 1u, 255u, 256u, 0x80000000u, 0xffffff00u, 0xffffffffu}) {
    const double d = evorec_u01(w);
    EXPECT_GT(d, 0.0);
    EXPECT_LT(d, 1.0);
    EXPECT_EQ(static_cast<double>(evorec_u01_float(w)), d);
    EXPECT_EQ(evorec_u01_double(w), d);
    const double d53 = evorec_u01_double53(w, ~w);
    EXPECT_GE(d53, 0.0);
    EXPECT_LT(d53, 1.0);
  }
  EXPECT_EQ(evorec_u01_double53(0xffffffffu, 0xffffffffu), 1.0 - 1.1102230246251565e-16);
  // Mean of many draws is 1/2 and evorec_below covers [0, n) evenly.
  double sum = 0;
  std::array<int, 6> counts{};
  const int n = 60000;
  for (int k = 0; k < n; ++k) {
    const evorec_u32 w = evorec_draw(7, 0, 1, static_cast<evorec_u32>(k), EVOREC_RNG_INIT_X, 0);
    sum += evorec_u01(w);
    ++counts[evorec_below(w, 6)];
  }
  EXPECT_NEAR(sum / n, 0.5, 0.01);                    // sd of the mean is 0.0012
  for (int c : counts) EXPECT_NEAR(c, n / 6.0, 500);  // sd is ~91
}

TEST(Philox, DePickGivesDistinctIndicesCoveringTheRest) {
  const int n = 5;
  std::array<std::array<int, n>, n> seen{};
  for (int k = 0; k < 4000; ++k) {
    for (int i = 0; i < n; ++i) {
      int r1, r2;
      evorec_de_pick(evorec_draw(1, 0, 1, k, 5, 0), evorec_draw(1, 0, 1, k, 5, 1), n, i, &r1, &r2);
      ASSERT_NE(r1, i);
      ASSERT_NE(r2, i);
      ASSERT_NE(r1, r2);
      ASSERT_GE(std::min(r1, r2), 0);
      ASSERT_LT(std::max(r1, r2), n);
      ++seen[i][r2];
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (j != i) {
        EXPECT_GT(seen[i][j], 800) << i << " " << j;  // expected 1000
      }
    }
  }
}

}  // namespace
