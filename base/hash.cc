#include "base/hash.h"

#include "absl/strings/str_cat.h"

namespace uavfarm::base {

Fnv1a64Hasher& Fnv1a64Hasher::Update(absl::string_view bytes) {
  for (unsigned char c : bytes) UpdateByte(c);
  return *this;
}

std::string Fnv1a64Hasher::Hex() const { return absl::StrCat(absl::Hex(state_, absl::kZeroPad16)); }

uint64_t Fnv1a64(absl::string_view bytes) { return Fnv1a64Hasher().Update(bytes).value(); }

std::string Fnv1a64Hex(absl::string_view bytes) { return Fnv1a64Hasher().Update(bytes).Hex(); }

}  // namespace uavfarm::base
