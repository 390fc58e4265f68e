// The gateway under overload, end to end on loopback: a full admission queue answers 429 with
// Retry-After while health, metrics and cache hits are still answered; idle keep-alive
// connections do not delay a new request; callers that go away are not sent or are aborted;
// every request libcurl puts on the wire is counted.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <grpcpp/grpcpp.h>
#include <httplib.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "llm_gateway/client_connection.h"
#include "llm_gateway/gateway.h"
#include "llm_gateway/http_front.h"
#include "llm_gateway/server.h"
#include "nlohmann/json.hpp"
#include "uavfarm/v1/llm.grpc.pb.h"

namespace uavfarm::gateway {
namespace {

using nlohmann::json;

// Waits until `done`; gives up with a test failure after a minute rather than hanging the run
// (a bound for a condition that must come true, not a timing assertion).
void WaitFor(const std::function<bool()>& done) {
  const absl::Time give_up = absl::Now() + absl::Minutes(1);
  while (!done()) {
    if (absl::Now() > give_up) {
      ADD_FAILURE() << "condition not reached within a minute";
      return;
    }
    absl::SleepFor(absl::Milliseconds(2));
  }
}

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  // A safety net against a hung test, not a timing assertion.
  timeval tv{60, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  return fd;
}

bool SendAll(int fd, const std::string& data) {
  size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

// Reads one HTTP message (headers and a Content-Length body) from `fd`; "" on EOF or error.
// `pending` keeps bytes read past the message.
std::string ReadMessage(int fd, std::string* pending) {
  std::string& buf = *pending;
  size_t header_end;
  char chunk[4096];
  while ((header_end = buf.find("\r\n\r\n")) == std::string::npos) {
    const ssize_t n = ::recv(fd, chunk, sizeof(chunk), 0);
    if (n <= 0) return "";
    buf.append(chunk, static_cast<size_t>(n));
  }
  size_t length = 0;
  for (absl::string_view line : absl::StrSplit(buf.substr(0, header_end), "\r\n")) {
    if (absl::StartsWithIgnoreCase(line, "content-length:")) {
      if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(line.substr(15)), &length)) return "";
    }
  }
  while (buf.size() < header_end + 4 + length) {
    const ssize_t n = ::recv(fd, chunk, sizeof(chunk), 0);
    if (n <= 0) return "";
    buf.append(chunk, static_cast<size_t>(n));
  }
  std::string message = buf.substr(0, header_end + 4 + length);
  buf.erase(0, message.size());
  return message;
}

std::string Get(const std::string& path) {
  return absl::StrCat("GET ", path, " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
}

std::string PostChat(const std::string& content) {
  const std::string body = json{{"model", "gen"},
                                {"messages", {{{"role", "user"}, {"content", content}}}},
                                {"sample_key", "k"},
                                {"temperature", 0}}
                               .dump();
  return absl::StrCat("POST /v1/chat/completions HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      "Content-Type: application/json\r\nContent-Length: ",
                      body.size(), "\r\n\r\n", body);
}

// An OpenAI-compatible upstream on raw sockets, so a test controls each connection: it can
// hang a request until released (noticing when the gateway closes the connection) or reset a
// reused connection right after reading a request, before any byte of a response.
class RawUpstream {
 public:
  enum class Mode { kAnswer, kHang, kResetReused };

  RawUpstream() {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    ::listen(listen_fd_, 128);
    socklen_t len = sizeof(addr);
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    acceptor_ = std::thread([this] { Accept(); });
  }
  ~RawUpstream() {
    stopping_ = true;
    ::shutdown(listen_fd_, SHUT_RDWR);
    ::close(listen_fd_);
    acceptor_.join();
    absl::MutexLock lock(&mu_);
    for (std::thread& t : connections_) t.join();
  }

  std::string base_url() const { return absl::StrCat("http://127.0.0.1:", port_, "/v1"); }
  void set_mode(Mode mode) { mode_ = mode; }
  void Release() { released_ = true; }
  int received() const { return received_; }
  int hanging() const { return hanging_; }
  int closed_while_hanging() const { return closed_while_hanging_; }

 private:
  void Accept() {
    while (!stopping_) {
      const int fd = ::accept(listen_fd_, nullptr, nullptr);
      if (fd < 0) return;
      absl::MutexLock lock(&mu_);
      connections_.emplace_back([this, fd] { Serve(fd); });
    }
  }

  void Serve(int fd) {
    std::string pending;
    for (int served = 0; !stopping_; ++served) {
      if (!WaitReadable(fd)) break;
      if (ReadMessage(fd, &pending).empty()) break;
      ++received_;
      if (mode_ == Mode::kResetReused && served > 0) {
        linger hard{1, 0};  // Close with a reset: the client sees its reused connection die.
        ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &hard, sizeof(hard));
        break;
      }
      if (mode_ == Mode::kHang && !Hang(fd)) break;
      const std::string body =
          R"({"id":"x","object":"chat.completion","created":0,"model":"m","choices":[{"index":0,)"
          R"("message":{"role":"assistant","content":"ok"},"finish_reason":"stop"}],)"
          R"("usage":{"prompt_tokens":1,"completion_tokens":1,"total_tokens":2}})";
      if (!SendAll(fd, absl::StrCat("HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n"
                                    "Content-Length: ", body.size(), "\r\n\r\n", body))) {
        break;
      }
    }
    ::close(fd);
  }

  bool WaitReadable(int fd) {
    while (!stopping_) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) != 0) return true;
    }
    return false;
  }

  // Holds the request until Release(); false if the client closed the connection first.
  bool Hang(int fd) {
    ++hanging_;
    while (!released_ && !stopping_) {
      pollfd p{fd, POLLIN | POLLRDHUP, 0};
      if (::poll(&p, 1, 20) > 0) {
        char c;
        if (::recv(fd, &c, 1, MSG_PEEK) <= 0) {
          ++closed_while_hanging_;
          --hanging_;
          return false;
        }
      }
    }
    --hanging_;
    return !stopping_;
  }

  int listen_fd_ = -1;
  int port_ = 0;
  std::thread acceptor_;
  std::atomic<bool> stopping_{false};
  std::atomic<Mode> mode_{Mode::kAnswer};
  std::atomic<bool> released_{false};
  std::atomic<int> received_{0};
  std::atomic<int> hanging_{0};
  std::atomic<int> closed_while_hanging_{0};
  absl::Mutex mu_;
  std::vector<std::thread> connections_ ABSL_GUARDED_BY(mu_);
};

// The value of a Prometheus sample line beginning with `prefix`, summed over matching lines.
double Metric(const std::string& text, const std::string& prefix) {
  double total = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (!absl::StartsWith(line, prefix)) continue;
    double v = 0;
    if (absl::SimpleAtod(line.substr(line.rfind(' ') + 1), &v)) total += v;
  }
  return total;
}

class OverloadTest : public ::testing::Test {
 protected:
  void Start(int max_concurrency, int max_queued, v1::CacheMode cache = v1::CACHE_READ_WRITE) {
    v1::ModelProfile p;
    p.set_name("gen");
    p.set_provider("openai");
    p.set_base_url(upstream_.base_url());
    p.set_model("m");
    p.set_max_concurrency(max_concurrency);
    p.set_max_queued(max_queued);
    p.set_max_retries(-1);  // None.
    p.set_timeout_s(120);
    p.set_usd_per_mtok_input(1);
    p.set_usd_per_mtok_output(1);
    GatewayOptions o;
    *o.config.add_profiles() = p;
    o.config.set_cache_mode(cache);
    absl::StatusOr<std::unique_ptr<Gateway>> g = Gateway::Create(std::move(o));
    ASSERT_TRUE(g.ok()) << g.status();
    gateway_ = *std::move(g);
    HttpFrontOptions http;
    absl::StatusOr<std::unique_ptr<HttpFront>> front = HttpFront::Start(gateway_.get(), http);
    ASSERT_TRUE(front.ok()) << front.status();
    front_ = *std::move(front);
  }
  void TearDown() override {
    upstream_.Release();
    for (std::thread& t : callers_) t.join();
    if (front_) front_->Stop();
  }

  // Sends `request` on a new connection from another thread; the connection stays open.
  void CallInBackground(const std::string& request) {
    callers_.emplace_back([this, request] {
      const int fd = Connect(front_->port());
      std::string pending;
      SendAll(fd, request);
      ReadMessage(fd, &pending);
      ::close(fd);
    });
  }
  std::string Metrics() { return gateway_->PrometheusMetrics(); }
  double QueueDepth() { return Metric(Metrics(), "uavfarm_gateway_queue_depth{"); }

  RawUpstream upstream_;
  std::unique_ptr<Gateway> gateway_;
  std::unique_ptr<HttpFront> front_;
  std::vector<std::thread> callers_;
};

TEST_F(OverloadTest, IdleKeepAliveConnectionsDoNotDelayANewRequest) {
  Start(4, 0);
  // 64 clients each make a request and keep the connection open, idle, as keep-alive
  // clients do; each holds a server thread while it idles.
  std::vector<int> idle;
  std::string pending;
  for (int i = 0; i < 64; ++i) {
    const int fd = Connect(front_->port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(SendAll(fd, Get("/healthz")));
    ASSERT_TRUE(absl::StartsWith(ReadMessage(fd, &pending), "HTTP/1.1 200"));
    idle.push_back(fd);
  }
  const int fresh = Connect(front_->port());
  ASSERT_TRUE(SendAll(fresh, Get("/healthz")));
  EXPECT_TRUE(absl::StartsWith(ReadMessage(fresh, &pending), "HTTP/1.1 200"));
  // Every idle connection is still open and served: the answer above did not wait for one of
  // them to be closed by the keep-alive timeout.
  for (int fd : idle) {
    ASSERT_TRUE(SendAll(fd, Get("/healthz")));
    EXPECT_TRUE(absl::StartsWith(ReadMessage(fd, &pending), "HTTP/1.1 200"));
    ::close(fd);
  }
  ::close(fresh);
}

TEST_F(OverloadTest, FullQueueAnswers429WhileHealthMetricsAndCacheHitsStillAnswer) {
  Start(/*max_concurrency=*/1, /*max_queued=*/2);
  httplib::Client client("127.0.0.1", front_->port());
  client.set_read_timeout(60, 0);
  // A reply in the cache, made while the upstream still answers.
  const std::string cached = PostChat("cached question");
  {
    const int fd = Connect(front_->port());
    std::string pending;
    SendAll(fd, cached);
    ASSERT_TRUE(absl::StartsWith(ReadMessage(fd, &pending), "HTTP/1.1 200"));
    ::close(fd);
  }
  ASSERT_EQ(upstream_.received(), 1);
  // Now the upstream hangs: one call in flight, two waiting — the queue is full.
  upstream_.set_mode(RawUpstream::Mode::kHang);
  CallInBackground(PostChat("in flight"));
  WaitFor([&] { return upstream_.hanging() == 1; });
  CallInBackground(PostChat("queued 1"));
  CallInBackground(PostChat("queued 2"));
  WaitFor([&] { return QueueDepth() == 2; });

  httplib::Result refused = client.Post(
      "/v1/chat/completions",
      json{{"model", "gen"}, {"messages", {{{"role", "user"}, {"content", "one too many"}}}}}
          .dump(),
      "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 429);
  EXPECT_TRUE(refused->has_header("Retry-After"));
  EXPECT_GE(std::atoi(refused->get_header_value("Retry-After").c_str()), 1);
  EXPECT_NE(refused->get_header_value("x-should-retry"), "false");
  const json error = json::parse(refused->body)["error"];
  EXPECT_EQ(error["code"], "rate_limit_exceeded");
  EXPECT_NE(error["code"], "budget_exhausted");

  httplib::Result health = client.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  httplib::Result metrics = client.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 200);
  EXPECT_EQ(Metric(metrics->body, "uavfarm_gateway_queue_full_total{"), 1);
  const int fd = Connect(front_->port());
  std::string pending;
  SendAll(fd, cached);
  const std::string hit = ReadMessage(fd, &pending);
  ::close(fd);
  EXPECT_TRUE(absl::StartsWith(hit, "HTTP/1.1 200")) << hit;
  EXPECT_TRUE(absl::StrContains(absl::AsciiStrToLower(hit), "x-uavfarm-cache-hit: true"));
  // All of it was answered while the queue stayed full and the upstream held its call.
  EXPECT_EQ(QueueDepth(), 2);
  EXPECT_EQ(upstream_.hanging(), 1);
  EXPECT_EQ(upstream_.received(), 2);
}

TEST_F(OverloadTest, CallerThatDisconnectsWhileQueuedIsNeverSent) {
  Start(/*max_concurrency=*/1, /*max_queued=*/0, v1::CACHE_OFF);
  upstream_.set_mode(RawUpstream::Mode::kHang);
  CallInBackground(PostChat("in flight"));
  WaitFor([&] { return upstream_.hanging() == 1; });
  const int fd = Connect(front_->port());
  SendAll(fd, PostChat("gives up"));
  WaitFor([&] { return QueueDepth() == 1; });
  ::close(fd);
  WaitFor([&] { return Metric(Metrics(), "uavfarm_gateway_cancelled_total{") == 1; });
  EXPECT_EQ(QueueDepth(), 0);
  upstream_.set_mode(RawUpstream::Mode::kAnswer);
  upstream_.Release();
  for (std::thread& t : callers_) t.join();
  callers_.clear();
  // A later call goes out; the one that gave up never did.
  const int next = Connect(front_->port());
  std::string pending;
  SendAll(next, PostChat("next"));
  EXPECT_TRUE(absl::StartsWith(ReadMessage(next, &pending), "HTTP/1.1 200"));
  ::close(next);
  EXPECT_EQ(upstream_.received(), 2);  // "in flight" and "next".
  EXPECT_EQ(Metric(Metrics(), "uavfarm_gateway_upstream_requests_total{"), 2);
}

TEST_F(OverloadTest, CallerThatDisconnectsInFlightAbortsTheUpstreamRequest) {
  Start(/*max_concurrency=*/4, /*max_queued=*/0, v1::CACHE_OFF);
  upstream_.set_mode(RawUpstream::Mode::kHang);
  const int fd = Connect(front_->port());
  SendAll(fd, PostChat("gives up in flight"));
  WaitFor([&] { return upstream_.hanging() == 1; });
  ::close(fd);
  // The gateway closes its connection to the upstream (a provider stops generating then).
  WaitFor([&] { return upstream_.closed_while_hanging() == 1; });
  // The call's counters are updated one after another as it ends: wait for the last of them.
  WaitFor([&] {
    const std::string m = Metrics();
    return Metric(m, "uavfarm_gateway_cancelled_total{") == 1 &&
           Metric(m, "uavfarm_gateway_failures_total{") == 1 &&
           Metric(m, "uavfarm_gateway_in_flight{") == 0;
  });
  const std::string metrics = Metrics();
  EXPECT_EQ(Metric(metrics, "uavfarm_gateway_upstream_requests_total{"), 1);
  EXPECT_EQ(Metric(metrics, "uavfarm_gateway_failures_total{"), 1);
  EXPECT_EQ(Metric(metrics, "uavfarm_gateway_cost_usd_total{"), 0);  // No reply, no bill.
  EXPECT_EQ(Metric(metrics, "uavfarm_gateway_in_flight{"), 0);
  EXPECT_EQ(upstream_.received(), 1);  // Aborted, not retried.
}

TEST_F(OverloadTest, EveryRequestLibcurlSendsIsCounted) {
  Start(/*max_concurrency=*/1, /*max_queued=*/0, v1::CACHE_OFF);
  // Each request on a reused connection is read and then reset; libcurl re-sends it on a
  // fresh connection by itself, which the gateway's own attempt count never sees.
  upstream_.set_mode(RawUpstream::Mode::kResetReused);
  for (int i = 0; i < 5; ++i) {
    const int fd = Connect(front_->port());
    std::string pending;
    SendAll(fd, PostChat(absl::StrCat("call ", i)));
    EXPECT_TRUE(absl::StartsWith(ReadMessage(fd, &pending), "HTTP/1.1 200"));
    ::close(fd);
  }
  EXPECT_GT(upstream_.received(), 5);  // The resets did cause re-sends.
  EXPECT_EQ(Metric(Metrics(), "uavfarm_gateway_upstream_requests_total{"),
            upstream_.received());
}

TEST_F(OverloadTest, ResendThatWouldExceedRpmIsNotSent) {
  v1::ModelProfile p;
  p.set_name("gen");
  p.set_provider("openai");
  p.set_base_url(upstream_.base_url());
  p.set_model("m");
  p.set_rpm(2);
  p.set_rpm_burst(2);
  p.set_max_retries(-1);  // None: the refused re-send fails the call.
  GatewayOptions o;
  *o.config.add_profiles() = p;
  o.config.set_cache_mode(v1::CACHE_OFF);
  std::unique_ptr<Gateway> gateway = *Gateway::Create(std::move(o));
  upstream_.set_mode(RawUpstream::Mode::kResetReused);
  v1::CompleteRequest r;
  r.set_profile("gen");
  r.add_messages()->set_role("user");
  r.mutable_messages(0)->set_content("first");
  r.set_sample_key("a");
  ASSERT_TRUE(gateway->Complete(r).ok());  // A fresh connection: answered.
  // The second request goes out on the reused connection, which dies; the window has room
  // for it but not for libcurl's re-send, so that is not sent.
  r.set_sample_key("b");
  absl::StatusOr<v1::CompleteResponse> second = gateway->Complete(r);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find("exceed the profile's rpm"), std::string::npos)
      << second.status();
  EXPECT_EQ(upstream_.received(), 2);  // Never more than rpm in the window.
  EXPECT_EQ(Metric(gateway->PrometheusMetrics(), "uavfarm_gateway_upstream_requests_total{"),
            2);
}

TEST(OverloadGrpcTest, FullQueueAndCancelledRpcs) {
  RawUpstream upstream;
  upstream.set_mode(RawUpstream::Mode::kHang);
  GatewayServerOptions o;
  v1::ModelProfile* p = o.gateway.config.add_profiles();
  p->set_name("gen");
  p->set_provider("openai");
  p->set_base_url(upstream.base_url());
  p->set_model("m");
  p->set_max_concurrency(1);
  p->set_max_queued(1);
  p->set_max_retries(-1);
  o.gateway.config.set_cache_mode(v1::CACHE_OFF);
  o.http_enabled = false;
  std::unique_ptr<GatewayServer> server = *GatewayServer::Start(std::move(o));
  auto stub = v1::LlmGateway::NewStub(
      grpc::CreateChannel(server->grpc_target(), grpc::InsecureChannelCredentials()));
  auto request = [](const std::string& content) {
    v1::CompleteRequest r;
    r.set_profile("gen");
    r.add_messages()->set_role("user");
    r.mutable_messages(0)->set_content(content);
    r.set_sample_key(content);
    return r;
  };
  std::vector<std::thread> calls;
  calls.emplace_back([&] { (void)server->gateway().Complete(request("in flight")); });
  WaitFor([&] { return upstream.hanging() == 1; });
  // A queued RPC that its client cancels leaves the queue unsent.
  grpc::ClientContext cancelled_context;
  std::atomic<int> cancelled_code{-1};
  calls.emplace_back([&] {
    v1::CompleteResponse response;
    cancelled_code = stub->Complete(&cancelled_context, request("cancelled"), &response)
                         .error_code();
  });
  WaitFor([&] {
    return Metric(server->gateway().PrometheusMetrics(), "uavfarm_gateway_queue_depth{") == 1;
  });
  // The queue (max_queued 1) is full: refused at once, transient, with when to come back.
  grpc::ClientContext context;
  v1::CompleteResponse response;
  grpc::Status refused = stub->Complete(&context, request("one too many"), &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const auto& trailers = context.GetServerTrailingMetadata();
  EXPECT_EQ(trailers.count(kShouldRetryMetadata), 0u);
  auto retry_after = trailers.find(kRetryAfterMsMetadata);
  ASSERT_NE(retry_after, trailers.end());
  EXPECT_GE(std::atoi(std::string(retry_after->second.data(), retry_after->second.size()).c_str()),
            1000);
  cancelled_context.TryCancel();
  WaitFor([&] {
    return Metric(server->gateway().PrometheusMetrics(), "uavfarm_gateway_cancelled_total{") == 1;
  });
  upstream.set_mode(RawUpstream::Mode::kAnswer);
  upstream.Release();
  for (std::thread& t : calls) t.join();
  EXPECT_EQ(cancelled_code, static_cast<int>(grpc::StatusCode::CANCELLED));
  EXPECT_EQ(upstream.received(), 1);  // Only the call in flight reached the upstream.
  server->Stop();
}

TEST(ClientConnection, FindsTheServerSideSocketAndSeesItsPeerClose) {
  const int server = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ::listen(server, 4);
  socklen_t len = sizeof(addr);
  ::getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  const int client = Connect(port);
  const int accepted = ::accept(server, nullptr, nullptr);
  sockaddr_in peer{};
  len = sizeof(peer);
  ::getsockname(client, reinterpret_cast<sockaddr*>(&peer), &len);
  const int client_port = ntohs(peer.sin_port);
  // The client's socket in this process has the mirrored endpoints; the accepted one is found.
  EXPECT_EQ(ClientConnection::FindSocket("127.0.0.1", client_port, "127.0.0.1", port), accepted);
  ClientConnection connection("127.0.0.1", client_port, "127.0.0.1", port);
  EXPECT_FALSE(connection.Closed());
  SendAll(client, "pending bytes the server has not read");
  EXPECT_FALSE(connection.Closed());
  ::close(client);
  WaitFor([&] { return connection.Closed(); });
  ::close(accepted);
  ::close(server);
}

}  // namespace
}  // namespace uavfarm::gateway
