// Security, health checking and reflection of the farm's gRPC servers, against a real
// coordinator on loopback: the bearer token on every Coordinator call, TLS and mutual TLS,
// health on the main and the health-only port, reflection, and the flag/secret helpers.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "absl/flags/flag.h"
#include <unistd.h>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "base/rpc/env_flags.h"
#include "base/rpc/rpc_security.h"
#include "base/rpc/rpc_server.h"
#include "coordinator/server.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "uavfarm/v1/farm.grpc.pb.h"

ABSL_FLAG(int, deploy_test_port, 7, "A flag the environment tests set");
ABSL_FLAG(std::string, deploy_test_name, "default", "A flag the environment tests set");

namespace uavfarm::rpc {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kToken[] = "s3cret-farm-token-0123456789";
constexpr char kWrongToken[] = "guessed-token-9876543210";

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

std::string FreshJournal(const std::string& name) {
  const std::string path = TempPath(name + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

class RpcSecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: ctest runs each test of this suite as its own process, in parallel.
    certs_ = new std::string(TempPath(absl::StrCat("deploy-certs-", getpid())));
    const std::string cmd = absl::StrCat(UAVFARM_SOURCE_DIR,
                                         "/tests/integration/deploy/make-test-certs.sh ", *certs_);
    have_certs_ = std::system(cmd.c_str()) == 0;
  }
  static std::string Cert(const std::string& name) { return *certs_ + "/" + name; }

  std::unique_ptr<coordinator::CoordinatorServer> StartCoordinator(RpcServerOptions rpc) {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    journal_ = FreshJournal(name);
    auto server = coordinator::CoordinatorServer::Start(journal_, rpc, {});
    EXPECT_TRUE(server.ok()) << server.status();
    return server.ok() ? *std::move(server) : nullptr;
  }

  static grpc::Status GetSweep(const std::shared_ptr<grpc::Channel>& channel) {
    auto stub = v1::Coordinator::NewStub(channel);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    v1::GetSweepRequest req;
    req.set_sweep_id("no-such-sweep");
    v1::SweepStatus resp;
    return stub->GetSweep(&ctx, req, &resp);
  }

  static std::shared_ptr<grpc::Channel> Channel(const std::string& target, ClientSecurity s) {
    auto channel = MakeChannel(target, s);
    EXPECT_TRUE(channel.ok()) << channel.status();
    return *channel;
  }

  static std::string* certs_;
  static bool have_certs_;
  std::string journal_;
};
std::string* RpcSecurityTest::certs_ = nullptr;
bool RpcSecurityTest::have_certs_ = false;

TEST_F(RpcSecurityTest, EveryCoordinatorCallNeedsTheToken) {
  RpcServerOptions rpc;
  rpc.security.bearer_token = kToken;
  auto server = StartCoordinator(rpc);
  ASSERT_NE(server, nullptr);

  ClientSecurity none;
  ClientSecurity wrong;
  wrong.bearer_token = kWrongToken;
  ClientSecurity right;
  right.bearer_token = kToken;

  ::testing::internal::CaptureStderr();
  const grpc::Status anonymous = GetSweep(Channel(server->address(), none));
  const grpc::Status guessed = GetSweep(Channel(server->address(), wrong));
  // A refused SubmitSweep must not journal anything.
  auto stub = v1::Coordinator::NewStub(Channel(server->address(), wrong));
  grpc::ClientContext ctx;
  v1::SubmitSweepRequest submit;
  submit.mutable_spec()->set_name("intruder");
  v1::SubmitSweepResponse submitted;
  const grpc::Status submit_status = stub->SubmitSweep(&ctx, submit, &submitted);
  const std::string log = ::testing::internal::GetCapturedStderr();

  EXPECT_EQ(anonymous.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(guessed.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(submit_status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(server->journal()->ListSweeps()->empty());
  // With the right token the call reaches the service (which then says the sweep is unknown).
  EXPECT_EQ(GetSweep(Channel(server->address(), right)).error_code(),
            grpc::StatusCode::NOT_FOUND);

  EXPECT_THAT(log, HasSubstr("refused /uavfarm.v1.Coordinator/GetSweep from ipv4:127.0.0.1:"));
  EXPECT_THAT(log, HasSubstr("no bearer token"));
  EXPECT_THAT(log, HasSubstr("wrong bearer token"));
  EXPECT_THAT(log, HasSubstr("refused /uavfarm.v1.Coordinator/SubmitSweep"));
  EXPECT_THAT(log, Not(HasSubstr(kToken)));
  EXPECT_THAT(log, Not(HasSubstr(kWrongToken)));
  EXPECT_THAT(guessed.error_message(), Not(HasSubstr(kToken)));
}

TEST_F(RpcSecurityTest, WithoutATokenTheServerIsOpen) {
  auto server = StartCoordinator({});
  ASSERT_NE(server, nullptr);
  ClientSecurity with_token;
  with_token.bearer_token = kToken;  // Sent but not needed.
  EXPECT_EQ(GetSweep(Channel(server->address(), {})).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(GetSweep(Channel(server->address(), with_token)).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(RpcSecurityTest, TlsServerRefusesPlaintextAndUntrustedClients) {
  if (!have_certs_) GTEST_SKIP() << "openssl not available to make test certificates";
  RpcServerOptions rpc;
  rpc.security.tls_cert_file = Cert("server.crt");
  rpc.security.tls_key_file = Cert("server.key");
  rpc.security.bearer_token = kToken;
  auto server = StartCoordinator(rpc);
  ASSERT_NE(server, nullptr);

  ClientSecurity plaintext;
  plaintext.bearer_token = kToken;
  EXPECT_EQ(GetSweep(Channel(server->address(), plaintext)).error_code(),
            grpc::StatusCode::UNAVAILABLE);

  ClientSecurity untrusting;
  untrusting.bearer_token = kToken;
  untrusting.tls_ca_file = Cert("other-ca.crt");
  EXPECT_EQ(GetSweep(Channel(server->address(), untrusting)).error_code(),
            grpc::StatusCode::UNAVAILABLE);

  ClientSecurity trusted;
  trusted.bearer_token = kToken;
  trusted.tls_ca_file = Cert("ca.crt");
  EXPECT_EQ(GetSweep(Channel(server->address(), trusted)).error_code(),
            grpc::StatusCode::NOT_FOUND);

  // TLS does not replace the token.
  ClientSecurity tls_no_token;
  tls_no_token.tls_ca_file = Cert("ca.crt");
  EXPECT_EQ(GetSweep(Channel(server->address(), tls_no_token)).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(RpcSecurityTest, MutualTlsRequiresAClientCertificateFromTheFarmCa) {
  if (!have_certs_) GTEST_SKIP() << "openssl not available to make test certificates";
  RpcServerOptions rpc;
  rpc.security.tls_cert_file = Cert("server.crt");
  rpc.security.tls_key_file = Cert("server.key");
  rpc.security.tls_client_ca_file = Cert("ca.crt");
  auto server = StartCoordinator(rpc);
  ASSERT_NE(server, nullptr);

  ClientSecurity no_cert;
  no_cert.tls_ca_file = Cert("ca.crt");
  EXPECT_EQ(GetSweep(Channel(server->address(), no_cert)).error_code(),
            grpc::StatusCode::UNAVAILABLE);

  ClientSecurity with_cert = no_cert;
  with_cert.tls_cert_file = Cert("client.crt");
  with_cert.tls_key_file = Cert("client.key");
  EXPECT_EQ(GetSweep(Channel(server->address(), with_cert)).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(RpcSecurityTest, HealthOnBothPortsAndReflectionOnTheMainPort) {
  RpcServerOptions rpc;
  rpc.security.bearer_token = kToken;
  rpc.health_listen = "127.0.0.1:0";
  auto server = StartCoordinator(rpc);
  ASSERT_NE(server, nullptr);
  ASSERT_FALSE(server->health_address().empty());
  ASSERT_NE(server->health_address(), server->address());

  // Probes send no token: health and reflection answer without one.
  auto main_port = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
  auto health_port =
      grpc::CreateChannel(server->health_address(), grpc::InsecureChannelCredentials());
  const absl::Duration t = absl::Seconds(5);
  EXPECT_EQ(CheckHealth(main_port, "", t), HealthState::kServing);
  EXPECT_EQ(CheckHealth(main_port, "uavfarm.v1.Coordinator", t), HealthState::kServing);
  EXPECT_EQ(CheckHealth(health_port, "", t), HealthState::kServing);
  EXPECT_EQ(CheckHealth(health_port, "uavfarm.v1.Coordinator", t), HealthState::kServing);
  EXPECT_EQ(CheckHealth(health_port, "uavfarm.v1.NoSuchService", t),
            HealthState::kUnknownService);

  std::string detail;
  const std::vector<std::string> services = ListServicesByReflection(main_port, t, &detail);
  EXPECT_THAT(services, Contains("uavfarm.v1.Coordinator")) << detail;
  EXPECT_THAT(services, Contains("grpc.health.v1.Health"));
  // The health-only port exposes no farm service.
  EXPECT_THAT(ListServicesByReflection(health_port, t), Not(Contains("uavfarm.v1.Coordinator")));
  EXPECT_EQ(GetSweep(health_port).error_code(), grpc::StatusCode::UNIMPLEMENTED);

  // Shutdown reports NOT_SERVING before it stops accepting calls; afterwards nothing answers.
  const std::string health_address = server->health_address();
  server->Shutdown(absl::Seconds(1));
  EXPECT_EQ(CheckHealth(grpc::CreateChannel(health_address, grpc::InsecureChannelCredentials()),
                        "", absl::Seconds(1)),
            HealthState::kUnreachable);
}

TEST_F(RpcSecurityTest, RpcServerReportsNotServingOnBothPorts) {
  RpcServerOptions rpc;
  rpc.health_listen = "127.0.0.1:0";
  rpc.health_names = {"uavfarm.v1.SimWorker"};
  auto server = RpcServer::Start(rpc, {});
  ASSERT_TRUE(server.ok()) << server.status();
  auto health_port =
      grpc::CreateChannel((*server)->health_address(), grpc::InsecureChannelCredentials());
  auto main_port = grpc::CreateChannel((*server)->address(), grpc::InsecureChannelCredentials());
  EXPECT_EQ(CheckHealth(health_port, "uavfarm.v1.SimWorker", absl::Seconds(5)),
            HealthState::kServing);
  (*server)->SetServing(false);
  EXPECT_EQ(CheckHealth(health_port, "", absl::Seconds(5)), HealthState::kNotServing);
  EXPECT_EQ(CheckHealth(health_port, "uavfarm.v1.SimWorker", absl::Seconds(5)),
            HealthState::kNotServing);
  EXPECT_EQ(CheckHealth(main_port, "", absl::Seconds(5)), HealthState::kNotServing);
}

TEST_F(RpcSecurityTest, BadSecurityConfigurationIsAClearError) {
  ServerSecurity half;
  half.tls_cert_file = "/nonexistent/server.crt";
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> creds = MakeServerCredentials(half);
  ASSERT_FALSE(creds.ok());
  EXPECT_THAT(creds.status().message(), HasSubstr("--tls_key"));

  ServerSecurity missing;
  missing.tls_cert_file = "/nonexistent/server.crt";
  missing.tls_key_file = "/nonexistent/server.key";
  creds = MakeServerCredentials(missing);
  ASSERT_FALSE(creds.ok());
  EXPECT_THAT(creds.status().message(), HasSubstr("/nonexistent/server.crt"));

  const std::string not_pem = TempPath("not.pem");
  std::ofstream(not_pem) << "hello\n";
  ClientSecurity client;
  client.tls_ca_file = not_pem;
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = MakeChannel("127.0.0.1:1", client);
  ASSERT_FALSE(channel.ok());
  EXPECT_THAT(channel.status().message(), HasSubstr("no PEM block"));

  RpcServerOptions taken;
  taken.listen = "256.0.0.1:1";
  EXPECT_THAT(RpcServer::Start(taken, {}).status().message(), HasSubstr("256.0.0.1:1"));
}

TEST_F(RpcSecurityTest, TokensComeFromAFileOrANamedVariableNeverEmpty) {
  const std::string file = TempPath("token");
  std::ofstream(file) << "  " << kToken << "\n";
  EXPECT_EQ(*ResolveBearerToken("", file), kToken);
  EXPECT_EQ(*ResolveBearerToken("", ""), "");

  const std::string empty = TempPath("empty-token");
  std::ofstream(empty) << "\n";
  absl::StatusOr<std::string> t = ResolveBearerToken("", empty);
  ASSERT_FALSE(t.ok());
  EXPECT_THAT(t.status().message(), HasSubstr("is empty"));

  setenv("UAVFARM_DEPLOY_TEST_TOKEN", kToken, 1);
  EXPECT_EQ(*ResolveBearerToken("UAVFARM_DEPLOY_TEST_TOKEN", ""), kToken);
  t = ResolveBearerToken("UAVFARM_DEPLOY_TEST_UNSET", "");
  ASSERT_FALSE(t.ok());
  EXPECT_THAT(t.status().message(), HasSubstr("UAVFARM_DEPLOY_TEST_UNSET"));
  EXPECT_FALSE(ResolveBearerToken("UAVFARM_DEPLOY_TEST_TOKEN", file).ok());
  EXPECT_THAT(ResolveBearerToken("", TempPath("absent")).status().message(), HasSubstr("absent"));
}

TEST(EnvFlagsTest, EnvironmentSetsFlagsAndBadValuesNameTheVariable) {
  setenv("UAVFARM_DEPLOY_TEST_PORT", "7411", 1);
  setenv("UAVFARM_DEPLOY_TEST_NAME", "from-env", 1);
  std::vector<std::string> applied;
  ASSERT_TRUE(ApplyEnvironmentToFlags("UAVFARM_", &applied).ok());
  EXPECT_EQ(absl::GetFlag(FLAGS_deploy_test_port), 7411);
  EXPECT_EQ(absl::GetFlag(FLAGS_deploy_test_name), "from-env");
  EXPECT_THAT(applied, Contains("UAVFARM_DEPLOY_TEST_PORT"));

  setenv("UAVFARM_DEPLOY_TEST_PORT", "seventy", 1);
  absl::Status s = ApplyEnvironmentToFlags("UAVFARM_");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("UAVFARM_DEPLOY_TEST_PORT"));
  EXPECT_THAT(s.message(), HasSubstr("--deploy_test_port"));
  unsetenv("UAVFARM_DEPLOY_TEST_PORT");
  unsetenv("UAVFARM_DEPLOY_TEST_NAME");
}

}  // namespace
}  // namespace uavfarm::rpc
