// `uavfarm eval-accuracy --clgsce DIR [--eval_items published|scripts:DIR|published,scripts:DIR]
//     [--eval_configs 1,2,3,4] [--eval_repetitions 3] [--eval_prompt_pack default|clgsce]
//     [--eval_gateway HOST:PORT --eval_profile P | --eval_gateway_config FILE --eval_profile P]
//     [--format md|csv|json] [--out FILE]`:
// runs the evaluator alone on observations whose right verdict is known (the published
// evaluator-configuration set and/or observations of the project's scripts) and prints the
// accuracy on correct observations, on incorrect ones and in total, per configuration.
// Without a gateway the synthetic LLM answers, and the first output line says so.
// Exit 0 on success, 2 on bad flags or data, 1 when the gateway fails.
#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/log.h"
#include "coordinator/cli/commands.h"
#include "datasets/clgsce.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "llm_gateway/config.h"
#include "llm_gateway/log.h"
#include "llm_gateway/providers/synthetic/synthetic_provider.h"
#include "llm_gateway/server.h"
#include "sim_worker/episode/eval_accuracy.h"
#include "sim_worker/episode/methods.h"

ABSL_DECLARE_FLAG(std::string, clgsce);
ABSL_DECLARE_FLAG(std::string, set);
ABSL_DECLARE_FLAG(std::string, format);
ABSL_DECLARE_FLAG(std::string, out);
ABSL_FLAG(std::string, eval_gateway_config, "",
          "eval-accuracy: gateway config (textproto) for an in-process gateway");
ABSL_DECLARE_FLAG(std::string, scoring_preset);
ABSL_FLAG(std::string, eval_items, "published",
          "eval-accuracy: item sets, comma-separated: published (the CLGSCE evaluator set) and/or "
          "scripts:DIR (scripts <set>_<N>[_label].py flown for task N of --set)");
ABSL_FLAG(std::string, eval_configs, "1,2,3,4",
          "eval-accuracy: evaluator configurations (1 roles, 2 +rules, 3 +references, 4 all)");
ABSL_FLAG(int, eval_repetitions, 3, "eval-accuracy: repetitions per item and configuration");
ABSL_FLAG(std::string, eval_prompt_pack, "default",
          "eval-accuracy: prompt pack: default, dir:PATH, or clgsce (the published prompts of "
          "--clgsce) / clgsce:DIR");
ABSL_FLAG(std::string, eval_gateway, "", "eval-accuracy: a running gateway's gRPC address");
ABSL_FLAG(std::string, eval_profile, "", "eval-accuracy: the evaluator's gateway profile");
ABSL_FLAG(std::string, eval_observation, "semantic/published",
          "eval-accuracy: renderer of script observations (and semantic vs numerical prompts)");
ABSL_FLAG(std::string, eval_stop_rule, "contains-yes",
          "eval-accuracy: verdict rule: contains-yes (published) or first-word");
ABSL_FLAG(uint64_t, eval_seed, 0, "eval-accuracy: seed in the sample keys");
ABSL_FLAG(int, eval_parallel, 4, "eval-accuracy: requests in flight at once");
ABSL_FLAG(std::string, eval_log, "",
          "eval-accuracy: append the in-process gateway's log (a line per call) to this file; "
          "without it a call is a verbose log event (--log_level=verbose) and only failed calls "
          "are printed");

namespace uavfarm::cli {
namespace {

// 2 (the default) for a command line that cannot run, 1 when the work fails.
int Fail(const std::string& message, int code = 2) {
  std::fprintf(stderr, "uavfarm eval-accuracy: %s\n", message.c_str());
  return code;
}

// The helpers below return 0 when they succeed, else the exit code after printing why (Fail).

// The evaluation's options from the flags, but for the profile; `dir` is --clgsce.
int ReadOptions(const std::string& dir, episode::EvalAccuracyOptions* options) {
  options->repetitions = absl::GetFlag(FLAGS_eval_repetitions);
  options->observation = absl::GetFlag(FLAGS_eval_observation);
  options->seed = absl::GetFlag(FLAGS_eval_seed);
  options->parallel = absl::GetFlag(FLAGS_eval_parallel);
  options->prompt_pack = absl::GetFlag(FLAGS_eval_prompt_pack);
  if (options->prompt_pack == "clgsce") options->prompt_pack = "clgsce:" + dir;
  const std::string rule = absl::GetFlag(FLAGS_eval_stop_rule);
  if (rule == "contains-yes") {
    options->stop_rule = v1::STOP_RULE_CONTAINS_YES;
  } else if (rule == "first-word") {
    options->stop_rule = v1::STOP_RULE_FIRST_WORD;
  } else {
    return Fail(absl::StrCat("--eval_stop_rule: unknown '", rule, "' (contains-yes, first-word)"));
  }
  const std::vector<v1::EvaluatorConfig> paper = episode::PaperEvaluatorConfigs();
  for (absl::string_view name : absl::StrSplit(absl::GetFlag(FLAGS_eval_configs), ',',
                                               absl::SkipWhitespace())) {
    bool found = false;
    for (const v1::EvaluatorConfig& c : paper) {
      if (c.name() == name) {
        options->configs.push_back(c);
        found = true;
      }
    }
    if (!found) return Fail(absl::StrCat("--eval_configs: unknown configuration '", name, "' (1..4)"));
  }
  return 0;
}

// The items of --eval_items, in its order; script observations are rendered by `observation`.
int LoadItems(const std::string& dir, const std::string& observation,
              std::vector<episode::EvalItem>* items) {
  for (absl::string_view source : absl::StrSplit(absl::GetFlag(FLAGS_eval_items), ',',
                                                 absl::SkipWhitespace())) {
    if (source == "published") {
      absl::StatusOr<std::vector<episode::EvalItem>> p = episode::LoadPublishedEvalSet(dir);
      if (!p.ok()) return Fail(std::string(p.status().message()), 1);
      items->insert(items->end(), p->begin(), p->end());
    } else if (absl::ConsumePrefix(&source, "scripts:")) {
      const std::string set = absl::GetFlag(FLAGS_set).empty() ? "advanced" : absl::GetFlag(FLAGS_set);
      absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(dir, set);
      if (!suite.ok()) return Fail(std::string(suite.status().message()), 1);
      absl::StatusOr<std::vector<episode::ScriptCase>> cases =
          episode::LoadScriptCases(std::string(source), *suite);
      if (!cases.ok()) return Fail(std::string(cases.status().message()), 1);
      absl::StatusOr<scoring::Preset> preset =
          scoring::FindPreset(absl::GetFlag(FLAGS_scoring_preset));
      if (!preset.ok()) return Fail(std::string(preset.status().message()));
      absl::StatusOr<std::vector<episode::EvalItem>> s =
          episode::EvalItemsFromScripts(*cases, observation, v1::SimSettings(), *preset);
      if (!s.ok()) return Fail(std::string(s.status().message()), 1);
      items->insert(items->end(), s->begin(), s->end());
    } else {
      return Fail(absl::StrCat("--eval_items: unknown source '", source,
                               "' (published or scripts:DIR)"));
    }
  }
  return 0;
}

// An in-process gateway logs a line per call — 480 for the published items — which would bury
// the result: those lines are verbose log events, failed calls warnings, and --eval_log keeps
// every line in a file. While installed, the lines go to the file and the quiet ones are counted.
struct QuietLog {
  std::shared_ptr<std::ofstream> file;
  std::shared_ptr<std::atomic<int64_t>> quiet = std::make_shared<std::atomic<int64_t>>(0);
  gateway::LogSink previous;
  bool installed = false;
  ~QuietLog() {
    if (installed) gateway::SetLogSink(std::move(previous));
  }
};

absl::Status InstallQuietLog(QuietLog* quiet_log) {
  const std::string path = absl::GetFlag(FLAGS_eval_log);
  if (path.empty()) return absl::OkStatus();  // The farm's log filters by level.
  quiet_log->file = std::make_shared<std::ofstream>(path, std::ios::app);
  if (!*quiet_log->file) return absl::UnavailableError(absl::StrCat("cannot write ", path));
  auto file = quiet_log->file;
  auto quiet = quiet_log->quiet;
  auto mu = std::make_shared<std::mutex>();
  quiet_log->previous = gateway::SetLogSink([file, quiet, mu](absl::string_view line) {
    std::lock_guard<std::mutex> lock(*mu);
    *file << line << '\n';
    if (absl::StrContains(line, " status=")) {
      base::LogWarning("gateway", line);
    } else {
      ++*quiet;
    }
  });
  quiet_log->installed = true;
  return absl::OkStatus();
}

// Starts the gateway of this process (without --eval_gateway): the config of
// --eval_gateway_config, else the synthetic LLM, then the default profile and `*synthetic`.
int StartLocalGateway(QuietLog* quiet_log, episode::EvalAccuracyOptions* options,
                      bool* synthetic, std::unique_ptr<gateway::GatewayServer>* local) {
  gateway::GatewayServerOptions server;
  server.http_enabled = false;
  synthetic::RegisterSyntheticProvider(&server.gateway.providers);
  if (!absl::GetFlag(FLAGS_eval_gateway_config).empty()) {
    absl::StatusOr<v1::GatewayConfig> config =
        gateway::LoadGatewayConfig(absl::GetFlag(FLAGS_eval_gateway_config));
    if (!config.ok()) return Fail(std::string(config.status().message()), 1);
    server.gateway.config = *std::move(config);
  } else {
    v1::ModelProfile* p = server.gateway.config.add_profiles();
    p->set_name("synthetic");
    p->set_provider("synthetic");
    p->set_model("synthetic-evaluator");
    if (options->profile.empty()) options->profile = "synthetic";
    *synthetic = true;
  }
  if (absl::Status s = InstallQuietLog(quiet_log); !s.ok()) {
    return Fail(std::string(s.message()), 1);
  }
  absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> started =
      gateway::GatewayServer::Start(std::move(server));
  if (!started.ok()) return Fail(std::string(started.status().message()), 1);
  *local = *std::move(started);
  return 0;
}

// Prints `output` to stdout, or writes it to --out.
int WriteOutput(const std::string& output, bool synthetic) {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) {
    std::fputs(output.c_str(), stdout);
  } else {
    std::ofstream file(out, std::ios::binary);
    file << output;
    if (!file) return Fail(absl::StrCat("cannot write ", out), 1);
    if (synthetic) std::fprintf(stderr, "SYNTHETIC LLM: verdicts from the synthetic error model\n");
  }
  return 0;
}

}  // namespace

int RunEvalAccuracy(const Args& args) {
  if (!args.empty()) return Fail(absl::StrCat("unexpected argument '", args[0], "'"));
  const std::string dir = absl::GetFlag(FLAGS_clgsce);
  if (dir.empty()) return Fail("--clgsce DIR is required (tasks and the published item set)");

  episode::EvalAccuracyOptions options;
  if (int code = ReadOptions(dir, &options); code != 0) return code;
  const std::string format = absl::GetFlag(FLAGS_format);
  if (format != "md" && format != "csv" && format != "json") {
    return Fail(absl::StrCat("--format: '", format, "' is not md, csv or json"));
  }
  std::vector<episode::EvalItem> items;
  if (int code = LoadItems(dir, options.observation, &items); code != 0) return code;
  if (items.empty()) return Fail("no items to evaluate");

  // Where the evaluator's answers come from. The log outlives the gateway that writes to it.
  QuietLog quiet_log;
  std::unique_ptr<gateway::GatewayServer> local;
  std::string target = absl::GetFlag(FLAGS_eval_gateway);
  options.profile = absl::GetFlag(FLAGS_eval_profile);
  bool synthetic = false;
  if (target.empty()) {
    if (int code = StartLocalGateway(&quiet_log, &options, &synthetic, &local); code != 0) {
      return code;
    }
    target = local->grpc_target();
  }
  if (options.profile.empty()) return Fail("--eval_profile is required with a gateway");
  for (const v1::ModelProfile& p : local ? local->gateway().config().profiles()
                                         : google::protobuf::RepeatedPtrField<v1::ModelProfile>()) {
    if (p.name() == options.profile && p.provider() == "synthetic") synthetic = true;
  }

  episode::LlmClient llm(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()), {});
  std::atomic<bool> cancelled{false};
  absl::StatusOr<episode::EvalAccuracyReport> report =
      episode::RunEvalAccuracy(llm, items, options, cancelled);
  if (quiet_log.installed && *quiet_log.quiet > 0) {
    base::LogInfo("eval-accuracy", "gateway calls answered",
                  {{"calls", static_cast<int64_t>(quiet_log.quiet->load())},
                   {"log", absl::GetFlag(FLAGS_eval_log)}});
  }
  if (!report.ok()) return Fail(std::string(report.status().message()), 1);
  if (absl::StartsWith(report->model, "synthetic-")) synthetic = true;
  absl::StatusOr<std::string> text = episode::FormatEvalAccuracy(*report, format);
  if (!text.ok()) return Fail(std::string(text.status().message()), 1);
  std::string output = *text;
  if (synthetic && format == "md") {
    output = "SYNTHETIC LLM: the verdicts come from the synthetic error model, not an LLM; this "
             "tests the farm and is no evidence about a model.\n\n" + output;
  }
  return WriteOutput(output, synthetic);
}

}  // namespace uavfarm::cli
