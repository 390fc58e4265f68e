// A running coordinator: journal + service + gRPC server on one address.
//
// Used by the `uavfarm-coordinator` binary, by the embedded `uavfarm run` and by tests. Start
// with port 0 to let the kernel pick a free port; address() then says which. The server also
// answers gRPC health checking and reflection (see base/rpc/rpc_server.h); with a
// bearer token every Coordinator call must carry it (UNAUTHENTICATED otherwise, logged with
// the peer). The journal stays open until the server is destroyed; closing it checkpoints the
// SQLite WAL into the journal file.
#ifndef UAVFARM_COORDINATOR_SERVER_H_
#define UAVFARM_COORDINATOR_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "base/rpc/rpc_server.h"
#include "coordinator/journal.h"
#include "coordinator/service.h"

namespace uavfarm::coordinator {

class CoordinatorServer {
 public:
  // Opens the journal at `journal_path` and serves on `listen` ("127.0.0.1:0").
  static absl::StatusOr<std::unique_ptr<CoordinatorServer>> Start(
      const std::string& journal_path, const std::string& listen, CoordinatorOptions options);
  // The same with TLS, a bearer token and a health-only port (`rpc`).
  static absl::StatusOr<std::unique_ptr<CoordinatorServer>> Start(
      const std::string& journal_path, const rpc::RpcServerOptions& rpc,
      CoordinatorOptions options);
  ~CoordinatorServer();

  const std::string& address() const { return rpc_->address(); }
  const std::string& health_address() const { return rpc_->health_address(); }
  std::shared_ptr<grpc::Channel> InProcessChannel() const { return rpc_->InProcessChannel(); }
  CoordinatorService* service() { return service_.get(); }
  Journal* journal() { return journal_.get(); }
  // Reports NOT_SERVING, ends WatchSweep streams, stops accepting calls and waits up to
  // `grace` for calls in flight (a report being committed finishes its transaction).
  void Shutdown(absl::Duration grace = absl::Seconds(2));
  void Wait() { rpc_->Wait(); }

 private:
  CoordinatorServer() = default;
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<CoordinatorService> service_;
  std::unique_ptr<grpc::Service> guarded_;  // service_ behind the bearer-token check.
  std::unique_ptr<rpc::RpcServer> rpc_;
  bool shut_down_ = false;
};

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_SERVER_H_
