// Secret comparison: the answer (timing is not measured; see base/secret.h for what it leaks).
#include "base/secret.h"

#include <string>

#include "gtest/gtest.h"

namespace uavfarm::base {
namespace {

TEST(Secret, EqualSecretsMatch) {
  EXPECT_TRUE(SecretEquals("farm-token-1", "farm-token-1"));
  EXPECT_TRUE(SecretEquals(std::string("a\0b", 3), std::string("a\0b", 3)));
  EXPECT_TRUE(SecretEquals("", ""));
}

TEST(Secret, AnyDifferingByteRefuses) {
  EXPECT_FALSE(SecretEquals("farm-token-2", "farm-token-1"));
  EXPECT_FALSE(SecretEquals("Farm-token-1", "farm-token-1"));
  EXPECT_FALSE(SecretEquals(std::string("a\0b", 3), std::string("a\0c", 3)));
}

TEST(Secret, DifferentLengthsRefuseEvenWhenOneIsAPrefixOrARepeat) {
  EXPECT_FALSE(SecretEquals("farm-token", "farm-token-1"));
  EXPECT_FALSE(SecretEquals("farm-token-1x", "farm-token-1"));
  // `expected` is read cyclically: its repetition must still be refused.
  EXPECT_FALSE(SecretEquals("abab", "ab"));
  EXPECT_FALSE(SecretEquals("", "secret"));
  EXPECT_FALSE(SecretEquals("secret", ""));
}

}  // namespace
}  // namespace uavfarm::base
