#include "base/rpc/env_flags.h"

#include <algorithm>
#include <cstdlib>

#include "absl/flags/commandlineflag.h"
#include "absl/flags/reflection.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace uavfarm::rpc {

absl::Status ApplyEnvironmentToFlags(absl::string_view prefix, std::vector<std::string>* applied) {
  std::vector<std::pair<std::string, absl::CommandLineFlag*>> flags;
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    if (flag->IsRetired()) continue;
    flags.emplace_back(absl::StrCat(prefix, absl::AsciiStrToUpper(name)), flag);
  }
  // Sorted so errors and the startup log come out in a stable order.
  std::sort(flags.begin(), flags.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [variable, flag] : flags) {
    const char* value = std::getenv(variable.c_str());
    if (value == nullptr) continue;
    std::string error;
    if (!flag->ParseFrom(value, &error)) {
      return absl::InvalidArgumentError(
          absl::StrCat("environment variable ", variable, " (flag --", flag->Name(),
                       "): ", error));
    }
    if (applied != nullptr) applied->push_back(variable);
  }
  return absl::OkStatus();
}

}  // namespace uavfarm::rpc
