// Preflight: before a sweep spends anything, check that every model profile it will call can
// serve — the key is there and accepted, the endpoint answers, the model is known — so that a
// missing key stops a run in a second with one message, instead of failing every episode.
#ifndef UAVFARM_COORDINATOR_PREFLIGHT_H_
#define UAVFARM_COORDINATOR_PREFLIGHT_H_

#include <functional>
#include <string>

#include "absl/status/status.h"
#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator {

// Calls `check` once for each profile the spec's episodes use (ProfilesUsed). OK when all can
// serve, or when the spec does not load (SubmitSweep's validation reports that better); else
// FAILED_PRECONDITION with one line per profile that cannot, saying that nothing ran and how
// to skip the check.
absl::Status PreflightProfiles(const v1::SweepSpec& spec,
                               const std::function<absl::Status(const std::string&)>& check);

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_PREFLIGHT_H_
