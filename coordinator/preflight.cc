#include "coordinator/preflight.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/spec.h"

namespace uavfarm::coordinator {

absl::Status PreflightProfiles(const v1::SweepSpec& spec,
                               const std::function<absl::Status(const std::string&)>& check) {
  absl::StatusOr<LoadedSweep> loaded = LoadSweep(spec, SpecContext{});
  if (!loaded.ok()) return absl::OkStatus();
  std::vector<std::string> problems;
  for (const std::string& profile : ProfilesUsed(*loaded)) {
    const absl::Status s = check(profile);
    if (!s.ok()) problems.push_back(std::string(s.message()));
  }
  if (problems.empty()) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat(
      "preflight: ", absl::StrJoin(problems, "\npreflight: "),
      "\nno episode was run (--no_preflight skips this check)"));
}

}  // namespace uavfarm::coordinator
