// Streaming: the SSE parser and chunk accumulator on their own, then "stream": true end to end
// — fake upstream streaming over chunked transfer, the gateway relaying each chunk to an HTTP
// client as it arrives, include_usage, cache replay, accounting, errors before and during the
// stream, and a client that hangs up.
#include <curl/curl.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "llm_gateway/gateway.h"
#include "llm_gateway/http_front.h"
#include "llm_gateway/providers/openai.h"
#include "llm_gateway/providers/sse.h"
#include "nlohmann/json.hpp"
#include "tests/unit/gateway/fake_openai_server.h"

namespace uavfarm::gateway {
namespace {

using nlohmann::json;
using testing::FakeOpenAiServer;
using testing::FakeStep;
using ::testing::HasSubstr;

constexpr char kKeyVar[] = "UAVFARM_STREAM_TEST_KEY";

std::vector<SseEvent> ParseAll(const std::vector<std::string>& pieces) {
  SseParser parser;
  std::vector<SseEvent> events;
  for (const std::string& piece : pieces) {
    parser.Feed(piece, [&](const SseEvent& e) {
      events.push_back(e);
      return true;
    });
  }
  return events;
}

TEST(SseParserTest, EventsSplitAcrossReadsAreReassembled) {
  const std::string stream = "data: {\"a\":1}\n\ndata: {\"b\":2}\n\ndata: [DONE]\n\n";
  std::vector<std::string> bytes;
  for (char c : stream) bytes.push_back(std::string(1, c));
  const std::vector<SseEvent> events = ParseAll(bytes);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].data, "{\"a\":1}");
  EXPECT_EQ(events[1].data, "{\"b\":2}");
  EXPECT_EQ(events[2].data, "[DONE]");
}

TEST(SseParserTest, CrlfAndCrEndLinesEvenWhenSplitBetweenReads) {
  const std::vector<SseEvent> events =
      ParseAll({"data: one\r", "\n\r", "\ndata: two\r\rdata:three\n\n"});
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].data, "one");
  EXPECT_EQ(events[1].data, "two");
  EXPECT_EQ(events[2].data, "three");  // No space after the colon is fine too.
}

TEST(SseParserTest, CommentsAndKeepAlivesAreSkippedAndDataLinesJoined) {
  const std::vector<SseEvent> events = ParseAll(
      {": keep-alive\n\n", ":\n", "id: 7\nretry: 100\ndata: first\ndata: second\n\n"});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].data, "first\nsecond");
  EXPECT_EQ(events[0].event, "");
}

TEST(SseParserTest, NamedEventsKeepTheirNameAndTheParserStopsWhenAsked) {
  SseParser parser;
  std::vector<SseEvent> seen;
  const bool go_on = parser.Feed(
      "event: error\ndata: {\"error\":{\"message\":\"boom\"}}\n\ndata: after\n\n",
      [&](const SseEvent& e) {
        seen.push_back(e);
        return e.event != "error";
      });
  EXPECT_FALSE(go_on);
  ASSERT_EQ(seen.size(), 1u);  // The event after the refused one is not parsed.
  EXPECT_EQ(seen[0].event, "error");
  EXPECT_THAT(seen[0].data, HasSubstr("boom"));
}

TEST(SseParserTest, AnEventIsOnlyDispatchedByItsBlankLine) {
  SseParser parser;
  int events = 0;
  parser.Feed("data: partial\n", [&](const SseEvent&) { return ++events, true; });
  EXPECT_EQ(events, 0);
  parser.Feed("\n", [&](const SseEvent&) { return ++events, true; });
  EXPECT_EQ(events, 1);
}

TEST(ChatChunkAccumulatorTest, FoldsContentToolCallsFinishAndUsage) {
  ChatChunkAccumulator acc;
  const char* chunks[] = {
      R"({"id":"c","model":"m-1","system_fingerprint":"fp_1","choices":[{"index":0,"delta":{"role":"assistant","content":""},"finish_reason":null}]})",
      R"({"choices":[{"index":0,"delta":{"content":"Hel"}}]})",
      R"({"choices":[{"index":0,"delta":{"content":"lo"}}]})",
      R"({"choices":[{"index":0,"delta":{"tool_calls":[{"index":0,"id":"call_1","type":"function","function":{"name":"fly","arguments":"{\"alt"}}]}}]})",
      R"({"choices":[{"index":0,"delta":{"tool_calls":[{"index":0,"function":{"arguments":"\": 5}"}}]}}]})",
      R"({"choices":[{"index":1,"delta":{"content":"other"}}]})",
      R"({"choices":[{"index":0,"delta":{},"finish_reason":"tool_calls"}]})",
      R"({"choices":[],"usage":{"prompt_tokens":11,"completion_tokens":7,"total_tokens":18,"completion_tokens_details":{"reasoning_tokens":3}}})",
  };
  for (const char* c : chunks) ASSERT_TRUE(acc.Add(json::parse(c)).ok()) << c;
  absl::StatusOr<ProviderReply> reply = acc.Reply();
  ASSERT_TRUE(reply.ok()) << reply.status();
  EXPECT_EQ(reply->content, "Hello");
  EXPECT_EQ(reply->model, "m-1");
  EXPECT_EQ(reply->finish_reason, "tool_calls");
  EXPECT_EQ(reply->prompt_tokens, 11);
  EXPECT_EQ(reply->completion_tokens, 7);
  EXPECT_EQ(reply->reasoning_tokens, 3);
  EXPECT_TRUE(acc.has_usage());
  EXPECT_TRUE(acc.finished());

  const json full = acc.ProviderJson();
  EXPECT_EQ(full["system_fingerprint"], "fp_1");
  EXPECT_EQ(full["usage"]["total_tokens"], 18);
  ASSERT_EQ(full["choices"].size(), 2u);
  const json& call = full["choices"][0]["message"]["tool_calls"][0];
  EXPECT_EQ(call["id"], "call_1");
  EXPECT_EQ(call["type"], "function");
  EXPECT_EQ(call["function"]["name"], "fly");
  EXPECT_EQ(call["function"]["arguments"], "{\"alt\": 5}");
  EXPECT_EQ(full["choices"][0]["finish_reason"], "tool_calls");
  EXPECT_EQ(full["choices"][1]["message"]["content"], "other");
  EXPECT_TRUE(full["choices"][1]["finish_reason"].is_null());
}

TEST(ChatChunkAccumulatorTest, NotAChunkIsRefusedAndNoChoiceIsNoReply) {
  ChatChunkAccumulator acc;
  EXPECT_FALSE(acc.Add(json::parse(R"({"object":"something else"})")).ok());
  EXPECT_FALSE(acc.Reply().ok());
  EXPECT_FALSE(acc.finished());
}

TEST(OpenAiRequestBodyTest, AStreamedCallAsksForAStreamWithUsage) {
  v1::CompleteRequest request;
  request.add_messages()->set_content("hi");
  v1::SamplingParams params;
  v1::ModelProfile profile;
  profile.set_model("m");
  const std::string key = "k";
  ProviderCall plain{request, params, profile, key, absl::InfiniteFuture(), 1, nullptr, {}, {}};
  EXPECT_FALSE(json::parse(OpenAiRequestBody(plain)).contains("stream"));
  const StreamSink sink = [](const StreamChunk&) { return true; };
  ProviderCall streamed{request, params, profile, key, absl::InfiniteFuture(), 1, &sink, {}, {}};
  const json body = json::parse(OpenAiRequestBody(streamed));
  EXPECT_EQ(body["stream"], true);
  EXPECT_EQ(body["stream_options"]["include_usage"], true);
}

// An HTTP client reading a streamed reply event by event, on its own thread.
class StreamClient {
 public:
  // Hangs up (the write callback refuses the bytes) once the first content chunk is read.
  bool hang_up_after_first_content = false;
  // Notified when the first chunk with content text arrives.
  absl::Notification first_content;

  void Start(const std::string& url, const std::string& body,
             std::vector<std::string> headers = {}) {
    body_ = body;
    headers_ = std::move(headers);
    thread_ = std::thread([this, url] { Run(url); });
  }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  ~StreamClient() { Join(); }

  long status() const { return status_; }
  const std::string& content_type() const { return content_type_; }
  const std::string& raw() const { return raw_; }
  std::vector<SseEvent> events() {
    absl::MutexLock lock(&mu_);
    return events_;
  }
  // The data of every event but [DONE], parsed.
  std::vector<json> chunks() {
    std::vector<json> out;
    for (const SseEvent& e : events()) {
      if (e.data != "[DONE]") out.push_back(json::parse(e.data));
    }
    return out;
  }
  std::string Content() {
    std::string text;
    for (const json& c : chunks()) {
      for (const json& choice : c.value("choices", json::array())) {
        const json delta = choice.value("delta", json::object());
        if (delta.contains("content") && delta["content"].is_string()) {
          text += delta["content"].get<std::string>();
        }
      }
    }
    return text;
  }
  std::string header(const std::string& name) {
    auto it = headers_seen_.find(name);
    return it == headers_seen_.end() ? "" : it->second;
  }

 private:
  void Run(const std::string& url) {
    CURL* curl = curl_easy_init();
    curl_slist* list = curl_slist_append(nullptr, "Content-Type: application/json");
    for (const std::string& h : headers_) list = curl_slist_append(list, h.c_str());
    curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
    curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body_.c_str());
    curl_easy_setopt(curl, CURLOPT_HTTPHEADER, list);
    curl_easy_setopt(curl, CURLOPT_TIMEOUT, 60L);
    curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, +[](char* d, size_t s, size_t n, void* u) {
      return static_cast<StreamClient*>(u)->OnBytes(absl::string_view(d, s * n)) ? s * n : 0;
    });
    curl_easy_setopt(curl, CURLOPT_WRITEDATA, this);
    curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION, +[](char* d, size_t s, size_t n, void* u) {
      absl::string_view line(d, s * n);
      const size_t colon = line.find(':');
      if (colon != absl::string_view::npos) {
        std::string name(line.substr(0, colon));
        for (char& c : name) c = static_cast<char>(std::tolower(c));
        static_cast<StreamClient*>(u)->headers_seen_[name] =
            std::string(absl::StripAsciiWhitespace(line.substr(colon + 1)));
      }
      return s * n;
    });
    curl_easy_setopt(curl, CURLOPT_HEADERDATA, this);
    curl_easy_perform(curl);
    curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &status_);
    char* type = nullptr;
    curl_easy_getinfo(curl, CURLINFO_CONTENT_TYPE, &type);
    if (type != nullptr) content_type_ = type;
    curl_slist_free_all(list);
    curl_easy_cleanup(curl);
  }

  bool OnBytes(absl::string_view bytes) {
    raw_.append(bytes.data(), bytes.size());
    bool go_on = true;
    parser_.Feed(bytes, [&](const SseEvent& e) {
      bool content = false;
      if (e.data != "[DONE]") {
        json chunk = json::parse(e.data, nullptr, false);
        if (chunk.is_object() && chunk.contains("choices") && chunk["choices"].is_array()) {
          for (const json& c : chunk["choices"]) {
            if (c.contains("delta") && c["delta"].value("content", "") != "") content = true;
          }
        }
      }
      {
        absl::MutexLock lock(&mu_);
        events_.push_back(e);
      }
      if (content && !first_content.HasBeenNotified()) {
        first_content.Notify();
        if (hang_up_after_first_content) go_on = false;
      }
      return go_on;
    });
    return go_on;
  }

  std::string body_;
  std::vector<std::string> headers_;
  std::thread thread_;
  long status_ = 0;
  std::string content_type_;
  std::string raw_;
  std::map<std::string, std::string> headers_seen_;
  SseParser parser_;
  absl::Mutex mu_;
  std::vector<SseEvent> events_ ABSL_GUARDED_BY(mu_);
};

class StreamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv(kKeyVar, "sk-stream-test-key", 1);
    v1::ModelProfile p;
    p.set_name("gen");
    p.set_provider("openai");
    p.set_base_url(fake_.base_url());
    p.set_model("fake-model");
    p.set_api_key_env(kKeyVar);
    p.set_max_retries(3);
    p.set_backoff_initial_s(0.01);
    p.set_backoff_max_s(0.05);
    p.set_timeout_s(60);
    p.set_usd_per_mtok_input(1.0);
    p.set_usd_per_mtok_output(2.0);
    GatewayOptions o;
    *o.config.add_profiles() = p;
    o.config.set_cache_mode(v1::CACHE_READ_WRITE);
    absl::StatusOr<std::unique_ptr<Gateway>> g = Gateway::Create(std::move(o));
    ASSERT_TRUE(g.ok()) << g.status();
    gateway_ = *std::move(g);
    absl::StatusOr<std::unique_ptr<HttpFront>> front = HttpFront::Start(gateway_.get(), {});
    ASSERT_TRUE(front.ok()) << front.status();
    front_ = *std::move(front);
    url_ = absl::StrCat("http://127.0.0.1:", front_->port(), "/v1/chat/completions");
  }

  static std::string Body(const std::string& content, bool include_usage = false,
                          bool stream = true) {
    json body = {{"model", "gen"},
                 {"stream", stream},
                 {"messages", json::array({{{"role", "user"}, {"content", content}}})}};
    if (include_usage) body["stream_options"] = {{"include_usage", true}};
    return body.dump();
  }

  const v1::ProfileStats* Row(const std::string& sweep) {
    stats_ = gateway_->Stats({});
    for (const auto& row : stats_.profiles()) {
      if (row.profile() == "gen" && row.sweep_id() == sweep) return &row;
    }
    return nullptr;
  }

  FakeOpenAiServer fake_;
  std::unique_ptr<Gateway> gateway_;
  std::unique_ptr<HttpFront> front_;
  std::string url_;
  v1::StatsResponse stats_;
};

TEST_F(StreamTest, TheFirstChunkReachesTheCallerBeforeTheProviderSendsTheLast) {
  // The fake holds its last piece until the caller has read the first content chunk: only a
  // gateway that forwards chunks as they come can finish this stream.
  absl::Notification* caller_saw_first = nullptr;
  std::atomic<bool> released_by_caller{false};
  StreamClient client;
  caller_saw_first = &client.first_content;
  FakeStep step = FakeStep::Success("one two three four");
  step.stream_chunks = 4;
  step.before_chunk = [&](int piece) {
    if (piece == 3) {
      released_by_caller = caller_saw_first->WaitForNotificationWithTimeout(absl::Seconds(30));
    }
  };
  fake_.Script({step});
  client.Start(url_, Body("fly"), {"X-Uavfarm-Sample-Key: s1", "X-Uavfarm-Sweep-Id: sw"});
  client.Join();

  EXPECT_TRUE(released_by_caller);
  EXPECT_EQ(client.status(), 200);
  EXPECT_THAT(client.content_type(), HasSubstr("text/event-stream"));
  EXPECT_EQ(client.Content(), "one two three four");
  std::vector<json> chunks = client.chunks();
  ASSERT_GE(chunks.size(), 6u);  // Role, four pieces, finish.
  const std::string id = chunks[0]["id"];
  EXPECT_EQ(id.rfind("chatcmpl-", 0), 0u);
  for (const json& c : chunks) {
    EXPECT_EQ(c["id"], id);
    EXPECT_EQ(c["object"], "chat.completion.chunk");
    EXPECT_EQ(c["model"], "fake-model");
    EXPECT_FALSE(c.contains("usage")) << c;  // Not asked for.
  }
  EXPECT_EQ(chunks.back()["choices"][0]["finish_reason"], "stop");
  ASSERT_FALSE(client.events().empty());
  EXPECT_EQ(client.events().back().data, "[DONE]");
  EXPECT_EQ(client.header("x-uavfarm-cache-hit"), "false");

  // Upstream was asked for a stream with usage even though the caller did not ask for usage,
  // and the call is accounted with it.
  const json upstream = json::parse(fake_.requests().at(0).body);
  EXPECT_EQ(upstream["stream"], true);
  EXPECT_EQ(upstream["stream_options"]["include_usage"], true);
  const v1::ProfileStats* row = Row("sw");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->calls(), 1);
  EXPECT_GT(row->prompt_tokens(), 0);
  EXPECT_EQ(row->completion_tokens(), 20);
  EXPECT_GT(row->cost_usd(), 0);
}

TEST_F(StreamTest, IncludeUsageGivesALastUsageChunkAndNullUsageElsewhere) {
  FakeStep step = FakeStep::Success("counted");
  step.prompt_tokens = 13;
  step.completion_tokens = 5;
  step.reasoning_tokens = 2;
  fake_.Script({step});
  StreamClient client;
  client.Start(url_, Body("usage please", /*include_usage=*/true),
               {"X-Uavfarm-Sample-Key: u1", "X-Uavfarm-Sweep-Id: usage"});
  client.Join();
  ASSERT_EQ(client.status(), 200);
  std::vector<json> chunks = client.chunks();
  ASSERT_GE(chunks.size(), 2u);
  const json& last = chunks.back();
  EXPECT_TRUE(last["choices"].empty());
  EXPECT_EQ(last["usage"]["prompt_tokens"], 13);
  EXPECT_EQ(last["usage"]["completion_tokens"], 5);
  EXPECT_EQ(last["usage"]["completion_tokens_details"]["reasoning_tokens"], 2);
  for (size_t i = 0; i + 1 < chunks.size(); ++i) {
    ASSERT_TRUE(chunks[i].contains("usage")) << chunks[i];
    EXPECT_TRUE(chunks[i]["usage"].is_null()) << chunks[i];
  }
  EXPECT_EQ(client.events().back().data, "[DONE]");
  const v1::ProfileStats* row = Row("usage");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->prompt_tokens(), 13);
  EXPECT_EQ(row->completion_tokens(), 5);
  EXPECT_EQ(row->reasoning_tokens(), 2);
  EXPECT_DOUBLE_EQ(row->cost_usd(), (13 * 1.0 + 5 * 2.0) / 1e6);
}

TEST_F(StreamTest, ACachedReplyReplaysAsTheSameStream) {
  fake_.Script({FakeStep::Success("cached words")});
  StreamClient first;
  first.Start(url_, Body("again"), {"X-Uavfarm-Sample-Key: c1"});
  first.Join();
  ASSERT_EQ(first.status(), 200);

  StreamClient second;
  second.Start(url_, Body("again", /*include_usage=*/true), {"X-Uavfarm-Sample-Key: c1"});
  second.Join();
  EXPECT_EQ(fake_.request_count(), 1);  // The second was served from the cache.
  EXPECT_EQ(second.status(), 200);
  EXPECT_THAT(second.content_type(), HasSubstr("text/event-stream"));
  EXPECT_EQ(second.header("x-uavfarm-cache-hit"), "true");
  EXPECT_EQ(second.Content(), "cached words");
  EXPECT_EQ(second.Content(), first.Content());
  std::vector<json> a = first.chunks(), b = second.chunks();
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a[0]["id"], b[0]["id"]);  // Both named after the cache key.
  EXPECT_EQ(b[0]["choices"][0]["delta"]["role"], "assistant");
  EXPECT_EQ(b[b.size() - 2]["choices"][0]["finish_reason"], "stop");
  EXPECT_TRUE(b.back()["choices"].empty());
  EXPECT_EQ(b.back()["usage"]["completion_tokens"], 20);
  EXPECT_EQ(second.events().back().data, "[DONE]");

  // The cache holds the complete reply: a non-streamed caller gets the same text.
  StreamClient plain;
  plain.Start(url_, Body("again", false, /*stream=*/false), {"X-Uavfarm-Sample-Key: c1"});
  plain.Join();
  EXPECT_EQ(fake_.request_count(), 1);
  EXPECT_EQ(json::parse(plain.raw())["choices"][0]["message"]["content"], "cached words");
}

TEST_F(StreamTest, ACachedToolCallReplaysAsToolCallDeltas) {
  FakeStep step = FakeStep::Success();
  step.choices_json = R"([{"index": 0, "message": {"role": "assistant", "content": null,
      "tool_calls": [{"id": "call_9", "type": "function",
                      "function": {"name": "takeoff", "arguments": "{\"alt\": 3}"}}]},
      "finish_reason": "tool_calls"}])";
  step.extra_body_json = R"({"system_fingerprint": "fp_tool"})";
  fake_.Script({step});
  StreamClient plain;
  plain.Start(url_, Body("tool", false, /*stream=*/false), {"X-Uavfarm-Sample-Key: t1"});
  plain.Join();
  ASSERT_EQ(plain.status(), 200);

  StreamClient replay;
  replay.Start(url_, Body("tool"), {"X-Uavfarm-Sample-Key: t1"});
  replay.Join();
  EXPECT_EQ(fake_.request_count(), 1);
  EXPECT_EQ(replay.header("x-uavfarm-cache-hit"), "true");
  json call;
  json finish;
  for (const json& c : replay.chunks()) {
    EXPECT_EQ(c["system_fingerprint"], "fp_tool");
    const json& choice = c["choices"][0];
    if (choice["delta"].contains("tool_calls")) call = choice["delta"]["tool_calls"][0];
    if (choice["finish_reason"].is_string()) finish = choice["finish_reason"];
  }
  EXPECT_EQ(call["index"], 0);
  EXPECT_EQ(call["id"], "call_9");
  EXPECT_EQ(call["function"]["name"], "takeoff");
  EXPECT_EQ(call["function"]["arguments"], "{\"alt\": 3}");
  EXPECT_EQ(finish, "tool_calls");
  EXPECT_EQ(replay.Content(), "");
}

TEST_F(StreamTest, AnErrorBeforeTheFirstChunkIsAnHttpErrorAndRetriesStillHappen) {
  fake_.Script({FakeStep::Error(400, "messages too long")});
  StreamClient refused;
  refused.Start(url_, Body("too long"));
  refused.Join();
  EXPECT_EQ(refused.status(), 400);
  EXPECT_THAT(refused.content_type(), HasSubstr("application/json"));
  EXPECT_THAT(json::parse(refused.raw())["error"]["message"].get<std::string>(),
              HasSubstr("messages too long"));

  // A 503 before any chunk is retried like any other attempt; the caller sees only the stream.
  fake_.Script({FakeStep::Error(503, "busy"), FakeStep::Success("after a retry")});
  StreamClient retried;
  retried.Start(url_, Body("retry"));
  retried.Join();
  EXPECT_EQ(retried.status(), 200);
  EXPECT_EQ(retried.Content(), "after a retry");
  EXPECT_EQ(retried.header("x-uavfarm-attempts"), "2");
}

TEST_F(StreamTest, AnErrorMidStreamEndsItWithAnErrorEventAndNothingIsCached) {
  FakeStep step = FakeStep::Success("never finished text");
  step.stream_chunks = 4;
  step.stream_error_after = 2;
  fake_.Script({step});
  StreamClient client;
  client.Start(url_, Body("break"), {"X-Uavfarm-Sample-Key: e1"});
  client.Join();
  EXPECT_EQ(client.status(), 200);  // The stream had started.
  std::vector<SseEvent> events = client.events();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().event, "error");
  const json error = json::parse(events.back().data);
  EXPECT_THAT(error["error"]["message"].get<std::string>(), HasSubstr("the model crashed"));
  for (const SseEvent& e : events) EXPECT_NE(e.data, "[DONE]");
  EXPECT_FALSE(client.Content().empty());  // The pieces before the error got through.
  EXPECT_EQ(fake_.request_count(), 1);     // Not retried: the caller had seen text.

  // Nothing was cached: the same request goes upstream again.
  fake_.Script({FakeStep::Success("second try")});
  StreamClient again;
  again.Start(url_, Body("break"), {"X-Uavfarm-Sample-Key: e1"});
  again.Join();
  EXPECT_EQ(fake_.request_count(), 2);
  EXPECT_EQ(again.Content(), "second try");
}

TEST_F(StreamTest, ACallerThatHangsUpAbortsTheUpstreamTransfer) {
  constexpr int kPieces = 400;
  FakeStep step = FakeStep::Success(std::string(kPieces, 'x'));
  step.stream_chunks = kPieces;
  step.chunk_delay = absl::Milliseconds(5);
  fake_.Script({step});
  StreamClient client;
  client.hang_up_after_first_content = true;
  client.Start(url_, Body("long reply"), {"X-Uavfarm-Sweep-Id: gone"});
  client.Join();
  ASSERT_TRUE(client.first_content.HasBeenNotified());

  // The fake's stream ends once the gateway has closed the upstream connection.
  for (int i = 0; i < 3000; ++i) {
    std::vector<testing::StreamRecord> streams = fake_.streams();
    if (!streams.empty() && streams[0].ended) break;
    absl::SleepFor(absl::Milliseconds(10));
  }
  std::vector<testing::StreamRecord> streams = fake_.streams();
  ASSERT_EQ(streams.size(), 1u);
  EXPECT_TRUE(streams[0].ended);
  EXPECT_TRUE(streams[0].cut);
  EXPECT_LT(streams[0].pieces_sent, kPieces);
  // The call failed (nothing to cache), and the front is free for the next caller.
  fake_.Script({FakeStep::Success("next")});
  StreamClient next;
  next.Start(url_, Body("long reply"));
  next.Join();
  EXPECT_EQ(next.Content(), "next");
}

TEST_F(StreamTest, StreamOptionsWithoutStreamIsRefused) {
  StreamClient client;
  json body = json::parse(Body("x", true, /*stream=*/false));
  client.Start(url_, body.dump());
  client.Join();
  EXPECT_EQ(client.status(), 400);
  EXPECT_THAT(client.raw(), HasSubstr("stream_options"));
  EXPECT_EQ(fake_.request_count(), 0);
}

}  // namespace
}  // namespace uavfarm::gateway
