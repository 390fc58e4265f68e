// The HTTP front as a faithful OpenAI-compatible proxy, over real HTTP against the fake
// upstream on 127.0.0.1: request fields forwarded verbatim (and keyed) or refused by name,
// replies kept as the provider sent them (tool calls, every choice, system_fingerprint, usage
// details), the provider's error code/type/param, x-request-id, n > 1, GET /v1/models/{id},
// and cache control (headers, and no silent reuse of unkeyed samples).
#include <curl/curl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "llm_gateway/cache.h"
#include "llm_gateway/cache_key.h"
#include "llm_gateway/log.h"
#include "llm_gateway/providers/synthetic/synthetic_provider.h"
#include "llm_gateway/server.h"
#include "nlohmann/json.hpp"
#include "tests/unit/gateway/fake_openai_server.h"

namespace uavfarm::gateway {
namespace {

using nlohmann::json;
using testing::FakeOpenAiServer;
using testing::FakeStep;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kSecret[] = "sk-fidelity-Qw93SECRETplugh2208";
constexpr char kKeyVar[] = "UAVFARM_GATEWAY_FIDELITY_KEY";

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/gwf_" + std::to_string(::getpid()) + "_" + name;
}

struct HttpReply {
  long status = 0;
  std::map<std::string, std::string> headers;  // Lower-cased names.
  std::string body;
  json Json() const { return json::parse(body, nullptr, false); }
  std::string Header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? "" : it->second;
  }
};

// One request with libcurl: a POST when `body` is non-empty, else a GET.
HttpReply Http(const std::string& url, const std::string& body = "",
               const std::vector<std::string>& headers = {}) {
  HttpReply reply;
  CURL* curl = curl_easy_init();
  curl_slist* list = curl_slist_append(nullptr, "Content-Type: application/json");
  for (const std::string& h : headers) list = curl_slist_append(list, h.c_str());
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  if (!body.empty()) curl_easy_setopt(curl, CURLOPT_POSTFIELDS, body.c_str());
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

v1::ModelProfile FakeProfile(const FakeOpenAiServer& fake, const std::string& name = "gen") {
  v1::ModelProfile p;
  p.set_name(name);
  p.set_provider("openai");
  p.set_base_url(fake.base_url());
  p.set_model("fake-model");
  p.set_api_key_env(kKeyVar);
  p.set_max_retries(2);
  p.set_backoff_initial_s(0.01);
  p.set_backoff_max_s(0.02);
  p.set_timeout_s(10);
  p.set_usd_per_mtok_input(1.0);
  p.set_usd_per_mtok_output(2.0);
  return p;
}

v1::ModelProfile SyntheticProfile(const std::string& name = "syn") {
  v1::ModelProfile p;
  p.set_name(name);
  p.set_provider("synthetic");
  p.set_model("syn");
  return p;
}

// A provider that answers with text only and forwards nothing beyond it (the default of
// Provider::ForwardsRequestFields), to see the harmless fields let through.
class TextOnlyProvider : public Provider {
 public:
  AttemptOutcome Attempt(const ProviderCall&) override {
    ProviderReply reply;
    reply.content = "text only";
    reply.finish_reason = "stop";
    return AttemptOutcome::Success(reply);
  }
};

class GatewayFidelityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv(kKeyVar, kSecret, 1);
    SetLogSink([this](absl::string_view line) {
      absl::MutexLock lock(&mu_);
      log_.emplace_back(line);
    });
  }
  void TearDown() override {
    server_.reset();
    SetLogSink(nullptr);
    for (const std::string& line : Log()) EXPECT_THAT(line, Not(HasSubstr(kSecret)));
  }
  std::vector<std::string> Log() {
    absl::MutexLock lock(&mu_);
    return log_;
  }

  void Start(std::vector<v1::ModelProfile> profiles, const std::string& token = "",
             const std::string& cache_path = "") {
    GatewayServerOptions o;
    for (const v1::ModelProfile& p : profiles) *o.gateway.config.add_profiles() = p;
    o.gateway.config.set_cache_path(cache_path);
    synthetic::RegisterSyntheticProvider(&o.gateway.providers);
    o.gateway.providers.Register("textonly", [](const v1::ModelProfile&, const ProviderContext&)
                                     -> absl::StatusOr<std::unique_ptr<Provider>> {
      return std::unique_ptr<Provider>(new TextOnlyProvider);
    });
    o.grpc_address = "";
    o.bearer_token = token;
    absl::StatusOr<std::unique_ptr<GatewayServer>> server = GatewayServer::Start(std::move(o));
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
    base_ = absl::StrCat("http://127.0.0.1:", server_->http_port());
  }
  HttpReply Chat(const json& body, const std::vector<std::string>& headers = {}) {
    return Http(base_ + "/v1/chat/completions", body.dump(), headers);
  }
  json Sent(size_t i) { return json::parse(fake_.requests().at(i).body); }

  FakeOpenAiServer fake_;
  std::unique_ptr<GatewayServer> server_;
  std::string base_;
  absl::Mutex mu_;
  std::vector<std::string> log_;
};

json Messages(const std::string& text) {
  return json::array({{{"role", "system"}, {"content", "You write drone code."}},
                      {{"role", "user"}, {"content", text}}});
}

// Request fields the gateway does not model, as an OpenAI SDK sends them.
json UnmodelledFields() {
  return {
      {"tools", json::array({{{"type", "function"},
                              {"function",
                               {{"name", "fly_to"},
                                {"description", "Fly to a NED point."},
                                {"parameters",
                                 {{"type", "object"},
                                  {"properties", {{"x", {{"type", "number"}}}}},
                                  {"required", json::array({"x"})}}}}}}})},
      {"tool_choice", "auto"},
      {"parallel_tool_calls", false},
      {"response_format", {{"type", "json_object"}}},
      {"stop", json::array({"\n\n", "END"})},
      {"logprobs", true},
      {"top_logprobs", 2},
      {"frequency_penalty", 0.25},
      {"presence_penalty", -0.5},
      {"logit_bias", {{"50256", -100}}},
      {"user", "researcher-7"},
      {"metadata", {{"run", "a"}}},
      {"store", false},
      {"service_tier", "default"},
      {"prediction", {{"type", "content"}, {"content", "aw.takeoff()"}}},
  };
}

TEST_F(GatewayFidelityTest, UnmodelledFieldsReachTheProviderVerbatimAndAreKeyed) {
  Start({FakeProfile(fake_)});
  json body = {{"model", "gen"}, {"messages", Messages("take off")}, {"temperature", 0},
               {"max_tokens", 64}, {"sample_key", "s1"}, {"sweep_id", "sw"},
               {"sweep_budget_usd", 5}};
  body.update(UnmodelledFields());
  HttpReply r = Chat(body);
  ASSERT_EQ(r.status, 200) << r.body;
  json sent = Sent(0);
  const json fields = UnmodelledFields();
  for (const auto& [name, value] : fields.items()) {
    EXPECT_EQ(sent[name], value) << name;
  }
  EXPECT_EQ(sent["model"], "fake-model");  // The profile's model, not the caller's "gen".
  EXPECT_EQ(sent["max_tokens"], 64);
  // The uavfarm fields are the gateway's: consumed, not forwarded.
  for (const char* consumed : {"sample_key", "sweep_id", "sweep_budget_usd"}) {
    EXPECT_FALSE(sent.contains(consumed)) << consumed;
  }

  // The same request again is a hit; one field changed is another request.
  EXPECT_EQ(Chat(body).Json()["uavfarm"]["cache_hit"], true);
  EXPECT_EQ(fake_.request_count(), 1);
  json other_stop = body;
  other_stop["stop"] = "END";
  EXPECT_EQ(Chat(other_stop).Json()["uavfarm"]["cache_hit"], false);
  json no_tools = body;
  no_tools.erase("tools");
  EXPECT_EQ(Chat(no_tools).Json()["uavfarm"]["cache_hit"], false);
  EXPECT_EQ(fake_.request_count(), 3);

  // A field the gateway sets itself cannot be overridden through extra_json (gRPC callers).
  v1::CompleteRequest grpc_style;
  grpc_style.set_profile("gen");
  grpc_style.add_messages()->set_role("user");
  grpc_style.mutable_messages(0)->set_content("x");
  grpc_style.set_extra_json(R"({"model": "other-model"})");
  absl::StatusOr<v1::CompleteResponse> refused = server_->gateway().Complete(grpc_style);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("'model'"));
}

TEST_F(GatewayFidelityTest, MalformedFieldsAreA400NamingThem) {
  Start({FakeProfile(fake_)});
  for (const auto& [field, value, expected] :
       std::vector<std::tuple<std::string, json, std::string>>{
           {"temperature", "hot", "'temperature' must be a number"},
           {"tools", "fly", "'tools' must be an array"},
           {"n", 1.5, "'n' must be an integer"},
           {"n", 0, "'n' must be in [1, 128]"},
           {"logprobs", "yes", "'logprobs' must be a boolean"},
       }) {
    json body = {{"model", "gen"}, {"messages", Messages("x")}, {field, value}};
    HttpReply r = Chat(body);
    EXPECT_EQ(r.status, 400) << field;
    EXPECT_THAT(r.Json()["error"]["message"].get<std::string>(), HasSubstr(expected));
  }
  EXPECT_EQ(fake_.request_count(), 0);
}

TEST_F(GatewayFidelityTest, ToolCallsRoundTripVerbatim) {
  const json tool_calls = json::array(
      {{{"id", "call_abc123"},
        {"type", "function"},
        {"function", {{"name", "fly_to"}, {"arguments", "{\"x\": 5}"}}}}});
  FakeStep calls;
  calls.choices_json = json::array({{{"index", 0},
                                     {"message",
                                      {{"role", "assistant"},
                                       {"content", nullptr},
                                       {"tool_calls", tool_calls}}},
                                     {"logprobs", nullptr},
                                     {"finish_reason", "tool_calls"}}})
                           .dump();
  calls.extra_body_json = R"({"system_fingerprint": "fp_tools_1"})";
  fake_.Script({calls, FakeStep::Success("flown")});
  Start({FakeProfile(fake_)});
  json body = {{"model", "gen"}, {"messages", Messages("fly 5 m north")},
               {"tools", UnmodelledFields()["tools"]}, {"sample_key", "t1"}};
  HttpReply r = Chat(body);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Sent(0)["tools"], body["tools"]);
  json reply = r.Json();
  const json& message = reply["choices"][0]["message"];
  EXPECT_EQ(message["tool_calls"], tool_calls);
  EXPECT_TRUE(message["content"].is_null());
  EXPECT_EQ(reply["choices"][0]["finish_reason"], "tool_calls");
  EXPECT_EQ(reply["system_fingerprint"], "fp_tools_1");

  // The caller sends the assistant's tool call and the tool's result back.
  json next = body;
  next["messages"].push_back(message);
  const json tool_result = {{"role", "tool"}, {"tool_call_id", "call_abc123"},
                            {"content", "arrived at x=5"}};
  next["messages"].push_back(tool_result);
  r = Chat(next);
  ASSERT_EQ(r.status, 200) << r.body;
  json sent = Sent(1);
  ASSERT_EQ(sent["messages"].size(), 4u);
  EXPECT_EQ(sent["messages"][2], message);
  EXPECT_EQ(sent["messages"][3], tool_result);
  EXPECT_EQ(r.Json()["choices"][0]["message"]["content"], "flown");
  // The tool result is part of the key: another result is another request.
  next["messages"][3]["content"] = "blocked by a wall";
  EXPECT_EQ(Chat(next).Json()["uavfarm"]["cache_hit"], false);
  EXPECT_EQ(fake_.request_count(), 3);
}

TEST_F(GatewayFidelityTest, AProviderThatCannotHonourAFieldRefusesItByName) {
  v1::ModelProfile text_only;
  text_only.set_name("plain");
  text_only.set_provider("textonly");
  Start({SyntheticProfile(), text_only});
  json body = {{"model", "syn"}, {"messages", Messages("x")},
               {"tools", UnmodelledFields()["tools"]}};
  HttpReply r = Chat(body);
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.Json()["error"]["message"],
            "profile 'syn' (provider synthetic) cannot honour request field 'tools'");
  body = {{"model", "syn"}, {"messages", Messages("x")}, {"n", 2}};
  r = Chat(body);
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.Json()["error"]["message"],
            "profile 'syn' (provider synthetic) cannot honour request field 'n'");
  body["messages"].push_back({{"role", "assistant"}, {"content", "hi"}, {"name", "bot"}});
  body["stop"] = "END";
  r = Chat(body);
  EXPECT_EQ(r.Json()["error"]["message"],
            "profile 'syn' (provider synthetic) cannot honour request fields 'n', 'stop', "
            "'messages[2].name'");

  // Labels of the call change no answer: let through.
  body = {{"model", "plain"}, {"messages", Messages("x")}, {"user", "u1"},
          {"metadata", {{"k", "v"}}}, {"store", true}};
  r = Chat(body);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json()["choices"][0]["message"]["content"], "text only");
  body["response_format"] = {{"type", "json_object"}};
  EXPECT_EQ(Chat(body).status, 400);
}

TEST_F(GatewayFidelityTest, TheProvidersErrorCodeTypeParamAndStatusPassThrough) {
  const std::string context_error =
      R"({"error": {"message": "This model's maximum context length is 8192 tokens.",
          "type": "invalid_request_error", "param": "messages",
          "code": "context_length_exceeded"}})";
  FakeStep too_long = FakeStep::Raw(400, context_error, "application/json");
  too_long.headers = {{"x-request-id", "req_upstream_400"}};
  FakeStep unprocessable = FakeStep::Raw(
      422, R"({"error": {"message": "bad schema", "type": "invalid_request_error",
                "param": "response_format", "code": "invalid_json_schema"}})",
      "application/json");
  FakeStep too_large = FakeStep::Raw(413, R"({"error": {"message": "too large",
                                               "type": "invalid_request_error", "code": null}})",
                                     "application/json");
  fake_.Script({too_long, unprocessable, too_large});
  Start({FakeProfile(fake_)});
  json body = {{"model", "gen"}, {"messages", Messages("a very long prompt")}, {"sample_key", "e"}};
  HttpReply r = Chat(body);
  EXPECT_EQ(r.status, 400);
  json error = r.Json()["error"];
  EXPECT_EQ(error["code"], "context_length_exceeded");
  EXPECT_EQ(error["type"], "invalid_request_error");
  EXPECT_EQ(error["param"], "messages");
  EXPECT_THAT(error["message"].get<std::string>(), HasSubstr("maximum context length"));
  EXPECT_EQ(r.Header("x-uavfarm-provider-request-id"), "req_upstream_400");
  EXPECT_EQ(r.Header("x-should-retry"), "false");

  r = Chat(body);
  EXPECT_EQ(r.status, 422);  // Not the 400 that INVALID_ARGUMENT maps to.
  EXPECT_EQ(r.Json()["error"]["code"], "invalid_json_schema");
  EXPECT_EQ(r.Json()["error"]["param"], "response_format");
  r = Chat(body);
  EXPECT_EQ(r.status, 413);  // Not the 422 that FAILED_PRECONDITION maps to.
  EXPECT_EQ(r.Json()["error"]["code"], "FAILED_PRECONDITION");  // The provider gave none.
  EXPECT_EQ(fake_.request_count(), 3);  // Refusals are not retried.

  // What the gateway retried and gave up on is its own 503, with the provider's last code.
  FakeStep overloaded = FakeStep::Raw(
      503, R"({"error": {"message": "busy", "type": "server_error", "code": "overloaded"}})",
      "application/json");
  fake_.Script({overloaded, overloaded, overloaded});
  body["sample_key"] = "e2";
  r = Chat(body);
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(r.Json()["error"]["code"], "overloaded");
  EXPECT_EQ(r.Json()["error"]["type"], "server_error");
}

TEST_F(GatewayFidelityTest, EveryReplyCarriesARequestIdThatTheLogNames) {
  fake_.SetDefault([] {
    FakeStep s = FakeStep::Success("ok");
    s.headers = {{"x-request-id", "req_up_42"}};
    return s;
  }());
  Start({FakeProfile(fake_)}, "tok");
  const std::string auth = "Authorization: Bearer tok";
  json body = {{"model", "gen"}, {"messages", Messages("x")}, {"sample_key", "id1"}};
  std::vector<HttpReply> replies = {
      Chat(body, {auth}),                                       // Fresh call.
      Chat(body, {auth}),                                       // Cache hit.
      Chat(body),                                               // 401.
      Chat({{"model", "nope"}, {"messages", Messages("x")}}, {auth}),  // 404.
      Http(base_ + "/v1/chat/completions", "{not json", {auth}),     // 400.
      Http(base_ + "/healthz"),
      Http(base_ + "/metrics", "", {auth}),
      Http(base_ + "/v1/models", "", {auth}),
      Http(base_ + "/no/such/route"),
  };
  const std::regex shape("req_[0-9a-f]{24}");
  std::set<std::string> ids;
  for (const HttpReply& r : replies) {
    EXPECT_TRUE(std::regex_match(r.Header("x-request-id"), shape))
        << r.status << " '" << r.Header("x-request-id") << "'";
    ids.insert(r.Header("x-request-id"));
  }
  EXPECT_EQ(ids.size(), replies.size());  // One per request.
  EXPECT_EQ(replies[0].status, 200);
  EXPECT_EQ(replies[0].Header("x-uavfarm-provider-request-id"), "req_up_42");
  // A cache hit made no provider request.
  EXPECT_EQ(replies[1].Json()["uavfarm"]["cache_hit"], true);
  EXPECT_EQ(replies[1].Header("x-uavfarm-provider-request-id"), "");
  EXPECT_EQ(replies[2].status, 401);
  EXPECT_EQ(replies[3].status, 404);
  EXPECT_EQ(replies[4].status, 400);
  EXPECT_EQ(replies[8].status, 404);

  int named = 0;
  for (const std::string& line : Log()) {
    if (absl::StartsWith(line, "complete profile=gen") &&
        absl::StrContains(line, absl::StrCat("request_id=", replies[0].Header("x-request-id")))) {
      ++named;
      EXPECT_THAT(line, HasSubstr("provider_request_id=req_up_42"));
    }
  }
  EXPECT_EQ(named, 1);
}

TEST_F(GatewayFidelityTest, NChoicesAreOneUpstreamCallAndAllOfThemAreCached) {
  FakeStep two;
  two.choices_json = R"js([
    {"index": 0, "message": {"role": "assistant", "content": "aw.takeoff()"},
     "logprobs": null, "finish_reason": "stop"},
    {"index": 1, "message": {"role": "assistant", "content": "aw.fly_to([0, 0, -5])"},
     "logprobs": null, "finish_reason": "length"}])js";
  two.prompt_tokens = 30;
  two.completion_tokens = 17;
  two.extra_body_json = R"({"system_fingerprint": "fp_n2",
    "usage": {"prompt_tokens": 30, "completion_tokens": 17, "total_tokens": 47,
              "prompt_tokens_details": {"cached_tokens": 8},
              "completion_tokens_details": {"reasoning_tokens": 0,
                                            "accepted_prediction_tokens": 0}}})";
  fake_.Script({two});
  Start({FakeProfile(fake_)});
  json body = {{"model", "gen"}, {"messages", Messages("take off")}, {"n", 2},
               {"temperature", 1.0}, {"sample_key", "n2"}, {"sweep_id", "nsweep"}};
  HttpReply r = Chat(body);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Sent(0)["n"], 2);
  json reply = r.Json();
  ASSERT_EQ(reply["choices"].size(), 2u);
  EXPECT_EQ(reply["choices"][0]["message"]["content"], "aw.takeoff()");
  EXPECT_EQ(reply["choices"][1]["message"]["content"], "aw.fly_to([0, 0, -5])");
  EXPECT_EQ(reply["choices"][1]["finish_reason"], "length");
  EXPECT_EQ(reply["system_fingerprint"], "fp_n2");
  EXPECT_EQ(reply["usage"]["prompt_tokens_details"]["cached_tokens"], 8);
  EXPECT_EQ(reply["usage"]["completion_tokens_details"]["accepted_prediction_tokens"], 0);

  HttpReply hit = Chat(body);
  ASSERT_EQ(hit.status, 200);
  json cached = hit.Json();
  EXPECT_EQ(cached["uavfarm"]["cache_hit"], true);
  EXPECT_EQ(cached["choices"], reply["choices"]);
  EXPECT_EQ(cached["system_fingerprint"], "fp_n2");
  EXPECT_EQ(cached["usage"], reply["usage"]);
  EXPECT_EQ(fake_.request_count(), 1);

  // Usage and cost counted once, for the one call; the gRPC-side content is the first choice.
  v1::StatsResponse stats = server_->gateway().Stats({});
  for (const v1::ProfileStats& row : stats.profiles()) {
    if (row.sweep_id() != "nsweep") continue;
    EXPECT_EQ(row.calls(), 2);
    EXPECT_EQ(row.completion_tokens(), 17);
    EXPECT_DOUBLE_EQ(row.cost_usd(), (30 * 1.0 + 17 * 2.0) / 1e6);
  }
}

TEST_F(GatewayFidelityTest, ModelsRetrieveAnswersForAProfileAnd404sOtherwise) {
  Start({FakeProfile(fake_), SyntheticProfile()}, "tok");
  HttpReply r = Http(base_ + "/v1/models/syn", "", {"Authorization: Bearer tok"});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json(), json({{"id", "syn"}, {"object", "model"}, {"created", 0},
                            {"owned_by", "uavfarm-gateway"}}));
  r = Http(base_ + "/v1/models/gpt-4o", "", {"Authorization: Bearer tok"});
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.Json()["error"]["code"], "model_not_found");
  EXPECT_EQ(r.Json()["error"]["type"], "invalid_request_error");
  EXPECT_THAT(r.Json()["error"]["message"].get<std::string>(), HasSubstr("'gpt-4o'"));
  EXPECT_EQ(Http(base_ + "/v1/models/syn").status, 401);  // Same guard as the listing.
}

TEST_F(GatewayFidelityTest, CacheControlHeadersDecideWhatTheCacheServesAndKeeps) {
  Start({FakeProfile(fake_)});
  json body = {{"model", "gen"}, {"messages", Messages("x")}, {"sample_key", "cc"}};
  auto content = [](const HttpReply& r) {
    return r.Json()["choices"][0]["message"]["content"].get<std::string>();
  };
  // no-store: a fresh call, and nothing recorded.
  HttpReply r = Chat(body, {"Cache-Control: no-store"});
  EXPECT_EQ(content(r), "reply 1");
  EXPECT_EQ(r.Json()["uavfarm"]["cache_hit"], false);
  r = Chat(body);
  EXPECT_EQ(content(r), "reply 2");  // Not served what the no-store call got.
  EXPECT_EQ(content(Chat(body)), "reply 2");  // Recorded by the default call.
  // no-cache: not served from the cache; the fresh reply replaces the recorded one.
  r = Chat(body, {"Cache-Control: max-age=0, no-cache"});
  EXPECT_EQ(content(r), "reply 3");
  EXPECT_EQ(content(Chat(body)), "reply 3");
  // The same through X-Uavfarm-Cache, which wins over Cache-Control.
  EXPECT_EQ(content(Chat(body, {"X-Uavfarm-Cache: refresh"})), "reply 4");
  EXPECT_EQ(content(Chat(body, {"X-Uavfarm-Cache: no-store"})), "reply 5");
  EXPECT_EQ(content(Chat(body, {"X-Uavfarm-Cache: default", "Cache-Control: no-cache"})),
            "reply 4");
  EXPECT_EQ(fake_.request_count(), 5);
  r = Chat(body, {"X-Uavfarm-Cache: sometimes"});
  EXPECT_EQ(r.status, 400);
  EXPECT_THAT(r.Json()["error"]["message"].get<std::string>(), HasSubstr("X-Uavfarm-Cache"));
}

TEST_F(GatewayFidelityTest, UnkeyedSamplesAreNewSamplesUnlessTheProfileReusesThem) {
  v1::ModelProfile reuse = FakeProfile(fake_, "reuse");
  reuse.set_reuse_unkeyed_samples(true);
  v1::ModelProfile replay = FakeProfile(fake_, "replayed");
  replay.set_provider("replay");
  replay.set_recorded_provider("openai");
  Start({FakeProfile(fake_), reuse, replay});
  json body = {{"model", "gen"}, {"messages", Messages("x")}, {"temperature", 1.0}};
  std::set<std::string> answers;
  for (int i = 0; i < 5; ++i) {
    HttpReply r = Chat(body);
    ASSERT_EQ(r.status, 200) << r.body;
    answers.insert(r.Json()["choices"][0]["message"]["content"].get<std::string>());
  }
  EXPECT_EQ(fake_.request_count(), 5);
  EXPECT_EQ(answers.size(), 5u);
  // The latest sample is what the cache keeps: a replay profile of the same identity serves it.
  json replayed = body;
  replayed["model"] = "replayed";
  HttpReply r = Chat(replayed, {"Cache-Control: no-cache"});  // Replay calls no one.
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json()["choices"][0]["message"]["content"], "reply 5");
  EXPECT_EQ(r.Json()["uavfarm"]["cache_hit"], true);

  // Unset temperature samples too (the provider's default is 1).
  json unset = {{"model", "gen"}, {"messages", Messages("y")}};
  Chat(unset);
  Chat(unset);
  EXPECT_EQ(fake_.request_count(), 7);
  // Temperature 0, a sample key, or a profile that allows it: one answer, reused.
  json greedy = {{"model", "gen"}, {"messages", Messages("z")}, {"temperature", 0}};
  Chat(greedy);
  EXPECT_EQ(Chat(greedy).Json()["uavfarm"]["cache_hit"], true);
  json keyed = body;
  keyed["sample_key"] = "rep0";
  Chat(keyed);
  EXPECT_EQ(Chat(keyed).Json()["uavfarm"]["cache_hit"], true);
  EXPECT_EQ(fake_.request_count(), 9);
  json reused = {{"model", "reuse"}, {"messages", Messages("w")}, {"temperature", 1.0}};
  for (int i = 0; i < 5; ++i) Chat(reused);
  EXPECT_EQ(fake_.request_count(), 10);
}

TEST(GatewayFidelityCacheKey, APlainRequestKeepsTheKeyItHadBeforeExtraFieldsExisted) {
  v1::ModelProfile p;
  p.set_name("gen");
  p.set_provider("openai");
  p.set_base_url("http://127.0.0.1:1/v1");
  p.set_model("m1");
  p.mutable_default_params()->set_temperature(0.7);
  v1::CompleteRequest r;
  r.set_profile("gen");
  r.add_messages()->set_role("system");
  r.mutable_messages(0)->set_content("You write drone code.");
  r.add_messages()->set_role("user");
  r.mutable_messages(1)->set_content("take off");
  r.mutable_params()->set_max_tokens(64);
  r.set_sample_key("rep0/it0");
  const v1::SamplingParams params = EffectiveParams(r, p);
  // Computed by the key code as it was before raw messages and extra fields were added.
  const std::string old_key = "37cd88350421c0060165912dce0a21c9758a7ddc0880c3fdd51c0238c2e780c5";
  EXPECT_EQ(CacheKey(p, r, params), old_key);
  // An explicit cache policy does not change what is asked.
  r.set_cache_policy(v1::CACHE_POLICY_REFRESH);
  EXPECT_EQ(CacheKey(p, r, params), old_key);

  v1::CompleteRequest extra = r;
  extra.set_extra_json(R"({"stop": "END", "user": "u"})");
  EXPECT_NE(CacheKey(p, extra, params), old_key);
  v1::CompleteRequest reordered = r;
  reordered.set_extra_json(R"({ "user": "u", "stop": "END" })");
  EXPECT_EQ(CacheKey(p, reordered, params), CacheKey(p, extra, params));
  v1::CompleteRequest raw = r;
  raw.mutable_messages(1)->set_raw_json(R"({"role": "user", "content": "take off", "name": "a"})");
  EXPECT_NE(CacheKey(p, raw, params), old_key);
}

// A cache file as the gateway wrote it before it kept provider JSON (schema version 2).
TEST(GatewayFidelityCache, AVersion2CacheIsUpgradedAndItsEntriesHaveNoProviderJson) {
  const std::string path = TempPath("v2.sqlite");
  std::remove(path.c_str());
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    const char* sql = R"sql(
      CREATE TABLE responses (key TEXT PRIMARY KEY, profile TEXT NOT NULL,
        sweep_id TEXT NOT NULL, key_material TEXT NOT NULL, model TEXT NOT NULL,
        content BLOB NOT NULL, prompt_tokens INTEGER NOT NULL,
        completion_tokens INTEGER NOT NULL, reasoning_tokens INTEGER NOT NULL,
        cost_usd REAL NOT NULL, latency_s REAL NOT NULL,
        finish_reason TEXT NOT NULL DEFAULT '');
      CREATE INDEX responses_sweep ON responses(sweep_id);
      INSERT INTO responses VALUES ('old', 'gen', 's', '{}', 'm0', 'recorded in v2', 5, 6, 0,
                                    0.5, 2.0, 'length');
      PRAGMA user_version=2;
    )sql";
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
    sqlite3_free(error);
    sqlite3_close(db);
  }
  const std::string exported = TempPath("v2_export.sqlite");
  std::remove(exported.c_str());
  {
    auto cache = *ResponseCache::Open(path);
    std::optional<v1::CompleteResponse> old = *cache->Get("old");
    ASSERT_TRUE(old.has_value());
    EXPECT_EQ(old->content(), "recorded in v2");
    EXPECT_EQ(old->finish_reason(), "length");
    EXPECT_EQ(old->provider_json(), "");
    v1::CompleteResponse fresh;
    fresh.set_content("a");
    fresh.set_provider_json(R"({"choices":[],"system_fingerprint":"fp"})");
    ASSERT_TRUE(cache->Put("new", {"gen", "s", "{}"}, fresh).ok());
    EXPECT_EQ(*cache->Export(exported), 2);
  }
  auto cache = *ResponseCache::Open(path);
  EXPECT_EQ((*cache->Get("new"))->provider_json(), R"({"choices":[],"system_fingerprint":"fp"})");
  auto imported = *ResponseCache::Open("");
  ASSERT_EQ(imported->Import(path)->imported, 2);
  EXPECT_EQ((*imported->Get("new"))->provider_json(),
            R"({"choices":[],"system_fingerprint":"fp"})");
  EXPECT_EQ((*imported->Get("old"))->provider_json(), "");
  auto from_export = *ResponseCache::Open("");
  EXPECT_EQ(from_export->Import(exported)->imported, 2);
}

TEST(GatewayFidelityCache, AReplacingPutWinsOverTheStoredEntryBeforeAndAfterItIsWritten) {
  const std::string path = TempPath("replace.sqlite");
  std::remove(path.c_str());
  v1::CompleteResponse first, second;
  first.set_content("first");
  second.set_content("second");
  {
    auto cache = *ResponseCache::Open(path);
    ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, first).ok());
    cache->Flush();
    ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, second).ok());  // Ignored: first wins.
    EXPECT_EQ((*cache->Get("k"))->content(), "first");
    ASSERT_TRUE(cache->Put("k", {"gen", "s", "{}"}, second, /*replace=*/true).ok());
    EXPECT_EQ((*cache->Get("k"))->content(), "second");  // Pending.
    cache->Flush();
    EXPECT_EQ((*cache->Get("k"))->content(), "second");  // Written.
    EXPECT_EQ(*cache->Size(), 1);
  }
  auto cache = *ResponseCache::Open(path);
  EXPECT_EQ((*cache->Get("k"))->content(), "second");
}

}  // namespace
}  // namespace uavfarm::gateway
