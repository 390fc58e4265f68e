// fake-openai: an OpenAI-compatible chat-completions server on 127.0.0.1, a test and benchmark
// instrument standing in for a real model behind real HTTP.
//
//   fake-openai [--port=0] [--threads=512] [--latency_s=0] [--verdict=yes|no]
//               [--finish_reason=stop] [--api_key_env=NAME] [--stats_file=PATH]
//               [--models=ID,ID,...]
//
// Its first line on stdout is "listening on 127.0.0.1:PORT" (flushed), so a caller can pass
// --port=0 and read the port it got. It serves
//   POST /v1/chat/completions  a chat.completion for every well-formed request, after
//                              --latency_s: evaluator-looking requests get "YES" or
//                              "NO: <reason>" (--verdict), every other request a fenced
//                              ```python block flying the drone with the `aw` skill API;
//   GET  /v1/models, /v1/models/{id}  the OpenAI model list of --models / one of them (404
//                              for another id); chat completions answer any model;
//   GET  /stats                the statistics below (also written to --stats_file).
// A request is an evaluator's when its last user message is one the episode runner sends an
// evaluator: the published runner's "Task description: ... Action steps: ...", the default
// prompt pack's "Task: ... Flown actions: ...", or the self-evaluation question ("Answer YES,
// or NO ..."). Replies are a function of the request alone, so equal requests get equal
// replies. Usage: prompt_tokens = message characters / 4 + 1, completion_tokens = reply
// characters / 4 + 1 (at most max_tokens / max_completion_tokens when the request sets one).
// With --api_key_env, /v1/ requests whose Authorization is not "Bearer <that variable's
// value>" get OpenAI's 401 error (chat completions among them are counted as unauthorized).
//
// Statistics (JSON; times in seconds since the server started, on a monotonic clock):
//   start_unix_s          wall-clock time of the start
//   uptime_s              now
//   requests              chat-completion requests received (unauthorized ones included)
//   generator_requests, evaluator_requests, unauthorized_requests, bad_requests
//   in_flight             chat-completion requests being answered now
//   max_in_flight         the most ever answered at once
//   mean_in_flight        time-weighted mean of in_flight over busy_span_s (0 before any)
//   in_flight_area_s      the integral of in_flight over time (request-seconds)
//   busy_span_s           [first arrival, last departure, or now while busy]
//   arrivals_s            every chat-completion request's arrival, ascending
//   departures_s          every answered request's departure, ascending
// in_flight(t) = #arrivals <= t - #departures <= t, so the two lists give the in-flight
// count over any window (e.g. the middle 80% of a run) and requests per 60 s window.
// SIGTERM / SIGINT stop the server, write --stats_file and exit 0.
#include <httplib.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "nlohmann/json.hpp"

ABSL_FLAG(int, port, 0, "Port on 127.0.0.1; 0 = pick a free one (printed on the first line)");
ABSL_FLAG(int, threads, 512, "Handler threads: the most requests answered at once");
ABSL_FLAG(double, latency_s, 0, "Seconds to wait before answering each chat completion");
ABSL_FLAG(std::string, verdict, "yes", "What evaluator requests get: yes (\"YES\") or no "
                                       "(\"NO: <reason>\")");
ABSL_FLAG(std::string, finish_reason, "stop", "choices[0].finish_reason of every reply");
ABSL_FLAG(std::string, api_key_env, "",
          "Environment variable holding the only accepted key (Authorization: Bearer KEY); "
          "empty = accept any request");
ABSL_FLAG(std::string, stats_file, "", "Write the statistics JSON here on exit and on GET /stats");
// The example gateway config's models, so it runs against the fake with only base_url changed.
ABSL_FLAG(std::string, models, "fake-model,gpt-4o-2024-08-06,o3-mini,llama-3.1-8b-instruct",
          "Comma-separated model ids that GET /v1/models lists");

namespace {

using nlohmann::json;

double Since(absl::Time start) { return absl::ToDoubleSeconds(absl::Now() - start); }

// Request counts and the in-flight curve.
class Stats {
 public:
  Stats() : start_(absl::Now()) {}

  // Returns the arrival time.
  double Arrive() {
    absl::MutexLock lock(&mu_);
    const double t = Since(start_);
    Advance(t);
    ++requests_;
    arrivals_.push_back(t);
    if (first_arrival_ < 0) first_arrival_ = t;
    ++in_flight_;
    max_in_flight_ = std::max(max_in_flight_, in_flight_);
    return t;
  }
  void Depart() {
    absl::MutexLock lock(&mu_);
    const double t = Since(start_);
    Advance(t);
    --in_flight_;
    departures_.push_back(t);
    last_departure_ = t;
  }
  void Count(const char* what) {
    absl::MutexLock lock(&mu_);
    ++counts_[what];
  }

  json ToJson() {
    absl::MutexLock lock(&mu_);
    const double now = Since(start_);
    Advance(now);
    const double end = in_flight_ > 0 ? now : last_departure_;
    const double span = first_arrival_ >= 0 ? end - first_arrival_ : 0;
    std::vector<double> departures = departures_;
    std::sort(departures.begin(), departures.end());
    return json{
        {"start_unix_s", absl::ToDoubleSeconds(start_ - absl::UnixEpoch())},
        {"uptime_s", now},
        {"requests", requests_},
        {"generator_requests", counts_["generator"]},
        {"evaluator_requests", counts_["evaluator"]},
        {"unauthorized_requests", counts_["unauthorized"]},
        {"bad_requests", counts_["bad"]},
        {"in_flight", in_flight_},
        {"max_in_flight", max_in_flight_},
        {"mean_in_flight", span > 0 ? area_ / span : 0.0},
        {"in_flight_area_s", area_},
        {"busy_span_s", first_arrival_ >= 0 ? json::array({first_arrival_, end}) : json::array()},
        {"arrivals_s", arrivals_},
        {"departures_s", departures},
    };
  }

 private:
  void Advance(double t) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    area_ += in_flight_ * std::max(0.0, t - last_change_);
    last_change_ = std::max(last_change_, t);
  }

  const absl::Time start_;
  absl::Mutex mu_;
  int64_t requests_ ABSL_GUARDED_BY(mu_) = 0;
  std::map<std::string, int64_t> counts_ ABSL_GUARDED_BY(mu_);
  int in_flight_ ABSL_GUARDED_BY(mu_) = 0;
  int max_in_flight_ ABSL_GUARDED_BY(mu_) = 0;
  double area_ ABSL_GUARDED_BY(mu_) = 0;
  double last_change_ ABSL_GUARDED_BY(mu_) = 0;
  double first_arrival_ ABSL_GUARDED_BY(mu_) = -1;
  double last_departure_ ABSL_GUARDED_BY(mu_) = 0;
  std::vector<double> arrivals_ ABSL_GUARDED_BY(mu_);
  std::vector<double> departures_ ABSL_GUARDED_BY(mu_);
};

bool WriteStats(const std::string& path, const json& stats) {
  if (path.empty()) return true;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << stats.dump(2) << "\n";
    if (!out) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

json ErrorBody(const std::string& message, const std::string& type, const std::string& code) {
  return json{{"error", {{"message", message}, {"type", type}, {"param", nullptr},
                         {"code", code.empty() ? json(nullptr) : json(code)}}}};
}

std::string LastUserMessage(const json& messages) {
  for (auto it = messages.rbegin(); it != messages.rend(); ++it) {
    if (it->is_object() && it->value("role", "") == "user" && (*it)["content"].is_string()) {
      return (*it)["content"].get<std::string>();
    }
  }
  return "";
}

bool IsEvaluatorRequest(const std::string& user) {
  return absl::StartsWith(user, "Task description:") ||
         (absl::StartsWith(user, "Task:") && absl::StrContains(user, "Flown actions:")) ||
         absl::StrContains(user, "Answer YES, or NO");
}

// A plausible generator reply: prose, then one fenced script (take off, climb, a leg, a turn);
// distances vary with the request so different tasks fly differently.
std::string GeneratorReply(const std::string& user) {
  const size_t h = std::hash<std::string>{}(user);
  const int climb = 3 + static_cast<int>(h % 5);
  const int leg = 5 + static_cast<int>((h / 5) % 10);
  const int turn = 90 * (1 + static_cast<int>((h / 50) % 3));
  return absl::StrFormat(
      "Here is the code for the task.\n\n"
      "```python\n"
      "aw.takeoff()\n"
      "x, y, z = aw.get_drone_position()\n"
      "aw.fly_to([x, y, z - %d])\n"
      "x, y, z = aw.get_drone_position()\n"
      "aw.fly_to([x + %d, y, z])\n"
      "aw.set_yaw(aw.get_yaw() + %d)\n"
      "```\n\n"
      "The drone takes off, climbs %d meters, flies %d meters north and turns %d degrees.\n",
      climb, leg, turn, climb, leg, turn);
}

int64_t Tokens(size_t chars) { return static_cast<int64_t>(chars / 4 + 1); }

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("An OpenAI-compatible fake chat-completions server on 127.0.0.1");
  absl::ParseCommandLine(argc, argv);
  const std::string verdict = absl::GetFlag(FLAGS_verdict);
  if (verdict != "yes" && verdict != "no") {
    std::fprintf(stderr, "fake-openai: --verdict must be yes or no, not '%s'\n", verdict.c_str());
    return 2;
  }
  const int threads = std::max(1, absl::GetFlag(FLAGS_threads));
  const absl::Duration latency = absl::Seconds(std::max(0.0, absl::GetFlag(FLAGS_latency_s)));
  const std::string finish_reason = absl::GetFlag(FLAGS_finish_reason);
  const std::string stats_file = absl::GetFlag(FLAGS_stats_file);
  std::string expected_authorization;
  if (const std::string env = absl::GetFlag(FLAGS_api_key_env); !env.empty()) {
    const char* key = std::getenv(env.c_str());
    if (key == nullptr || *key == '\0') {
      std::fprintf(stderr, "fake-openai: --api_key_env: %s is not set\n", env.c_str());
      return 2;
    }
    expected_authorization = absl::StrCat("Bearer ", key);
  }

  // Signals go to one thread that stops the server; every other thread blocks them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  Stats stats;
  httplib::Server server;
  server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // Headers and body in separate segments would meet Nagle and delayed ACKs (40 ms a reply).
  server.set_tcp_nodelay(true);
  int listen_fd = -1;
  server.set_socket_options([&listen_fd](socket_t sock) {
    httplib::default_socket_options(sock);
    listen_fd = sock;
  });

  // OpenAI's answer to a missing or wrong key.
  auto Authorized = [&expected_authorization](const httplib::Request& req,
                                              httplib::Response& res) {
    if (expected_authorization.empty() ||
        req.get_header_value("Authorization") == expected_authorization) {
      return true;
    }
    res.status = 401;
    res.set_content(ErrorBody("Incorrect API key provided.", "invalid_request_error",
                              "invalid_api_key").dump(),
                    "application/json");
    return false;
  };
  const std::vector<std::string> models =
      absl::StrSplit(absl::GetFlag(FLAGS_models), ',', absl::SkipEmpty());

  server.Post("/v1/chat/completions", [&](const httplib::Request& req, httplib::Response& res) {
    stats.Arrive();
    struct DepartOnReturn {
      Stats* stats;
      ~DepartOnReturn() { stats->Depart(); }
    } depart{&stats};
    if (!Authorized(req, res)) {
      stats.Count("unauthorized");
      return;
    }
    const json request = json::parse(req.body, nullptr, false);
    if (!request.is_object() || !request.contains("messages") || !request["messages"].is_array() ||
        request["messages"].empty()) {
      stats.Count("bad");
      res.status = 400;
      res.set_content(ErrorBody("'messages' must be a non-empty array.", "invalid_request_error",
                                "").dump(),
                      "application/json");
      return;
    }
    size_t prompt_chars = 0;
    for (const json& m : request["messages"]) {
      if (m.is_object() && m.contains("content") && m["content"].is_string()) {
        prompt_chars += m["content"].get<std::string>().size();
      }
    }
    const std::string user = LastUserMessage(request["messages"]);
    const bool evaluator = IsEvaluatorRequest(user);
    stats.Count(evaluator ? "evaluator" : "generator");
    std::string content;
    if (!evaluator) {
      content = GeneratorReply(user);
    } else if (verdict == "yes") {
      content = "YES";
    } else {
      content = "NO: the flown actions do not match the task; the drone must fly 5 meters "
                "further north before it turns.";
    }
    int64_t completion = Tokens(content.size());
    for (const char* cap : {"max_tokens", "max_completion_tokens"}) {
      if (request.contains(cap) && request[cap].is_number_integer()) {
        completion = std::min(completion, request[cap].get<int64_t>());
      }
    }
    const int64_t prompt = Tokens(prompt_chars);
    const std::string model = request.contains("model") && request["model"].is_string()
                                  ? request["model"].get<std::string>()
                                  : "fake-model";
    if (latency > absl::ZeroDuration()) absl::SleepFor(latency);
    const json body = {
        {"id", absl::StrCat("chatcmpl-fake-", std::hash<std::string>{}(req.body))},
        {"object", "chat.completion"},
        {"created", absl::ToUnixSeconds(absl::Now())},
        {"model", model},
        {"choices", json::array({{{"index", 0},
                                  {"message", {{"role", "assistant"}, {"content", content}}},
                                  {"finish_reason", finish_reason}}})},
        {"usage", {{"prompt_tokens", prompt},
                   {"completion_tokens", completion},
                   {"total_tokens", prompt + completion},
                   {"completion_tokens_details", {{"reasoning_tokens", 0}}}}}};
    res.set_content(body.dump(), "application/json");
  });

  auto model_object = [](const std::string& id) {
    return json{{"id", id}, {"object", "model"}, {"created", 1700000000},
                {"owned_by", "fake-openai"}};
  };
  server.Get("/v1/models", [&](const httplib::Request& req, httplib::Response& res) {
    if (!Authorized(req, res)) return;
    json data = json::array();
    for (const std::string& id : models) data.push_back(model_object(id));
    res.set_content(json{{"object", "list"}, {"data", data}}.dump(), "application/json");
  });
  server.Get(R"(/v1/models/(.+))", [&](const httplib::Request& req, httplib::Response& res) {
    if (!Authorized(req, res)) return;
    const std::string id = req.matches[1];
    if (std::find(models.begin(), models.end(), id) == models.end()) {
      res.status = 404;
      res.set_content(ErrorBody(absl::StrCat("The model '", id, "' does not exist"),
                                "invalid_request_error", "model_not_found").dump(),
                      "application/json");
      return;
    }
    res.set_content(model_object(id).dump(), "application/json");
  });
  server.Get("/stats", [&](const httplib::Request&, httplib::Response& res) {
    const json s = stats.ToJson();
    WriteStats(stats_file, s);
    res.set_content(s.dump(), "application/json");
  });

  const int requested_port = absl::GetFlag(FLAGS_port);
  int port = requested_port;
  if (requested_port == 0) {
    port = server.bind_to_any_port("127.0.0.1");
  } else if (!server.bind_to_port("127.0.0.1", requested_port)) {
    port = -1;
  }
  if (port <= 0) {
    std::fprintf(stderr, "fake-openai: cannot listen on 127.0.0.1:%d\n", requested_port);
    return 1;
  }
  // cpp-httplib listens with a backlog of 5: hundreds of clients connecting at once would
  // have their SYNs dropped and retried a second later.
  if (listen_fd >= 0) ::listen(listen_fd, 4096);
  std::printf("listening on 127.0.0.1:%d\n", port);
  std::fflush(stdout);

  std::thread stopper([&server, stop_signals] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    server.stop();
  });
  const bool served = server.listen_after_bind();
  // listen_after_bind returns once stop() ran; a failure to serve also ends here, and then
  // the stopper still waits for its signal, so it is given one.
  if (!served) kill(getpid(), SIGTERM);
  stopper.join();
  if (!WriteStats(stats_file, stats.ToJson())) {
    std::fprintf(stderr, "fake-openai: cannot write %s\n", stats_file.c_str());
    return 1;
  }
  return 0;
}
