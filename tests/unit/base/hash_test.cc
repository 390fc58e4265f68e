// FNV-1a 64: the published test vectors, and the incremental form that callers hashing several
// parts rely on to keep their byte sequence.
#include "base/hash.h"

#include <string>

#include "gtest/gtest.h"

namespace uavfarm::base {
namespace {

TEST(Fnv1a64, PublishedTestVectors) {
  // From the FNV reference (Noll's test suite): "", "a", "foobar".
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(Fnv1a64(""), kFnv1a64OffsetBasis);
}

TEST(Fnv1a64, HexIsSixteenLowerCaseDigits) {
  EXPECT_EQ(Fnv1a64Hex(""), "cbf29ce484222325");
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(Fnv1a64Hex("foobar"), "85944171f73967e8");
  // A value with leading zero nibbles keeps them: 0x0... would otherwise print short.
  Fnv1a64Hasher h;
  for (int i = 0; i < 1 << 12 && (h.value() >> 60) != 0; ++i) h.Update("x");
  ASSERT_EQ(h.value() >> 60, 0u) << "no value with a leading zero nibble found";
  EXPECT_EQ(h.Hex().size(), 16u);
  EXPECT_EQ(h.Hex()[0], '0');
}

TEST(Fnv1a64, PartsHashLikeTheirConcatenation) {
  EXPECT_EQ(Fnv1a64Hasher().Update("foo").Update("bar").value(), Fnv1a64("foobar"));
  EXPECT_EQ(Fnv1a64Hasher().Update("").Update("a").value(), Fnv1a64("a"));
  // The journal's message hash: role, NUL, content, as one byte sequence.
  const std::string bytes("user\0hello", 10);
  EXPECT_EQ(Fnv1a64Hasher().Update("user").UpdateByte('\0').Update("hello").value(),
            Fnv1a64(bytes));
  EXPECT_EQ(Fnv1a64(bytes), 0x17b47799ddac2f66ull);
  EXPECT_NE(Fnv1a64(bytes), Fnv1a64("userhello"));  // The NUL is hashed, not dropped.
}

TEST(Fnv1a64, BytesAboveAsciiHashAsUnsigned) {
  // A signed char would sign-extend 0xff into the XOR and change every later step.
  Fnv1a64Hasher h;
  h.UpdateByte(0xff);
  EXPECT_EQ(Fnv1a64("\xff"), h.value());
  EXPECT_EQ(Fnv1a64("\xff"), (kFnv1a64OffsetBasis ^ 0xffull) * kFnv1a64Prime);
}

}  // namespace
}  // namespace uavfarm::base
