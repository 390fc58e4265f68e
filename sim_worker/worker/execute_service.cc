#include "sim_worker/worker/execute_service.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/rpc/status.h"
#include "scoring/match.h"
#include "sim_worker/episode/flight.h"
#include "sim_worker/observe/render.h"
#include "sim_worker/script/extract.h"

namespace uavfarm::worker {

absl::StatusOr<v1::ExecuteResponse> Execute(const v1::ExecuteRequest& request) {
  const std::string format =
      request.observation_format().empty() ? "semantic/published" : request.observation_format();
  const observe::ObservationRenderer* renderer = observe::FindRenderer(format);
  if (renderer == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation_format: unknown format '", format, "' (known: ",
                     absl::StrJoin(observe::RendererNames(), ", "), ")"));
  }
  v1::ScoringSpec scoring_spec;
  scoring_spec.set_preset(request.scoring_preset());
  absl::StatusOr<scoring::Preset> preset = scoring::ResolveScoring(scoring_spec);
  if (!preset.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("scoring_preset: ", preset.status().message()));
  }

  v1::ExecuteResponse response;
  absl::StatusOr<script::ExtractedCode> code = script::ExtractCode(request.code());
  if (!code.ok()) {
    response.set_extraction_error(std::string(code.status().message()));
    return response;
  }
  absl::StatusOr<v1::Trace> trace =
      episode::FlyScript(code->code, request.task(), request.sim(), request.limits());
  if (!trace.ok()) return trace.status();
  response.set_observation(observe::RenderTrace(*renderer, *trace, request.task()));
  episode::FlightScore score =
      episode::ScoreTrace(*trace, request.task(), *preset, scoring::Matcher::kPositional);
  for (v1::DetectedAction& a : score.actions) *response.add_actions() = std::move(a);
  if (request.task().ground_truth_size() > 0) {
    response.set_completeness(score.match.completeness);
    response.set_success(score.match.success);
  }
  *response.mutable_trace() = *std::move(trace);
  return response;
}

grpc::Status ExecuteService::Execute(grpc::ServerContext*, const v1::ExecuteRequest* request,
                                     v1::ExecuteResponse* response) {
  absl::StatusOr<v1::ExecuteResponse> r = worker::Execute(*request);
  if (!r.ok()) return rpc::ToGrpcStatus(r.status());
  *response = *std::move(r);
  return grpc::Status::OK;
}

}  // namespace uavfarm::worker
