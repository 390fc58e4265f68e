// The closed loop against a real gateway whose replies are scripted per call: stop on YES,
// refine on NO with the exact correction prompt, the cap, replies without code, scripts that
// raise or never end, prefix sharing vs independent runs, Self-Refine's single conversation,
// the open loop, the numerical observation, gateway outages, budgets and cancellation, and
// replies cut off at the token limit.
#include <fstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "sim_worker/episode/closed_loop.h"
#include "sim_worker/episode/loop_policy.h"
#include "sim_worker/episode/methods.h"
#include "sim_worker/episode/prompt_pack.h"
#include "tests/common/reserved_port.h"
#include "tests/unit/episode/scripted_gateway.h"

namespace uavfarm::episode {
namespace {

using testing::kProviderError;
using testing::Fenced;
using testing::ScriptedGateway;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kCorrect[] =
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0], p[1], p[2] - 5])\n"
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0] + 5, p[1], p[2]])";
constexpr char kWrong[] =  // Flies south instead of north.
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0], p[1], p[2] - 5])\n"
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0] - 5, p[1], p[2]])";
constexpr char kRaises[] =
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0], p[1], p[2] - 5])\n"
    "aw.fly_to([q[0] + 5, p[1], p[2]])";

v1::Task SimpleTask() {
  v1::Task t;
  t.set_id("test/1");
  t.set_text("Climb 5 meters, then fly 5 meters north.");
  t.set_start_airborne(true);
  v1::Action* up = t.add_ground_truth();
  up->set_dz(-5);
  v1::Action* north = t.add_ground_truth();
  north->set_dx(5);
  return t;
}

v1::EpisodeSpec Spec(const std::string& method_name, int cap, std::vector<int> report_caps = {}) {
  v1::MethodSpec m;
  m.set_name(method_name);
  absl::StatusOr<v1::MethodSpec> resolved = ResolveMethod(m);
  EXPECT_TRUE(resolved.ok()) << resolved.status();
  v1::EpisodeSpec e;
  e.set_episode_id("ep-1");
  e.set_sweep_id("sweep-1");
  *e.mutable_task() = SimpleTask();
  e.set_suite("test-suite");
  e.set_repetition(2);
  *e.mutable_method() = *resolved;
  e.mutable_method()->set_generator_profile("gen");
  e.mutable_method()->set_evaluator_profile("eval");
  e.mutable_evaluator_config()->set_name("own");
  *e.mutable_evaluator_config()->mutable_parts() = resolved->evaluator_parts();
  e.set_iteration_cap(cap);
  for (int c : report_caps) e.add_report_caps(c);
  e.set_seed(42);
  e.set_attempt(1);
  return e;
}

RunnerOptions FastOptions() {
  RunnerOptions o;
  o.worker_id = "w-test";
  o.llm.unavailable_retry = absl::Seconds(5);
  o.llm.initial_backoff = absl::Seconds(0.05);
  o.llm.max_backoff = absl::Seconds(0.2);
  o.llm.rpc_timeout = absl::Seconds(20);
  return o;
}

// Replies that depend only on the request: the generator's n-th answer is `programs[n]` (n =
// assistant messages so far), the evaluator accepts exactly the observations containing
// `accept_if`.
testing::ReplyFn Replies(std::vector<std::string> programs, std::string accept_if,
                         std::string rejection = "NO: Action 3 flies South instead of North.") {
  return [=](const v1::CompleteRequest& r, int) -> std::string {
    if (r.task().role() == "generator") {
      int n = 0;
      for (const auto& m : r.messages()) n += m.role() == "assistant";
      const std::string& p = programs[std::min<size_t>(n, programs.size() - 1)];
      return p.rfind("TEXT:", 0) == 0 ? p.substr(5) : Fenced(p);
    }
    const std::string& obs = r.messages(r.messages_size() - 1).content();
    return absl::StrContains(obs, accept_if) ? "YES" : rejection;
  };
}

absl::StatusOr<v1::EpisodeResult> RunEpisode(ScriptedGateway& gw, const v1::EpisodeSpec& spec,
                                             RunnerOptions options = FastOptions()) {
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(gw.Channel(), options);
  std::atomic<bool> cancelled{false};
  return runner->Run(spec, cancelled);
}

TEST(ClosedLoopTest, StopsOnYesAndRecordsEverything) {
  ScriptedGateway gw(Replies({kCorrect}, "North"));
  ASSERT_TRUE(gw.ok());
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("clgsce", 3, {0, 1, 3}));
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->status(), v1::EPISODE_DONE);
  EXPECT_EQ(r->episode_id(), "ep-1");
  EXPECT_EQ(r->worker_id(), "w-test");
  ASSERT_EQ(r->iterations_size(), 1);
  const v1::IterationRecord& it = r->iterations(0);
  EXPECT_TRUE(it.verdict_yes());
  EXPECT_EQ(it.evaluator_reply(), "YES");
  EXPECT_EQ(it.code(), std::string(kCorrect) + "\n");  // As extracted from the fence.
  EXPECT_DOUBLE_EQ(it.completeness(), 1.0);
  EXPECT_TRUE(it.success());
  EXPECT_EQ(it.scored_actions_size(), 2);
  EXPECT_EQ(it.observation(),
            "Action 1: Fly 5 meters up. Action 2: Fly 5 meters North in the world axis while "
            "facing north. The drone moves to [5, 0]. ");
  EXPECT_EQ(it.generator_usage().prompt_tokens(), 100);
  EXPECT_EQ(it.evaluator_usage().completion_tokens(), 10);
  EXPECT_EQ(it.generator_model(), "scripted");
  EXPECT_GT(it.cost_usd(), 0);
  EXPECT_GT(it.trace().calls_size(), 0);
  EXPECT_EQ(it.trace().samples_size(), 0);  // Dropped unless asked for.
  // Generator: system + task; evaluator: system + user.
  EXPECT_EQ(it.prompt_hashes_size(), 4);
  ASSERT_EQ(r->caps_size(), 3);
  for (const v1::CapResult& c : r->caps()) {
    EXPECT_EQ(c.final_iteration(), 0);
    EXPECT_TRUE(c.success());
    EXPECT_EQ(c.correct(), 2);
    EXPECT_EQ(c.expected(), 2);
    EXPECT_EQ(c.tokens(), 220);
  }

  // What went over the wire.
  std::vector<v1::CompleteRequest> gen = gw.log().OfRole("generator");
  std::vector<v1::CompleteRequest> eval = gw.log().OfRole("evaluator");
  ASSERT_EQ(gen.size(), 1u);
  ASSERT_EQ(eval.size(), 1u);
  EXPECT_EQ(gen[0].profile(), "gen");
  EXPECT_EQ(gen[0].sweep_id(), "sweep-1");
  EXPECT_EQ(gen[0].task().suite(), "test-suite");
  EXPECT_EQ(gen[0].task().task_id(), "test/1");
  EXPECT_EQ(gen[0].sample_key(), "seed=42/rep=2/it=0/generator");
  EXPECT_EQ(eval[0].sample_key(), "seed=42/rep=2/it=0/evaluator");
  absl::StatusOr<PromptPack> pack = LoadPromptPack("default");
  ASSERT_TRUE(pack.ok());
  ASSERT_EQ(gen[0].messages_size(), 2);
  EXPECT_EQ(gen[0].messages(0).content(), pack->generator_prefix[0].content());
  EXPECT_EQ(gen[0].messages(1).content(), SimpleTask().text());
  ASSERT_EQ(eval[0].messages_size(), 2);
  EXPECT_EQ(eval[0].profile(), "eval");
  EXPECT_EQ(eval[0].messages(0).content(), pack->semantic_by_parts.at("roles+rules+references"));
  EXPECT_EQ(eval[0].messages(1).content(),
            FillTemplate(pack->evaluator_message,
                         {{"task", SimpleTask().text()}, {"observation", it.observation()}}));
}

TEST(ClosedLoopTest, RefinesOnNoWithTheExactCorrectionPrompt) {
  ScriptedGateway gw(Replies({kWrong, kCorrect}, "North"));
  v1::EpisodeSpec spec = Spec("clgsce", 6, {0, 1, 6});
  spec.mutable_method()->set_correction_template("Differences: {feedback} -- fix it.");
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 2);
  EXPECT_FALSE(r->iterations(0).verdict_yes());
  // Every "NO" is removed, as the published runner does ("North" has none).
  EXPECT_EQ(r->iterations(0).feedback(), ": Action 3 flies South instead of North.");
  EXPECT_DOUBLE_EQ(r->iterations(0).completeness(), 0.5);
  EXPECT_TRUE(r->iterations(1).verdict_yes());
  EXPECT_DOUBLE_EQ(r->iterations(1).completeness(), 1.0);

  std::vector<v1::CompleteRequest> gen = gw.log().OfRole("generator");
  ASSERT_EQ(gen.size(), 2u);
  // The generator keeps its conversation: system, task, its first reply, the correction.
  ASSERT_EQ(gen[1].messages_size(), 4);
  EXPECT_EQ(gen[1].messages(2).role(), "assistant");
  EXPECT_EQ(gen[1].messages(2).content(), Fenced(kWrong));
  EXPECT_EQ(gen[1].messages(3).role(), "user");
  EXPECT_EQ(gen[1].messages(3).content(),
            "Differences: : Action 3 flies South instead of North. -- fix it.");
  EXPECT_EQ(gen[1].sample_key(), "seed=42/rep=2/it=1/generator");
  // The evaluator is single-step every time.
  for (const auto& e : gw.log().OfRole("evaluator")) EXPECT_EQ(e.messages_size(), 2);

  ASSERT_EQ(r->caps_size(), 3);
  EXPECT_EQ(r->caps(0).cap(), 0);
  EXPECT_EQ(r->caps(0).final_iteration(), 0);
  EXPECT_DOUBLE_EQ(r->caps(0).completeness(), 0.5);
  EXPECT_EQ(r->caps(0).correct(), 1);
  EXPECT_EQ(r->caps(1).final_iteration(), 1);
  EXPECT_TRUE(r->caps(1).success());
  EXPECT_EQ(r->caps(2).final_iteration(), 1);
  EXPECT_EQ(r->caps(0).tokens(), 220);
  EXPECT_EQ(r->caps(2).tokens(), 440);
  EXPECT_DOUBLE_EQ(r->caps(2).cost_usd(), r->iterations(0).cost_usd() + r->iterations(1).cost_usd());
}

// The published correction prompt (from the published main.py), supplied from a file at run
// time as a user reproducing the paper would.
TEST(ClosedLoopTest, PublishedCorrectionPromptFromAFile) {
  const std::string path = ::testing::TempDir() + "/published_correction.txt";
  {
    std::ofstream out(path);
    out << "\n The differences between actions and task description: {feedback} \n Please reason "
           "where you did wrong and refine the code based on the differences. \n";
  }
  ScriptedGateway gw(Replies({kWrong, kCorrect}, "North", "NO Action 3 flies South."));
  v1::EpisodeSpec spec = Spec("clgsce", 2);
  spec.mutable_method()->set_correction_template("@" + path);
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
  ASSERT_TRUE(r.ok()) << r.status();
  std::vector<v1::CompleteRequest> gen = gw.log().OfRole("generator");
  ASSERT_EQ(gen.size(), 2u);
  const std::string feedback = std::string("NO Action 3 flies South.").replace(0, 2, "");
  EXPECT_EQ(gen[1].messages(3).content(),
            "\n The differences between actions and task description: " + feedback +
                " \n Please reason where you did wrong and refine the code based on the "
                "differences. ");
}

TEST(ClosedLoopTest, RespectsTheCapAndEvaluatesTheLastIteration) {
  ScriptedGateway gw(Replies({kWrong}, "never accepted"));
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("clgsce", 2, {0, 2}));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r->iterations(i).iteration(), i);
    EXPECT_FALSE(r->iterations(i).verdict_yes());
  }
  EXPECT_EQ(gw.log().OfRole("generator").size(), 3u);
  EXPECT_EQ(gw.log().OfRole("evaluator").size(), 3u);
  EXPECT_EQ(r->caps(1).final_iteration(), 2);
  EXPECT_DOUBLE_EQ(r->caps(1).completeness(), 0.5);
}

TEST(ClosedLoopTest, ReplyWithoutCodeIsAResultAndTheLoopGoesOn) {
  ScriptedGateway gw(Replies({"TEXT:I am not able to write this program.", kCorrect}, "North"));
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("clgsce", 3));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 2);
  const v1::IterationRecord& first = r->iterations(0);
  EXPECT_THAT(first.extraction_error(), HasSubstr("no code"));
  EXPECT_TRUE(first.code().empty());
  EXPECT_EQ(first.trace().calls_size(), 0);
  EXPECT_DOUBLE_EQ(first.completeness(), 0.0);
  EXPECT_THAT(first.observation(), HasSubstr("No code was found"));
  std::vector<v1::CompleteRequest> eval = gw.log().OfRole("evaluator");
  ASSERT_EQ(eval.size(), 2u);
  EXPECT_THAT(eval[0].messages(1).content(), HasSubstr("No code was found"));
  EXPECT_TRUE(r->iterations(1).success());
}

TEST(ClosedLoopTest, ScriptThatRaisesIsObservedWithItsError) {
  ScriptedGateway gw(Replies({kRaises}, "never"));
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("clgsce", 0));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 1);
  const v1::IterationRecord& it = r->iterations(0);
  EXPECT_THAT(it.trace().error(), HasSubstr("NameError"));
  EXPECT_EQ(it.trace().error_line(), 3);
  EXPECT_EQ(it.observation(),
            "Action 1: Fly 5 meters up. Action 2: Error in executing line 3 with error message "
            "NameError: name 'q' is not defined. ");
  EXPECT_DOUBLE_EQ(it.completeness(), 0.5);
}

TEST(ClosedLoopTest, ScriptsThatNeverEndAreStoppedByTheLimits) {
  // A busy loop hits the step limit; an endless flight hits the skill-call limit.
  ScriptedGateway gw(Replies({"x = 0\nwhile True:\n    x += 1",
                              "p = aw.get_drone_position()\nwhile True:\n"
                              "    aw.set_yaw(aw.get_yaw() + 0.1)"},
                             "never"));
  v1::EpisodeSpec spec = Spec("clgsce", 1);
  spec.mutable_limits()->set_max_steps(20000);
  spec.mutable_limits()->set_max_skill_calls(40);
  // That they were stopped is the limits' errors below, not how long the run took.
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 2);
  EXPECT_THAT(r->iterations(0).trace().error(), HasSubstr("TimeoutError"));
  EXPECT_THAT(r->iterations(0).observation(), HasSubstr("Error in executing"));
  EXPECT_THAT(r->iterations(1).trace().error(), HasSubstr("RuntimeError"));
  EXPECT_DOUBLE_EQ(r->iterations(1).completeness(), 0.0);
}

// One run at cap K reports the same result at every k <= K as an independent run capped at k
// (same seed, same replies): the prefix rule the planner relies on.
TEST(ClosedLoopTest, PrefixSharingEqualsIndependentRuns) {
  const char kWrong2[] =
      "p = aw.get_drone_position()\naw.fly_to([p[0], p[1], p[2] - 5])\n"
      "p = aw.get_drone_position()\naw.fly_to([p[0], p[1] + 5, p[2]])";
  ScriptedGateway gw(Replies({kWrong, kWrong2, kCorrect}, "North"));
  v1::EpisodeSpec shared = Spec("clgsce", 3, {0, 1, 2, 3});
  shared.mutable_sim()->set_noise_profile("airsim-like");  // Seeds matter.
  absl::StatusOr<v1::EpisodeResult> all = RunEpisode(gw, shared);
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->iterations_size(), 3);  // Accepted at iteration 2.
  ASSERT_EQ(all->caps_size(), 4);
  for (int k = 0; k <= 3; ++k) {
    v1::EpisodeSpec alone = shared;
    alone.set_iteration_cap(k);
    alone.clear_report_caps();
    absl::StatusOr<v1::EpisodeResult> one = RunEpisode(gw, alone);
    ASSERT_TRUE(one.ok()) << one.status();
    ASSERT_EQ(one->caps_size(), 1);
    const v1::CapResult& a = all->caps(k);
    const v1::CapResult& b = one->caps(0);
    EXPECT_EQ(a.cap(), b.cap());
    EXPECT_EQ(a.final_iteration(), b.final_iteration()) << k;
    EXPECT_EQ(a.completeness(), b.completeness()) << k;
    EXPECT_EQ(a.success(), b.success()) << k;
    EXPECT_EQ(a.tokens(), b.tokens()) << k;
    EXPECT_DOUBLE_EQ(a.cost_usd(), b.cost_usd()) << k;
    for (int i = 0; i < one->iterations_size(); ++i) {
      const v1::IterationRecord& x = all->iterations(i);
      const v1::IterationRecord& y = one->iterations(i);
      EXPECT_EQ(x.code(), y.code());
      EXPECT_EQ(x.observation(), y.observation());
      EXPECT_EQ(x.completeness(), y.completeness());
      EXPECT_THAT(x.prompt_hashes(), ::testing::ElementsAreArray(y.prompt_hashes()));
      EXPECT_EQ(x.trace().calls_size(), y.trace().calls_size());
      for (int c = 0; c < x.trace().calls_size(); ++c) {
        EXPECT_EQ(x.trace().calls(c).after().x(), y.trace().calls(c).after().x());
      }
    }
  }
  EXPECT_DOUBLE_EQ(all->caps(0).completeness(), 0.5);
  EXPECT_EQ(all->caps(2).final_iteration(), 2);
  EXPECT_EQ(all->caps(3).final_iteration(), 2);
}

// The journal keeps the hashes of the messages sent; RebuildPrompts gets their texts back from
// the prompts and the recorded replies — exactly what the gateway received, for every method.
TEST(ClosedLoopTest, ThePromptsOfARecordedEpisodeRebuildToWhatWasSent) {
  for (const char* method : {"clgsce", "self_refine", "numerical", "gsce"}) {
    ScriptedGateway gw([](const v1::CompleteRequest& r, int index) -> std::string {
      if (r.task().role() == "generator") return Fenced(index == 0 ? kWrong : kCorrect);
      return index == 0 ? "NO, action 2 goes south" : "YES";
    });
    const v1::EpisodeSpec spec = Spec(method, 3);
    absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
    ASSERT_TRUE(r.ok()) << method << ": " << r.status();
    std::atomic<bool> never{false};
    auto context = EpisodeContext::Create(spec, nullptr, &never);
    ASSERT_TRUE(context.ok()) << context.status();
    absl::StatusOr<std::vector<std::vector<v1::ChatMessage>>> prompts =
        (*context)->RebuildPrompts(*r);
    ASSERT_TRUE(prompts.ok()) << method << ": " << prompts.status();
    ASSERT_EQ(prompts->size(), static_cast<size_t>(r->iterations_size())) << method;
    // What the gateway received, call by call, is the rebuilt messages in order.
    std::vector<v1::ChatMessage> received, rebuilt;
    for (const v1::CompleteRequest& request : gw.log().Requests()) {
      received.insert(received.end(), request.messages().begin(), request.messages().end());
    }
    for (const auto& iteration : *prompts) rebuilt.insert(rebuilt.end(), iteration.begin(), iteration.end());
    ASSERT_EQ(rebuilt.size(), received.size()) << method;
    for (size_t i = 0; i < rebuilt.size(); ++i) {
      EXPECT_EQ(rebuilt[i].role(), received[i].role()) << method << " message " << i;
      EXPECT_EQ(rebuilt[i].content(), received[i].content()) << method << " message " << i;
    }
  }
  // A record whose hashes do not match (another policy, changed prompts) is refused by name.
  ScriptedGateway gw(Replies({kCorrect}, "North"));
  const v1::EpisodeSpec spec = Spec("clgsce", 1);
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
  ASSERT_TRUE(r.ok());
  r->mutable_iterations(0)->set_prompt_hashes(0, "0000000000000000");
  std::atomic<bool> never{false};
  auto context = EpisodeContext::Create(spec, nullptr, &never);
  ASSERT_TRUE(context.ok());
  EXPECT_EQ((*context)->RebuildPrompts(*r).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(ClosedLoopTest, SelfRefineEvaluatesInTheGeneratorsConversation) {
  ScriptedGateway gw([](const v1::CompleteRequest& r, int index) -> std::string {
    if (r.task().role() == "generator") return Fenced(index == 0 ? kWrong : kCorrect);
    EXPECT_EQ(r.task().role(), "self_evaluator");
    return index == 0 ? "NO, action 2 goes south" : "YES";
  });
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("self_refine", 4));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 2);
  EXPECT_TRUE(r->iterations(1).verdict_yes());
  EXPECT_TRUE(gw.log().OfRole("evaluator").empty());
  std::vector<v1::CompleteRequest> self = gw.log().OfRole("self_evaluator");
  ASSERT_EQ(self.size(), 2u);
  EXPECT_EQ(self[0].profile(), "gen");  // The generator judges itself.
  // system, task, reply, self-evaluation request.
  ASSERT_EQ(self[0].messages_size(), 4);
  const std::string& ask = self[0].messages(3).content();
  EXPECT_THAT(ask, HasSubstr(r->iterations(0).observation()));
  EXPECT_THAT(ask, HasSubstr("# Rules"));  // The evaluator prompt is part of the request.
  std::vector<v1::CompleteRequest> gen = gw.log().OfRole("generator");
  ASSERT_EQ(gen.size(), 2u);
  // ... then its own verdict and the regeneration request.
  ASSERT_EQ(gen[1].messages_size(), 6);
  EXPECT_EQ(gen[1].messages(4).content(), "NO, action 2 goes south");
  EXPECT_EQ(gen[1].messages(5).content(), Spec("self_refine", 0).method().correction_template());
}

TEST(ClosedLoopTest, ATruncatedGeneratorReplyIsMarkedInItsIterationRecord) {
  // The first reply stops mid-script at the token limit; the refinement is complete.
  ScriptedGateway gw(Replies({"TEXT:Here is the script.\n```python\np = aw.get_drone_position()\n"
                              "aw.fly_to([p[0], p[1],",
                              kCorrect},
                             "North"));
  gw.SetFinishReasons([](const v1::CompleteRequest& r, int index) -> std::string {
    return r.task().role() == "generator" && index == 0 ? "length" : "stop";
  });
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("clgsce", 3, {0, 3}));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 2);
  const v1::IterationRecord& cut = r->iterations(0);
  EXPECT_TRUE(cut.generator_truncated());
  EXPECT_EQ(cut.generator_finish_reason(), "length");
  EXPECT_FALSE(cut.evaluator_truncated());
  EXPECT_EQ(cut.evaluator_finish_reason(), "stop");
  EXPECT_LT(cut.completeness(), 1.0);  // Scored like any other reply.
  const v1::IterationRecord& whole = r->iterations(1);
  EXPECT_FALSE(whole.generator_truncated());
  EXPECT_EQ(whole.generator_finish_reason(), "stop");
  EXPECT_TRUE(whole.verdict_yes());
}

TEST(ClosedLoopTest, ATruncatedSelfEvaluationIsMarkedAsTheEvaluatorsReply) {
  // A reasoning model that spends its whole budget thinking answers with no text at all.
  ScriptedGateway gw([](const v1::CompleteRequest& r, int index) -> std::string {
    if (r.task().role() == "generator") return Fenced(kCorrect);
    return index == 0 ? "" : "YES";
  });
  gw.SetFinishReasons([](const v1::CompleteRequest& r, int index) -> std::string {
    return r.task().role() == "self_evaluator" && index == 0 ? "length" : "stop";
  });
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("self_refine", 2));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_GE(r->iterations_size(), 1);
  const v1::IterationRecord& it = r->iterations(0);
  EXPECT_FALSE(it.generator_truncated());
  EXPECT_EQ(it.generator_finish_reason(), "stop");
  EXPECT_TRUE(it.evaluator_truncated());
  EXPECT_EQ(it.evaluator_finish_reason(), "length");
  EXPECT_EQ(it.evaluator_reply(), "");
  EXPECT_FALSE(it.verdict_yes());
}

TEST(ClosedLoopTest, OpenLoopGeneratesOnceWhateverTheCap) {
  ScriptedGateway gw(Replies({kWrong, kCorrect}, "North"));
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("gsce", 6, {0, 6}));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 1);
  EXPECT_TRUE(r->iterations(0).observation().empty());
  EXPECT_GT(r->iterations(0).trace().calls_size(), 0);  // The scoring flight.
  EXPECT_EQ(gw.log().Requests().size(), 1u);
  ASSERT_EQ(r->caps_size(), 2);
  EXPECT_EQ(r->caps(1).final_iteration(), 0);
  EXPECT_DOUBLE_EQ(r->caps(1).completeness(), 0.5);
}

TEST(ClosedLoopTest, NumericalMethodSeesNumbersAndItsOwnPrompt) {
  ScriptedGateway gw(Replies({kCorrect}, "[5, 0, 0, 0]"));
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("numerical", 2));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 1);
  EXPECT_EQ(r->iterations(0).observation(), "1, [0, 0, -5, 0]. 2, [5, 0, 0, 0]. ");
  absl::StatusOr<PromptPack> pack = LoadPromptPack("default");
  EXPECT_EQ(gw.log().OfRole("evaluator")[0].messages(0).content(), pack->numerical);
}

TEST(ClosedLoopTest, PublishedPromptPackReproducesThePublishedConversation) {
  ScriptedGateway gw(Replies({kCorrect}, "North"));
  v1::EpisodeSpec spec = Spec("clgsce", 1);
  spec.mutable_method()->set_prompt_pack(std::string("clgsce:") + UAVFARM_CLGSCE_DIR);
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::CompleteRequest gen = gw.log().OfRole("generator")[0];
  ASSERT_EQ(gen.messages_size(), 3);
  EXPECT_EQ(gen.messages(1).role(), "user");
  EXPECT_EQ(gen.messages(2).content(), SimpleTask().text() + "\n");
  const v1::CompleteRequest eval = gw.log().OfRole("evaluator")[0];
  EXPECT_EQ(eval.messages(1).content(), "Task description: " + SimpleTask().text() +
                                            "\n\nAction steps: " + r->iterations(0).observation());
}

TEST(ClosedLoopTest, BestOfNKeepsTheBestObservationPerCap) {
  ScriptedGateway gw([](const v1::CompleteRequest& r, int) -> std::string {
    EXPECT_EQ(r.task().role(), "generator");
    if (absl::EndsWith(r.sample_key(), "cand0")) return "no code here";
    if (absl::EndsWith(r.sample_key(), "cand1")) return Fenced(kRaises);
    return Fenced(kCorrect);
  });
  v1::MethodSpec m;
  m.set_name("best_of_3");
  m.set_evaluator(v1::EVALUATOR_NONE);
  m.set_policy("best_of_n");
  v1::EpisodeSpec spec = Spec("gsce", 2, {0, 1, 2});
  *spec.mutable_method() = *ResolveMethod(m);
  spec.mutable_method()->set_generator_profile("gen");
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, spec);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->iterations_size(), 3);
  EXPECT_TRUE(gw.log().OfRole("evaluator").empty());
  // Each candidate is an independent sample: no conversation history.
  for (const auto& g : gw.log().OfRole("generator")) EXPECT_EQ(g.messages_size(), 2);
  EXPECT_EQ(r->caps(0).final_iteration(), 0);
  EXPECT_EQ(r->caps(1).final_iteration(), 1);  // Raises, but has code and flew.
  EXPECT_EQ(r->caps(2).final_iteration(), 2);
  EXPECT_TRUE(r->caps(2).success());
  EXPECT_THAT(LoopPolicyNames(), ::testing::Contains("best_of_n"));
}

TEST(ClosedLoopTest, SpecErrorsAreStatusesNamingTheField) {
  ScriptedGateway gw(Replies({kCorrect}, "North"));
  v1::EpisodeSpec bad_renderer = Spec("clgsce", 1);
  bad_renderer.mutable_method()->set_observation("semantic/klingon");
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, bad_renderer);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("semantic/klingon"));
  v1::EpisodeSpec no_profile = Spec("clgsce", 1);
  no_profile.mutable_method()->clear_evaluator_profile();
  EXPECT_THAT(RunEpisode(gw, no_profile).status().message(), HasSubstr("evaluator profile"));
  v1::EpisodeSpec bad_policy = Spec("clgsce", 1);
  bad_policy.mutable_method()->set_policy("simulated_annealing");
  EXPECT_EQ(RunEpisode(gw, bad_policy).status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(gw.log().Requests().empty());
}

// A gateway that comes up after the episode started (a restart) costs time, not the episode.
TEST(ClosedLoopTest, SurvivesAGatewayOutage) {
  // Reserved: the runner is given the address before the gateway exists.
  const int port = ReservePort();
  const std::string address = absl::StrCat("127.0.0.1:", port);
  std::unique_ptr<ScriptedGateway> late;
  std::thread starter([&] {
    absl::SleepFor(absl::Seconds(1.5));
    late = std::make_unique<ScriptedGateway>(Replies({kCorrect}, "North"), address);
  });
  RunnerOptions options = FastOptions();
  options.llm.unavailable_retry = absl::Seconds(10);
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(MakeGatewayChannel(address), options);
  std::atomic<bool> cancelled{false};
  absl::StatusOr<v1::EpisodeResult> r = runner->Run(Spec("clgsce", 1), cancelled);
  starter.join();
  ASSERT_TRUE(late && late->ok());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->iterations(0).verdict_yes());
}

TEST(ClosedLoopTest, GatewayThatStaysDownFailsTheAttempt) {
  RunnerOptions options = FastOptions();
  options.llm.unavailable_retry = absl::Seconds(0.5);
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(
      // A reserved port: nothing listens there, and nothing else can start to.
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", ReservePort()),
                          grpc::InsecureChannelCredentials()),
      options);
  std::atomic<bool> cancelled{false};
  absl::StatusOr<v1::EpisodeResult> r = runner->Run(Spec("clgsce", 1), cancelled);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(r.status().message(), HasSubstr("generator call of iteration 0"));
}

// A provider that keeps failing is retried by the gateway, and only there: its final
// UNAVAILABLE is not mistaken for an unreachable gateway and retried again (which would
// multiply the provider attempts by the runner's retries).
TEST(ClosedLoopTest, AProviderThatKeepsFailingIsRetriedOnlyByTheGateway) {
  ScriptedGateway gw([](const v1::CompleteRequest&, int) -> std::string { return kProviderError; });
  RunnerOptions options = FastOptions();
  options.llm.unavailable_retry = absl::Seconds(600);
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(gw.Channel(), options);
  std::atomic<bool> cancelled{false};
  absl::StatusOr<v1::EpisodeResult> r = runner->Run(Spec("clgsce", 1), cancelled);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(r.status().message(), HasSubstr("scripted provider error (HTTP 500)"));
  EXPECT_THAT(r.status().message(), Not(HasSubstr("gateway unreachable")));
  // One attempt and the gateway's two retries.
  EXPECT_EQ(gw.log().OfRole("generator").size(), 3u);
}

// The embedded farm's runner calls its gateway in-process: the same episode as over RPC, and
// the gateway's errors are its final answers there too (never retried by the runner).
TEST(ClosedLoopTest, InProcessGatewayRunsTheSameEpisodeAndErrorsAsOverRpc) {
  ScriptedGateway over_rpc(Replies({kWrong, kCorrect}, "North"));
  absl::StatusOr<v1::EpisodeResult> expected = RunEpisode(over_rpc, Spec("clgsce", 3));
  ASSERT_TRUE(expected.ok()) << expected.status();

  ScriptedGateway local(Replies({kWrong, kCorrect}, "North"));
  ClosedLoopRunner runner(
      [&](const v1::CompleteRequest& request,
          absl::Time deadline) -> absl::StatusOr<v1::CompleteResponse> {
        EXPECT_GT(deadline, absl::Now() + FastOptions().llm.rpc_timeout - absl::Seconds(5));
        return local.Core().Complete(request, deadline);
      },
      FastOptions());
  std::atomic<bool> cancelled{false};
  absl::StatusOr<v1::EpisodeResult> got = runner.Run(Spec("clgsce", 3), cancelled);
  ASSERT_TRUE(got.ok()) << got.status();
  ASSERT_EQ(got->iterations_size(), expected->iterations_size());
  ASSERT_EQ(got->iterations_size(), 2);
  for (int i = 0; i < got->iterations_size(); ++i) {
    EXPECT_EQ(got->iterations(i).code(), expected->iterations(i).code());
    EXPECT_EQ(got->iterations(i).observation(), expected->iterations(i).observation());
    EXPECT_EQ(got->iterations(i).verdict_yes(), expected->iterations(i).verdict_yes());
    EXPECT_EQ(got->iterations(i).completeness(), expected->iterations(i).completeness());
  }
  EXPECT_EQ(local.log().Requests().size(), over_rpc.log().Requests().size());

  int calls = 0;
  ClosedLoopRunner provider_down(
      [&](const v1::CompleteRequest&, absl::Time) -> absl::StatusOr<v1::CompleteResponse> {
        ++calls;
        return absl::UnavailableError("profile 'gen': provider error (HTTP 500), gave up");
      },
      FastOptions());
  absl::StatusOr<v1::EpisodeResult> down = provider_down.Run(Spec("clgsce", 3), cancelled);
  EXPECT_EQ(down.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(calls, 1);

  ClosedLoopRunner refused(
      [](const v1::CompleteRequest&, absl::Time) -> absl::StatusOr<v1::CompleteResponse> {
        return absl::ResourceExhaustedError("sweep budget of $1 spent");
      },
      FastOptions());
  absl::StatusOr<v1::EpisodeResult> r = refused.Run(Spec("clgsce", 3), cancelled);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(r.status().message(), HasSubstr("gateway: sweep budget of $1 spent"));
}

TEST(ClosedLoopTest, ExhaustedBudgetFailsTheAttempt) {
  // A budget far below one call's estimated price: the gateway refuses before calling.
  ScriptedGateway gw(Replies({kCorrect}, "North"), "127.0.0.1:0", 1e-9);
  absl::StatusOr<v1::EpisodeResult> r = RunEpisode(gw, Spec("clgsce", 1));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(gw.log().Requests().empty());
}

TEST(ClosedLoopTest, CancellationStopsTheEpisode) {
  std::atomic<bool> cancelled{false};
  ScriptedGateway gw([&](const v1::CompleteRequest& r, int) -> std::string {
    if (r.task().role() == "evaluator") cancelled = true;  // The lease is lost mid-episode.
    return r.task().role() == "generator" ? Fenced(kWrong) : "NO";
  });
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(gw.Channel(), FastOptions());
  absl::StatusOr<v1::EpisodeResult> r = runner->Run(Spec("clgsce", 5), cancelled);
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(gw.log().OfRole("generator").size(), 1u);
}

}  // namespace
}  // namespace uavfarm::episode
