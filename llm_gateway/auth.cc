#include "llm_gateway/auth.h"

#include "absl/strings/match.h"
#include "base/secret.h"

namespace uavfarm::gateway {

bool BearerMatches(absl::string_view header, absl::string_view token) {
  constexpr absl::string_view kScheme = "bearer ";
  if (token.empty() || header.size() < kScheme.size() ||
      !absl::EqualsIgnoreCase(header.substr(0, kScheme.size()), kScheme)) {
    return false;
  }
  return base::SecretEquals(header.substr(kScheme.size()), token);
}

}  // namespace uavfarm::gateway
