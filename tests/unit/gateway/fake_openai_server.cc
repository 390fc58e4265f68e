#include "tests/unit/gateway/fake_openai_server.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdio>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "nlohmann/json.hpp"

namespace uavfarm::gateway::testing {
namespace {

using nlohmann::json;

// The server-side socket of the connection from `remote_port`, so a "reset" step can make
// the kernel answer with RST: SO_LINGER with a zero timeout turns the close into an abort.
void ArmResetOnClose(int local_port, int remote_port) {
  for (int fd = 3; fd < 4096; ++fd) {
    sockaddr_in local{}, peer{};
    socklen_t local_len = sizeof(local), peer_len = sizeof(peer);
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &local_len) != 0) continue;
    if (getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &peer_len) != 0) continue;
    if (local.sin_family != AF_INET || ntohs(local.sin_port) != local_port ||
        ntohs(peer.sin_port) != remote_port) {
      continue;
    }
    linger l{1, 0};
    setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof(l));
    return;
  }
}

}  // namespace

FakeOpenAiServer::FakeOpenAiServer() : server_(std::make_unique<httplib::Server>()) {
  server_->new_task_queue = [] { return new httplib::ThreadPool(96); };
  server_->Post("/v1/chat/completions", [this](const httplib::Request& req,
                                               httplib::Response& res) {
    const absl::Time arrived = absl::Now();
    FakeStep step = NextStep();
    int64_t n = 0;
    {
      absl::MutexLock lock(&mu_);
      n = ++served_;
    }
    if (step.delay > absl::ZeroDuration()) absl::SleepFor(step.delay);
    for (const auto& [name, value] : step.headers) res.set_header(name, value);
    RecordedRequest record{arrived, req.path, req.body, req.get_header_value("Authorization"), 0};
    switch (step.kind) {
      case FakeStep::Kind::kHttpError: {
        res.status = step.status;
        std::string body = step.body;
        if (step.echo_authorization) {
          body = json{{"error", {{"message", "Incorrect API key provided: " +
                                                 record.authorization}}}}.dump();
        }
        res.set_content(body, step.content_type.c_str());
        break;
      }
      case FakeStep::Kind::kMalformed:
        res.set_content("{\"choices\": [{\"message\": {\"content\": \"trunc", "application/json");
        break;
      case FakeStep::Kind::kReset: {
        ArmResetOnClose(port_, req.remote_port);
        // A body the provider never delivers: the connection is aborted instead.
        res.set_content_provider(
            64, "application/json",
            [](size_t, size_t, httplib::DataSink&) { return false; });
        break;
      }
      case FakeStep::Kind::kSuccess: {
        json request = json::parse(req.body, nullptr, false);
        int64_t chars = 0;
        int64_t max_tokens = 1 << 30;
        std::string model = "fake-model";
        if (request.is_object()) {
          for (const json& m : request.value("messages", json::array())) {
            if (m.contains("content") && m["content"].is_string()) {
              chars += static_cast<int64_t>(m["content"].get<std::string>().size());
            }
          }
          max_tokens = request.value("max_tokens", request.value("max_completion_tokens", max_tokens));
          model = request.value("model", model);
        }
        const int64_t prompt = step.prompt_tokens >= 0 ? step.prompt_tokens : chars / 4 + 1;
        const int64_t completion = step.completion_tokens >= 0
                                       ? step.completion_tokens
                                       : std::min<int64_t>(max_tokens, 20);
        record.charged_tokens = prompt + completion;
        json body = {
            {"id", absl::StrCat("chatcmpl-fake-", n)},
            {"object", "chat.completion"},
            {"created", 1700000000},
            {"model", model},
            {"choices",
             json::array({{{"index", 0},
                           {"message",
                            {{"role", "assistant"},
                             {"content", step.content.empty() ? absl::StrCat("reply ", n)
                                                              : step.content}}},
                           {"finish_reason", step.finish_reason.empty()
                                                 ? json(nullptr)
                                                 : json(step.finish_reason)}}})},
            {"usage",
             {{"prompt_tokens", prompt},
              {"completion_tokens", completion},
              {"total_tokens", prompt + completion},
              {"completion_tokens_details", {{"reasoning_tokens", step.reasoning_tokens}}}}}};
        if (!step.choices_json.empty()) body["choices"] = json::parse(step.choices_json);
        if (!step.extra_body_json.empty()) body.update(json::parse(step.extra_body_json));
        if (request.is_object() && request.value("stream", false)) {
          Stream(body, step, request, res);
          break;
        }
        res.set_content(body.dump(), "application/json");
        break;
      }
    }
    absl::MutexLock lock(&mu_);
    requests_.push_back(std::move(record));
  });
  // cpp-httplib 0.11 listens with a backlog of 5; raise it so 50 concurrent clients connecting
  // at once are not stalled by dropped SYNs.
  int listen_fd = -1;
  // Without it, headers and body go out in separate segments and Nagle plus delayed ACK
  // add 40 ms to every response.
  server_->set_tcp_nodelay(true);
  server_->set_socket_options([&listen_fd](socket_t sock) {
    httplib::default_socket_options(sock);
    listen_fd = sock;
  });
  port_ = server_->bind_to_any_port("127.0.0.1");
  if (listen_fd >= 0) ::listen(listen_fd, 1024);
  httplib::Server* server = server_.get();
  thread_ = std::thread([server] { server->listen_after_bind(); });
  // stop() before the accept loop runs would be lost and join() would hang.
  // Bounded: this library also serves binaries without gtest, so a server that never starts
  // ends the process with the reason rather than hanging it.
  for (const absl::Time give_up = absl::Now() + absl::Minutes(1); !server_->is_running();) {
    if (absl::Now() > give_up) {
      std::fprintf(stderr, "fake OpenAI server: not accepting a minute after bind\n");
      std::abort();
    }
    absl::SleepFor(absl::Milliseconds(1));
  }
}

FakeOpenAiServer::~FakeOpenAiServer() {
  server_->stop();
  thread_.join();
}

void FakeOpenAiServer::Stream(const json& reply, const FakeStep& step, const json& request,
                              httplib::Response& res) {
  const bool include_usage =
      request.contains("stream_options") && request["stream_options"].is_object() &&
      request["stream_options"].value("include_usage", false);
  json envelope = {{"id", reply["id"]}, {"object", "chat.completion.chunk"},
                   {"created", reply["created"]}, {"model", reply["model"]}};
  auto event = [&](json choices, bool usage) {
    json chunk = envelope;
    chunk["choices"] = std::move(choices);
    if (include_usage) chunk["usage"] = usage ? reply["usage"] : json(nullptr);
    return "data: " + chunk.dump() + "\n\n";
  };
  auto delta = [&](json d, json finish) {
    return json::array({{{"index", 0}, {"delta", std::move(d)}, {"finish_reason", finish}}});
  };
  const json& choice = reply["choices"][0];
  const std::string content = choice["message"].value("content", "");
  // events[i] is sent after piece index[i] - 1; -1 = not a content piece.
  auto events = std::make_shared<std::vector<std::pair<int, std::string>>>();
  events->push_back({-1, event(delta({{"role", "assistant"}, {"content", ""}}, nullptr), false)});
  const int pieces = std::max(1, step.stream_chunks);
  for (int i = 0; i < pieces; ++i) {
    const size_t begin = content.size() * i / pieces, end = content.size() * (i + 1) / pieces;
    if (step.stream_error_after >= 0 && i == step.stream_error_after) break;
    events->push_back({i, event(delta({{"content", content.substr(begin, end - begin)}}, nullptr),
                                false)});
  }
  if (step.stream_error_after >= 0) {
    events->push_back({-1, "event: error\ndata: {\"error\":{\"message\":\"the model crashed\","
                           "\"type\":\"server_error\"}}\n\n"});
  } else {
    events->push_back({-1, event(delta(json::object(), choice["finish_reason"]), false)});
    if (include_usage) events->push_back({-1, event(json::array(), true)});
    events->push_back({-1, "data: [DONE]\n\n"});
  }
  size_t record = 0;
  {
    absl::MutexLock lock(&mu_);
    record = streams_.size();
    streams_.emplace_back();
  }
  auto next = std::make_shared<size_t>(0);
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, events, next, record, step](size_t, httplib::DataSink& sink) {
        if (*next == events->size()) {
          sink.done();
          return true;
        }
        const auto& [piece, text] = (*events)[(*next)++];
        if (piece >= 0) {
          if (step.before_chunk) step.before_chunk(piece);
          if (piece > 0 && step.chunk_delay > absl::ZeroDuration()) {
            absl::SleepFor(step.chunk_delay);
          }
        }
        if (!sink.write(text.data(), text.size())) return false;
        if (piece >= 0) {
          absl::MutexLock lock(&mu_);
          ++streams_[record].pieces_sent;
        }
        return true;
      },
      [this, events, next, record](bool) {
        absl::MutexLock lock(&mu_);
        streams_[record].ended = true;
        streams_[record].cut = *next < events->size();
      });
}

std::vector<StreamRecord> FakeOpenAiServer::streams() {
  absl::MutexLock lock(&mu_);
  return streams_;
}

std::string FakeOpenAiServer::base_url() const {
  return absl::StrCat("http://127.0.0.1:", port_, "/v1");
}

void FakeOpenAiServer::Script(std::vector<FakeStep> steps) {
  absl::MutexLock lock(&mu_);
  for (FakeStep& s : steps) script_.push_back(std::move(s));
}

void FakeOpenAiServer::SetDefault(FakeStep step) {
  absl::MutexLock lock(&mu_);
  default_step_ = std::move(step);
}

FakeStep FakeOpenAiServer::NextStep() {
  absl::MutexLock lock(&mu_);
  if (script_.empty()) return default_step_;
  FakeStep step = std::move(script_.front());
  script_.pop_front();
  return step;
}

std::vector<RecordedRequest> FakeOpenAiServer::requests() {
  absl::MutexLock lock(&mu_);
  return requests_;
}

int FakeOpenAiServer::arrivals() {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(served_);
}

int FakeOpenAiServer::request_count() {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(requests_.size());
}

}  // namespace uavfarm::gateway::testing
