// Gateway behaviour over real HTTP against the fake OpenAI-compatible server on 127.0.0.1:
// retries and their waits, provider hints, fatal errors, limits, cache, replay, budgets,
// secrecy of the API key, and both fronts (gRPC, OpenAI-style HTTP through libcurl).
#include <curl/curl.h>
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "llm_gateway/cache_key.h"
#include "llm_gateway/gateway.h"
#include "llm_gateway/log.h"
#include "llm_gateway/retry.h"
#include "llm_gateway/server.h"
#include "nlohmann/json.hpp"
#include "tests/unit/gateway/fake_openai_server.h"
#include "tests/unit/gateway/test_certs.h"
#include "uavfarm/v1/llm.grpc.pb.h"

namespace uavfarm::gateway {
namespace {

using testing::FakeOpenAiServer;
using testing::FakeStep;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kSecret[] = "sk-test-Zq81SECRETxyzzy4471";
constexpr char kKeyVar[] = "UAVFARM_GATEWAY_TEST_KEY";

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/gwh_" + std::to_string(::getpid()) + "_" + name;
}

v1::ModelProfile FakeProfile(const FakeOpenAiServer& fake, const std::string& name = "gen") {
  v1::ModelProfile p;
  p.set_name(name);
  p.set_provider("openai");
  p.set_base_url(fake.base_url());
  p.set_model("fake-model");
  p.set_api_key_env(kKeyVar);
  p.set_max_retries(3);
  p.set_backoff_initial_s(0.02);
  p.set_backoff_max_s(0.1);
  p.set_timeout_s(10);
  p.set_usd_per_mtok_input(1.0);
  p.set_usd_per_mtok_output(2.0);
  return p;
}

// Real time plus every wait the gateway asked for, which passes at once: the retry waits are
// observed exactly (what the gateway slept between which attempts) and cost no real time.
// Now() is monotone because the waits only add to it.
class RecordingClock : public Clock {
 public:
  // `requests_seen` is how many requests the provider has received so far.
  explicit RecordingClock(std::function<int()> requests_seen)
      : requests_seen_(std::move(requests_seen)) {}
  absl::Time Now() override {
    absl::MutexLock lock(&mu_);
    return absl::Now() + slept_;
  }
  void SleepFor(absl::Duration d) override {
    const int seen = requests_seen_();
    absl::MutexLock lock(&mu_);
    slept_ += d;
    waits_[seen] += d;
  }
  // The total wait after the provider had seen n requests (and before request n + 1), by n.
  std::map<int, absl::Duration> waits() {
    absl::MutexLock lock(&mu_);
    return waits_;
  }

 private:
  const std::function<int()> requests_seen_;
  absl::Mutex mu_;
  absl::Duration slept_ ABSL_GUARDED_BY(mu_);
  std::map<int, absl::Duration> waits_ ABSL_GUARDED_BY(mu_);
};

std::unique_ptr<Gateway> MakeGateway(std::vector<v1::ModelProfile> profiles,
                                     const std::string& cache_path = "",
                                     v1::CacheMode mode = v1::CACHE_READ_WRITE,
                                     Clock* clock = RealClock::Get()) {
  GatewayOptions o;
  o.clock = clock;
  for (auto& p : profiles) *o.config.add_profiles() = p;
  o.config.set_cache_path(cache_path);
  o.config.set_cache_mode(mode);
  absl::StatusOr<std::unique_ptr<Gateway>> g = Gateway::Create(std::move(o));
  EXPECT_TRUE(g.ok()) << g.status();
  return g.ok() ? *std::move(g) : nullptr;
}

v1::CompleteRequest Req(const std::string& content, const std::string& sample_key = "r0/i0",
                        const std::string& sweep = "sweep-1", const std::string& profile = "gen") {
  v1::CompleteRequest r;
  r.set_profile(profile);
  auto* system = r.add_messages();
  system->set_role("system");
  system->set_content("You write drone code.");
  auto* user = r.add_messages();
  user->set_role("user");
  user->set_content(content);
  r.set_sample_key(sample_key);
  r.set_sweep_id(sweep);
  return r;
}

const v1::ProfileStats* Row(const v1::StatsResponse& s, const std::string& profile,
                            const std::string& sweep) {
  for (const auto& row : s.profiles()) {
    if (row.profile() == profile && row.sweep_id() == sweep) return &row;
  }
  return nullptr;
}

// Every test captures the gateway log and checks that the key never shows up in it.
class GatewayHttpTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv(kKeyVar, kSecret, 1);
    SetLogSink([this](absl::string_view line) {
      absl::MutexLock lock(&mu_);
      log_.emplace_back(line);
    });
  }
  void TearDown() override {
    SetLogSink(nullptr);
    for (const std::string& line : Log()) EXPECT_THAT(line, Not(HasSubstr(kSecret)));
  }
  std::vector<std::string> Log() {
    absl::MutexLock lock(&mu_);
    return log_;
  }

  FakeOpenAiServer fake_;
  absl::Mutex mu_;
  std::vector<std::string> log_;
};

TEST_F(GatewayHttpTest, SuccessCarriesContentUsageCostAndSendsTheKey) {
  FakeStep step = FakeStep::Success("def main(): pass");
  step.prompt_tokens = 1000;
  step.completion_tokens = 500;
  step.reasoning_tokens = 120;
  fake_.Script({step});
  auto gateway = MakeGateway({FakeProfile(fake_)});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("fly up 5 m"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->content(), "def main(): pass");
  EXPECT_EQ(r->usage().prompt_tokens(), 1000);
  EXPECT_EQ(r->usage().completion_tokens(), 500);
  EXPECT_EQ(r->usage().reasoning_tokens(), 120);
  EXPECT_DOUBLE_EQ(r->cost_usd(), (1000 * 1.0 + 500 * 2.0) / 1e6);
  EXPECT_EQ(r->attempts(), 1);
  EXPECT_FALSE(r->cache_hit());
  EXPECT_EQ(r->model(), "fake-model");
  EXPECT_GT(r->latency_s(), 0);
  ASSERT_EQ(fake_.request_count(), 1);
  const testing::RecordedRequest sent = fake_.requests()[0];
  EXPECT_EQ(sent.authorization, absl::StrCat("Bearer ", kSecret));
  nlohmann::json body = nlohmann::json::parse(sent.body);
  EXPECT_EQ(body["model"], "fake-model");
  EXPECT_EQ(body["messages"][1]["content"], "fly up 5 m");
}

TEST_F(GatewayHttpTest, RetriesServerErrorsWithTheSeededJitteredBackoff) {
  v1::ModelProfile p = FakeProfile(fake_);
  p.set_backoff_initial_s(0.1);
  p.set_backoff_max_s(0.4);
  fake_.Script({FakeStep::Error(500, "boom"), FakeStep::Error(503, "busy"), FakeStep::Success()});
  RecordingClock clock([this] { return fake_.request_count(); });
  auto gateway = MakeGateway({p}, "", v1::CACHE_READ_WRITE, &clock);
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("retry me"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->attempts(), 3);
  ASSERT_EQ(fake_.request_count(), 3);
  // The waits are the ones the call's seed gives, each within its full-jitter ceiling, and
  // each comes between the failed attempt and its retry.
  Backoff expected(absl::Seconds(0.1), absl::Seconds(0.4), BackoffSeed(r->cache_key()));
  std::map<int, absl::Duration> waits;
  for (int retry = 0; retry < 2; ++retry) {
    waits[retry + 1] = expected.Next(retry, std::nullopt);
    EXPECT_LE(waits[retry + 1], absl::Milliseconds(100) * (1 << retry)) << "retry " << retry;
  }
  EXPECT_EQ(clock.waits(), waits);
  const v1::ProfileStats* row = Row(gateway->Stats({}), "gen", "sweep-1");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->retries(), 2);
  EXPECT_EQ(row->server_errors(), 2);
  EXPECT_EQ(row->failures(), 0);
}

TEST_F(GatewayHttpTest, HonoursRetryAfterBeyondTheBackoffCap) {
  fake_.Script({FakeStep::Error(429, "slow down", {{"Retry-After", "1"}}), FakeStep::Success()});
  RecordingClock clock([this] { return fake_.request_count(); });
  // Backoff cap 0.1 s.
  auto gateway = MakeGateway({FakeProfile(fake_)}, "", v1::CACHE_READ_WRITE, &clock);
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("hint"));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(fake_.request_count(), 2);
  EXPECT_EQ(clock.waits(), (std::map<int, absl::Duration>{{1, absl::Seconds(1)}}));
  EXPECT_EQ(Row(gateway->Stats({}), "gen", "sweep-1")->rate_limited(), 1);
}

TEST_F(GatewayHttpTest, ReadsTheHintOfEveryFailedAttempt) {
  // The first 429 asks for 100 ms, the second for 1.2 s (x-ratelimit-reset-requests with the
  // request budget exhausted). Reusing the first hint would retry far too early.
  fake_.Script({FakeStep::Error(429, "a", {{"x-ratelimit-remaining-requests", "0"},
                                           {"x-ratelimit-reset-requests", "100ms"}}),
                FakeStep::Error(429, "b", {{"x-ratelimit-remaining-requests", "0"},
                                           {"x-ratelimit-remaining-tokens", "90000"},
                                           {"x-ratelimit-reset-requests", "1.2s"},
                                           {"x-ratelimit-reset-tokens", "9m"}}),
                FakeStep::Success()});
  RecordingClock clock([this] { return fake_.request_count(); });
  auto gateway = MakeGateway({FakeProfile(fake_)}, "", v1::CACHE_READ_WRITE, &clock);
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("hints"));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(fake_.request_count(), 3);
  // Each hint in full (the jitter, at most 0.02 s, is below both); the tokens reset (9 min) is
  // not the exhausted budget.
  EXPECT_EQ(clock.waits(), (std::map<int, absl::Duration>{{1, absl::Milliseconds(100)},
                                                          {2, absl::Milliseconds(1200)}}));
}

TEST_F(GatewayHttpTest, HintBeyondTheDeadlineFailsAtOnceWithTheReason) {
  fake_.Script({FakeStep::Error(429, "quota", {{"Retry-After", "107"}})});
  RecordingClock clock([this] { return fake_.request_count(); });
  auto gateway = MakeGateway({FakeProfile(fake_)}, "", v1::CACHE_READ_WRITE, &clock);
  v1::CompleteRequest req = Req("long wait");
  req.set_deadline_s(2);
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(req);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(r.status().message(), HasSubstr("provider asked to wait 107"));
  EXPECT_THAT(r.status().message(), HasSubstr("HTTP 429"));
  EXPECT_TRUE(clock.waits().empty()) << "waited for a retry that could not be in time";
  EXPECT_EQ(fake_.request_count(), 1);
}

TEST_F(GatewayHttpTest, UnauthorizedIsNotRetriedAndNamesTheProfileNotTheKey) {
  FakeStep step = FakeStep::Error(401, "");
  step.echo_authorization = true;  // Like OpenAI quoting the key back.
  fake_.Script({step});
  auto gateway = MakeGateway({FakeProfile(fake_)});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("who am i"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(r.status().message(), HasSubstr("profile 'gen'"));
  EXPECT_THAT(r.status().message(), HasSubstr(kKeyVar));
  EXPECT_THAT(r.status().message(), Not(HasSubstr(kSecret)));
  EXPECT_EQ(fake_.request_count(), 1);
}

TEST_F(GatewayHttpTest, BadRequestIsNotRetriedAndCarriesTheProviderMessage) {
  FakeStep step = FakeStep::Error(400, "");
  step.echo_authorization = true;
  fake_.Script({FakeStep::Error(400, "max_tokens is too large: 999999")});
  auto gateway = MakeGateway({FakeProfile(fake_)});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("too big"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("max_tokens is too large: 999999"));
  EXPECT_EQ(fake_.request_count(), 1);
  // A provider message quoting the key is passed on with the key redacted.
  fake_.Script({step});
  r = gateway->Complete(Req("echo"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("[redacted]"));
  EXPECT_THAT(r.status().message(), Not(HasSubstr(kSecret)));
}

TEST_F(GatewayHttpTest, MalformedJsonAndResetConnectionsAreRetried) {
  fake_.Script({FakeStep::Malformed(), FakeStep::Reset(), FakeStep::Success("fine")});
  auto gateway = MakeGateway({FakeProfile(fake_)});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("flaky"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->content(), "fine");
  EXPECT_EQ(r->attempts(), 3);
  EXPECT_EQ(fake_.request_count(), 3);
  std::string retries;
  for (const std::string& line : Log()) {
    if (absl::StartsWith(line, "retry ")) retries += line + "\n";
  }
  EXPECT_THAT(retries, HasSubstr("malformed response"));
  EXPECT_THAT(retries, HasSubstr("failed:"));  // The transport error of the reset.
}

TEST_F(GatewayHttpTest, SlowAttemptTimesOutAndIsRetried) {
  v1::ModelProfile p = FakeProfile(fake_);
  p.set_attempt_timeout_s(0.3);
  fake_.Script({FakeStep::Slow(absl::Seconds(1.5)), FakeStep::Success("in time")});
  auto gateway = MakeGateway({p});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("slow"));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->attempts(), 2);
  EXPECT_EQ(r->content(), "in time");
}

TEST_F(GatewayHttpTest, GivesUpAfterMaxRetriesWithTheLastError) {
  v1::ModelProfile p = FakeProfile(fake_);
  p.set_max_retries(2);
  fake_.SetDefault(FakeStep::Error(502, "upstream gone"));
  auto gateway = MakeGateway({p});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("doomed"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(r.status().message(), HasSubstr("gave up after 3 attempts"));
  EXPECT_THAT(r.status().message(), HasSubstr("HTTP 502"));
  EXPECT_THAT(r.status().message(), HasSubstr("upstream gone"));
  EXPECT_EQ(fake_.request_count(), 3);
  EXPECT_EQ(Row(gateway->Stats({}), "gen", "sweep-1")->failures(), 1);
}

// Max requests (or reported tokens) the provider saw in any window of length `w`.
double MaxSeen(const std::vector<testing::RecordedRequest>& r, absl::Duration w, bool tokens) {
  double best = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    double sum = 0;
    for (size_t j = 0; j < r.size(); ++j) {
      if (r[j].at >= r[i].at && r[j].at < r[i].at + w) sum += tokens ? r[j].charged_tokens : 1;
    }
    best = std::max(best, sum);
  }
  return best;
}

TEST_F(GatewayHttpTest, ProviderNeverSeesMoreThanRpmOrTpmInASlidingWindow) {
  // Scaled-down limits: 6 requests and 400 tokens per 1 s window; 18 concurrent callers.
  v1::ModelProfile p = FakeProfile(fake_);
  p.set_rpm(6);
  p.set_tpm(400);
  p.set_limit_window_s(1.0);
  p.set_max_concurrency(64);
  // A whole window of burst, so that the sliding window (not the pacing, which would space
  // the 18 calls 1/6 s apart) is the limit this test pushes against.
  p.set_rpm_burst(6);
  auto gateway = MakeGateway({p}, "", v1::CACHE_OFF);
  auto run = [&](int calls, const std::string& prefix) {
    std::vector<std::thread> callers;
    std::atomic<int> ok{0};
    for (int i = 0; i < calls; ++i) {
      callers.emplace_back([&, i] {
        v1::CompleteRequest req = Req(std::string(40, 'x'), absl::StrCat(prefix, i));
        req.mutable_params()->set_max_tokens(20);
        if (gateway->Complete(req).ok()) ++ok;
      });
    }
    for (auto& t : callers) t.join();
    return ok.load();
  };
  // Warm up connections and server threads so that first-connection costs on either side do
  // not skew when the fake stamps the measured requests.
  ASSERT_EQ(run(6, "warm"), 6);
  absl::SleepFor(absl::Milliseconds(1100));
  EXPECT_EQ(run(18, "k"), 18);
  std::vector<testing::RecordedRequest> requests = fake_.requests();
  requests.erase(requests.begin(), requests.begin() + 6);
  ASSERT_EQ(requests.size(), 18u);
  // The fake stamps a request when its handler runs, which on a loaded machine can lag the
  // arrival by tens of milliseconds; a window 10% shorter must hold regardless.
  const absl::Duration w = absl::Milliseconds(900);
  EXPECT_LE(MaxSeen(requests, w, false), 6);
  EXPECT_LE(MaxSeen(requests, w, true), 400);
  // That the limiter is not idle either (admits at the earliest time the binding limit allows)
  // is asserted exactly on a manual clock in limiter_test.cc (SpreadsTheMinutesQuota...), not
  // here on real time.
}

TEST_F(GatewayHttpTest, CacheHitIsByteExactWithOriginalAccounting) {
  const std::string content = std::string("for i in range(4):\n\taw.fly(\"\xe2\x86\x91\", 5)\0end", 37);
  FakeStep step = FakeStep::Success(content);
  step.prompt_tokens = 321;
  step.completion_tokens = 123;
  fake_.Script({step});
  const std::string path = TempPath("hit.sqlite");
  std::remove(path.c_str());
  auto gateway = MakeGateway({FakeProfile(fake_)}, path);
  absl::StatusOr<v1::CompleteResponse> first = gateway->Complete(Req("square"));
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->content(), content);
  absl::StatusOr<v1::CompleteResponse> again = gateway->Complete(Req("square"));
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->cache_hit());
  EXPECT_EQ(again->attempts(), 0);
  EXPECT_EQ(again->content(), first->content());
  EXPECT_EQ(again->usage().SerializeAsString(), first->usage().SerializeAsString());
  EXPECT_EQ(again->cost_usd(), first->cost_usd());
  EXPECT_EQ(again->latency_s(), first->latency_s());
  EXPECT_EQ(again->cache_key(), first->cache_key());
  EXPECT_EQ(fake_.request_count(), 1);
  // Another repetition is an independent sample: a fresh call.
  absl::StatusOr<v1::CompleteResponse> other = gateway->Complete(Req("square", "r1/i0"));
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(other->cache_hit());
  EXPECT_EQ(fake_.request_count(), 2);
  // The cache survives a restart of the gateway.
  gateway.reset();
  auto restarted = MakeGateway({FakeProfile(fake_)}, path);
  EXPECT_EQ(restarted->Complete(Req("square"))->content(), content);
  EXPECT_EQ(fake_.request_count(), 2);
}

TEST_F(GatewayHttpTest, FinishReasonComesFromTheProviderAndSurvivesTheCache) {
  // A reasoning model that spent most of its budget thinking stops mid-code.
  FakeStep cut = FakeStep::Success("```python\naw.fly_to([0, 0, -");
  cut.completion_tokens = 500;
  cut.reasoning_tokens = 480;
  cut.finish_reason = "length";
  FakeStep silent = FakeStep::Success("YES");
  silent.finish_reason = "";  // Sent as null, as some servers do.
  fake_.Script({cut, silent});
  const std::string path = TempPath("finish.sqlite");
  std::remove(path.c_str());
  auto gateway = MakeGateway({FakeProfile(fake_)}, path);
  absl::StatusOr<v1::CompleteResponse> first = gateway->Complete(Req("long task"));
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->finish_reason(), "length");
  EXPECT_EQ(first->usage().reasoning_tokens(), 480);
  absl::StatusOr<v1::CompleteResponse> hit = gateway->Complete(Req("long task"));
  ASSERT_TRUE(hit.ok()) << hit.status();
  EXPECT_TRUE(hit->cache_hit());
  EXPECT_EQ(hit->finish_reason(), "length");
  EXPECT_EQ(hit->usage().reasoning_tokens(), 480);
  EXPECT_EQ(gateway->Complete(Req("judge"))->finish_reason(), "");
  EXPECT_EQ(gateway->Complete(Req("again", "r1/i0"))->finish_reason(), "stop");  // Default step.
  // And after a restart, from the cache file.
  gateway.reset();
  auto restarted = MakeGateway({FakeProfile(fake_)}, path);
  absl::StatusOr<v1::CompleteResponse> stored = restarted->Complete(Req("long task"));
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_TRUE(stored->cache_hit());
  EXPECT_EQ(stored->finish_reason(), "length");
  EXPECT_EQ(fake_.request_count(), 3);
}

TEST_F(GatewayHttpTest, CacheOffAlwaysCallsTheProvider) {
  auto gateway = MakeGateway({FakeProfile(fake_)}, "", v1::CACHE_OFF);
  EXPECT_EQ(gateway->Complete(Req("same"))->content(), "reply 1");
  EXPECT_EQ(gateway->Complete(Req("same"))->content(), "reply 2");
  EXPECT_EQ(*gateway->cache().Size(), 0);
}

TEST_F(GatewayHttpTest, ReplayServesAnExportedCacheAndNamesTheKeyOnAMiss) {
  const std::string exported = TempPath("export.sqlite");
  std::remove(exported.c_str());
  {
    auto recorder = MakeGateway({FakeProfile(fake_)});
    ASSERT_TRUE(recorder->Complete(Req("recorded")).ok());
    ASSERT_EQ(*recorder->cache().Export(exported), 1);
  }
  v1::ModelProfile replay = FakeProfile(fake_, "gen-replay");
  replay.set_provider("replay");
  replay.set_recorded_provider("openai");
  replay.clear_api_key_env();
  auto player = MakeGateway({replay});
  ASSERT_EQ(player->cache().Import(exported)->imported, 1);
  absl::StatusOr<v1::CompleteResponse> hit =
      player->Complete(Req("recorded", "r0/i0", "sweep-1", "gen-replay"));
  ASSERT_TRUE(hit.ok()) << hit.status();
  EXPECT_TRUE(hit->cache_hit());
  EXPECT_EQ(hit->content(), "reply 1");
  EXPECT_EQ(hit->finish_reason(), "stop");  // What the recording saw.

  v1::CompleteRequest miss = Req("never asked", "r0/i0", "sweep-1", "gen-replay");
  absl::StatusOr<v1::CompleteResponse> r = player->Complete(miss);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  const std::string key = CacheKey(replay, miss, EffectiveParams(miss, replay));
  EXPECT_THAT(r.status().message(), HasSubstr(key));
  EXPECT_EQ(fake_.request_count(), 1);  // Replay never reaches the provider.
}

TEST_F(GatewayHttpTest, BudgetFailsClosedBeforeTheCallThatWouldExceedIt) {
  // $1 and $2 per million tokens; max_tokens 1000 -> each call is estimated at just over
  // $0.002 and charged about $0.0004 (20 completion tokens).
  auto gateway = MakeGateway({FakeProfile(fake_)});
  auto req = [](int i, const std::string& sweep) {
    v1::CompleteRequest r = Req("budget", absl::StrCat("k", i), sweep);
    r.mutable_params()->set_max_tokens(1000);
    r.set_sweep_budget_usd(0.0025);
    return r;
  };
  int ok = 0;
  absl::Status refused;
  for (int i = 0; i < 40 && refused.ok(); ++i) {
    absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(req(i, "tight"));
    if (r.ok()) {
      ++ok;
    } else {
      refused = r.status();
    }
  }
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(refused.message(), HasSubstr("sweep 'tight'"));
  EXPECT_GE(ok, 1);
  EXPECT_EQ(fake_.request_count(), ok);  // The refused call never went out.
  const v1::ProfileStats* row = Row(gateway->Stats({}), "gen", "tight");
  ASSERT_NE(row, nullptr);
  EXPECT_LE(row->cost_usd(), 0.0025);
  EXPECT_EQ(row->budget_rejections(), 1);
  EXPECT_DOUBLE_EQ(row->budget_usd(), 0.0025);
  // Cache hits spend nothing, so recorded calls still replay.
  EXPECT_TRUE(gateway->Complete(req(0, "tight")).ok());
  // Other sweeps have their own budgets.
  EXPECT_TRUE(gateway->Complete(req(100, "roomy")).ok());
}

TEST_F(GatewayHttpTest, UnknownProfileAndBadRequestsGetClearErrors) {
  auto gateway = MakeGateway({FakeProfile(fake_)});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("x", "k", "s", "nope"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(r.status().message(), HasSubstr("'nope'"));
  EXPECT_THAT(r.status().message(), HasSubstr("gen"));
  v1::CompleteRequest bad = Req("x");
  bad.mutable_messages(0)->set_role("robot");
  EXPECT_THAT(gateway->Complete(bad).status().message(), HasSubstr("messages[0].role"));
  bad = Req("x");
  bad.mutable_params()->set_temperature(7);
  EXPECT_EQ(gateway->Complete(bad).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(fake_.request_count(), 0);
}

TEST_F(GatewayHttpTest, ProfileWithAMissingKeyFailsItsCallsNamingTheVariable) {
  v1::ModelProfile missing = FakeProfile(fake_, "nokey");
  missing.set_api_key_env("UAVFARM_GATEWAY_TEST_UNSET_KEY");
  ::unsetenv("UAVFARM_GATEWAY_TEST_UNSET_KEY");
  auto gateway = MakeGateway({FakeProfile(fake_), missing});
  ASSERT_NE(gateway, nullptr);
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("x", "k", "s", "nokey"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(r.status().message(), HasSubstr("UAVFARM_GATEWAY_TEST_UNSET_KEY"));
  EXPECT_TRUE(gateway->Complete(Req("x")).ok());  // The other profile still serves.
  EXPECT_EQ(fake_.request_count(), 1);
}

TEST_F(GatewayHttpTest, CheckProfileNamesWhatKeepsAProfileFromServingAndSendsNoCompletion) {
  v1::ModelProfile missing = FakeProfile(fake_, "nokey");
  missing.set_api_key_env("UAVFARM_GATEWAY_TEST_UNSET_KEY");
  ::unsetenv("UAVFARM_GATEWAY_TEST_UNSET_KEY");
  auto gateway = MakeGateway({FakeProfile(fake_), missing});
  ASSERT_NE(gateway, nullptr);
  const absl::Time deadline = absl::Now() + absl::Seconds(10);
  // This fake has no model listing (404): the endpoint answered, so the profile passes.
  EXPECT_TRUE(gateway->CheckProfile("gen", deadline).ok());
  const absl::Status nokey = gateway->CheckProfile("nokey", deadline);
  EXPECT_EQ(nokey.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(nokey.message(), HasSubstr("UAVFARM_GATEWAY_TEST_UNSET_KEY"));
  const absl::Status unknown = gateway->CheckProfile("nope", deadline);
  EXPECT_EQ(unknown.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.message(), HasSubstr("configured: gen, nokey"));
  EXPECT_EQ(fake_.request_count(), 0);
}

TEST_F(GatewayHttpTest, AReplySaysHowLongItsCallQueuedForTheLimiterAndACacheHitDidNot) {
  v1::ModelProfile one = FakeProfile(fake_);
  one.set_max_concurrency(1);
  auto gateway = MakeGateway({one});
  ASSERT_NE(gateway, nullptr);
  fake_.SetDefault(FakeStep::Slow(absl::Milliseconds(300)));
  // Two calls at once: whichever is admitted second waits for the only slot.
  absl::StatusOr<v1::CompleteResponse> a, b;
  std::thread first([&] { a = gateway->Complete(Req("a")); });
  std::thread second([&] { b = gateway->Complete(Req("b")); });
  first.join();
  second.join();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_GE(std::max(a->queued_s(), b->queued_s()), 0.2);
  EXPECT_LT(std::min(a->queued_s(), b->queued_s()), std::max(a->queued_s(), b->queued_s()));
  absl::StatusOr<v1::CompleteResponse> hit = gateway->Complete(Req("b"));
  ASSERT_TRUE(hit.ok());
  EXPECT_TRUE(hit->cache_hit());
  EXPECT_EQ(hit->queued_s(), 0) << "the wait belonged to the first call, not to the reply";
}

// ---- Fronts ----

struct HttpResult {
  long status = 0;
  std::string body;
};

HttpResult Curl(const std::string& url, const std::string& body = "",
                const std::vector<std::string>& headers = {}, const std::string& ca_file = "") {
  HttpResult result;
  CURL* curl = curl_easy_init();
  curl_slist* list = nullptr;
  for (const std::string& h : headers) list = curl_slist_append(list, h.c_str());
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  if (!body.empty()) curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, list);
  curl_easy_setopt(curl, CURLOPT_TIMEOUT, 20L);
  if (!ca_file.empty()) curl_easy_setopt(curl, CURLOPT_CAINFO, ca_file.c_str());
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION,
                   +[](char* d, size_t s, size_t n, void* u) {
                     static_cast<std::string*>(u)->append(d, s * n);
                     return s * n;
                   });
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &result.body);
  if (curl_easy_perform(curl) == CURLE_OK) {
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &result.status);
  }
  curl_slist_free_all(list);
  curl_easy_cleanup(curl);
  return result;
}

std::unique_ptr<GatewayServer> StartServer(FakeOpenAiServer& fake, const std::string& token,
                                           const std::string& cert = "",
                                           const std::string& key = "") {
  GatewayServerOptions o;
  *o.gateway.config.add_profiles() = FakeProfile(fake);
  o.bearer_token = token;
  o.tls_cert_file = cert;
  o.tls_key_file = key;
  absl::StatusOr<std::unique_ptr<GatewayServer>> server = GatewayServer::Start(std::move(o));
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

constexpr char kChatBody[] = R"({
  "model": "gen",
  "messages": [{"role": "system", "content": "You write drone code."},
               {"role": "user", "content": "take off"}],
  "temperature": 0.5,
  "max_tokens": 64
})";

TEST_F(GatewayHttpTest, HttpFrontAnswersPlainOpenAiJsonFromLibcurl) {
  auto server = StartServer(fake_, "");
  ASSERT_NE(server, nullptr);
  const std::string base = absl::StrCat("http://127.0.0.1:", server->http_port());
  HttpResult r = Curl(base + "/v1/chat/completions", kChatBody,
                      {"Content-Type: application/json", "X-Uavfarm-Sweep-Id: http-sweep",
                       "X-Uavfarm-Sample-Key: s1"});
  ASSERT_EQ(r.status, 200) << r.body;
  nlohmann::json reply = nlohmann::json::parse(r.body);
  EXPECT_EQ(reply["object"], "chat.completion");
  EXPECT_EQ(reply["choices"][0]["message"]["role"], "assistant");
  EXPECT_EQ(reply["choices"][0]["message"]["content"], "reply 1");
  EXPECT_EQ(reply["choices"][0]["finish_reason"], "stop");
  EXPECT_GT(reply["usage"]["prompt_tokens"].get<int>(), 0);
  EXPECT_EQ(reply["usage"]["total_tokens"].get<int>(),
            reply["usage"]["prompt_tokens"].get<int>() +
                reply["usage"]["completion_tokens"].get<int>());
  // Sampling parameters reach the provider.
  nlohmann::json sent = nlohmann::json::parse(fake_.requests().at(0).body);
  EXPECT_EQ(sent["temperature"], 0.5);
  EXPECT_EQ(sent["max_tokens"], 64);
  // The same request is a cache hit through the same path.
  r = Curl(base + "/v1/chat/completions", kChatBody,
           {"X-Uavfarm-Sweep-Id: http-sweep", "X-Uavfarm-Sample-Key: s1"});
  EXPECT_EQ(nlohmann::json::parse(r.body)["uavfarm"]["cache_hit"], true);
  EXPECT_EQ(fake_.request_count(), 1);
  // Accounting is shared with the gRPC side.
  EXPECT_EQ(Row(server->gateway().Stats({}), "gen", "http-sweep")->calls(), 2);

  HttpResult models = Curl(base + "/v1/models");
  ASSERT_EQ(models.status, 200);
  EXPECT_EQ(nlohmann::json::parse(models.body)["data"][0]["id"], "gen");
  EXPECT_EQ(Curl(base + "/healthz").status, 200);
  HttpResult metrics = Curl(base + "/metrics");
  EXPECT_THAT(metrics.body,
              HasSubstr("uavfarm_gateway_calls_total{profile=\"gen\",sweep=\"http-sweep\"} 2"));
  EXPECT_THAT(metrics.body, HasSubstr("# TYPE uavfarm_gateway_cache_hits_total counter"));

  HttpResult stream = Curl(base + "/v1/chat/completions",
                           R"({"model":"gen","stream":true,"messages":[{"role":"user","content":"s"}]})");
  EXPECT_EQ(stream.status, 200);
  EXPECT_THAT(stream.body, HasSubstr("chat.completion.chunk"));
  EXPECT_THAT(stream.body, HasSubstr("data: [DONE]"));

  HttpResult unknown = Curl(base + "/v1/chat/completions",
                            R"({"model":"nope","messages":[{"role":"user","content":"s"}]})");
  EXPECT_EQ(unknown.status, 404);
  EXPECT_THAT(nlohmann::json::parse(unknown.body)["error"]["message"].get<std::string>(),
              HasSubstr("'nope'"));
  EXPECT_EQ(Curl(base + "/v1/chat/completions", "{not json").status, 400);
  for (const auto& body : {unknown.body, metrics.body, models.body}) {
    EXPECT_THAT(body, Not(HasSubstr(kSecret)));
  }
}

TEST_F(GatewayHttpTest, HttpFrontReturnsTheProvidersFinishReason) {
  FakeStep cut = FakeStep::Success("aw.fly_to([0, 0, -");
  cut.finish_reason = "length";
  fake_.Script({cut});
  auto server = StartServer(fake_, "");
  ASSERT_NE(server, nullptr);
  const std::string url = absl::StrCat("http://127.0.0.1:", server->http_port(),
                                       "/v1/chat/completions");
  HttpResult r = Curl(url, kChatBody, {"X-Uavfarm-Sample-Key: cut"});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(nlohmann::json::parse(r.body)["choices"][0]["finish_reason"], "length");
  // The streamed form of the same (now cached) completion ends with the same reason.
  const std::string streamed = R"({"model": "gen", "stream": true,
    "messages": [{"role": "system", "content": "You write drone code."},
                 {"role": "user", "content": "take off"}],
    "temperature": 0.5, "max_tokens": 64})";
  HttpResult s = Curl(url, streamed, {"X-Uavfarm-Sample-Key: cut"});
  ASSERT_EQ(s.status, 200) << s.body;
  EXPECT_THAT(s.body, HasSubstr(R"("finish_reason":"length")"));
  EXPECT_EQ(fake_.request_count(), 1);
  // A complete reply still says "stop".
  r = Curl(url, kChatBody, {"X-Uavfarm-Sample-Key: whole"});
  EXPECT_EQ(nlohmann::json::parse(r.body)["choices"][0]["finish_reason"], "stop");
}

TEST_F(GatewayHttpTest, BearerTokenGuardsBothFronts) {
  auto server = StartServer(fake_, "farm-token-1");
  ASSERT_NE(server, nullptr);
  const std::string base = absl::StrCat("http://127.0.0.1:", server->http_port());
  EXPECT_EQ(Curl(base + "/v1/chat/completions", kChatBody).status, 401);
  EXPECT_EQ(Curl(base + "/v1/chat/completions", kChatBody, {"Authorization: Bearer wrong"}).status,
            401);
  EXPECT_EQ(Curl(base + "/metrics").status, 401);
  EXPECT_EQ(Curl(base + "/healthz").status, 200);  // Probes need no token.
  EXPECT_EQ(
      Curl(base + "/v1/chat/completions", kChatBody, {"Authorization: Bearer farm-token-1"}).status,
      200);

  auto stub = v1::LlmGateway::NewStub(
      grpc::CreateChannel(server->grpc_target(), grpc::InsecureChannelCredentials()));
  v1::CompleteResponse response;
  {
    grpc::ClientContext context;
    EXPECT_EQ(stub->Complete(&context, Req("grpc"), &response).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  grpc::ClientContext context;
  context.AddMetadata("authorization", "Bearer farm-token-1");
  grpc::Status status = stub->Complete(&context, Req("grpc"), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(fake_.request_count(), 2);
}

TEST_F(GatewayHttpTest, GrpcServiceEndToEnd) {
  fake_.Script({FakeStep::Error(429, "wait", {{"retry-after-ms", "50"}}), FakeStep::Success("ok")});
  auto server = StartServer(fake_, "");
  ASSERT_NE(server, nullptr);
  auto stub = v1::LlmGateway::NewStub(
      grpc::CreateChannel(server->grpc_target(), grpc::InsecureChannelCredentials()));
  v1::CompleteResponse response;
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    grpc::Status status = stub->Complete(&context, Req("over grpc"), &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  EXPECT_EQ(response.content(), "ok");
  EXPECT_EQ(response.attempts(), 2);
  {
    grpc::ClientContext context;
    v1::CompleteResponse missing;
    grpc::Status status = stub->Complete(&context, Req("x", "k", "s", "nope"), &missing);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  }
  grpc::ClientContext context;
  v1::StatsRequest sreq;
  sreq.set_sweep_id("sweep-1");
  v1::StatsResponse stats;
  ASSERT_TRUE(stub->Stats(&context, sreq, &stats).ok());
  ASSERT_EQ(stats.profiles_size(), 1);
  const v1::ProfileStats& row = stats.profiles(0);
  EXPECT_EQ(row.calls(), 1);
  EXPECT_EQ(row.rate_limited(), 1);
  EXPECT_EQ(row.retries(), 1);
  EXPECT_EQ(row.concurrency_limit(), 8);  // Halved from 16 by the 429.
  EXPECT_GT(row.prompt_tokens(), 0);
  EXPECT_THAT(stats.DebugString(), Not(HasSubstr(kSecret)));
}

TEST_F(GatewayHttpTest, TlsOnBothFronts) {
  testing::PemPair pem = testing::MakeSelfSignedCertificate();
  const std::string cert = TempPath("cert.pem"), key = TempPath("key.pem");
  std::ofstream(cert) << pem.cert;
  std::ofstream(key) << pem.key;
  auto server = StartServer(fake_, "", cert, key);
  ASSERT_NE(server, nullptr);
  HttpResult r = Curl(absl::StrCat("https://127.0.0.1:", server->http_port(), "/v1/chat/completions"),
                      kChatBody, {}, cert);
  EXPECT_EQ(r.status, 200) << r.body;
  // Plain HTTP to the TLS port does not get an answer.
  EXPECT_NE(Curl(absl::StrCat("http://127.0.0.1:", server->http_port(), "/healthz")).status, 200);

  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = pem.cert;
  auto stub = v1::LlmGateway::NewStub(
      grpc::CreateChannel(server->grpc_target(), grpc::SslCredentials(ssl)));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  v1::CompleteResponse response;
  grpc::Status status = stub->Complete(&context, Req("tls"), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
}

TEST_F(GatewayHttpTest, KeyNeverAppearsInLogsErrorsOrResponses) {
  FakeStep echo400 = FakeStep::Error(400, "");
  echo400.echo_authorization = true;
  FakeStep echo500 = FakeStep::Error(500, "");
  echo500.echo_authorization = true;
  FakeStep echo401 = FakeStep::Error(401, "");
  echo401.echo_authorization = true;
  fake_.Script({echo400, echo500, FakeStep::Success(), echo401});
  auto server = StartServer(fake_, "");
  ASSERT_NE(server, nullptr);
  std::vector<std::string> seen;
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<v1::CompleteResponse> r = server->gateway().Complete(Req(absl::StrCat("q", i)));
    seen.push_back(r.ok() ? r->DebugString() : std::string(r.status().message()));
  }
  seen.push_back(server->gateway().PrometheusMetrics());
  seen.push_back(server->gateway().Stats({}).DebugString());
  seen.push_back(Curl(absl::StrCat("http://127.0.0.1:", server->http_port(), "/v1/chat/completions"),
                      kChatBody).body);
  for (const std::string& text : seen) EXPECT_THAT(text, Not(HasSubstr(kSecret)));
  // The fake did get the key and did echo it, so the checks above are not vacuous.
  ASSERT_GE(fake_.request_count(), 3);
  EXPECT_THAT(fake_.requests()[0].authorization, HasSubstr(kSecret));
  EXPECT_FALSE(Log().empty());
}

// ---- Retries that do not multiply, and keys quoted back in part ----

struct HttpResultWithHeaders {
  long status = 0;
  std::string body;
  std::map<std::string, std::string> headers;  // Lower-cased names.
};

HttpResultWithHeaders CurlWithHeaders(const std::string& url, const std::string& body,
                                      const std::vector<std::string>& headers) {
  HttpResultWithHeaders result;
  CURL* curl = curl_easy_init();
  curl_slist* list = nullptr;
  for (const std::string& h : headers) list = curl_slist_append(list, h.c_str());
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, list);
  curl_easy_setopt(curl, CURLOPT_TIMEOUT, 30L);
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION,
                   +[](char* d, size_t s, size_t n, void* u) {
                     static_cast<std::string*>(u)->append(d, s * n);
                     return s * n;
                   });
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &result.body);
  curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION,
                   +[](char* d, size_t s, size_t n, void* u) {
                     const std::string line(d, s * n);
                     const size_t colon = line.find(':');
                     if (colon != std::string::npos) {
                       std::string name = line.substr(0, colon);
                       std::transform(name.begin(), name.end(), name.begin(), ::tolower);
                       std::string value = line.substr(colon + 1);
                       while (!value.empty() && (value.front() == ' ')) value.erase(0, 1);
                       while (!value.empty() && (value.back() == '\r' || value.back() == '\n')) {
                         value.pop_back();
                       }
                       (*static_cast<std::map<std::string, std::string>*>(u))[name] = value;
                     }
                     return s * n;
                   });
  curl_easy_setopt(curl, CURLOPT_HEADERDATA, &result.headers);
  if (curl_easy_perform(curl) == CURLE_OK) {
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &result.status);
  }
  curl_slist_free_all(list);
  curl_easy_cleanup(curl);
  return result;
}

std::string ChatUrl(const GatewayServer& server) {
  return absl::StrCat("http://127.0.0.1:", server.http_port(), "/v1/chat/completions");
}

// The first run of kMinRedactedRun characters of `key` that occurs in `text`, or "".
std::string LeakedRun(const std::string& text, const std::string& key) {
  for (size_t i = 0; i + kMinRedactedRun <= key.size(); ++i) {
    const std::string run = key.substr(i, kMinRedactedRun);
    if (absl::StrContains(text, run)) return run;
  }
  return "";
}

TEST_F(GatewayHttpTest, HungUpstreamIsCutByTheDefaultAttemptTimeoutAndRetried) {
  v1::ModelProfile p = FakeProfile(fake_);
  p.set_timeout_s(1.2);  // attempt_timeout_s unset: half of it, 0.6 s.
  fake_.SetDefault(FakeStep::Slow(absl::Seconds(2)));
  auto gateway = MakeGateway({p});
  absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req("hang"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kDeadlineExceeded) << r.status();
  EXPECT_THAT(r.status().message(), HasSubstr("no response from"));
  // The first attempt was cut and retried; the second ran into the call's deadline.
  EXPECT_EQ(fake_.arrivals(), 2);
  std::string retries;
  for (const std::string& line : Log()) {
    if (absl::StartsWith(line, "retry ")) retries += line + "\n";
  }
  EXPECT_THAT(retries, HasSubstr("attempt=1"));
  EXPECT_THAT(retries, HasSubstr("no response from"));
}

TEST_F(GatewayHttpTest, TheSdksTimeoutHeaderIsTheCallersDeadline) {
  fake_.SetDefault(FakeStep::Slow(absl::Seconds(3)));
  auto server = StartServer(fake_, "");  // timeout_s 10: attempts of 5 s.
  ASSERT_NE(server, nullptr);
  const absl::Time start = absl::Now();
  HttpResultWithHeaders r = CurlWithHeaders(
      ChatUrl(*server), kChatBody, {"Content-Type: application/json", "x-stainless-timeout: 1"});
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(900));
  ASSERT_EQ(r.status, 504) << r.body;
  const std::string message = nlohmann::json::parse(r.body)["error"]["message"];
  EXPECT_THAT(message, HasSubstr("deadline"));
  EXPECT_THAT(message, HasSubstr("x-stainless-timeout 1s"));
  EXPECT_EQ(r.headers["x-should-retry"], "false");
  // Only one attempt fits in the caller's second.
  EXPECT_EQ(fake_.arrivals(), 1);
}

TEST_F(GatewayHttpTest, FinalErrorsTellTheSdkNotToRetryAndPassOnTheProvidersHint) {
  fake_.SetDefault(FakeStep::Error(429, "slow down", {{"retry-after-ms", "50"}}));
  auto server = StartServer(fake_, "");  // max_retries 3.
  ASSERT_NE(server, nullptr);
  HttpResultWithHeaders limited =
      CurlWithHeaders(ChatUrl(*server), kChatBody, {"Content-Type: application/json"});
  EXPECT_EQ(limited.status, 503) << limited.body;
  EXPECT_THAT(limited.body, HasSubstr("gave up after 4 attempts"));
  EXPECT_EQ(limited.headers["x-should-retry"], "false");
  EXPECT_EQ(limited.headers["retry-after"], "1");  // Whole seconds, rounded up.
  EXPECT_EQ(limited.headers["retry-after-ms"], "50");
  EXPECT_EQ(fake_.arrivals(), 4);

  fake_.SetDefault(FakeStep::Error(502, "upstream gone"));
  HttpResultWithHeaders gone =
      CurlWithHeaders(ChatUrl(*server), kChatBody, {"Content-Type: application/json"});
  EXPECT_EQ(gone.status, 503) << gone.body;
  EXPECT_EQ(gone.headers["x-should-retry"], "false");
  EXPECT_EQ(gone.headers.count("retry-after"), 0) << "the provider gave no hint";
  EXPECT_EQ(fake_.arrivals(), 8);
}

TEST_F(GatewayHttpTest, NoPartOfTheKeyInAPlainTextErrorBodyReachesTheCallerOrTheLog) {
  const std::string key = kSecret;
  // The key starts just before the 300-character cut, and a body quoting only a slice of it.
  const std::string near_cut = std::string(290, '.') + key + " was rejected";
  const std::string slice = "proxy: token " + key.substr(5, 20) + " unknown";
  auto server = StartServer(fake_, "");
  ASSERT_NE(server, nullptr);
  std::vector<std::string> seen;
  for (const std::string& body : {near_cut, slice}) {
    fake_.SetDefault(FakeStep::Raw(500, body));
    HttpResultWithHeaders r =
        CurlWithHeaders(ChatUrl(*server), kChatBody, {"Content-Type: application/json"});
    EXPECT_EQ(r.status, 503) << r.body;
    EXPECT_THAT(r.body, HasSubstr("[redacted]"));
    seen.push_back(r.body);
    absl::StatusOr<v1::CompleteResponse> direct = server->gateway().Complete(Req(body));
    ASSERT_FALSE(direct.ok());
    seen.push_back(std::string(direct.status().message()));
  }
  EXPECT_THAT(seen[0], HasSubstr(std::string(100, '.'))) << "the body's text is passed on";
  for (const std::string& line : Log()) seen.push_back(line);
  for (const std::string& text : seen) EXPECT_EQ(LeakedRun(text, key), "") << text;
}

TEST(RedactSecret, RedactsEveryRunOfEightOrMoreCharactersOfTheKey) {
  const std::string key = "sk-proj-ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  EXPECT_EQ(RedactSecret("key " + key + " end", key), "key [redacted] end");
  EXPECT_EQ(RedactSecret("got " + key.substr(10, 20) + ".", key), "got [redacted].");
  EXPECT_EQ(RedactSecret("got " + key.substr(10, 8) + ".", key), "got [redacted].");
  // Seven characters of the key are ordinary text.
  EXPECT_EQ(RedactSecret("got " + key.substr(10, 7) + ".", key), "got " + key.substr(10, 7) + ".");
  // Two slices from different places of the key, side by side, become one marker.
  EXPECT_EQ(RedactSecret(key.substr(30, 9) + key.substr(2, 12) + "!", key), "[redacted]!");
  EXPECT_EQ(RedactSecret("a " + key.substr(0, 9) + " b " + key.substr(20, 9), key),
            "a [redacted] b [redacted]");
  // A key shorter than the run length is redacted where it occurs whole.
  EXPECT_EQ(RedactSecret("x abc123 abc12", "abc123"), "x [redacted] abc12");
  EXPECT_EQ(RedactSecret("anything", ""), "anything");
  EXPECT_EQ(RedactSecret("", key), "");
}

}  // namespace
}  // namespace uavfarm::gateway
