// All four built-in methods run on the published advanced suite against the synthetic LLM
// (the gateway's seeded error model): every episode completes with well-formed records, the
// open loop generates once, the closed loops refine and keep their conversations, and the
// prompt-prefix rule holds per cap.
#include <map>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "datasets/clgsce.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "llm_gateway/providers/synthetic/synthetic_provider.h"
#include "llm_gateway/server.h"
#include "sim_worker/episode/closed_loop.h"
#include "sim_worker/episode/methods.h"

namespace uavfarm::episode {
namespace {

// `generator_max_tokens` > 0 caps the generator profile's replies.
std::unique_ptr<gateway::GatewayServer> SyntheticGateway(int generator_max_tokens = 0) {
  gateway::GatewayServerOptions options;
  options.http_enabled = false;
  options.gateway.config.set_cache_mode(v1::CACHE_OFF);
  synthetic::RegisterSyntheticProvider(&options.gateway.providers);
  for (const char* name : {"synth-gen", "synth-eval"}) {
    v1::ModelProfile* p = options.gateway.config.add_profiles();
    p->set_name(name);
    p->set_provider("synthetic");
    p->set_model(absl::StrCat("synthetic-", name));
    p->set_usd_per_mtok_input(1.1);
    p->set_usd_per_mtok_output(4.4);
    if (generator_max_tokens > 0 && absl::string_view(name) == "synth-gen") {
      p->mutable_default_params()->set_max_tokens(generator_max_tokens);
    }
  }
  absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> server =
      gateway::GatewayServer::Start(std::move(options));
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

TEST(SyntheticMethodsTest, AllFourMethodsRunOnThePublishedAdvancedSuite) {
  absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(UAVFARM_CLGSCE_DIR, "advanced");
  ASSERT_TRUE(suite.ok()) << suite.status();
  std::unique_ptr<gateway::GatewayServer> gw = SyntheticGateway();
  ASSERT_NE(gw, nullptr);
  RunnerOptions options;
  options.worker_id = "synthetic-test";
  options.llm.unavailable_retry = absl::Seconds(5);
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(
      grpc::CreateChannel(gw->grpc_target(), grpc::InsecureChannelCredentials()), options);
  std::atomic<bool> cancelled{false};
  constexpr int kCap = 3;

  for (absl::string_view name : kBuiltinMethods) {
    SCOPED_TRACE(name);
    v1::MethodSpec m;
    m.set_name(std::string(name));
    absl::StatusOr<v1::MethodSpec> method = ResolveMethod(m);
    ASSERT_TRUE(method.ok());
    method->set_generator_profile("synth-gen");
    method->set_evaluator_profile("synth-eval");
    double sum_cap0 = 0, sum_cap = 0;
    int refined = 0;
    for (const v1::Task& task : suite->tasks()) {
      v1::EpisodeSpec e;
      e.set_episode_id(absl::StrCat(name, "/", task.id()));
      e.set_sweep_id("synthetic-test");
      *e.mutable_task() = task;
      e.set_suite(suite->name());
      *e.mutable_method() = *method;
      e.mutable_evaluator_config()->set_name("own");
      *e.mutable_evaluator_config()->mutable_parts() = method->evaluator_parts();
      e.set_iteration_cap(kCap);
      e.add_report_caps(0);
      e.add_report_caps(kCap);
      e.set_seed(1000 + task.id().size());
      absl::StatusOr<v1::EpisodeResult> r = runner->Run(e, cancelled);
      ASSERT_TRUE(r.ok()) << task.id() << ": " << r.status();
      ASSERT_EQ(r->status(), v1::EPISODE_DONE);
      ASSERT_EQ(r->caps_size(), 2);
      ASSERT_GE(r->iterations_size(), 1);
      ASSERT_LE(r->iterations_size(), kCap + 1);
      for (const v1::IterationRecord& it : r->iterations()) {
        EXPECT_TRUE(absl::StartsWith(it.generator_model(), "synthetic-")) << it.generator_model();
        EXPECT_GE(it.completeness(), 0.0);
        EXPECT_LE(it.completeness(), 1.0);
        EXPECT_GT(it.generator_usage().prompt_tokens(), 0);
        EXPECT_EQ(it.generator_finish_reason(), "stop");  // No max_tokens: nothing is cut.
        EXPECT_FALSE(it.generator_truncated());
        if (name == "gsce") {
          EXPECT_TRUE(it.evaluator_reply().empty());
          EXPECT_EQ(it.evaluator_finish_reason(), "");
        } else {
          EXPECT_FALSE(it.observation().empty());
          EXPECT_FALSE(it.evaluator_reply().empty());
          EXPECT_EQ(it.evaluator_finish_reason(), "stop");
          EXPECT_FALSE(it.evaluator_truncated());
        }
      }
      // A closed loop stops exactly at its first accepting verdict.
      for (int i = 0; i + 1 < r->iterations_size(); ++i) EXPECT_FALSE(r->iterations(i).verdict_yes());
      if (name == "gsce") {
        EXPECT_EQ(r->iterations_size(), 1);
      }
      refined += r->iterations_size() > 1;
      EXPECT_EQ(r->caps(0).final_iteration(), 0);
      EXPECT_DOUBLE_EQ(r->caps(0).completeness(), r->iterations(0).completeness());
      EXPECT_LE(r->caps(0).cost_usd(), r->caps(1).cost_usd());
      sum_cap0 += r->caps(0).completeness();
      sum_cap += r->caps(1).completeness();
    }
    if (name != "gsce") {
      EXPECT_GT(refined, 0) << "no episode was refined";
    } else {
      EXPECT_DOUBLE_EQ(sum_cap0, sum_cap);
    }
    RecordProperty(absl::StrCat(name, "_completeness_cap0"), std::to_string(sum_cap0 / 20));
    RecordProperty(absl::StrCat(name, "_completeness_cap", kCap), std::to_string(sum_cap / 20));
    std::printf("%-12s completeness cap 0: %.3f  cap %d: %.3f  refined episodes: %d\n",
                std::string(name).c_str(), sum_cap0 / 20, kCap, sum_cap / 20, refined);
  }
}

TEST(SyntheticMethodsTest, AGeneratorCappedByMaxTokensIsRecordedAsTruncated) {
  absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(UAVFARM_CLGSCE_DIR, "advanced");
  ASSERT_TRUE(suite.ok()) << suite.status();
  std::unique_ptr<gateway::GatewayServer> gw = SyntheticGateway(/*generator_max_tokens=*/25);
  ASSERT_NE(gw, nullptr);
  RunnerOptions options;
  options.worker_id = "synthetic-test";
  options.llm.unavailable_retry = absl::Seconds(5);
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(
      grpc::CreateChannel(gw->grpc_target(), grpc::InsecureChannelCredentials()), options);
  std::atomic<bool> cancelled{false};
  v1::MethodSpec m;
  m.set_name("clgsce");
  absl::StatusOr<v1::MethodSpec> method = ResolveMethod(m);
  ASSERT_TRUE(method.ok());
  method->set_generator_profile("synth-gen");
  method->set_evaluator_profile("synth-eval");
  v1::EpisodeSpec e;
  e.set_episode_id("capped");
  e.set_sweep_id("synthetic-test");
  *e.mutable_task() = suite->tasks(0);
  e.set_suite(suite->name());
  *e.mutable_method() = *method;
  e.mutable_evaluator_config()->set_name("own");
  *e.mutable_evaluator_config()->mutable_parts() = method->evaluator_parts();
  e.set_iteration_cap(1);
  e.add_report_caps(1);
  e.set_seed(7);
  absl::StatusOr<v1::EpisodeResult> r = runner->Run(e, cancelled);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_GE(r->iterations_size(), 1);
  for (const v1::IterationRecord& it : r->iterations()) {
    // 25 tokens hold no whole script: every reply stops at the cap, and says so.
    EXPECT_TRUE(it.generator_truncated());
    EXPECT_EQ(it.generator_finish_reason(), "length");
    EXPECT_EQ(it.generator_usage().completion_tokens(), 25);
    EXPECT_FALSE(it.evaluator_truncated());
    EXPECT_EQ(it.evaluator_finish_reason(), "stop");
  }
}

}  // namespace
}  // namespace uavfarm::episode
