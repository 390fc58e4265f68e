// Environment fallbacks for command-line flags, so a container can be configured entirely
// through its environment (Kubernetes env, compose environment:).
//
// Contract: for every registered flag NAME, an environment variable PREFIX + upper-case NAME
// (e.g. UAVFARM_LEASE_TTL for --lease_ttl) sets its value; a flag given on the command line
// still wins, because this runs before absl::ParseCommandLine. A value that does not parse is
// an error naming the variable, not a silent default. Secrets are never passed this way: token
// flags name a file or a variable (*_file, *_env), so the value never sits in a flag.
#ifndef UAVFARM_BASE_RPC_ENV_FLAGS_H_
#define UAVFARM_BASE_RPC_ENV_FLAGS_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace uavfarm::rpc {

// Applies PREFIX<NAME> variables to the registered flags; `applied` (optional) gets the
// variable names used, for the startup log.
absl::Status ApplyEnvironmentToFlags(absl::string_view prefix = "UAVFARM_",
                                     std::vector<std::string>* applied = nullptr);

}  // namespace uavfarm::rpc

#endif  // UAVFARM_BASE_RPC_ENV_FLAGS_H_
