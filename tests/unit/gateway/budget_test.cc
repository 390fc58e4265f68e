// Sweep budgets as hard caps, against the fake OpenAI-compatible server on 127.0.0.1:
// concurrent calls without max_tokens never overshoot and refused calls never reach the
// provider, spend survives a restart on the same cache file, and the HTTP front answers a
// refusal in a way OpenAI clients do not retry.
#include <curl/curl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "llm_gateway/accounting.h"
#include "llm_gateway/cache.h"
#include "llm_gateway/gateway.h"
#include "llm_gateway/http_front.h"
#include "llm_gateway/log.h"
#include "nlohmann/json.hpp"
#include "tests/unit/gateway/fake_openai_server.h"

namespace uavfarm::gateway {
namespace {

using testing::FakeOpenAiServer;
using testing::FakeStep;
using ::testing::HasSubstr;

constexpr char kKeyVar[] = "UAVFARM_GATEWAY_BUDGET_TEST_KEY";

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/gwb_" + std::to_string(::getpid()) + "_" + name;
}

// $1 in, $2 out per million tokens; a reply without max_tokens may run to 4000 tokens, so a
// call's worst case is a little over $0.008.
v1::ModelProfile Profile(const FakeOpenAiServer& fake) {
  v1::ModelProfile p;
  p.set_name("gen");
  p.set_provider("openai");
  p.set_base_url(fake.base_url());
  p.set_model("fake-model");
  p.set_api_key_env(kKeyVar);
  p.set_max_retries(-1);
  p.set_timeout_s(30);
  p.set_usd_per_mtok_input(1.0);
  p.set_usd_per_mtok_output(2.0);
  p.set_max_completion_tokens(4000);
  p.set_max_concurrency(200);
  return p;
}

std::unique_ptr<Gateway> MakeGateway(const v1::ModelProfile& profile,
                                     const std::string& cache_path = "") {
  GatewayOptions o;
  *o.config.add_profiles() = profile;
  o.config.set_cache_path(cache_path);
  absl::StatusOr<std::unique_ptr<Gateway>> g = Gateway::Create(std::move(o));
  EXPECT_TRUE(g.ok()) << g.status();
  return g.ok() ? *std::move(g) : nullptr;
}

v1::CompleteRequest Req(const std::string& sample_key, const std::string& sweep,
                        double budget_usd) {
  v1::CompleteRequest r;
  r.set_profile("gen");
  auto* user = r.add_messages();
  user->set_role("user");
  user->set_content("write the mission");
  r.set_sample_key(sample_key);
  r.set_sweep_id(sweep);
  r.set_sweep_budget_usd(budget_usd);
  return r;
}

// A reply that uses all of the completion the profile allows: the case a budget must survive.
FakeStep LongestReply(absl::Duration delay) {
  FakeStep s = FakeStep::Slow(delay);
  s.completion_tokens = 4000;
  return s;
}

class BudgetTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    ::setenv(kKeyVar, "sk-budget-test", 1);
    SetLogSink([](absl::string_view) {});  // Hundreds of refusals would bury the test output.
  }
  void TearDown() override { SetLogSink(nullptr); }
  FakeOpenAiServer fake_;
};

struct Outcome {
  int ok = 0;
  int refused = 0;
  int other = 0;
  double spent = 0;
  std::string refusal;
};

Outcome RunConcurrently(Gateway& gateway, int calls, const std::string& sweep, double budget) {
  std::vector<absl::StatusOr<v1::CompleteResponse>> results(calls,
                                                            absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int i = 0; i < calls; ++i) {
    threads.emplace_back([&, i] {
      results[i] = gateway.Complete(Req(absl::StrCat("k", i), sweep, budget));
    });
  }
  for (std::thread& t : threads) t.join();
  Outcome out;
  for (const auto& r : results) {
    if (r.ok()) {
      ++out.ok;
      out.spent += r->cost_usd();
    } else if (IsBudgetExhausted(r.status())) {
      ++out.refused;
      out.refusal = std::string(r.status().message());
    } else {
      ++out.other;
      ADD_FAILURE() << r.status();
    }
  }
  return out;
}

TEST_P(BudgetTest, ConcurrentCallsWithoutMaxTokensNeverSpendMoreThanTheBudget) {
  const int calls = GetParam();
  fake_.SetDefault(LongestReply(absl::Milliseconds(20)));
  auto gateway = MakeGateway(Profile(fake_));
  ASSERT_NE(gateway, nullptr);
  const double budget = 0.05;  // Six worst cases.
  Outcome out = RunConcurrently(*gateway, calls, "tight", budget);
  EXPECT_LE(out.spent, budget);
  EXPECT_GE(out.ok, 5);  // Calls that fit once the others settle wait rather than fail.
  EXPECT_EQ(out.ok + out.refused, calls);
  EXPECT_EQ(fake_.request_count(), out.ok);  // Refused calls never went out.
  EXPECT_THAT(out.refusal, HasSubstr("budget exhausted"));
  EXPECT_THAT(out.refusal, HasSubstr("$0.050000 budget"));
  const v1::StatsResponse stats = gateway->Stats({});
  ASSERT_EQ(stats.profiles_size(), 1);
  EXPECT_LE(stats.profiles(0).cost_usd(), budget);
  EXPECT_EQ(stats.profiles(0).budget_rejections(), out.refused);
}

INSTANTIATE_TEST_SUITE_P(Concurrency, BudgetTest, ::testing::Values(10, 100));

TEST_F(BudgetTest, CallsThatFitAfterTheOthersSettleAreServedNotRefused) {
  // Each reply is short (20 tokens) but may be long, so only three reservations fit at once;
  // all ten calls still fit the budget one after another.
  fake_.SetDefault(FakeStep::Slow(absl::Milliseconds(20)));
  auto gateway = MakeGateway(Profile(fake_));
  ASSERT_NE(gateway, nullptr);
  Outcome out = RunConcurrently(*gateway, 10, "short-replies", 0.025);
  EXPECT_EQ(out.ok, 10);
  EXPECT_EQ(out.refused, 0);
}

TEST_F(BudgetTest, WorstCaseIsMaxTokensWhenGivenElseTheProfileLimitElseTheDefault) {
  v1::ModelProfile p = Profile(fake_);
  EXPECT_EQ(WorstCaseCompletionTokens(p), 4000);
  p.clear_max_completion_tokens();
  EXPECT_EQ(WorstCaseCompletionTokens(p), kDefaultMaxCompletionTokens);
  // A call with max_tokens reserves only that: a budget too small for the profile's worst
  // case still serves it.
  fake_.SetDefault(FakeStep::Success());
  auto gateway = MakeGateway(Profile(fake_));
  ASSERT_NE(gateway, nullptr);
  v1::CompleteRequest r = Req("small", "s", 0.001);
  EXPECT_TRUE(IsBudgetExhausted(gateway->Complete(r).status()));
  r.mutable_params()->set_max_tokens(100);
  EXPECT_TRUE(gateway->Complete(r).ok());
  EXPECT_EQ(fake_.request_count(), 1);
}

TEST_F(BudgetTest, ARestartedGatewayOnTheSameCacheStartsFromTheRecordedSpend) {
  const std::string path = TempPath("restart.sqlite");
  std::remove(path.c_str());
  fake_.SetDefault(LongestReply(absl::ZeroDuration()));
  const double budget = 0.03;  // Three calls at their worst case.
  int first_run = 0;
  {
    auto gateway = MakeGateway(Profile(fake_), path);
    ASSERT_NE(gateway, nullptr);
    for (int i = 0; i < 10; ++i) {
      absl::StatusOr<v1::CompleteResponse> r = gateway->Complete(Req(absl::StrCat("a", i),
                                                                     "sweep", budget));
      if (!r.ok()) {
        EXPECT_TRUE(IsBudgetExhausted(r.status())) << r.status();
        break;
      }
      ++first_run;
    }
  }
  EXPECT_EQ(first_run, 3);
  EXPECT_EQ(fake_.request_count(), 3);

  auto restarted = MakeGateway(Profile(fake_), path);
  ASSERT_NE(restarted, nullptr);
  absl::StatusOr<v1::CompleteResponse> r = restarted->Complete(Req("b0", "sweep", budget));
  EXPECT_TRUE(IsBudgetExhausted(r.status())) << r.status();
  EXPECT_EQ(fake_.request_count(), 3);  // Refused before it was sent.
  // Recorded calls still replay (cache hits spend nothing), and other sweeps are unaffected.
  EXPECT_TRUE(restarted->Complete(Req("a0", "sweep", budget)).ok());
  EXPECT_TRUE(restarted->Complete(Req("b0", "other-sweep", budget)).ok());
  EXPECT_EQ(fake_.request_count(), 4);
  restarted.reset();
  std::remove(path.c_str());
}

TEST(BudgetJournal, ACallInFlightAtACrashCountsAtItsWorstCase) {
  const std::string path = TempPath("crash.sqlite");
  std::remove(path.c_str());
  {
    absl::StatusOr<std::unique_ptr<ResponseCache>> cache = ResponseCache::Open(path);
    ASSERT_TRUE(cache.ok()) << cache.status();
    Accounting accounting(0, cache->get());
    ASSERT_TRUE(accounting.LoadJournal().ok());
    ASSERT_TRUE(accounting.Reserve("gen", "s", 1.0, 0.25).ok());
    accounting.Settle("s", 0.25, 0.1);
    ASSERT_TRUE(accounting.Reserve("gen", "s", 1.0, 0.5).ok());
    // No Settle: the process dies with the call in flight.
  }
  absl::StatusOr<std::unique_ptr<ResponseCache>> cache = ResponseCache::Open(path);
  ASSERT_TRUE(cache.ok()) << cache.status();
  Accounting accounting(0, cache->get());
  ASSERT_TRUE(accounting.LoadJournal().ok());
  absl::Status refused = accounting.Reserve("gen", "s", 1.0, 0.45);
  EXPECT_TRUE(IsBudgetExhausted(refused)) << refused;
  EXPECT_THAT(refused.message(), HasSubstr("spent $0.600000 of its $1.000000 budget"));
  EXPECT_TRUE(accounting.Reserve("gen", "s", 1.0, 0.4).ok());
  cache->reset();
  std::remove(path.c_str());
}

struct HttpReply {
  long status = 0;
  std::string body;
  std::map<std::string, std::string> headers;  // Lower-case names.
};

HttpReply Post(const std::string& url, const std::string& body) {
  HttpReply reply;
  CURL* curl = curl_easy_init();
  curl_slist* list = curl_slist_append(nullptr, "Content-Type: application/json");
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, list);
  curl_easy_setopt(curl, CURLOPT_TIMEOUT, 20L);
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION,
                   +[](char* d, size_t s, size_t n, void* u) {
                     static_cast<std::string*>(u)->append(d, s * n);
                     return s * n;
                   });
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &reply.body);
  curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION,
                   +[](char* d, size_t s, size_t n, void* u) {
                     std::string line(d, s * n);
                     const size_t colon = line.find(':');
                     if (colon != std::string::npos) {
                       (*static_cast<std::map<std::string, std::string>*>(u))
                           [absl::AsciiStrToLower(line.substr(0, colon))] =
                               std::string(absl::StripAsciiWhitespace(line.substr(colon + 1)));
                     }
                     return s * n;
                   });
  curl_easy_setopt(curl, CURLOPT_HEADERDATA, &reply.headers);
  if (curl_easy_perform(curl) == CURLE_OK) {
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &reply.status);
  }
  curl_slist_free_all(list);
  curl_easy_cleanup(curl);
  return reply;
}

TEST_F(BudgetTest, HttpRefusalIsNotARateLimitAndTellsClientsNotToRetry) {
  fake_.SetDefault(FakeStep::Success());
  auto gateway = MakeGateway(Profile(fake_));
  ASSERT_NE(gateway, nullptr);
  absl::StatusOr<std::unique_ptr<HttpFront>> front = HttpFront::Start(gateway.get(), {});
  ASSERT_TRUE(front.ok()) << front.status();
  const std::string url =
      absl::StrCat("http://127.0.0.1:", (*front)->port(), "/v1/chat/completions");
  // No max_tokens: the worst case (4000 tokens, ~$0.008) does not fit $0.005.
  HttpReply r = Post(url, R"({"model": "gen", "sweep_id": "http", "sweep_budget_usd": 0.005,
                              "messages": [{"role": "user", "content": "take off"}]})");
  EXPECT_EQ(r.status, 402) << r.body;
  EXPECT_EQ(r.headers["x-should-retry"], "false");
  nlohmann::json error = nlohmann::json::parse(r.body)["error"];
  EXPECT_EQ(error["code"], "budget_exhausted");
  EXPECT_EQ(error["type"], "insufficient_quota");
  EXPECT_THAT(error["message"].get<std::string>(),
              HasSubstr("budget exhausted: sweep 'http' has spent $0.000000 of its $0.005000"));
  EXPECT_EQ(fake_.request_count(), 0);
  (*front)->Stop();
}

}  // namespace
}  // namespace uavfarm::gateway
