#include "base/rpc/rpc_security.h"

#include <cstdlib>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "base/file.h"
#include "base/log.h"
#include "base/secret.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/client_interceptor.h"

namespace uavfarm::rpc {
namespace {

constexpr absl::string_view kScheme = "bearer ";

// Adds the bearer token to the initial metadata of every call made on a channel.
class BearerInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit BearerInterceptor(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({"authorization", *header_});
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class BearerInterceptorFactory final
    : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerInterceptorFactory(const std::string& token)
      : header_(absl::StrCat("Bearer ", token)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new BearerInterceptor(&header_);
  }

 private:
  const std::string header_;  // Lives as long as the channel that owns the factory.
};

}  // namespace

absl::StatusOr<std::string> ReadPemFile(const std::string& path, absl::string_view what) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return absl::NotFoundError(absl::StrCat("cannot read ", what, " '", path, "'"));
  if (text->find("-----BEGIN") == std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " '", path, "' holds no PEM block (-----BEGIN ...)"));
  }
  return text;
}

absl::StatusOr<std::string> ReadSecretFile(const std::string& path, absl::string_view what) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return absl::NotFoundError(absl::StrCat("cannot read ", what, " '", path, "'"));
  std::string secret(absl::StripAsciiWhitespace(*text));
  if (secret.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(what, " '", path, "' is empty"));
  }
  return secret;
}

absl::StatusOr<std::string> ResolveBearerToken(const std::string& env_name,
                                               const std::string& file,
                                               absl::string_view flag_prefix) {
  if (!env_name.empty() && !file.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("set at most one of ", flag_prefix, "_env and ", flag_prefix, "_file"));
  }
  if (!file.empty()) return ReadSecretFile(file, absl::StrCat(flag_prefix, "_file"));
  if (env_name.empty()) return std::string();
  const char* value = std::getenv(env_name.c_str());
  std::string token(absl::StripAsciiWhitespace(value == nullptr ? "" : value));
  if (token.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        flag_prefix, "_env: environment variable ", env_name, " is not set or empty"));
  }
  return token;
}

bool TlsEnabled(const ServerSecurity& s) {
  return !s.tls_cert_file.empty() || !s.tls_key_file.empty() || !s.tls_client_ca_file.empty();
}

bool TlsEnabled(const ClientSecurity& s) {
  return s.tls || !s.tls_ca_file.empty() || !s.tls_cert_file.empty() ||
         !s.tls_key_file.empty() || !s.tls_server_name.empty();
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerSecurity& security) {
  if (!TlsEnabled(security)) return grpc::InsecureServerCredentials();
  if (security.tls_cert_file.empty() || security.tls_key_file.empty()) {
    return absl::InvalidArgumentError(
        "TLS needs both a server certificate (--tls_cert) and its key (--tls_key)");
  }
  absl::StatusOr<std::string> cert = ReadPemFile(security.tls_cert_file, "TLS certificate");
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPemFile(security.tls_key_file, "TLS key");
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  if (!security.tls_client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadPemFile(security.tls_client_ca_file, "TLS client CA");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const std::string& target,
                                                           const ClientSecurity& security,
                                                           grpc::ChannelArguments args) {
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (TlsEnabled(security)) {
    if (security.tls_cert_file.empty() != security.tls_key_file.empty()) {
      return absl::InvalidArgumentError(
          "a TLS client certificate needs its key and the key its certificate");
    }
    grpc::SslCredentialsOptions ssl;
    if (!security.tls_ca_file.empty()) {
      absl::StatusOr<std::string> ca = ReadPemFile(security.tls_ca_file, "TLS CA");
      if (!ca.ok()) return ca.status();
      ssl.pem_root_certs = *ca;
    }
    if (!security.tls_cert_file.empty()) {
      absl::StatusOr<std::string> cert =
          ReadPemFile(security.tls_cert_file, "TLS client certificate");
      if (!cert.ok()) return cert.status();
      absl::StatusOr<std::string> key = ReadPemFile(security.tls_key_file, "TLS client key");
      if (!key.ok()) return key.status();
      ssl.pem_cert_chain = *cert;
      ssl.pem_private_key = *key;
    }
    if (!security.tls_server_name.empty()) args.SetSslTargetNameOverride(security.tls_server_name);
    credentials = grpc::SslCredentials(ssl);
  }
  if (security.bearer_token.empty()) return grpc::CreateCustomChannel(target, credentials, args);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> factories;
  factories.push_back(std::make_unique<BearerInterceptorFactory>(security.bearer_token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(target, credentials, args,
                                                                  std::move(factories));
}

CallGuard::CallGuard(std::string bearer_token, std::string server_name)
    : token_(std::move(bearer_token)), server_name_(std::move(server_name)) {}

grpc::Status CallGuard::Check(const grpc::ServerContext& context, absl::string_view method) const {
  if (token_.empty()) return grpc::Status::OK;
  const auto& metadata = context.client_metadata();
  auto it = metadata.find("authorization");
  const char* problem = "no bearer token";
  if (it != metadata.end()) {
    const absl::string_view header(it->second.data(), it->second.size());
    if (header.size() >= kScheme.size() &&
        absl::EqualsIgnoreCase(header.substr(0, kScheme.size()), kScheme)) {
      if (base::SecretEquals(header.substr(kScheme.size()), token_)) return grpc::Status::OK;
      problem = "wrong bearer token";
    } else {
      problem = "authorization metadata is not 'Bearer <token>'";
    }
  }
  base::LogWarning(server_name_,
                   absl::StrCat("refused ", method, " from ", context.peer(), ": ", problem));
  return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                      absl::StrCat(problem, " (send metadata authorization: Bearer <token>)"));
}

}  // namespace uavfarm::rpc
