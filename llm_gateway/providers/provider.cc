#include "llm_gateway/providers/provider.h"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace uavfarm::gateway {

AttemptOutcome AttemptOutcome::Success(ProviderReply reply) {
  AttemptOutcome o;
  o.reply = std::move(reply);
  o.http_status = 200;
  return o;
}

AttemptOutcome AttemptOutcome::Fatal(absl::Status status, int http_status) {
  AttemptOutcome o;
  o.status = std::move(status);
  o.failure = FailureKind::kFatal;
  o.http_status = http_status;
  return o;
}

AttemptOutcome AttemptOutcome::Retryable(FailureKind kind, absl::Status status, int http_status,
                                         std::optional<absl::Duration> retry_hint) {
  AttemptOutcome o;
  o.status = std::move(status);
  o.failure = kind;
  o.http_status = http_status;
  o.retry_hint = retry_hint;
  return o;
}

void ProviderRegistry::Register(const std::string& name, ProviderFactory factory) {
  factories_[name] = std::move(factory);
}

std::vector<std::string> ProviderRegistry::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, factory] : factories_) names.push_back(name);
  return names;
}

absl::StatusOr<std::unique_ptr<Provider>> ProviderRegistry::Create(
    const v1::ModelProfile& profile, const ProviderContext& context) const {
  auto it = factories_.find(profile.provider());
  if (it == factories_.end()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "profile '", profile.name(), "': unknown provider '", profile.provider(),
        "'; this gateway has: ", absl::StrJoin(Names(), ", ")));
  }
  return it->second(profile, context);
}

std::string RedactSecret(absl::string_view text, absl::string_view secret) {
  const size_t window = std::min(kMinRedactedRun, secret.size());
  if (window == 0 || text.size() < window) return std::string(text);
  // Every window of the secret, packed into an integer (window <= 8 bytes). A text position is
  // covered when some window of the text over it is a window of the secret; the covered
  // positions are then exactly the union of the text's runs of >= `window` characters that
  // occur in the secret (every window inside such a run occurs in the secret too).
  auto pack = [window](absl::string_view s, size_t at) {
    uint64_t v = 0;
    for (size_t i = 0; i < window; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
    return v;
  };
  std::vector<uint64_t> windows;
  windows.reserve(secret.size() - window + 1);
  for (size_t j = 0; j + window <= secret.size(); ++j) windows.push_back(pack(secret, j));
  std::sort(windows.begin(), windows.end());
  std::vector<bool> covered(text.size(), false);
  bool any = false;
  size_t covered_until = 0;  // Positions below it are already marked.
  for (size_t i = 0; i + window <= text.size(); ++i) {
    if (!std::binary_search(windows.begin(), windows.end(), pack(text, i))) continue;
    any = true;
    for (size_t k = std::max(i, covered_until); k < i + window; ++k) covered[k] = true;
    covered_until = i + window;
  }
  if (!any) return std::string(text);
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    if (!covered[i]) {
      out += text[i++];
      continue;
    }
    out += "[redacted]";
    while (i < text.size() && covered[i]) ++i;
  }
  return out;
}

}  // namespace uavfarm::gateway
