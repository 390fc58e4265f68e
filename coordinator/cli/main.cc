// `uavfarm`: the farm's command line. Dispatches to one subcommand per file.
//
// The flags are Abseil flags, and so global to the binary; what makes them a command's own is the
// table below, which lists for every command the flags it reads. Before Abseil parses anything,
// main scans the command line, finds the command and the flags given, and refuses (exit 2) a flag
// that does not exist, one the command does not read, or a value the flag cannot hold; it answers
// `--help` itself. Only then does Abseil parse, which can no longer fail. The log's flags
// (--log_format, --log_level) are common to every command.
//
// Exit codes of every command: 0 success, 1 the work failed, 2 usage error.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/internal/program_name.h"
#include "absl/flags/internal/usage.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/log.h"
#include "base/version.h"
#include "coordinator/cli/commands.h"

namespace {

constexpr int kUsageError = 2;

// Flags of every command that talks to a coordinator.
constexpr char kConnectFlags[] = "coordinator auth_token_file auth_token_env tls tls_ca";

// Flags every command accepts besides its own: how the log (base/log.h) writes to stderr.
constexpr char kCommonFlags[] = "log_format log_level";

struct Command {
  std::string name;
  std::string summary;      // one line, for `uavfarm help`
  std::string synopsis;     // the arguments, after "uavfarm NAME"
  std::string description;  // one paragraph
  std::string flags;        // the flags the command reads, space-separated, without dashes
  std::string example;      // a whole command line
  int (*run)(const uavfarm::cli::Args&);
};

// Keep sorted by name; `uavfarm help` prints this table. A command's flags are the ones its file
// (and the helpers it calls) read with absl::GetFlag: keep the list in step with the code. One
// entry per command, so the function is as long as the CLI is wide; it holds data, not logic.
const std::vector<Command>& Commands() {
  static const std::vector<Command>* commands = new std::vector<Command>{
      {"cancel", "stop handing out a sweep's work", "SWEEP_ID",
       "Asks the coordinator to stop handing out the sweep's pending episodes; episodes in "
       "flight finish. `uavfarm resume` hands them out again.",
       kConnectFlags, "uavfarm cancel 3f2a9c --coordinator 127.0.0.1:7411",
       uavfarm::cli::RunCancel},
      {"episodes", "list a run's episodes by key with status, completeness, SR, tokens, cost",
       "RUN",
       "One line per episode of a run (a run directory, its journal, or a sweep id under "
       "--run_root): key, status, completeness, success at the cap, tokens and cost. The "
       "filters narrow the list; --json prints one JSON object per line.",
       "journal run_root method suite task config failed cap json",
       "uavfarm episodes runs/smoke --method clgsce --failed", uavfarm::cli::RunEpisodes},
      {"eval-accuracy", "evaluator accuracy on observations with known verdicts, per configuration",
       "--clgsce DIR",
       "Runs the evaluator alone on observations whose verdict is known (the published item "
       "set, oracle flights, perturbed flights) and reports, per evaluator configuration, how "
       "often it agrees. Uses an in-process gateway (--eval_gateway_config) or a running one "
       "(--eval_gateway).",
       "clgsce set format out scoring_preset eval_gateway_config eval_items eval_configs "
       "eval_repetitions eval_prompt_pack eval_gateway eval_profile eval_observation "
       "eval_stop_rule eval_seed eval_parallel eval_log",
       "uavfarm eval-accuracy --clgsce /data/clgsce --eval_gateway_config gateway.textproto "
       "--eval_profile gpt-4o",
       uavfarm::cli::RunEvalAccuracy},
      {"export", "every episode with all iterations as JSON Lines, or an Inspect AI log",
       "RUN --format jsonl|inspect",
       "Writes every episode of a run with all its iterations (prompts, code, flights, "
       "verdicts) as JSON Lines or as an Inspect AI evaluation log, to stdout or --out.",
       "format out journal run_root", "uavfarm export runs/smoke --format jsonl --out smoke.jsonl",
       uavfarm::cli::RunExport},
      {"fly", "fly one script in the simulator and print its observation (and score)",
       "SCRIPT.py",
       "Flies one script through the simulator's skills and prints the observation the "
       "evaluator would read; with --task (from --clgsce DIR --set S, or --suite FILE) also "
       "scores it against that task's ground truth.",
       "clgsce set suite task observation scoring_preset noise seed json",
       "uavfarm fly takeoff.py --clgsce /data/clgsce --set basic --task 3", uavfarm::cli::RunFly},
      {"help", "list the commands, or describe one", "[COMMAND]",
       "Without an argument lists the commands; with one prints that command's synopsis, flags "
       "and an example (the same as `uavfarm COMMAND --help`).",
       "", "uavfarm help run", nullptr},
      {"plan", "repetitions needed to tell two success rates apart (power by simulation)",
       "--sr_a A --sr_b B --tasks N | --synthetic SPEC",
       "Estimates by simulation how many repetitions per task a sweep needs to tell two "
       "methods' success rates apart with the given power; with --synthetic, from whole "
       "synthetic sweeps of a spec instead of a model.",
       "sr_a sr_b tasks icc task_corr reps_max alpha power simulations plan_seed plan_test "
       "synthetic plan_methods synthetic_simulations clgsce max_episodes workers",
       "uavfarm plan --sr_a 0.6 --sr_b 0.75 --tasks 40 --icc 0.3", uavfarm::cli::RunPlan},
      {"plot", "flight-path SVG of one episode (--episode ID), or rebuild a run's report", "RUN",
       "With --episode, draws that episode's flight path against the ground truth as SVG (to "
       "stdout or --out); without, rebuilds the run's report directory from its journal.",
       "episode iteration journal run_root out",
       "uavfarm plot runs/smoke --episode clgsce/basic/3/r1/config-4 --out ep.svg",
       uavfarm::cli::RunPlot},
      {"report", "print a finished sweep's report (--format md|csv|json|latex)",
       "RUN_DIR|JOURNAL|SWEEP_ID",
       "Prints a sweep's report. A run directory or journal is read offline; a sweep id is "
       "asked of the coordinator, else looked up in the journals under --run_root. A sweep "
       "that has not finished gets the report of its results so far, with a note on stderr.",
       absl::StrCat("format journal run_root ", kConnectFlags),
       "uavfarm report runs/smoke --format latex", uavfarm::cli::RunReport},
      {"resume", "hand a cancelled sweep's episodes out again and follow it", "SWEEP_ID",
       "Asks the coordinator to hand a cancelled sweep's episodes out again, then follows its "
       "progress (unless --nowatch).",
       absl::StrCat("watch watch_reconnect_s ", kConnectFlags), "uavfarm resume 3f2a9c",
       uavfarm::cli::RunResume},
      {"run", "run a sweep spec on the embedded farm (synthetic LLM unless configured)", "SPEC",
       "Runs a sweep spec with gateway, coordinator and workers in this process and writes the "
       "run to RUN_ROOT/<spec name>/ (journal, report). Without --gateway_config every LLM call "
       "goes to the synthetic error model. Rerunning an interrupted run resumes it.",
       "clgsce gateway_config workers max_in_flight no_preflight run_root replace dry_run "
       "max_episodes",
       "uavfarm run specs/smoke.textproto --gateway_config gateway.textproto",
       uavfarm::cli::RunRun},
      {"show", "one episode's transcript: code, flight, observation, verdict, matched actions",
       "[RUN] EPISODE",
       "Prints one episode's transcript, iteration by iteration: the messages sent, the code "
       "generated, the flight, the observation, the evaluator's verdict and the matched "
       "actions.",
       "journal run_root iteration full", "uavfarm show runs/smoke clgsce/basic/3/r1/config-4",
       uavfarm::cli::RunShow},
      {"submit", "submit a sweep spec to a running coordinator and follow it", "SPEC",
       "Submits a sweep spec to a running coordinator, after checking with the gateway that its "
       "model profiles can serve, and follows its progress (unless --nowatch). --dry_run prints "
       "the estimate and contacts nothing.",
       absl::StrCat("clgsce profile gateway gateway_config dry_run no_preflight watch "
                    "watch_reconnect_s ",
                    kConnectFlags),
       "uavfarm submit specs/paper.textproto --coordinator farm:7411 --gateway farm:7412",
       uavfarm::cli::RunSubmit},
      {"suites", "show or summarise task suites (published CLGSCE layout or native)",
       "show|summary|convert (--clgsce DIR [--set S] | --suite FILE) | generate --family F",
       "show prints every task of the suites, summary one line per complexity, convert writes "
       "a published set as a native suite (--out); generate makes a native suite from task "
       "families (--family list names them), optionally checking every oracle flight "
       "(--validate).",
       "clgsce set suite out family count suite_name seed validate",
       "uavfarm suites summary --clgsce /data/clgsce --set basic", uavfarm::cli::RunSuites},
      {"validate-suite", "fly every task's ground truth in the simulator and score it",
       "--clgsce DIR [--set S] | --suite FILE",
       "Flies every task's ground truth through the simulator's skills and checks that the "
       "scoring gives it full marks, so that the simulator cannot be blamed for a generated "
       "script's failure. Exits 1 when any task fails.",
       "clgsce set suite noise vehicle noise_seed scoring_preset",
       "uavfarm validate-suite --clgsce /data/clgsce --set advanced --noise airsim-like",
       uavfarm::cli::RunValidateSuite},
      {"view", "browse a run's tables, episodes and flights in a local web viewer", "RUN",
       "Serves a run's tables, episodes and flight paths to a browser on --host:--port, or "
       "writes them as a static site (--static DIR).",
       "journal run_root port host static", "uavfarm view runs/smoke --port 8080",
       uavfarm::cli::RunView},
      {"watch", "follow a sweep's progress", "SWEEP_ID",
       "Follows a sweep's progress on a running coordinator until it ends; exits 1 unless "
       "every episode succeeded.",
       absl::StrCat("watch_reconnect_s ", kConnectFlags), "uavfarm watch 3f2a9c",
       uavfarm::cli::RunWatch},
  };
  return *commands;
}

// Flags every command accepts: Abseil answers them before any command runs.
const std::set<std::string>& GlobalFlags() {
  static const auto* flags = new std::set<std::string>{"version", "helpfull"};
  return *flags;
}

const Command* FindCommand(const std::string& name) {
  for (const Command& c : Commands()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::vector<std::string> FlagsOf(const Command& command) {
  return absl::StrSplit(command.flags, ' ', absl::SkipEmpty());
}

std::vector<std::string> CommonFlags() { return absl::StrSplit(kCommonFlags, ' '); }

// On stdout when asked for (`uavfarm help`), on stderr after a usage error.
void PrintUsage(FILE* out) {
  std::fprintf(out, "usage: uavfarm COMMAND [flags] [args]\n\ncommands:\n");
  for (const Command& c : Commands()) {
    std::fprintf(out, "  %-16s %s\n", c.name.c_str(), c.summary.c_str());
  }
  std::fprintf(out,
               "\n`uavfarm COMMAND --help` describes a command and its flags; `uavfarm --version` "
               "the build.\nExit codes: 0 success, 1 the work failed, 2 usage error.\n");
}

std::string TypeOf(const absl::CommandLineFlag& flag) {
  if (flag.IsOfType<bool>()) return "bool";
  if (flag.IsOfType<int>()) return "int";
  if (flag.IsOfType<int64_t>()) return "int64";
  if (flag.IsOfType<uint64_t>()) return "uint64";
  if (flag.IsOfType<double>()) return "double";
  if (flag.IsOfType<std::string>()) return "string";
  return "value";
}

// The help text without a prefix naming the commands that read the flag ("run: ...",
// "run, submit: ...", "plan --synthetic: ..."), which --helpfull needs and `command --help` not.
// A prefix that does not name `command` stays: the text then says what the flag means elsewhere.
std::string HelpOf(const absl::CommandLineFlag& flag, const std::string& command) {
  const std::string help = flag.Help();
  const size_t colon = help.find(": ");
  if (colon == std::string::npos) return help;
  bool names_command = false;
  for (absl::string_view word :
       absl::StrSplit(help.substr(0, colon), absl::ByAnyChar(" ,"), absl::SkipEmpty())) {
    if (absl::StartsWith(word, "--")) continue;
    if (FindCommand(std::string(word)) == nullptr) return help;
    names_command |= word == command;
  }
  return names_command ? help.substr(colon + 2) : help;
}

// `text` broken into lines of at most `width` columns, each after `indent` spaces.
std::string Wrap(const std::string& text, int indent, int width = 80) {
  std::string out, line;
  for (absl::string_view word : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    if (!line.empty() && static_cast<int>(line.size() + 1 + word.size()) + indent > width) {
      absl::StrAppend(&out, std::string(indent, ' '), line, "\n");
      line.clear();
    }
    absl::StrAppend(&line, line.empty() ? "" : " ", word);
  }
  if (!line.empty()) absl::StrAppend(&out, std::string(indent, ' '), line, "\n");
  return out;
}

void PrintFlagHelp(const std::vector<std::string>& names, const Command& command) {
  for (const std::string& name : names) {
    const absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr) continue;
    std::string fallback = flag->DefaultValue();
    if (flag->IsOfType<std::string>()) fallback = absl::StrCat("\"", fallback, "\"");
    std::printf("  --%s (%s, default %s)\n%s", name.c_str(), TypeOf(*flag).c_str(),
                fallback.c_str(), Wrap(HelpOf(*flag, command.name), 6).c_str());
  }
}

void PrintCommandHelp(const Command& command) {
  std::printf("usage: uavfarm %s %s%s\n\n", command.name.c_str(), command.synopsis.c_str(),
              command.flags.empty() ? "" : " [flags]");
  std::printf("%s", Wrap(command.description, 0).c_str());
  if (!command.flags.empty()) {
    std::printf("\nflags (--name=value or --name value; dashes or underscores; --noname for a "
                "bool):\n");
    PrintFlagHelp(FlagsOf(command), command);
  }
  if (command.run != nullptr) {
    std::printf("\ncommon flags (every command; the log on stderr):\n");
    PrintFlagHelp(CommonFlags(), command);
  }
  std::printf("\nexample:\n  %s\n", command.example.c_str());
  std::printf("\nexit codes: 0 success, 1 the work failed, 2 usage error.\n");
}

int UsageError(const std::string& message) {
  std::fprintf(stderr, "uavfarm: %s\n", message.c_str());
  return kUsageError;
}

// What the scan of the command line found.
struct Scan {
  std::string command;              // the first positional argument, or ""
  std::vector<std::string> rest;    // the positional arguments after it
  std::vector<std::string> flags;   // the flags given, by their registered name
  bool help = false;                // --help or -h
  std::string error;                // a usage error, or ""
};

// Walks the command line as Abseil will parse it: "--name=value", "--name value" (except for
// bools), "--name" and "--noname" for bools, one dash or two, "--" ends the flags. Checks that
// every flag exists and its value parses.
Scan ScanCommandLine(const std::vector<std::string>& argv) {
  Scan scan;
  bool flags_ended = false;
  for (size_t i = 1; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (flags_ended || arg.size() < 2 || arg[0] != '-') {
      (scan.command.empty() ? scan.command : scan.rest.emplace_back()) = arg;
      continue;
    }
    if (arg == "--") {
      flags_ended = true;
      continue;
    }
    if (arg == "-h" || arg == "--help" || arg == "-help") {
      scan.help = true;
      continue;
    }
    const std::string body = arg.substr(arg[1] == '-' ? 2 : 1);
    const size_t eq = body.find('=');
    std::string name = body.substr(0, eq);
    const bool has_value = eq != std::string::npos;
    std::string value = has_value ? body.substr(eq + 1) : "";
    if (GlobalFlags().count(name)) {  // handled by Abseil's parse, not registered as flags
      scan.flags.push_back(name);
      continue;
    }
    const absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr && absl::StartsWith(name, "no")) {
      const absl::CommandLineFlag* positive = absl::FindCommandLineFlag(name.substr(2));
      if (positive != nullptr && positive->IsOfType<bool>()) {
        if (has_value) {
          scan.error = absl::StrCat("--", name, "=", value, ": the negative form of a bool flag "
                                    "takes no value (--", name.substr(2), "=false)");
          return scan;
        }
        flag = positive;
        name = name.substr(2);
        value = "false";
      }
    } else if (flag != nullptr && flag->IsOfType<bool>() && !has_value) {
      value = "true";
    } else if (flag != nullptr && !has_value) {
      if (i + 1 == argv.size()) {
        scan.error = absl::StrCat("--", name, " needs a value (--", name, "=VALUE)");
        return scan;
      }
      value = argv[++i];
    }
    if (flag == nullptr || flag->IsRetired()) {
      scan.error = absl::StrCat("unknown flag --", name);
      return scan;
    }
    // Parsing sets the flag; Abseil's parse sets it again to the same value.
    if (std::string error; !absl::FindCommandLineFlag(name)->ParseFrom(value, &error)) {
      scan.error = absl::StrCat("--", name, ": '", value, "' is not a valid ", TypeOf(*flag));
      return scan;
    }
    scan.flags.push_back(name);
  }
  return scan;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("uavfarm COMMAND [flags] [args]; `uavfarm help` lists commands");
  // Flags may be spelled with dashes (--sr-a) as well as underscores (--sr_a).
  std::vector<std::string> spelled(argv, argv + argc);
  std::vector<char*> normalized;
  for (std::string& arg : spelled) {
    if (arg == "--") break;
    if (arg.rfind("--", 0) == 0) {
      for (size_t i = 2; i < arg.size() && arg[i] != '='; ++i) {
        if (arg[i] == '-') arg[i] = '_';
      }
    }
  }
  for (std::string& arg : spelled) normalized.push_back(arg.data());
  argv = normalized.data();
  uavfarm::SetVersionFlag("uavfarm");
  absl::flags_internal::SetProgramInvocationName("uavfarm");

  const Scan scan = ScanCommandLine(spelled);
  const Command* command = scan.command.empty() ? nullptr : FindCommand(scan.command);
  if (!scan.command.empty() && command == nullptr) {
    return UsageError(absl::StrCat("unknown command '", scan.command,
                                   "'; `uavfarm help` lists commands"));
  }
  const std::string where = command == nullptr ? "" : absl::StrCat(" (", command->name, ")");
  if (!scan.error.empty()) {
    return UsageError(absl::StrCat(scan.error, where, "; `uavfarm ",
                                   command == nullptr ? "" : command->name + " ",
                                   "--help` lists the flags"));
  }
  // Abseil's own --helpfull exits 1; asking for help is not an error.
  if (std::find(scan.flags.begin(), scan.flags.end(), "helpfull") != scan.flags.end()) {
    absl::flags_internal::FlagsHelp(std::cout, "", absl::flags_internal::HelpFormat::kHumanReadable,
                                    absl::ProgramUsageMessage());
    return 0;
  }
  // `uavfarm [CMD] --help`; `uavfarm help CMD --help` describes CMD.
  if (scan.help) {
    if (command != nullptr && command->name == "help" && scan.rest.size() == 1 &&
        FindCommand(scan.rest[0]) != nullptr) {
      command = FindCommand(scan.rest[0]);
    }
    if (command == nullptr) {
      PrintUsage(stdout);
    } else {
      PrintCommandHelp(*command);
    }
    return 0;
  }
  if (command != nullptr) {
    const std::vector<std::string> accepted = FlagsOf(*command);
    const std::vector<std::string> common = CommonFlags();
    for (const std::string& given : scan.flags) {
      if (GlobalFlags().count(given)) continue;
      if (std::find(accepted.begin(), accepted.end(), given) != accepted.end()) continue;
      if (std::find(common.begin(), common.end(), given) != common.end()) continue;
      return UsageError(absl::StrCat(
          "--", given, " is not a flag of '", command->name, "'",
          accepted.empty() ? "; it takes none"
                           : absl::StrCat("; its flags: --", absl::StrJoin(accepted, ", --")),
          " (`uavfarm ", command->name, " --help`)"));
    }
  }
  // `uavfarm help [CMD]`.
  if (command != nullptr && command->name == "help") {
    if (scan.rest.size() > 1) return UsageError("usage: uavfarm help [COMMAND]");
    if (scan.rest.empty()) {
      PrintUsage(stdout);
      return 0;
    }
    command = FindCommand(scan.rest[0]);
    if (command == nullptr) {
      return UsageError(absl::StrCat("unknown command '", scan.rest[0],
                                     "'; `uavfarm help` lists commands"));
    }
    PrintCommandHelp(*command);
    return 0;
  }
  bool global_flag = false;
  for (const std::string& given : scan.flags) global_flag |= GlobalFlags().count(given) > 0;
  if (command == nullptr && !global_flag) {
    PrintUsage(stderr);
    return kUsageError;
  }
  // Every flag is known, the command's own and well-formed: Abseil's parse cannot fail now
  // (and answers --version and --helpfull itself).
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  uavfarm::base::InitLogFromFlags();
  if (command == nullptr) {
    PrintUsage(stderr);
    return kUsageError;
  }
  uavfarm::cli::Args args(positional.begin() + 2, positional.end());
  return command->run(args);
}
