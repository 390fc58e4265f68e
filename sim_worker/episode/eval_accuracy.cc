#include "sim_worker/episode/eval_accuracy.h"

#include <algorithm>
#include <dirent.h>
#include <thread>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/synchronization/mutex.h"
#include "base/csv.h"
#include "datasets/clgsce.h"
#include "nlohmann/json.hpp"
#include "sim_worker/episode/flight.h"
#include "sim_worker/episode/methods.h"
#include "sim_worker/episode/prompt_pack.h"
#include "sim_worker/episode/verdict.h"
#include "sim_worker/observe/render.h"

namespace uavfarm::episode {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines = absl::StrSplit(text, '\n');
  while (!lines.empty() && absl::StripAsciiWhitespace(lines.back()).empty()) lines.pop_back();
  return lines;
}

}  // namespace

absl::StatusOr<std::vector<EvalItem>> LoadPublishedEvalSet(const std::string& clgsce_dir) {
  const std::string traj_path = clgsce_dir + "/evaluator_configuration/trajectories.txt";
  const std::string truth_path = clgsce_dir + "/evaluator_configuration/ground_truth.txt";
  absl::StatusOr<std::string> traj = ReadTextFile(traj_path);
  if (!traj.ok()) return traj.status();
  absl::StatusOr<std::string> truth = ReadTextFile(truth_path);
  if (!truth.ok()) return truth.status();
  absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(clgsce_dir, "advanced");
  if (!suite.ok()) return suite.status();
  if (suite->tasks_size() == 0) {
    return absl::InvalidArgumentError(absl::StrCat(clgsce_dir, ": the advanced set is empty"));
  }
  const std::vector<std::string> observations = Lines(*traj);
  const std::vector<std::string> verdicts = Lines(*truth);
  if (observations.size() != verdicts.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(traj_path, " has ", observations.size(), " observations but ", truth_path,
                     " has ", verdicts.size(), " verdicts"));
  }
  std::vector<EvalItem> items;
  for (size_t i = 0; i < observations.size(); ++i) {
    const v1::Task& task = suite->tasks(static_cast<int>(i % suite->tasks_size()));
    EvalItem item;
    item.id = absl::StrCat("published/", i + 1);
    item.task_id = task.id();
    item.task_text = task.text();
    item.task = task;
    item.observation = observations[i];
    const absl::string_view v = absl::StripAsciiWhitespace(verdicts[i]);
    if (absl::StartsWith(v, "YES")) {
      item.expected_yes = true;
    } else if (size_t no = v.find("NO"); no != absl::string_view::npos) {
      absl::string_view reason = v.substr(no + 2);
      absl::ConsumePrefix(&reason, "!");
      item.reason = std::string(absl::StripAsciiWhitespace(reason));
    } else {
      return absl::InvalidArgumentError(absl::StrCat(truth_path, ":", i + 1,
                                                     ": expected a line starting with YES or "
                                                     "holding NO, got '", v, "'"));
    }
    items.push_back(std::move(item));
  }
  return items;
}

absl::StatusOr<std::vector<ScriptCase>> LoadScriptCases(const std::string& directory,
                                                        const v1::Suite& suite) {
  DIR* dir = opendir(directory.c_str());
  if (dir == nullptr) return absl::NotFoundError(absl::StrCat("cannot open directory ", directory));
  std::vector<std::string> names;
  while (dirent* e = readdir(dir)) names.emplace_back(e->d_name);
  closedir(dir);
  std::sort(names.begin(), names.end());
  std::vector<ScriptCase> cases;
  // "<set>_<N>" → the suite's task "<set>/<N>", or nullptr.
  auto task_of = [&suite](absl::string_view set_and_number) -> const v1::Task* {
    const std::vector<std::string> parts = absl::StrSplit(set_and_number, absl::MaxSplits('_', 1));
    int number = 0;
    if (parts.size() != 2 || !absl::SimpleAtoi(parts[1], &number)) return nullptr;
    const std::string id = absl::StrCat(parts[0], "/", number);
    for (const v1::Task& t : suite.tasks()) {
      if (t.id() == id) return &t;
    }
    return nullptr;
  };
  for (const std::string& name : names) {
    absl::string_view stem = name;
    if (!absl::ConsumeSuffix(&stem, ".py")) continue;
    const std::vector<std::string> parts = absl::StrSplit(stem, absl::MaxSplits('_', 2));
    const v1::Task* task =
        parts.size() >= 2 ? task_of(absl::StrCat(parts[0], "_", parts[1])) : nullptr;
    absl::StatusOr<std::string> code;
    if (task == nullptr) {
      // Otherwise the first line may name the task: "# WRONG (task advanced_12; ...)".
      code = ReadTextFile(absl::StrCat(directory, "/", name));
      if (!code.ok()) return code.status();
      const absl::string_view first = absl::string_view(*code).substr(0, code->find('\n'));
      const size_t at = first.find("task ");
      if (!absl::StartsWith(first, "#") || at == absl::string_view::npos) continue;
      absl::string_view ref = first.substr(at + 5);
      ref = ref.substr(0, ref.find_first_of(";) "));
      task = task_of(ref);
      if (task == nullptr) continue;
    } else {
      code = ReadTextFile(absl::StrCat(directory, "/", name));
      if (!code.ok()) return code.status();
    }
    cases.push_back({std::string(stem), *task, *std::move(code)});
  }
  return cases;
}

absl::StatusOr<std::vector<EvalItem>> EvalItemsFromScripts(const std::vector<ScriptCase>& cases,
                                                           const std::string& observation,
                                                           const v1::SimSettings& sim,
                                                           const scoring::Preset& preset) {
  const observe::ObservationRenderer* renderer = observe::FindRenderer(observation);
  if (renderer == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("unknown observation renderer '", observation,
                                                   "'"));
  }
  std::vector<EvalItem> items;
  for (const ScriptCase& c : cases) {
    absl::StatusOr<v1::Trace> trace = FlyScript(c.code, c.task, sim, v1::ScriptLimits());
    if (!trace.ok()) {
      return absl::Status(trace.status().code(),
                          absl::StrCat(c.name, ": ", trace.status().message()));
    }
    const FlightScore score = ScoreTrace(*trace, c.task, preset, scoring::Matcher::kPositional);
    EvalItem item;
    item.id = absl::StrCat("scripts/", c.name);
    item.task_id = c.task.id();
    item.task_text = c.task.text();
    item.task = c.task;
    item.observation = observe::RenderTrace(*renderer, *trace, c.task);
    item.expected_yes = score.match.success;
    if (!item.expected_yes) {
      item.reason = absl::StrCat(score.match.correct, " of ", score.match.expected,
                                 " ground-truth actions flown correctly");
      if (!trace->error().empty()) absl::StrAppend(&item.reason, "; ", trace->error());
    }
    items.push_back(std::move(item));
  }
  return items;
}

absl::StatusOr<EvalAccuracyReport> RunEvalAccuracy(const LlmClient& llm,
                                                   const std::vector<EvalItem>& items,
                                                   const EvalAccuracyOptions& options,
                                                   const std::atomic<bool>& cancelled) {
  if (options.profile.empty()) return absl::InvalidArgumentError("profile: must be set");
  if (options.repetitions < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("repetitions: must be at least 1, got ", options.repetitions));
  }
  if (items.empty()) return absl::InvalidArgumentError("no evaluation items");
  absl::StatusOr<PromptPack> pack = LoadPromptPack(options.prompt_pack);
  if (!pack.ok()) return pack.status();
  std::vector<v1::EvaluatorConfig> configs = options.configs;
  if (configs.empty()) configs = PaperEvaluatorConfigs();
  v1::MethodSpec method;
  method.set_name("eval-accuracy");
  method.set_observation(options.observation);

  std::vector<std::string> prompts;
  EvalAccuracyReport report;
  for (const v1::EvaluatorConfig& c : configs) {
    if (absl::Status s = ValidateEvaluatorConfig(c); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("configuration ", c.name(), ": ", s.message()));
    }
    absl::StatusOr<std::string> prompt = EvaluatorSystemPrompt(*pack, method, c);
    if (!prompt.ok()) return prompt.status();
    prompts.push_back(*std::move(prompt));
    ConfigAccuracy acc;
    acc.config = c.name();
    acc.parts = PartsKey({c.parts().begin(), c.parts().end()});
    report.configs.push_back(acc);
  }

  struct Job {
    size_t config, item;
    int repetition;
  };
  std::vector<Job> jobs;
  for (size_t c = 0; c < configs.size(); ++c) {
    for (int r = 0; r < options.repetitions; ++r) {
      for (size_t i = 0; i < items.size(); ++i) jobs.push_back({c, i, r});
    }
  }
  report.judgements.resize(jobs.size());
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  absl::Mutex mu;
  absl::Status first_error;
  auto worker = [&]() {
    for (;;) {
      if (stop.load() || cancelled.load()) return;
      const size_t j = next.fetch_add(1);
      if (j >= jobs.size()) return;
      const Job& job = jobs[j];
      const EvalItem& item = items[job.item];
      v1::CompleteRequest request;
      request.set_profile(options.profile);
      v1::ChatMessage* system = request.add_messages();
      system->set_role("system");
      system->set_content(prompts[job.config]);
      v1::ChatMessage* user = request.add_messages();
      user->set_role("user");
      user->set_content(FillTemplate(pack->evaluator_message,
                                     {{"task", item.task_text},
                                      {"task_line", TaskLine(item.task)},
                                      {"observation", item.observation}}));
      request.set_sweep_id(options.sweep_id);
      request.set_sample_key(absl::StrCat("evalacc/seed=", options.seed, "/rep=", job.repetition,
                                          "/item=", item.id, "/config=", configs[job.config].name()));
      request.mutable_task()->set_task_id(item.task_id);
      request.mutable_task()->set_role("evaluator");
      *request.mutable_task()->mutable_task() = item.task;
      request.mutable_task()->set_observation(options.observation);
      *request.mutable_task()->mutable_evaluator_parts() = configs[job.config].parts();
      absl::StatusOr<v1::CompleteResponse> response = llm.Complete(request, cancelled);
      if (!response.ok()) {
        absl::MutexLock lock(&mu);
        if (first_error.ok()) {
          first_error = absl::Status(response.status().code(),
                                     absl::StrCat("item ", item.id, ", configuration ",
                                                  configs[job.config].name(), ": ",
                                                  response.status().message()));
        }
        stop = true;
        return;
      }
      const Verdict verdict = ParseVerdict(response->content(), options.stop_rule);
      EvalJudgement& out = report.judgements[j];
      out.item_id = item.id;
      out.config = configs[job.config].name();
      out.repetition = job.repetition;
      out.expected_yes = item.expected_yes;
      out.verdict_yes = verdict.yes;
      out.reply = response->content();
      out.note = verdict.note;
      absl::MutexLock lock(&mu);
      ConfigAccuracy& acc = report.configs[job.config];
      if (item.expected_yes) {
        ++acc.yes_items;
        acc.yes_correct += verdict.yes;
      } else {
        ++acc.no_items;
        acc.no_correct += !verdict.yes;
      }
      report.cost_usd += response->cost_usd();
      report.tokens += response->usage().prompt_tokens() + response->usage().completion_tokens();
      if (!response->model().empty()) report.model = response->model();
    }
  };
  const int threads = std::max(1, std::min<int>(options.parallel, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!first_error.ok()) return first_error;
  if (cancelled.load()) return absl::CancelledError("evaluation-accuracy run cancelled");
  return report;
}

absl::StatusOr<std::string> FormatEvalAccuracy(const EvalAccuracyReport& report,
                                               absl::string_view format) {
  if (format.empty() || format == "md") {
    std::string out =
        "| configuration | parts | accuracy on correct O | accuracy on incorrect O | total |\n"
        "|---|---|---|---|---|\n";
    for (const ConfigAccuracy& c : report.configs) {
      absl::StrAppendFormat(&out, "| %s | %s | %.1f%% (%d/%d) | %.1f%% (%d/%d) | %.1f%% (%d/%d) |\n",
                            c.config, c.parts, 100 * c.on_correct(), c.yes_correct, c.yes_items,
                            100 * c.on_incorrect(), c.no_correct, c.no_items, 100 * c.total(),
                            c.yes_correct + c.no_correct, c.yes_items + c.no_items);
    }
    absl::StrAppendFormat(&out, "\n%d judgements, %d tokens, $%.4f%s\n", report.judgements.size(),
                          report.tokens, report.cost_usd,
                          report.model.empty() ? "" : absl::StrCat(", model ", report.model));
    return out;
  }
  if (format == "csv") {
    std::string out =
        "configuration,parts,correct_items,correct_accepted,incorrect_items,incorrect_rejected,"
        "accuracy_correct,accuracy_incorrect,accuracy_total\n";
    for (const ConfigAccuracy& c : report.configs) {
      absl::StrAppendFormat(&out, "%s,%s,%d,%d,%d,%d,%.6f,%.6f,%.6f\n",
                            base::CsvField(c.config), base::CsvField(c.parts), c.yes_items,
                            c.yes_correct, c.no_items, c.no_correct, c.on_correct(),
                            c.on_incorrect(), c.total());
    }
    return out;
  }
  if (format == "json") {
    nlohmann::json j;
    j["configurations"] = nlohmann::json::array();
    for (const ConfigAccuracy& c : report.configs) {
      j["configurations"].push_back({{"configuration", c.config},
                                     {"parts", c.parts},
                                     {"correct_items", c.yes_items},
                                     {"correct_accepted", c.yes_correct},
                                     {"incorrect_items", c.no_items},
                                     {"incorrect_rejected", c.no_correct},
                                     {"accuracy_correct", c.on_correct()},
                                     {"accuracy_incorrect", c.on_incorrect()},
                                     {"accuracy_total", c.total()}});
    }
    j["judgements"] = nlohmann::json::array();
    for (const EvalJudgement& e : report.judgements) {
      j["judgements"].push_back({{"item", e.item_id},
                                 {"configuration", e.config},
                                 {"repetition", e.repetition},
                                 {"expected_yes", e.expected_yes},
                                 {"verdict_yes", e.verdict_yes},
                                 {"reply", e.reply},
                                 {"note", e.note}});
    }
    j["tokens"] = report.tokens;
    j["cost_usd"] = report.cost_usd;
    j["model"] = report.model;
    return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  }
  return absl::InvalidArgumentError(
      absl::StrCat("format: unknown '", format, "' (expected md, csv or json)"));
}

}  // namespace uavfarm::episode
