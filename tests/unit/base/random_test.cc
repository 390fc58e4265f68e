// SplitMix64's known outputs and the derived seeds every sweep's draws follow from: a change
// here would silently change every seeded result, so the values are pinned.
#include "base/random.h"

#include <cstdint>
#include <vector>

#include "base/hash.h"
#include "gtest/gtest.h"

namespace uavfarm::base {
namespace {

TEST(SplitMix64, GeneratorMatchesTheReferenceOutputs) {
  // Vigna's splitmix64.c seeded with 0, and with 1234567.
  uint64_t state = 0;
  EXPECT_EQ(SplitMix64Next(&state), 0xe220a8397b1dcdafull);
  EXPECT_EQ(SplitMix64Next(&state), 0x6e789e6aa1b965f4ull);
  EXPECT_EQ(SplitMix64Next(&state), 0x06c45d188009454full);
  EXPECT_EQ(state, 3 * kSplitMix64Gamma);
  state = 1234567;
  EXPECT_EQ(SplitMix64Next(&state), 0x599ed017fb08fc85ull);
  EXPECT_EQ(SplitMix64Next(&state), 0x2c73f08458540fa5ull);
  EXPECT_EQ(SplitMix64Next(&state), 0x883ebce5a3f27c77ull);
}

TEST(SplitMix64, StatelessFormIsTheFirstOutput) {
  for (uint64_t seed : {0ull, 1ull, 1234567ull, ~0ull}) {
    uint64_t state = seed;
    EXPECT_EQ(SplitMix64(seed), SplitMix64Next(&state)) << seed;
  }
  static_assert(SplitMix64(0) == 0xe220a8397b1dcdafull, "usable in constant expressions");
}

TEST(SplitMix64, MixAloneHasNoStep) {
  EXPECT_EQ(SplitMix64Mix(0), 0u);  // Zero is its fixed point; the gamma step avoids it.
  EXPECT_EQ(SplitMix64Mix(1), 0x5692161d100b05e5ull);
  EXPECT_EQ(SplitMix64Mix(kSplitMix64Gamma), 0xe220a8397b1dcdafull);
}

TEST(DeriveSeed, IsSplitMixOfSeedXorLabelHash) {
  // The values scoring's bootstrap seeds and the episodes' flight seeds have always had.
  EXPECT_EQ(DeriveSeed(0, ""), 0xc3817c016ba4ff30ull);
  EXPECT_EQ(DeriveSeed(7, "advanced/7"), 0x8bfdd8eb52a18dc6ull);
  EXPECT_EQ(DeriveSeed(7, "bootstrap"), 0x6e6ce075324915f6ull);
  EXPECT_EQ(DeriveSeed(7, "bootstrap"), SplitMix64(7 ^ Fnv1a64("bootstrap")));
  EXPECT_NE(DeriveSeed(7, "advanced/7"), DeriveSeed(7, "advanced/8"));
  EXPECT_NE(DeriveSeed(7, "advanced/7"), DeriveSeed(8, "advanced/7"));
}

}  // namespace
}  // namespace uavfarm::base
