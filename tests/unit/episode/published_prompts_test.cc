// The `clgsce:DIR` prompt pack against the published pipeline itself: the published main.py and
// evaluator_configuration.py run under python3 with stand-ins for `openai`, `evaluate` and
// `my_utils` that record every request; the same tasks, replies and observations go through
// uavfarm's closed loop; every message of every call must be byte-identical (generator system
// prompt and skill API, task line, evaluator system prompt of the methods grid and of each
// ablation configuration, evaluator message, correction message, Self-Refine's requests). And a
// main.py that is missing or changed shape is an error naming the file and the statement.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "base/hash.h"
#include "datasets/clgsce.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "sim_worker/episode/closed_loop.h"
#include "sim_worker/episode/methods.h"
#include "sim_worker/episode/prompt_pack.h"
#include "tests/unit/episode/scripted_gateway.h"

namespace uavfarm::episode {
namespace {

namespace fs = std::filesystem;
using testing::Fenced;
using testing::ScriptedGateway;
using ::testing::HasSubstr;

const std::string kClgsce = UAVFARM_CLGSCE_DIR;
const std::string kPack = "clgsce:" + kClgsce;

constexpr char kWrong[] =
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0], p[1], p[2] - 5])\n"
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0] - 5, p[1], p[2]])";
constexpr char kCorrect[] =
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0], p[1], p[2] - 5])\n"
    "p = aw.get_drone_position()\n"
    "aw.fly_to([p[0] + 5, p[1], p[2]])";
// Per task the published loop makes four calls here: code, NO, refined code, YES.
constexpr char kRejection[] = "NO Action 2 flies south, the task says north. NOrth!";

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// The reply of the n-th call (0-based) of one task, for both pipelines.
std::string ReplyOf(int call) {
  switch (call % 4) {
    case 0: return Fenced(kWrong);
    case 1: return kRejection;
    case 2: return Fenced(kCorrect);
    default: return "YES";
  }
}

// Stand-ins that make the published scripts run without network, simulator or log files:
// `openai` records each request's messages (and stops the process after `limit` calls, before
// the script writes anything), `evaluate` returns the observations given, in order.
constexpr char kHarness[] = R"py(
import io, json, os, runpy, sys, types
out_path, script, limit, obs_path, replies_path = sys.argv[1:6]
args = sys.argv[6:]
observations = json.load(open(obs_path))
replies = json.load(open(replies_path))
calls = []

def record(messages):
    calls.append([{"role": m["role"], "content": m["content"]} for m in messages])
    reply = replies[(len(calls) - 1) % len(replies)]
    if len(calls) >= int(limit):
        with open(out_path, "w") as f:
            json.dump(calls, f)
        os._exit(0)
    return reply

class _Completions:
    def create(self, model, messages):
        reply = record(messages)
        message = types.SimpleNamespace(content=reply)
        return types.SimpleNamespace(choices=[types.SimpleNamespace(message=message)])

class _Responses:
    def create(self, model, input):
        return types.SimpleNamespace(output_text=record(input))

class OpenAI:
    def __init__(self, *a, **k):
        self.chat = types.SimpleNamespace(completions=_Completions())
        self.responses = _Responses()

def observe(*a, **k):
    return observations.pop(0) if observations else "Action 1: Take off. "

openai = types.ModuleType("openai"); openai.OpenAI = OpenAI
evaluate = types.ModuleType("evaluate")
evaluate.NL_observation = observe
evaluate.numerical_observation = observe
evaluate.evaluate_task = lambda *a, **k: None
my_utils = types.ModuleType("my_utils")
my_utils.overwrite_log = lambda *a, **k: None
my_utils.log = lambda *a, **k: None
my_utils.extract_python_code = lambda text: text
sys.modules.update(openai=openai, evaluate=evaluate, my_utils=my_utils)
sys.argv = [script] + args
sys.stdout = io.StringIO()
runpy.run_path(script, run_name="__main__")
with open(out_path, "w") as f:
    json.dump(calls, f)
)py";

// Runs `script` of the published code in `cwd` with `args`; the requests it sent, each as its
// messages (role, content).
nlohmann::json RunPublished(const std::string& name, const std::string& script,
                            const std::string& cwd, const std::vector<std::string>& args,
                            int limit, const std::vector<std::string>& observations) {
  const fs::path dir = fs::path(::testing::TempDir()) / "published_prompts" / name;
  fs::create_directories(dir);
  Write(dir / "harness.py", kHarness);
  Write(dir / "observations.json", nlohmann::json(observations).dump());
  nlohmann::json replies = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) replies.push_back(ReplyOf(i));
  Write(dir / "replies.json", replies.dump());
  std::string command = absl::StrCat("cd '", cwd, "' && /usr/bin/python3 '",
                                     (dir / "harness.py").string(), "' '",
                                     (dir / "calls.json").string(), "' '", script, "' ", limit,
                                     " '", (dir / "observations.json").string(), "' '",
                                     (dir / "replies.json").string(), "'");
  for (const std::string& a : args) absl::StrAppend(&command, " ", a);
  absl::StrAppend(&command, " 2>&1");
  std::string output;
  FILE* p = popen(command.c_str(), "r");
  EXPECT_NE(p, nullptr);
  if (p == nullptr) return nlohmann::json::array();
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) output.append(buf, n);
  EXPECT_EQ(pclose(p), 0) << output;
  const std::string calls = Read(dir / "calls.json");
  if (calls.empty()) {
    ADD_FAILURE() << "the published script recorded no calls: " << output;
    return nlohmann::json::array();
  }
  return nlohmann::json::parse(calls);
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

v1::Suite Advanced() {
  absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(kClgsce, "advanced");
  EXPECT_TRUE(suite.ok()) << suite.status();
  return suite.ok() ? *suite : v1::Suite();
}

// The iteration of a request, from its sample key ("seed=.../rep=.../it=N/role").
int IterationOf(const v1::CompleteRequest& r) {
  const size_t at = r.sample_key().find("/it=");
  return at == std::string::npos ? -1 : std::stoi(r.sample_key().substr(at + 4));
}

// One uavfarm episode of `method` (with the clgsce pack and nothing else set) on `task` under
// `config`, with the scripted replies; its requests in call order, and its result.
struct UavfarmRun {
  std::vector<v1::CompleteRequest> requests;
  v1::EpisodeResult result;
};
UavfarmRun RunUavfarm(const std::string& method, const v1::Task& task,
                      const v1::EvaluatorConfig& config) {
  ScriptedGateway gw([](const v1::CompleteRequest& r, int) -> std::string {
    if (r.task().role() == "generator") {
      int n = 0;
      for (const auto& m : r.messages()) n += m.role() == "assistant";
      // Self-Refine's conversation holds its own verdicts too: code, verdict, code.
      return ReplyOf(n == 0 ? 0 : 2);
    }
    return ReplyOf(IterationOf(r) == 0 ? 1 : 3);
  });
  EXPECT_TRUE(gw.ok());
  v1::MethodSpec m;
  m.set_name(method);
  m.set_prompt_pack(kPack);
  absl::StatusOr<v1::MethodSpec> resolved = ResolveMethod(m);
  EXPECT_TRUE(resolved.ok()) << resolved.status();
  v1::EpisodeSpec e;
  e.set_episode_id("ep-" + method + "-" + task.id());
  e.set_sweep_id("sweep-published");
  *e.mutable_task() = task;
  e.set_suite("clgsce/advanced");
  *e.mutable_method() = *resolved;
  e.mutable_method()->set_generator_profile("gen");
  e.mutable_method()->set_evaluator_profile("eval");
  *e.mutable_evaluator_config() = config;
  e.set_iteration_cap(6);
  e.set_seed(7);
  e.set_attempt(1);
  std::unique_ptr<EpisodeRunner> runner = MakeClosedLoopRunner(gw.Channel(), FastOptions());
  std::atomic<bool> cancelled{false};
  absl::StatusOr<v1::EpisodeResult> r = runner->Run(e, cancelled);
  EXPECT_TRUE(r.ok()) << r.status();
  UavfarmRun out;
  out.requests = gw.log().Requests();
  if (r.ok()) out.result = *r;
  return out;
}

void ExpectSameMessages(const v1::CompleteRequest& ours, const nlohmann::json& theirs,
                        const std::string& what) {
  ASSERT_EQ(static_cast<size_t>(ours.messages_size()), theirs.size()) << what;
  for (int i = 0; i < ours.messages_size(); ++i) {
    EXPECT_EQ(ours.messages(i).role(), theirs[i]["role"].get<std::string>()) << what << ", message " << i;
    EXPECT_EQ(ours.messages(i).content(), theirs[i]["content"].get<std::string>())
        << what << ", message " << i << " (" << ours.messages(i).role() << ")";
  }
}

v1::EvaluatorConfig Own() {
  v1::EvaluatorConfig c;
  c.set_name("own");
  for (const char* p : {"roles", "rules", "references"}) c.add_parts(p);
  return c;
}

// Tasks 1 (an ordinary line), 6, 8 and 18 (trailing spaces) and 20 (no final newline).
const std::vector<int> kTasks = {0, 5, 7, 17, 19};

// Each method of main.py against uavfarm's method of the same loop, call by call.
void ExpectMainPyConversations(const std::string& main_py_method, const std::string& method) {
  const v1::Suite suite = Advanced();
  ASSERT_EQ(suite.tasks_size(), 20);
  std::vector<std::string> observations(2 * suite.tasks_size(), "Action 1: Take off. ");
  std::map<int, UavfarmRun> runs;
  for (int t : kTasks) {
    runs[t] = RunUavfarm(method, suite.tasks(t), Own());
    const v1::EpisodeResult& r = runs[t].result;
    ASSERT_EQ(r.iterations_size(), 2) << "task " << t + 1;
    observations[2 * t] = r.iterations(0).observation();
    observations[2 * t + 1] = r.iterations(1).observation();
  }
  const nlohmann::json calls =
      RunPublished(main_py_method, kClgsce + "/code/main.py", kClgsce,
                   {"-m", main_py_method, "-t", "advanced"}, 4 * suite.tasks_size(), observations);
  ASSERT_EQ(calls.size(), static_cast<size_t>(4 * suite.tasks_size()));
  for (int t : kTasks) {
    const std::vector<v1::CompleteRequest>& ours = runs[t].requests;
    ASSERT_EQ(ours.size(), 4u) << "task " << t + 1;
    for (int c = 0; c < 4; ++c) {
      ExpectSameMessages(ours[c], calls[4 * t + c],
                         absl::StrCat(method, ", task ", t + 1, ", call ", c + 1, " (",
                                      ours[c].task().role(), ")"));
    }
  }
}

TEST(PublishedPromptsTest, ClgsceSendsWhatMainPysNlMethodSends) {
  ExpectMainPyConversations("NL", "clgsce");
}

TEST(PublishedPromptsTest, SelfRefineSendsWhatMainPysSelfRefineSends) {
  ExpectMainPyConversations("self-refine", "self_refine");
}

TEST(PublishedPromptsTest, NumericalSendsWhatMainPysNumericalMethodSends) {
  ExpectMainPyConversations("numerical", "numerical");
}

TEST(PublishedPromptsTest, GsceSendsWhatMainPysGsceSends) {
  const v1::Suite suite = Advanced();
  const nlohmann::json calls = RunPublished("GSCE", kClgsce + "/code/main.py", kClgsce,
                                            {"-m", "GSCE", "-t", "advanced"}, 20, {});
  ASSERT_EQ(calls.size(), 20u);
  for (int t : kTasks) {
    UavfarmRun ours = RunUavfarm("gsce", suite.tasks(t), Own());
    ASSERT_EQ(ours.requests.size(), 1u);
    ExpectSameMessages(ours.requests[0], calls[t], absl::StrCat("gsce, task ", t + 1));
  }
}

// The configuration grid: evaluator_configuration.py's system prompt for -c 1..4 is what a
// CLGSCE episode under the paper's configuration "1".."4" sends.
TEST(PublishedPromptsTest, EachConfigurationSendsWhatEvaluatorConfigurationPySends) {
  const v1::Suite suite = Advanced();
  const std::vector<v1::EvaluatorConfig> configs = PaperEvaluatorConfigs();
  for (const v1::EvaluatorConfig& config : configs) {
    const nlohmann::json calls =
        RunPublished("config" + config.name(), kClgsce + "/code/evaluator_configuration.py",
                     kClgsce + "/evaluator_configuration", {"-c", config.name()}, 1, {});
    ASSERT_EQ(calls.size(), 1u);
    UavfarmRun ours = RunUavfarm("clgsce", suite.tasks(0), config);
    ASSERT_EQ(ours.requests.size(), 4u);
    const v1::CompleteRequest& evaluation = ours.requests[1];
    ASSERT_EQ(evaluation.task().role(), "evaluator");
    EXPECT_EQ(evaluation.messages(0).role(), "system");
    EXPECT_EQ(evaluation.messages(0).content(), calls[0][0]["content"].get<std::string>())
        << "configuration " << config.name();
    // And its evaluator message has the published form for that task and trajectory.
    absl::StatusOr<PromptPack> pack = LoadPromptPack(kPack);
    ASSERT_TRUE(pack.ok()) << pack.status();
    const std::string trajectory = calls[0][1]["content"].get<std::string>().substr(
        calls[0][1]["content"].get<std::string>().find("Action steps: ") + 14);
    EXPECT_EQ(FillTemplate(pack->evaluator_message,
                           {{"task_line", TaskLine(suite.tasks(0))}, {"observation", trajectory}}),
              calls[0][1]["content"].get<std::string>());
  }
}

// The episode records which texts it used, with the files' hashes.
TEST(PublishedPromptsTest, TheEpisodeRecordsEachPublishedFileAndMainPySentenceWithItsHash) {
  UavfarmRun run = RunUavfarm("clgsce", Advanced().tasks(0), Own());
  std::map<std::string, v1::PromptSource> by_use;
  for (const v1::PromptSource& p : run.result.prompts()) by_use[p.use()] = p;
  const std::map<std::string, std::string> files = {
      {"generator system prompt", "system_prompts/airsim_drone.txt"},
      {"generator message 2 (user)", "system_prompts/airsim_drone_API.txt"},
      {"evaluator system prompt (configuration own)", "system_prompts/evaluator.txt"}};
  for (const auto& [use, file] : files) {
    ASSERT_TRUE(by_use.count(use)) << use;
    EXPECT_EQ(by_use[use].origin(), kClgsce + "/" + file);
    EXPECT_EQ(by_use[use].fnv1a64(),
              base::Fnv1a64Hex(
                  absl::StrReplaceAll(Read(kClgsce + "/" + file), {{"\r\n", "\n"}})));
  }
  ASSERT_TRUE(by_use.count("correction message"));
  EXPECT_THAT(by_use["correction message"].origin(),
              ::testing::MatchesRegex(".*/code/main\\.py:[0-9]+"));
  ASSERT_TRUE(by_use.count("evaluator message"));
  EXPECT_THAT(by_use["evaluator message"].origin(), HasSubstr("/code/main.py:"));
}

// A directory laid out like the published one (its files linked), with `main_py` as its main.py
// ("" = none).
std::string PublishedLayoutWith(const std::string& name, const std::string& main_py) {
  const fs::path dir = fs::path(::testing::TempDir()) / "published_layout" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* d : {"system_prompts", "evaluator_configuration", "task_sets", "ground_truth"}) {
    fs::create_directory_symlink(fs::path(kClgsce) / d, dir / d);
  }
  if (!main_py.empty()) Write(dir / "main.py", main_py);
  return dir.string();
}

std::string PublishedMainPy() { return Read(kClgsce + "/code/main.py"); }

// `from` must occur in the published main.py; the test would prove nothing otherwise.
std::string Changed(const std::string& from, const std::string& to) {
  const std::string text = PublishedMainPy();
  EXPECT_THAT(text, HasSubstr(from));
  return absl::StrReplaceAll(text, {{from, to}});
}

TEST(PublishedPromptsTest, AMissingMainPyIsAnErrorNamingWhereItWasLookedFor) {
  const std::string dir = PublishedLayoutWith("no-main", "");
  absl::StatusOr<PromptPack> pack = LoadPromptPack("clgsce:" + dir);
  ASSERT_FALSE(pack.ok());
  EXPECT_EQ(pack.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(pack.status().message(), HasSubstr(dir + "/main.py"));
  EXPECT_THAT(pack.status().message(), HasSubstr(dir + "/code/main.py"));
  // At DIR itself, as in the published repository, it is found.
  const std::string root = PublishedLayoutWith("main-at-root", PublishedMainPy());
  EXPECT_TRUE(LoadPromptPack("clgsce:" + root).ok());
}

TEST(PublishedPromptsTest, AMainPyOfAnotherShapeIsAnErrorNamingTheFileAndTheStatement) {
  struct Case {
    std::string name, main_py, expected;
  };
  const std::vector<Case> cases = {
      {"no-correction", Changed("correction_prompt =", "correction_text ="), "correction prompt"},
      {"correction-twice",
       Changed("correction_prompt =", "correction_prompt = \"x\" + feedback.replace(\"NO\", \"\")\n"
                                      "\t\t\t\t\tcorrection_prompt ="),
       "found 2 times"},
      {"correction-of-other-words",
       Changed("feedback.replace(\"NO\", \"\")", "feedback.strip()"), "feedback.strip()"},
      {"evaluator-message-as-f-string",
       Changed("prompt = \"Task description: \"", "prompt = f\"Task description: \""),
       "f-prefixed string"},
      {"no-regeneration-request",
       Changed("request(\"Please reason", "request(regenerate + \"Please reason"),
       "Self-Refine regeneration request"},
      {"no-self-evaluation", Changed("+ evaluator_sysprompt", "+ evaluator_text"),
       "evaluator_text"},
  };
  for (const Case& c : cases) {
    const std::string dir = PublishedLayoutWith(c.name, c.main_py);
    absl::StatusOr<PromptPack> pack = LoadPromptPack("clgsce:" + dir);
    ASSERT_FALSE(pack.ok()) << c.name;
    EXPECT_EQ(pack.status().code(), absl::StatusCode::kFailedPrecondition) << c.name;
    EXPECT_THAT(pack.status().message(), HasSubstr(dir + "/main.py")) << c.name;
    EXPECT_THAT(pack.status().message(), HasSubstr(c.expected)) << c.name;
    EXPECT_THAT(pack.status().message(), HasSubstr("changed shape")) << c.name;
  }
}

// A template the spec sets explicitly still wins over the pack's sentence.
TEST(PublishedPromptsTest, AnExplicitTemplateWinsOverMainPysSentence) {
  v1::MethodSpec m;
  m.set_name("clgsce");
  m.set_prompt_pack(kPack);
  m.set_correction_template("Fix: {feedback}");
  absl::StatusOr<v1::MethodSpec> resolved = ResolveMethod(m);
  ASSERT_TRUE(resolved.ok()) << resolved.status();
  absl::StatusOr<PromptPack> pack = LoadPromptPack(kPack);
  ASSERT_TRUE(pack.ok()) << pack.status();
  absl::StatusOr<EpisodePrompts> prompts = SelectEpisodePrompts(*pack, *resolved, Own());
  ASSERT_TRUE(prompts.ok()) << prompts.status();
  EXPECT_EQ(prompts->correction_template, "Fix: {feedback}");
  // Unset, it is main.py's; with the default pack there is no such sentence to fall back on.
  m.clear_correction_template();
  prompts = SelectEpisodePrompts(*pack, *ResolveMethod(m), Own());
  ASSERT_TRUE(prompts.ok()) << prompts.status();
  EXPECT_EQ(prompts->correction_template, pack->correction);
  m.set_prompt_pack("default");
  absl::StatusOr<PromptPack> own = LoadPromptPack("default");
  prompts = SelectEpisodePrompts(*own, *ResolveMethod(m), Own());
  ASSERT_TRUE(prompts.ok()) << prompts.status();
  EXPECT_NE(prompts->correction_template, pack->correction);
}

}  // namespace
}  // namespace uavfarm::episode
