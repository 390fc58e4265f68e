#include "llm_gateway/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/file.h"
#include "base/rpc/status.h"
#include "llm_gateway/auth.h"
#include "llm_gateway/retry.h"
#include "uavfarm/v1/llm.grpc.pb.h"

namespace uavfarm::gateway {
namespace {

class LlmGatewayService final : public v1::LlmGateway::Service {
 public:
  LlmGatewayService(Gateway* gateway, std::string token)
      : gateway_(gateway), token_(std::move(token)) {}

  grpc::Status Complete(grpc::ServerContext* context, const v1::CompleteRequest* request,
                        v1::CompleteResponse* response) override {
    if (grpc::Status s = Authorize(*context); !s.ok()) return s;
    absl::Time deadline = absl::FromChrono(context->deadline());
    // A cancelled RPC (the client gave up or went away) is dropped from the queue or aborted.
    const std::function<bool()> cancelled = [context] { return context->IsCancelled(); };
    absl::StatusOr<v1::CompleteResponse> reply =
        gateway_->Complete(*request, deadline, /*stream=*/nullptr, cancelled);
    if (!reply.ok()) {
      // The gateway has retried the provider already (or the error is not worth retrying), so
      // its answer is final: a client that retried it, as it would an unreachable gateway,
      // would multiply the provider attempts. Only a shutting-down gateway (CANCELLED) leaves
      // the client's own policy alone — the call may succeed against its restart.
      // A full admission queue is the exception: it is transient, and says when to come back.
      if (reply.status().code() != absl::StatusCode::kCancelled &&
          !IsAdmissionQueueFull(reply.status())) {
        context->AddTrailingMetadata(std::string(kShouldRetryMetadata), "false");
      }
      if (std::optional<absl::Duration> wait = RetryAfterOf(reply.status())) {
        context->AddTrailingMetadata(
            std::string(kRetryAfterMsMetadata),
            std::to_string(absl::ToInt64Milliseconds(absl::Ceil(*wait, absl::Milliseconds(1)))));
      }
      return rpc::ToGrpcStatus(reply.status());
    }
    *response = *std::move(reply);
    return grpc::Status::OK;
  }

  grpc::Status CheckProfiles(grpc::ServerContext* context,
                             const v1::CheckProfilesRequest* request,
                             v1::CheckProfilesResponse* response) override {
    if (grpc::Status s = Authorize(*context); !s.ok()) return s;
    const absl::Time deadline = std::min(absl::FromChrono(context->deadline()),
                                         absl::Now() + absl::Seconds(30));
    for (const std::string& name : request->profiles()) {
      const absl::Status s = gateway_->CheckProfile(name, deadline);
      v1::ProfileCheck* check = response->add_checks();
      check->set_profile(name);
      check->set_code(static_cast<int32_t>(s.code()));
      check->set_error(std::string(s.message()));
    }
    return grpc::Status::OK;
  }

  grpc::Status Stats(grpc::ServerContext* context, const v1::StatsRequest* request,
                     v1::StatsResponse* response) override {
    if (grpc::Status s = Authorize(*context); !s.ok()) return s;
    *response = gateway_->Stats(*request);
    return grpc::Status::OK;
  }

 private:
  grpc::Status Authorize(const grpc::ServerContext& context) const {
    if (token_.empty()) return grpc::Status::OK;
    const auto& metadata = context.client_metadata();
    auto it = metadata.find("authorization");
    if (it != metadata.end() &&
        BearerMatches(absl::string_view(it->second.data(), it->second.size()), token_)) {
      return grpc::Status::OK;
    }
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "missing or wrong bearer token (metadata authorization: Bearer <token>)");
  }

  Gateway* gateway_;
  const std::string token_;
};

absl::StatusOr<std::string> ReadFile(const std::string& path, absl::string_view what) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return absl::NotFoundError(absl::StrCat("cannot read ", what, " '", path, "'"));
  return text;
}

}  // namespace

std::unique_ptr<grpc::Service> MakeLlmGatewayService(Gateway* gateway, std::string bearer_token) {
  return std::make_unique<LlmGatewayService>(gateway, std::move(bearer_token));
}

absl::StatusOr<std::unique_ptr<GatewayServer>> GatewayServer::Start(
    GatewayServerOptions options) {
  std::unique_ptr<GatewayServer> server(new GatewayServer);
  absl::StatusOr<std::unique_ptr<Gateway>> gateway = Gateway::Create(std::move(options.gateway));
  if (!gateway.ok()) return gateway.status();
  server->gateway_ = *std::move(gateway);
  const bool tls = !options.tls_cert_file.empty() || !options.tls_key_file.empty();
  if (tls && (options.tls_cert_file.empty() || options.tls_key_file.empty())) {
    return absl::InvalidArgumentError("TLS needs both a certificate file and a key file");
  }

  if (!options.grpc_address.empty()) {
    std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
    if (tls) {
      absl::StatusOr<std::string> cert = ReadFile(options.tls_cert_file, "TLS certificate");
      if (!cert.ok()) return cert.status();
      absl::StatusOr<std::string> key = ReadFile(options.tls_key_file, "TLS key");
      if (!key.ok()) return key.status();
      grpc::SslServerCredentialsOptions ssl;
      ssl.pem_key_cert_pairs.push_back({*key, *cert});
      credentials = grpc::SslServerCredentials(ssl);
    }
    server->service_ = MakeLlmGatewayService(server->gateway_.get(), options.bearer_token);
    // gRPC health checking and server reflection, as on every farm service.
    grpc::EnableDefaultHealthCheckService(true);
    grpc::reflection::InitProtoReflectionServerBuilderPlugin();
    grpc::ServerBuilder builder;
    builder.AddListeningPort(options.grpc_address, credentials, &server->grpc_port_);
    builder.RegisterService(server->service_.get());
    // Calls wait on the provider for seconds; with the default of two idle pollers the server
    // created and ended a thread for almost every call under load.
    builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 64);
    server->grpc_server_ = builder.BuildAndStart();
    if (!server->grpc_server_ || server->grpc_port_ == 0) {
      return absl::UnavailableError(
          absl::StrCat("gRPC front: cannot listen on ", options.grpc_address));
    }
    const size_t colon = options.grpc_address.rfind(':');
    server->grpc_host_ = options.grpc_address.substr(0, colon);
    server->grpc_server_->GetHealthCheckService()->SetServingStatus("uavfarm.v1.LlmGateway", true);
  }
  if (!options.health_address.empty()) {
    grpc::EnableDefaultHealthCheckService(true);
    grpc::reflection::InitProtoReflectionServerBuilderPlugin();  // Makes it a sync server.
    grpc::ServerBuilder builder;
    builder.AddListeningPort(options.health_address, grpc::InsecureServerCredentials(),
                             &server->health_port_);
    server->health_server_ = builder.BuildAndStart();
    if (!server->health_server_ || server->health_port_ == 0) {
      return absl::UnavailableError(
          absl::StrCat("health port: cannot listen on ", options.health_address));
    }
    server->health_server_->GetHealthCheckService()->SetServingStatus("uavfarm.v1.LlmGateway",
                                                                      true);
  }
  if (options.http_enabled) {
    HttpFrontOptions http;
    http.host = options.http_host;
    http.port = options.http_port;
    http.bearer_token = options.bearer_token;
    http.tls_cert_file = options.tls_cert_file;
    http.tls_key_file = options.tls_key_file;
    absl::StatusOr<std::unique_ptr<HttpFront>> front =
        HttpFront::Start(server->gateway_.get(), std::move(http));
    if (!front.ok()) return front.status();
    server->http_ = *std::move(front);
  }
  return server;
}

std::string GatewayServer::grpc_target() const {
  std::string host = grpc_host_;
  if (host.empty() || host == "0.0.0.0" || host == "[::]") host = "127.0.0.1";
  return absl::StrCat(host, ":", grpc_port_);
}

GatewayServer::~GatewayServer() { Stop(); }

void GatewayServer::Stop() {
  if (stopped_) return;
  stopped_ = true;
  for (grpc::Server* s : {grpc_server_.get(), health_server_.get()}) {
    if (s != nullptr && s->GetHealthCheckService() != nullptr) {
      s->GetHealthCheckService()->SetServingStatus(false);
    }
  }
  if (gateway_) gateway_->Shutdown();
  if (http_) http_->Stop();
  if (grpc_server_) {
    grpc_server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    grpc_server_->Wait();
  }
  if (health_server_) {
    health_server_->Shutdown(std::chrono::system_clock::now());
    health_server_->Wait();
  }
}

}  // namespace uavfarm::gateway
