// RpcServer: how every farm service serves gRPC — its own services plus gRPC health checking
// (grpc.health.v1.Health) and server reflection on the main port, and optionally a second,
// plaintext port that serves only health checking (for kubelet and Docker probes, which can
// send neither TLS nor a token).
//
// Contract: Start() returns once both ports accept calls and report SERVING, overall ("") and
// for each name in `health_names`. Shutdown() first reports NOT_SERVING (so readiness probes
// take the instance out of rotation), then stops accepting calls, lets calls in flight finish
// for up to `grace` and cancels the rest. The token of RpcServerOptions::security is *not*
// checked here: each service checks it (CallGuard); health and reflection answer without one.
#ifndef UAVFARM_BASE_RPC_RPC_SERVER_H_
#define UAVFARM_BASE_RPC_RPC_SERVER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "base/rpc/rpc_security.h"
#include "grpcpp/channel.h"
#include "grpcpp/server.h"

namespace uavfarm::rpc {

struct RpcServerOptions {
  std::string listen = "127.0.0.1:0";    // host:port; port 0 = let the kernel pick.
  ServerSecurity security;               // TLS of the main port (the token is per service).
  std::string health_listen;             // Plaintext health-only host:port; "" = none.
  std::vector<std::string> health_names; // Service names reported besides "" (overall).
  int max_message_bytes = 64 << 20;
};

class RpcServer {
 public:
  // `services` must outlive the server.
  static absl::StatusOr<std::unique_ptr<RpcServer>> Start(
      const RpcServerOptions& options, const std::vector<grpc::Service*>& services);
  ~RpcServer();
  RpcServer(const RpcServer&) = delete;
  RpcServer& operator=(const RpcServer&) = delete;

  // "host:port" with the bound port ("0.0.0.0" stays as given).
  const std::string& address() const { return address_; }
  const std::string& health_address() const { return health_address_; }
  // A channel to this server inside the process (no sockets), for clients in the same process.
  std::shared_ptr<grpc::Channel> InProcessChannel() const;

  void SetServing(bool serving);
  void Shutdown(absl::Duration grace);
  void Wait() { server_->Wait(); }

 private:
  RpcServer() = default;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<grpc::Server> health_server_;
  std::vector<std::string> health_names_;
  std::string address_;
  std::string health_address_;
  bool shut_down_ = false;
};

// Process-wide setup every farm server needs before its builder runs: the default health
// checking service and the reflection plugin. Idempotent; Start() calls it.
void EnableHealthAndReflection();

enum class HealthState { kServing, kNotServing, kUnknownService, kUnreachable };
const char* HealthStateName(HealthState state);

// One grpc.health.v1.Health/Check call of `service` ("" = overall). `detail` gets the gRPC
// error of an unreachable server.
HealthState CheckHealth(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                        absl::Duration timeout, std::string* detail = nullptr);

// The service names grpc.reflection.v1alpha lists on `channel` (empty with `detail` on error).
std::vector<std::string> ListServicesByReflection(const std::shared_ptr<grpc::Channel>& channel,
                                                  absl::Duration timeout,
                                                  std::string* detail = nullptr);

}  // namespace uavfarm::rpc

#endif  // UAVFARM_BASE_RPC_RPC_SERVER_H_
