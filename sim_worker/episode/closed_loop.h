// The closed-loop episode runner: the EpisodeRunner the worker's pull loop calls.
//
// Run(spec) prepares an EpisodeContext (method, prompt pack, renderer, scoring), runs the
// method's loop policy (the standard loop of Algorithm 1 unless MethodSpec.policy names
// another), and returns every IterationRecord plus one CapResult per report cap: the result at
// cap k is the code of the iteration the policy picks for k (for the standard loop the last
// iteration <= k), with the latency, cost and tokens of all iterations <= k. Because the first
// k iterations of a loop capped at K are the loop capped at k (seeds and sample keys do not
// depend on the cap), one run at the largest cap serves every smaller one.
//
// Errors (the attempt could not be done): InvalidArgument/NotFound for a spec the worker cannot
// run (unknown renderer, missing prompt file, no profile), the gateway's error when it stayed
// unreachable past LlmClientOptions::unavailable_retry or refused (RESOURCE_EXHAUSTED budget,
// FAILED_PRECONDITION replay miss), CANCELLED when `cancelled` turned true. Bad code, script
// errors and NO verdicts are results. Thread-safe: one runner may run several episodes at once.
#ifndef UAVFARM_SIM_WORKER_EPISODE_CLOSED_LOOP_H_
#define UAVFARM_SIM_WORKER_EPISODE_CLOSED_LOOP_H_

#include <memory>
#include <string>
#include <vector>

#include "grpcpp/channel.h"
#include "sim_worker/episode/llm_client.h"
#include "sim_worker/episode/loop_policy.h"
#include "sim_worker/episode/runner.h"

namespace uavfarm::episode {

struct RunnerOptions {
  LlmClientOptions llm;
  ContextOptions context;
  std::string worker_id;  // Written into each result.
};

class ClosedLoopRunner : public EpisodeRunner {
 public:
  ClosedLoopRunner(std::shared_ptr<grpc::Channel> gateway, RunnerOptions options);
  // The gateway is called in-process, without RPC (the embedded farm).
  ClosedLoopRunner(InProcessGateway gateway, RunnerOptions options);

  absl::StatusOr<v1::EpisodeResult> Run(const v1::EpisodeSpec& episode,
                                        const std::atomic<bool>& cancelled) override;

 private:
  LlmClient llm_;
  RunnerOptions options_;
};

std::unique_ptr<EpisodeRunner> MakeClosedLoopRunner(std::shared_ptr<grpc::Channel> gateway,
                                                    RunnerOptions options = {});

// The CapResults of `iterations` for `caps` (ascending, deduplicated), as Run reports them.
std::vector<v1::CapResult> CapResults(const LoopPolicy& policy, const EpisodeContext& context,
                                      const std::vector<v1::IterationRecord>& iterations,
                                      std::vector<int> caps);

}  // namespace uavfarm::episode

#endif  // UAVFARM_SIM_WORKER_EPISODE_CLOSED_LOOP_H_
