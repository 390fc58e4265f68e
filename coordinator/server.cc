#include "coordinator/server.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "base/rpc/rpc_security.h"

namespace uavfarm::coordinator {
namespace {

// The Coordinator service behind the bearer-token check: every method is checked before the
// real service sees the call, so a refused call changes nothing.
class GuardedCoordinator final : public v1::Coordinator::Service {
 public:
  GuardedCoordinator(CoordinatorService* inner, std::string token)
      : inner_(inner), guard_(std::move(token), "uavfarm-coordinator") {}

#define UAVFARM_GUARDED(Method, Request, Response)                                        \
  grpc::Status Method(grpc::ServerContext* context, const v1::Request* request,           \
                      Response* response) override {                                      \
    if (grpc::Status s = guard_.Check(*context, "/uavfarm.v1.Coordinator/" #Method); !s.ok()) \
      return s;                                                                            \
    return inner_->Method(context, request, response);                                    \
  }
  UAVFARM_GUARDED(SubmitSweep, SubmitSweepRequest, v1::SubmitSweepResponse)
  UAVFARM_GUARDED(GetSweep, GetSweepRequest, v1::SweepStatus)
  UAVFARM_GUARDED(WatchSweep, WatchSweepRequest, grpc::ServerWriter<v1::SweepStatus>)
  UAVFARM_GUARDED(CancelSweep, CancelSweepRequest, v1::CancelSweepResponse)
  UAVFARM_GUARDED(ResumeSweep, ResumeSweepRequest, v1::ResumeSweepResponse)
  UAVFARM_GUARDED(LeaseEpisodes, LeaseEpisodesRequest, v1::LeaseEpisodesResponse)
  UAVFARM_GUARDED(ReportEpisode, ReportEpisodeRequest, v1::ReportEpisodeResponse)
  UAVFARM_GUARDED(Heartbeat, HeartbeatRequest, v1::HeartbeatResponse)
  UAVFARM_GUARDED(GetReport, GetReportRequest, v1::GetReportResponse)
#undef UAVFARM_GUARDED

 private:
  CoordinatorService* inner_;
  rpc::CallGuard guard_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<CoordinatorServer>> CoordinatorServer::Start(
    const std::string& journal_path, const std::string& listen, CoordinatorOptions options) {
  rpc::RpcServerOptions rpc;
  rpc.listen = listen;
  return Start(journal_path, rpc, std::move(options));
}

absl::StatusOr<std::unique_ptr<CoordinatorServer>> CoordinatorServer::Start(
    const std::string& journal_path, const rpc::RpcServerOptions& rpc,
    CoordinatorOptions options) {
  std::unique_ptr<CoordinatorServer> server(new CoordinatorServer);
  absl::StatusOr<std::unique_ptr<Journal>> journal = Journal::Open(journal_path);
  if (!journal.ok()) return journal.status();
  server->journal_ = *std::move(journal);
  server->service_ = std::make_unique<CoordinatorService>(server->journal_.get(), options);
  // A sweep that finished while its report could not be written gets it now.
  if (absl::Status s = server->service_->FinishPending(); !s.ok()) return s;

  server->guarded_ =
      std::make_unique<GuardedCoordinator>(server->service_.get(), rpc.security.bearer_token);
  rpc::RpcServerOptions serve = rpc;
  serve.health_names.push_back("uavfarm.v1.Coordinator");
  absl::StatusOr<std::unique_ptr<rpc::RpcServer>> running =
      rpc::RpcServer::Start(serve, {server->guarded_.get()});
  if (!running.ok()) return running.status();
  server->rpc_ = *std::move(running);
  return server;
}

void CoordinatorServer::Shutdown(absl::Duration grace) {
  if (shut_down_) return;
  shut_down_ = true;
  service_->Shutdown();
  rpc_->Shutdown(grace);
}

CoordinatorServer::~CoordinatorServer() {
  if (rpc_) Shutdown(absl::ZeroDuration());
}

}  // namespace uavfarm::coordinator
