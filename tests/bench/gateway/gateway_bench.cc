// Gateway benchmarks against the fake OpenAI-compatible server on 127.0.0.1:
//  * overhead: latency of 50 concurrent callers going straight to the fake server (libcurl)
//    versus through the gateway (gRPC front, and OpenAI-style HTTP front); p50 and p99. The
//    last argument is the fake's reply latency in ms: 0 makes the rows CPU-bound (every
//    microsecond of the gateway's path queues 50 callers on two cores), 100 is a provider
//    that takes as long as a short LLM reply, where what the gateway adds shows as latency;
//  * limiter utilisation: an open-loop load of 5x the configured rpm (or tpm) for several
//    windows, counting what the provider saw per window.
// Run: build/bin/gateway_bench --benchmark_counters_tabular=true
#include <curl/curl.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "benchmark/benchmark.h"
#include "llm_gateway/log.h"
#include "llm_gateway/server.h"
#include "tests/unit/gateway/fake_openai_server.h"
#include "uavfarm/v1/llm.grpc.pb.h"

namespace uavfarm::gateway {
namespace {

using testing::FakeOpenAiServer;

// Calls per case: enough for a stable p99 when replies are instant; fewer when each takes
// the fake's latency, so a case stays at a few seconds.
int CallsFor(int delay_ms) { return delay_ms > 0 ? 1000 : 2000; }

void SetLatency(FakeOpenAiServer& fake, int delay_ms) {
  if (delay_ms > 0) fake.SetDefault(testing::FakeStep::Slow(absl::Milliseconds(delay_ms)));
}

const char kBody[] =
    R"({"model":"%s","messages":[{"role":"system","content":"You write drone code."},)"
    R"({"role":"user","content":"fly a 10 m square at 5 m altitude, sample %d"}],"max_tokens":64})";

size_t Discard(char*, size_t s, size_t n, void*) { return s * n; }

v1::ModelProfile Profile(const FakeOpenAiServer& fake) {
  v1::ModelProfile p;
  p.set_name("gen");
  p.set_provider("openai");
  p.set_base_url(fake.base_url());
  p.set_model("fake-model");
  p.set_max_concurrency(256);
  p.set_usd_per_mtok_input(1);
  p.set_usd_per_mtok_output(2);
  return p;
}

std::unique_ptr<GatewayServer> Start(v1::ModelProfile profile, v1::CacheMode mode) {
  GatewayServerOptions o;
  *o.gateway.config.add_profiles() = std::move(profile);
  o.gateway.config.set_cache_mode(mode);
  o.gateway.config.set_cache_path("");
  auto server = GatewayServer::Start(std::move(o));
  if (!server.ok()) std::abort();
  return *std::move(server);
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// Runs state.range(0) threads making `calls` calls in all through `call`, and reports the
// latency distribution in milliseconds. With a reply latency, caller c starts c/callers of
// it late: callers that all started at once would stay in lock step and arrive as a burst of
// 50 every period, which measures the burst rather than 50 requests in flight.
template <typename Call>
void RunConcurrent(benchmark::State& state, int calls, absl::Duration latency, Call call) {
  const int kCallers = static_cast<int>(state.range(0));
  const int kCallsPerCaller = calls / kCallers;
  std::vector<double> latencies;
  absl::Mutex mu;
  for (auto _ : state) {
    std::vector<std::thread> threads;
    std::atomic<int> sample{0};
    for (int c = 0; c < kCallers; ++c) {
      threads.emplace_back([&, c] {
        auto client = call.MakeClient();
        absl::SleepFor(latency * c / kCallers);
        std::vector<double> mine;
        for (int i = 0; i < kCallsPerCaller; ++i) {
          const int n = sample++;
          const absl::Time t0 = absl::Now();
          if (!call.Call(client, n)) std::abort();
          mine.push_back(absl::ToDoubleMilliseconds(absl::Now() - t0));
        }
        absl::MutexLock lock(&mu);
        latencies.insert(latencies.end(), mine.begin(), mine.end());
      });
    }
    for (auto& t : threads) t.join();
  }
  state.counters["p50_ms"] = Percentile(latencies, 0.50);
  state.counters["p99_ms"] = Percentile(latencies, 0.99);
  state.counters["calls"] = static_cast<double>(latencies.size());
}

struct CurlCall {
  std::string url;
  std::string model;
  struct Client {
    CURL* curl;
    curl_slist* headers;
    ~Client() {
      curl_slist_free_all(headers);
      curl_easy_cleanup(curl);
    }
  };
  std::unique_ptr<Client> MakeClient() const {
    auto c = std::make_unique<Client>();
    c->curl = curl_easy_init();
    c->headers = curl_slist_append(nullptr, "Content-Type: application/json");
    c->headers = curl_slist_append(c->headers, "Expect:");
    return c;
  }
  bool Call(std::unique_ptr<Client>& c, int n) const {
    char body[512];
    std::snprintf(body, sizeof(body), kBody, model.c_str(), n);
    curl_easy_setopt(c->curl, CURLOPT_URL, url.c_str());
    curl_easy_setopt(c->curl, CURLOPT_POSTFIELDS, body);
    curl_easy_setopt(c->curl, CURLOPT_HTTPHEADER, c->headers);
    curl_easy_setopt(c->curl, CURLOPT_WRITEFUNCTION, Discard);
    curl_easy_setopt(c->curl, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(c->curl, CURLOPT_TCP_NODELAY, 1L);
    long status = 0;
    const bool ok = curl_easy_perform(c->curl) == CURLE_OK;
    curl_easy_getinfo(c->curl, CURLINFO_RESPONSE_CODE, &status);
    return ok && status == 200;
  }
};

struct GrpcCall {
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::LlmGateway::Stub> MakeClient() const {
    return v1::LlmGateway::NewStub(channel);
  }
  bool Call(std::unique_ptr<v1::LlmGateway::Stub>& stub, int n) const {
    v1::CompleteRequest r;
    r.set_profile("gen");
    auto* s = r.add_messages();
    s->set_role("system");
    s->set_content("You write drone code.");
    auto* u = r.add_messages();
    u->set_role("user");
    u->set_content(absl::StrCat("fly a 10 m square at 5 m altitude, sample ", n));
    r.mutable_params()->set_max_tokens(64);
    r.set_sample_key(absl::StrCat("s", n));
    r.set_sweep_id("bench");
    grpc::ClientContext context;
    v1::CompleteResponse response;
    return stub->Complete(&context, r, &response).ok();
  }
};

// Arguments: callers, fake latency ms.
void BM_Direct(benchmark::State& state) {
  FakeOpenAiServer fake;
  const int delay_ms = static_cast<int>(state.range(1));
  SetLatency(fake, delay_ms);
  RunConcurrent(state, CallsFor(delay_ms), absl::Milliseconds(delay_ms),
                CurlCall{fake.base_url() + "/chat/completions", "fake-model"});
}

// Arguments: callers, cache (0 off, 1 read-write), fake latency ms.
void BM_GatewayGrpc(benchmark::State& state) {
  FakeOpenAiServer fake;
  const int delay_ms = static_cast<int>(state.range(2));
  SetLatency(fake, delay_ms);
  const v1::CacheMode mode = state.range(1) ? v1::CACHE_READ_WRITE : v1::CACHE_OFF;
  auto server = Start(Profile(fake), mode);
  auto channel = grpc::CreateChannel(server->grpc_target(), grpc::InsecureChannelCredentials());
  RunConcurrent(state, CallsFor(delay_ms), absl::Milliseconds(delay_ms), GrpcCall{channel});
  state.SetLabel(state.range(1) ? "cache read-write, all misses" : "cache off");
}

// Arguments: callers, fake latency ms.
void BM_GatewayHttp(benchmark::State& state) {
  FakeOpenAiServer fake;
  const int delay_ms = static_cast<int>(state.range(1));
  SetLatency(fake, delay_ms);
  auto server = Start(Profile(fake), v1::CACHE_OFF);
  RunConcurrent(state, CallsFor(delay_ms), absl::Milliseconds(delay_ms),
                CurlCall{absl::StrCat("http://127.0.0.1:", server->http_port(),
                                      "/v1/chat/completions"),
                         "gen"});
  state.SetLabel("cache off");
}

// Open-loop overload: arrivals at 5x the limit for `windows` windows; each call waits at most
// one window for the limiter. Reports provider-side use of the limit after the first window
// (the first window starts empty and admits a burst, so it is excluded) and the worst window.
void BM_LimiterUtilisation(benchmark::State& state) {
  const bool tokens = state.range(0) == 1;
  const double limit = 40;            // Requests per window (or 40 calls' worth of tokens).
  const absl::Duration window = absl::Seconds(2);
  const int windows = 6;
  for (auto _ : state) {
    FakeOpenAiServer fake;
    v1::ModelProfile p = Profile(fake);
    p.set_limit_window_s(absl::ToDoubleSeconds(window));
    p.set_max_retries(-1);
    // The fake charges prompt chars/4 + 1 and min(max_tokens, 20) completion tokens.
    if (tokens) {
      p.set_tpm(limit * 40);  // About 40 calls of ~40 tokens (estimate ~55).
    } else {
      p.set_rpm(limit);
    }
    auto server = Start(p, v1::CACHE_OFF);
    Gateway& gateway = server->gateway();
    // Warm-up: open the connections and start the fake's threads, then let the window empty,
    // so first-connection costs do not skew when the fake stamps the measured requests.
    {
      std::vector<std::thread> warm;
      for (int i = 0; i < static_cast<int>(limit); ++i) {
        warm.emplace_back([&gateway, i] {
          v1::CompleteRequest r;
          r.set_profile("gen");
          auto* u = r.add_messages();
          u->set_role("user");
          u->set_content(absl::StrCat("warm-up call ", i, " before the overload run....."));
          r.mutable_params()->set_max_tokens(20);
          r.set_sample_key(absl::StrCat("warm", i));
          gateway.Complete(r).IgnoreError();
        });
      }
      for (auto& t : warm) t.join();
      absl::SleepFor(window + absl::Milliseconds(100));
    }
    const size_t warm_requests = fake.requests().size();
    const absl::Duration gap = window / (5 * limit);
    const absl::Time start = absl::Now();
    std::vector<std::thread> threads;
    std::atomic<int> succeeded{0}, timed_out{0}, other{0};
    for (int i = 0; absl::Now() < start + window * windows; ++i) {
      threads.emplace_back([&, i] {
        v1::CompleteRequest r;
        r.set_profile("gen");
        auto* u = r.add_messages();
        u->set_role("user");
        u->set_content(absl::StrCat("fly a 10 m square, sample ", i, " of the overload run....."));
        r.mutable_params()->set_max_tokens(20);
        r.set_sample_key(absl::StrCat(i));
        // Long enough that an admitted call is never cut short before it is sent.
        r.set_deadline_s(2 * absl::ToDoubleSeconds(window));
        absl::Status s = gateway.Complete(r).status();
        if (s.ok()) {
          ++succeeded;
        } else if (s.code() == absl::StatusCode::kDeadlineExceeded) {
          ++timed_out;
        } else {
          ++other;
        }
      });
      absl::SleepFor(start + gap * (i + 1) - absl::Now());
    }
    for (auto& t : threads) t.join();
    auto requests = fake.requests();
    requests.erase(requests.begin(), requests.begin() + static_cast<long>(warm_requests));
    const absl::Time from = start + window;
    const absl::Time to = start + window * windows;
    double used = 0;
    for (const auto& r : requests) {
      if (r.at >= from && r.at < to) used += tokens ? r.charged_tokens : 1;
    }
    // At saturation consecutive sends are exactly one window apart, so the fake's stamping
    // jitter (milliseconds) shows up at window edges; a window 2% shorter removes it.
    auto worst_in = [&](absl::Duration w) {
      double worst = 0;
      for (const auto& a : requests) {
        double in = 0;
        for (const auto& b : requests) {
          if (b.at >= a.at && b.at < a.at + w) in += tokens ? b.charged_tokens : 1;
        }
        worst = std::max(worst, in);
      }
      return worst;
    };
    const double worst = worst_in(window * 0.98);
    const double worst_exact = worst_in(window);
    const double capacity = (tokens ? limit * 40 : limit) * (windows - 1);
    state.counters["utilisation_pct"] = 100 * used / capacity;
    state.counters["worst_window_pct"] = 100 * worst / (tokens ? limit * 40 : limit);
    state.counters["worst_exact_pct"] = 100 * worst_exact / (tokens ? limit * 40 : limit);
    state.counters["offered_x"] = 5;
    state.counters["ok"] = succeeded.load();
    state.counters["queue_timeouts"] = timed_out.load();
    state.counters["errors"] = other.load();
    state.SetLabel(tokens ? "tpm-bound" : "rpm-bound");
  }
}

// Every case runs once (it is itself thousands of calls) and reports wall time in ms.
void OnceInMs(benchmark::internal::Benchmark* b) {
  b->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
}

// Concurrent callers: 50 is the target load; 1 shows the per-call cost alone.
BENCHMARK(BM_Direct)->Args({1, 0})->Args({50, 0})->Args({50, 100})->Apply(OnceInMs);
BENCHMARK(BM_GatewayGrpc)
    ->Args({1, 0, 0})
    ->Args({50, 0, 0})
    ->Args({50, 1, 0})
    ->Args({50, 0, 100})
    ->Args({50, 1, 100})
    ->Apply(OnceInMs);
BENCHMARK(BM_GatewayHttp)->Args({1, 0})->Args({50, 0})->Args({50, 100})->Apply(OnceInMs);
BENCHMARK(BM_LimiterUtilisation)->Arg(0)->Arg(1)->Apply(OnceInMs);

}  // namespace
}  // namespace uavfarm::gateway

int main(int argc, char** argv) {
  uavfarm::gateway::SetLogSink([](absl::string_view) {});  // Keep per-call log lines out.
  curl_global_init(CURL_GLOBAL_DEFAULT);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
