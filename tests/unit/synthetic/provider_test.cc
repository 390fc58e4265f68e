// The synthetic provider behind the real gateway: model name, usage rule, reported latency,
// determinism and caching, task lookup and its errors, config files.
#include "llm_gateway/providers/synthetic/synthetic_provider.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "llm_gateway/gateway.h"
#include "llm_gateway/providers/synthetic/synthetic_config.h"
#include "tests/unit/synthetic/test_observations.h"

namespace uavfarm::synthetic {
namespace {

using testing::AdvancedSuite;

std::unique_ptr<gateway::Gateway> MakeGateway(const std::string& base_url = "") {
  gateway::GatewayOptions options;
  RegisterSyntheticProvider(&options.providers);
  v1::ModelProfile* p = options.config.add_profiles();
  p->set_name("synth");
  p->set_provider("synthetic");
  p->set_model("planner");
  p->set_base_url(base_url);
  p->set_usd_per_mtok_input(1.0);
  p->set_usd_per_mtok_output(4.0);
  absl::StatusOr<std::unique_ptr<gateway::Gateway>> g = gateway::Gateway::Create(options);
  EXPECT_TRUE(g.ok()) << g.status();
  return g.ok() ? *std::move(g) : nullptr;
}

v1::CompleteRequest GeneratorRequest(const v1::Task& task, const std::string& key) {
  v1::CompleteRequest r;
  r.set_profile("synth");
  r.set_sample_key(key);
  r.set_sweep_id("test");
  v1::ChatMessage* system = r.add_messages();
  system->set_role("system");
  system->set_content("Write Python for the aw API.");
  v1::ChatMessage* user = r.add_messages();
  user->set_role("user");
  user->set_content(task.text());
  r.mutable_task()->set_role("generator");
  *r.mutable_task()->mutable_task() = task;
  return r;
}

TEST(ProviderTest, AnswersThroughTheGatewayAsASyntheticModel) {
  std::unique_ptr<gateway::Gateway> gw = MakeGateway();
  ASSERT_NE(gw, nullptr);
  const v1::Task& task = AdvancedSuite().tasks(4);
  const v1::CompleteRequest request = GeneratorRequest(task, "seed=1/rep=0/it=0");
  absl::StatusOr<v1::CompleteResponse> a = gw->Complete(request);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->model(), "synthetic-planner");
  EXPECT_TRUE(absl::StrContains(a->content(), "```python"));
  // Tokens: ceil(chars / 4) per message + 4 per message + 3 for the reply.
  int64_t prompt = 3;
  for (const v1::ChatMessage& m : request.messages()) {
    prompt += static_cast<int64_t>(std::ceil(m.content().size() / 4.0)) + 4;
  }
  EXPECT_EQ(a->usage().prompt_tokens(), prompt);
  EXPECT_EQ(a->usage().completion_tokens(),
            static_cast<int64_t>(std::ceil(a->content().size() / 4.0)));
  EXPECT_NEAR(a->cost_usd(),
              (a->usage().prompt_tokens() * 1.0 + a->usage().completion_tokens() * 4.0) / 1e6,
              1e-12);
  // Latency is the sampled one (about base + per-token terms), not the microseconds it took.
  EXPECT_GT(a->latency_s(), 0.1);
  EXPECT_LT(a->latency_s(), 60);

  absl::StatusOr<v1::CompleteResponse> hit = gw->Complete(request);
  ASSERT_TRUE(hit.ok());
  EXPECT_TRUE(hit->cache_hit());
  EXPECT_EQ(hit->content(), a->content());

  // A second gateway (no shared cache) gives the same text: nothing depends on the clock.
  std::unique_ptr<gateway::Gateway> other = MakeGateway();
  absl::StatusOr<v1::CompleteResponse> again = other->Complete(request);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->cache_hit());
  EXPECT_EQ(again->content(), a->content());
  EXPECT_DOUBLE_EQ(again->latency_s(), a->latency_s());
}

TEST(ProviderTest, UnknownTasksAndMissingRolesFailClearly) {
  std::unique_ptr<gateway::Gateway> gw = MakeGateway();
  v1::CompleteRequest request = GeneratorRequest(AdvancedSuite().tasks(0), "k");
  request.mutable_task()->clear_task();
  request.mutable_task()->set_suite("clgsce/advanced");
  request.mutable_task()->set_task_id("advanced/99");
  absl::StatusOr<v1::CompleteResponse> r = gw->Complete(request);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_TRUE(absl::StrContains(r.status().message(), "clgsce/advanced")) << r.status();

  request = GeneratorRequest(AdvancedSuite().tasks(0), "k2");
  request.mutable_task()->set_role("");
  r = gw->Complete(request);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(r.status().message(), "role")) << r.status();
}

TEST(ProviderTest, ConfigFileAddsSuitesAndOverridesDefaults) {
  const std::string path = absl::StrCat(::testing::TempDir(), "/synthetic_override.textproto");
  {
    std::ofstream out(path);
    out << "name: \"override-test\"\n"
        << "suites { clgsce { directory: \"" << UAVFARM_CLGSCE_DIR << "\" set: \"advanced\" } }\n"
        << "latency { base_s: 5 per_output_token_s: 0 per_input_token_s: 0 lognormal_sigma: 0 }\n";
  }
  std::unique_ptr<gateway::Gateway> gw = MakeGateway(path);
  ASSERT_NE(gw, nullptr);
  v1::CompleteRequest request = GeneratorRequest(AdvancedSuite().tasks(0), "k");
  request.mutable_task()->clear_task();
  request.mutable_task()->set_suite("clgsce/advanced");
  request.mutable_task()->set_task_id("advanced/1");
  absl::StatusOr<v1::CompleteResponse> r = gw->Complete(request);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_DOUBLE_EQ(r->latency_s(), 5.0);  // Sigma 0: exactly the median.

  // The defaults the file did not touch survive the merge.
  absl::StatusOr<v1::SyntheticConfig> config = LoadSyntheticConfig(path);
  ASSERT_TRUE(config.ok());
  absl::StatusOr<v1::SyntheticConfig> defaults = DefaultSyntheticConfig();
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(config->generator().p_fix_named(), defaults->generator().p_fix_named());
  EXPECT_EQ(config->name(), "override-test");

  absl::StatusOr<v1::SyntheticConfig> bad =
      ParseSyntheticConfig("generator { p_fix_named: 1.5 }", "bad.textproto", "");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(absl::StrContains(bad.status().message(), "p_fix_named")) << bad.status();
  bad = ParseSyntheticConfig("generator { operators { key: \"typo\" value {} } }", "bad", "");
  EXPECT_TRUE(absl::StrContains(bad.status().message(), "typo")) << bad.status();
  EXPECT_FALSE(ParseSyntheticConfig("not a config", "bad", "").ok());
  std::remove(path.c_str());
}

TEST(ProviderTest, EvaluatorAnswersYesOrNoWithFeedback) {
  absl::StatusOr<v1::SyntheticConfig> config = DefaultSyntheticConfig();
  ASSERT_TRUE(config.ok());
  absl::StatusOr<std::unique_ptr<SyntheticProvider>> p = SyntheticProvider::FromConfig(*config, "");
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(absl::StartsWith((*p)->model(), "synthetic-"));
  const v1::Task& task = AdvancedSuite().tasks(0);
  v1::CompleteRequest r;
  r.set_sample_key("e");
  v1::ChatMessage* user = r.add_messages();
  user->set_role("user");
  user->set_content(absl::StrCat(
      "Task description: ", task.text(),
      "\nAction steps: Action 1: Take off. Action 2: Fly 5 meters up. Action 3: Fly 5 meters "
      "North in the world axis while facing north. The drone moves to [5, 0]. Action 4: Fly 5 "
      "meters West in the world axis while facing north. The drone moves to [5, -5]."));
  r.mutable_task()->set_role("evaluator");
  *r.mutable_task()->mutable_task() = task;
  int no = 0, named = 0;
  for (int i = 0; i < 50; ++i) {
    r.set_sample_key(absl::StrCat("e", i));
    absl::StatusOr<SyntheticAnswer> a = (*p)->Answer(r, v1::SamplingParams());
    ASSERT_TRUE(a.ok()) << a.status();
    if (absl::StartsWith(a->content, "NO")) {
      ++no;
      named += absl::StrContains(a->content, "Action 4 flies west instead of east");
    } else {
      EXPECT_EQ(a->content, "YES");
    }
  }
  EXPECT_GT(no, 30);
  EXPECT_GT(named, 10);
}

}  // namespace
}  // namespace uavfarm::synthetic
