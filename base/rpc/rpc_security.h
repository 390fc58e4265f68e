// Transport security between the farm's services: optional TLS (server certificate, optional
// client CA for mutual TLS) and a shared bearer token carried on every call.
//
// Contract:
// - A server built from ServerSecurity speaks TLS iff a certificate and key are given; with a
//   client CA it also requires and verifies a client certificate. Half a pair is an error.
// - A channel built from ClientSecurity sends "authorization: Bearer <token>" on every call
//   (also over plaintext: inside a private network the token alone is the access control).
// - CallGuard checks that header in constant time per call; a refusal is UNAUTHENTICATED and
//   logs one line naming the method and the peer, never the expected or offered token.
// Used by the coordinator, the worker (both its server and its clients) and the tests.
#ifndef UAVFARM_BASE_RPC_RPC_SECURITY_H_
#define UAVFARM_BASE_RPC_RPC_SECURITY_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "grpcpp/channel.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_context.h"
#include "grpcpp/support/channel_arguments.h"

namespace uavfarm::rpc {

struct ServerSecurity {
  std::string bearer_token;        // Required on every farm call when non-empty.
  std::string tls_cert_file;       // PEM certificate (chain); TLS when set together with the key.
  std::string tls_key_file;        // PEM private key of tls_cert_file.
  std::string tls_client_ca_file;  // PEM CA: clients must present a certificate it signed.
};

struct ClientSecurity {
  std::string bearer_token;     // Sent on every call when non-empty.
  bool tls = false;             // Speak TLS (implied by tls_ca_file or a client certificate).
  std::string tls_ca_file;      // PEM roots that verify the server; empty = system roots.
  std::string tls_cert_file;    // Client certificate, for servers that require one.
  std::string tls_key_file;     // Its private key.
  std::string tls_server_name;  // Verify the server under this name instead of the target host.
};

// The whole file, or NotFound naming `what` and the path.
absl::StatusOr<std::string> ReadPemFile(const std::string& path, absl::string_view what);

// A secret stored in a file (Kubernetes secret mount, compose secret): surrounding whitespace
// stripped; an empty file is an error, so a missing secret cannot silently disable auth.
absl::StatusOr<std::string> ReadSecretFile(const std::string& path, absl::string_view what);

// The bearer token from exactly one of an environment variable *name* or a file; neither gives
// "" (no token). `flag_prefix` names the flags in errors ("--auth_token").
absl::StatusOr<std::string> ResolveBearerToken(const std::string& env_name,
                                               const std::string& file,
                                               absl::string_view flag_prefix = "--auth_token");

bool TlsEnabled(const ServerSecurity& security);
bool TlsEnabled(const ClientSecurity& security);

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerSecurity& security);

// A channel to `target` with the security applied (TLS credentials, token on every call).
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(
    const std::string& target, const ClientSecurity& security,
    grpc::ChannelArguments args = grpc::ChannelArguments());

// Checks the bearer token of calls to one service.
class CallGuard {
 public:
  // `server_name` prefixes the refusal log line ("uavfarm-coordinator"). Empty token = open.
  CallGuard(std::string bearer_token, std::string server_name);

  // OK, or UNAUTHENTICATED (logged with `method` and the peer address).
  grpc::Status Check(const grpc::ServerContext& context, absl::string_view method) const;

  bool open() const { return token_.empty(); }

 private:
  const std::string token_;
  const std::string server_name_;
};

}  // namespace uavfarm::rpc

#endif  // UAVFARM_BASE_RPC_RPC_SECURITY_H_
