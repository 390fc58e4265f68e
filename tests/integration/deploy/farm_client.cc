// deploy_farm_client: the test-side client of the deploy integration tests.
//
//   deploy_farm_client submit --coordinator ADDR --spec FILE [--clgsce DIR]   (prints sweep id)
//   deploy_farm_client wait   --coordinator ADDR --sweep ID [--timeout S]     (until done)
//   deploy_farm_client verify --journal FILE --sweep ID [--redone_by W --episodes E1,E2]
//
// submit/wait speak to the coordinator with the security flags (--auth_token_file, --tls_ca);
// verify opens a stopped coordinator's journal and checks that every episode of the sweep has
// exactly one result, all done, and that the listed episodes were finished by worker W after a
// failed attempt (an expired lease). Exit 0 on success, 1 with a one-line reason otherwise.
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/rpc/rpc_security.h"
#include "coordinator/journal.h"
#include "coordinator/spec.h"
#include "uavfarm/v1/farm.grpc.pb.h"

ABSL_FLAG(std::string, coordinator, "127.0.0.1:7411", "Coordinator address");
ABSL_FLAG(std::string, spec, "", "submit: SweepSpec textproto");
ABSL_FLAG(std::string, clgsce, "", "submit: replaces every CLGSCE suite directory");
ABSL_FLAG(std::string, sweep, "", "wait/verify: sweep id");
ABSL_FLAG(double, timeout, 60, "wait: seconds");
ABSL_FLAG(std::string, journal, "", "verify: journal file");
ABSL_FLAG(std::string, redone_by, "", "verify: worker that must have finished --episodes");
ABSL_FLAG(std::string, episodes, "", "verify: comma-separated episode ids");
ABSL_FLAG(std::string, auth_token_file, "", "Bearer token file");
ABSL_FLAG(std::string, tls_ca, "", "PEM CA of the coordinator's certificate (TLS)");

namespace {

using namespace uavfarm;  // NOLINT: a test tool.

int Fail(const std::string& message) {
  std::fprintf(stderr, "deploy_farm_client: %s\n", message.c_str());
  return 1;
}

std::unique_ptr<v1::Coordinator::Stub> Connect(std::string* error) {
  rpc::ClientSecurity security;
  absl::StatusOr<std::string> token =
      rpc::ResolveBearerToken("", absl::GetFlag(FLAGS_auth_token_file));
  if (!token.ok()) {
    *error = std::string(token.status().message());
    return nullptr;
  }
  security.bearer_token = *token;
  security.tls_ca_file = absl::GetFlag(FLAGS_tls_ca);
  auto channel = rpc::MakeChannel(absl::GetFlag(FLAGS_coordinator), security);
  if (!channel.ok()) {
    *error = std::string(channel.status().message());
    return nullptr;
  }
  return v1::Coordinator::NewStub(*channel);
}

int Submit() {
  absl::StatusOr<v1::SweepSpec> spec = coordinator::ReadSweepSpec(absl::GetFlag(FLAGS_spec));
  if (!spec.ok()) return Fail(std::string(spec.status().message()));
  if (!absl::GetFlag(FLAGS_clgsce).empty()) {
    for (v1::SuiteRef& suite : *spec->mutable_suites()) {
      if (suite.has_clgsce()) suite.mutable_clgsce()->set_directory(absl::GetFlag(FLAGS_clgsce));
    }
  }
  std::string error;
  auto stub = Connect(&error);
  if (!stub) return Fail(error);
  v1::SubmitSweepRequest req;
  *req.mutable_spec() = *spec;
  v1::SubmitSweepResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  grpc::Status s = stub->SubmitSweep(&ctx, req, &resp);
  if (!s.ok()) return Fail("SubmitSweep: " + s.error_message());
  std::printf("%s\n", resp.sweep_id().c_str());
  std::fprintf(stderr, "submitted %s: %d episodes\n", resp.sweep_id().c_str(), resp.episodes());
  return 0;
}

int Wait() {
  std::string error;
  auto stub = Connect(&error);
  if (!stub) return Fail(error);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<int64_t>(absl::GetFlag(FLAGS_timeout) * 1000));
  v1::SweepStatus status;
  while (std::chrono::steady_clock::now() < until) {
    v1::GetSweepRequest req;
    req.set_sweep_id(absl::GetFlag(FLAGS_sweep));
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    grpc::Status s = stub->GetSweep(&ctx, req, &status);
    if (s.ok() && status.state() != v1::SWEEP_RUNNING) break;
    if (!s.ok() && s.error_code() != grpc::StatusCode::UNAVAILABLE &&
        s.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
      return Fail("GetSweep: " + s.error_message());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  std::fprintf(stderr, "sweep %s: state %d, %d/%d done, %d failed, %d running\n",
               status.sweep_id().c_str(), status.state(), status.done(), status.total(),
               status.failed(), status.running());
  if (status.state() != v1::SWEEP_DONE) return Fail("sweep did not finish in time");
  if (status.failed() != 0) return Fail("sweep has failed episodes");
  return 0;
}

int Verify() {
  auto journal = coordinator::Journal::Open(absl::GetFlag(FLAGS_journal));
  if (!journal.ok()) return Fail(std::string(journal.status().message()));
  const std::string sweep = absl::GetFlag(FLAGS_sweep);
  auto episodes = (*journal)->Episodes(sweep);
  if (!episodes.ok()) return Fail(std::string(episodes.status().message()));
  auto results = (*journal)->Results(sweep);
  if (!results.ok()) return Fail(std::string(results.status().message()));
  std::set<std::string> planned;
  for (const v1::EpisodeSpec& e : *episodes) planned.insert(e.episode_id());
  std::map<std::string, int> seen;
  std::map<std::string, const v1::EpisodeResult*> by_id;
  std::map<std::string, int> per_worker;
  for (const v1::EpisodeResult& r : *results) {
    ++seen[r.episode_id()];
    by_id[r.episode_id()] = &r;
    ++per_worker[r.worker_id()];
    if (r.status() != v1::EPISODE_DONE) {
      return Fail("episode " + r.episode_id() + " is not done: " + r.failure_reason());
    }
  }
  for (const auto& [id, n] : seen) {
    if (n != 1) return Fail("episode " + id + " has " + std::to_string(n) + " results");
    if (!planned.count(id)) return Fail("result for unplanned episode " + id);
  }
  for (const std::string& id : planned) {
    if (!seen.count(id)) return Fail("episode " + id + " has no result");
  }
  std::vector<std::string> workers;
  for (const auto& [w, n] : per_worker) workers.push_back(w + "=" + std::to_string(n));
  std::printf("%zu episodes, each exactly once; by worker: %s\n", planned.size(),
              absl::StrJoin(workers, " ").c_str());
  if (!absl::GetFlag(FLAGS_episodes).empty()) {
    for (absl::string_view id : absl::StrSplit(absl::GetFlag(FLAGS_episodes), ',')) {
      auto it = by_id.find(std::string(id));
      if (it == by_id.end()) return Fail("episode " + std::string(id) + " not in the sweep");
      const v1::EpisodeResult& r = *it->second;
      if (r.worker_id() != absl::GetFlag(FLAGS_redone_by)) {
        return Fail("episode " + r.episode_id() + " was finished by " + r.worker_id() +
                    ", expected " + absl::GetFlag(FLAGS_redone_by));
      }
      // The coordinator counts the expired lease as a failed attempt before handing it out again.
      if (r.attempts() < 2) {
        return Fail("episode " + r.episode_id() + " took " + std::to_string(r.attempts()) +
                    " attempt(s); an expired lease should have counted as one");
      }
      std::printf("episode %s redone by %s (attempts %d)\n", r.episode_id().c_str(),
                  r.worker_id().c_str(), r.attempts());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = absl::ParseCommandLine(argc, argv);
  if (args.size() != 2) return Fail("usage: deploy_farm_client submit|wait|verify [flags]");
  const std::string command = args[1];
  if (command == "submit") return Submit();
  if (command == "wait") return Wait();
  if (command == "verify") return Verify();
  return Fail("unknown command " + command);
}
