// The embedded farm behind `uavfarm run`: gateway, coordinator and a worker as threads of one
// process, with the journal and the LLM cache in the run's directory (runs/NAME/). The worker
// keeps as many episodes in flight as the gateway admits, computing on one CPU slot per core
// (sim_worker/worker/pull_loop.h), and calls the coordinator's service and the gateway
// directly rather than over RPC (same handlers, same status codes; an RPC's two thread
// hand-offs left each CPU about a tenth idle); the sweep is submitted, watched and reported
// over in-process gRPC. Before anything runs, every profile the spec uses is checked
// (coordinator/preflight.h). The same components run as separate processes with no code change.
//
// The spec is checked and planned before anything is written: a refused spec (invalid, or past
// the episode bound) leaves no run directory, journal, reply cache or gateway log behind.
// The run owns its journal, so leases a dead earlier run left are handed back at start rather
// than waited out. Running a spec whose sweep is already in the journal resumes it; a finished sweep is
// re-reported from its journal without recomputation. A run directory belongs to one spec:
// another spec of the same name is refused before anything changes (coordinator/run_dir.h).
#ifndef UAVFARM_COORDINATOR_EMBEDDED_H_
#define UAVFARM_COORDINATOR_EMBEDDED_H_

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/planner.h"
#include "uavfarm/v1/farm.pb.h"
#include "uavfarm/v1/gateway_config.pb.h"

namespace uavfarm::coordinator {

struct EmbeddedOptions {
  std::string run_root = "runs";  // The run lives in run_root/<spec name>/.
  // A run directory holding another spec's run is refused (coordinator/run_dir.h); with
  // `replace` its contents are deleted and the run starts afresh.
  bool replace = false;
  int workers = 0;                // Episodes computing at once; 0 = one per core.
  // Upper bound of episodes in flight. Within it the count follows what the gateway admits
  // (sim_worker/worker/in_flight_window.h); 0 = InFlightWindow::kDefaultMax.
  int max_in_flight = 0;
  // Gateway profiles. Empty = the synthetic provider under the profile name "synthetic",
  // which every role of the spec then uses.
  v1::GatewayConfig gateway;
  // Before anything runs, check that every profile the spec uses can serve (Provider::Check);
  // a failure ends the run with FAILED_PRECONDITION naming the profile and the cause.
  bool preflight = true;
  absl::Duration lease_ttl = absl::Seconds(30);
  // A spec expanding to more episodes is refused before anything is written.
  int64_t max_episodes = kDefaultMaxEpisodesPerSweep;
  FILE* progress = stderr;        // Progress bar; nullptr = quiet.
  // Polled while the sweep runs; once it returns true the run stops leasing, cancels the
  // episodes in flight, hands their leases back (a rerun starts them at once) and returns
  // with `interrupted` set. Null = never.
  std::function<bool()> interrupted;
};

struct EmbeddedResult {
  std::string sweep_id;
  std::string run_dir;
  bool synthetic = false;
  bool interrupted = false;  // Stopped by EmbeddedOptions::interrupted; no report then.
  v1::SweepStatus status;  // Final progress.
  std::string report_md;   // The report, as GetReport returns it.
};

// The spec as it will run: with no gateway profiles configured, every profile becomes
// "synthetic".
v1::SweepSpec PrepareSpec(v1::SweepSpec spec, const EmbeddedOptions& options);

// What a spec run in this process is checked against: the gateway's profiles and the
// observation renderers and loop policies linked in.
SpecContext LocalSpecContext(const v1::GatewayConfig& gateway);

absl::StatusOr<EmbeddedResult> RunEmbedded(const v1::SweepSpec& spec,
                                           const EmbeddedOptions& options);

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_EMBEDDED_H_
