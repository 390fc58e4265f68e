// FNV-1a 64 (Fowler–Noll–Vo, variant 1a, 64 bits): the farm's stable hash for seeds derived from
// names, the fingerprint the journal keeps of every message, and the hash the report prints of
// every prompt text.
//
// Contract: the same bytes give the same value on every platform, compiler, process and version
// (unlike std::hash or absl::Hash), because stored journals, reports and every seeded draw depend
// on it. Not collision-resistant against chosen input; never use it for secrets.
#ifndef UAVFARM_BASE_HASH_H_
#define UAVFARM_BASE_HASH_H_

#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace uavfarm::base {

inline constexpr uint64_t kFnv1a64OffsetBasis = 14695981039346656037ull;
inline constexpr uint64_t kFnv1a64Prime = 1099511628211ull;

// The hash of a byte sequence fed in parts: Update("ab") then Update("c") equals Update("abc").
// Nothing separates the parts, so a caller hashing several fields adds its own separator or
// length (the journal's message hash puts a NUL between role and content).
class Fnv1a64Hasher {
 public:
  Fnv1a64Hasher() = default;

  Fnv1a64Hasher& Update(absl::string_view bytes);
  Fnv1a64Hasher& UpdateByte(unsigned char byte) {
    state_ = (state_ ^ byte) * kFnv1a64Prime;
    return *this;
  }

  // The hash of everything fed so far (the offset basis when nothing was).
  uint64_t value() const { return state_; }
  // value() as 16 lower-case hex digits.
  std::string Hex() const;

 private:
  uint64_t state_ = kFnv1a64OffsetBasis;
};

// FNV-1a 64 of `bytes`: Fnv1a64("") is 0xcbf29ce484222325, Fnv1a64("a") 0xaf63dc4c8601ec8c.
uint64_t Fnv1a64(absl::string_view bytes);
// Fnv1a64(bytes) as 16 lower-case hex digits.
std::string Fnv1a64Hex(absl::string_view bytes);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_HASH_H_
