// `uavfarm suites show|summary|convert`: load task suites and print or convert them.
// `uavfarm suites generate --family F[,F...] --count N --seed S [--out FILE] [--validate]`:
// procedural tasks (datasets/generator), N per family; --family list names the families.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "coordinator/cli/commands.h"
#include "absl/flags/declare.h"
#include "absl/strings/str_split.h"
#include "datasets/clgsce.h"
#include "datasets/generator/families.h"
#include "datasets/generator/generator.h"
#include "datasets/suite_io.h"
#include "sim_worker/oracle/oracle.h"

ABSL_FLAG(std::string, clgsce, "", "A CLGSCE-layout directory (task_sets/, ground_truth/, ...)");
ABSL_FLAG(std::string, set, "", "CLGSCE set: basic or advanced (default: both where it applies)");
ABSL_FLAG(std::string, suite, "", "A native suite file (textproto of uavfarm.v1.Suite)");
ABSL_FLAG(std::string, out, "", "Output file (suites convert|generate)");
ABSL_FLAG(std::string, family, "",
          "suites generate: families, comma-separated (basic, advanced, all, or `list`)");
ABSL_FLAG(int, count, 10, "suites generate: tasks per family");
ABSL_FLAG(std::string, suite_name, "generated", "suites generate: suite name (task id prefix)");
ABSL_FLAG(bool, validate, false,
          "suites generate: fly every task's ground truth in the simulator first");
ABSL_DECLARE_FLAG(uint64_t, seed);

namespace uavfarm::cli {
namespace {

const char* ComplexityName(v1::Complexity c) {
  switch (c) {
    case v1::COMPLEXITY_LOW: return "Low";
    case v1::COMPLEXITY_MEDIUM: return "Medium";
    case v1::COMPLEXITY_HIGH: return "High";
    case v1::COMPLEXITY_VERY_HIGH: return "Very High";
    default: return "-";
  }
}

// The suites the flags name: --suite FILE, or --clgsce DIR with --set (or both sets).
absl::StatusOr<std::vector<v1::Suite>> SuitesFromFlags() {
  const std::string dir = absl::GetFlag(FLAGS_clgsce);
  const std::string file = absl::GetFlag(FLAGS_suite);
  if (dir.empty() == file.empty()) {
    return absl::InvalidArgumentError("give exactly one of --clgsce DIR or --suite FILE");
  }
  std::vector<v1::Suite> suites;
  if (!file.empty()) {
    absl::StatusOr<v1::Suite> s = datasets::ReadNativeSuite(file);
    if (!s.ok()) return s.status();
    suites.push_back(*std::move(s));
    return suites;
  }
  std::vector<std::string> sets;
  if (!absl::GetFlag(FLAGS_set).empty()) {
    sets.push_back(absl::GetFlag(FLAGS_set));
  } else {
    for (absl::string_view s : datasets::kClgsceSets) sets.emplace_back(s);
  }
  for (const std::string& set : sets) {
    absl::StatusOr<v1::Suite> s = datasets::LoadClgsceSuite(dir, set);
    if (!s.ok()) return s.status();
    suites.push_back(*std::move(s));
  }
  return suites;
}

void PrintSuite(const v1::Suite& suite) {
  std::printf("# %s — %d tasks (%s)\n\n", suite.name().c_str(), suite.tasks_size(),
              suite.source().c_str());
  for (const v1::Task& t : suite.tasks()) {
    std::printf("%s  [%s, %d actions]\n  %s\n", t.id().c_str(), ComplexityName(t.complexity()),
                t.ground_truth_size(), t.text().c_str());
    for (int k = 0; k < t.ground_truth_size(); ++k) {
      const v1::Action& a = t.ground_truth(k);
      std::printf("    %2d  [%g, %g, %g, %g]\n", k + 1, a.dx(), a.dy(), a.dz(), a.dyaw());
    }
    std::printf("\n");
  }
}

void PrintSummary(const v1::Suite& suite) {
  int min_actions = 1 << 30, max_actions = 0, total = 0;
  std::map<int, int> by_complexity;
  for (const v1::Task& t : suite.tasks()) {
    min_actions = std::min(min_actions, t.ground_truth_size());
    max_actions = std::max(max_actions, t.ground_truth_size());
    total += t.ground_truth_size();
    ++by_complexity[t.complexity()];
  }
  std::printf("%-18s %4d tasks  actions %d–%d (mean %.2f)", suite.name().c_str(),
              suite.tasks_size(), min_actions, max_actions,
              static_cast<double>(total) / suite.tasks_size());
  if (by_complexity.size() > 1 || by_complexity.begin()->first != v1::COMPLEXITY_UNSPECIFIED) {
    std::printf("  complexity:");
    for (const auto& [c, n] : by_complexity) {
      std::printf(" %s=%d", ComplexityName(static_cast<v1::Complexity>(c)), n);
    }
  }
  std::printf("\n");
}

// `suites generate`: a seeded suite from the named families.
int RunGenerate(const Args& args) {
  if (args.size() > 1) {
    std::fprintf(stderr, "uavfarm suites generate: unexpected argument '%s'\n", args[1].c_str());
    return 2;
  }
  namespace gen = datasets::gen;
  const std::string families = absl::GetFlag(FLAGS_family);
  if (families.empty() || families == "list") {
    for (const gen::Family& f : gen::Families()) {
      std::printf("%-13s %-8s %s\n", f.name.c_str(),
                  f.style == gen::Style::kBasic ? "basic" : "advanced", f.summary.c_str());
    }
    if (families.empty()) {
      std::fprintf(stderr, "uavfarm suites generate: --family is required (names above, or "
                           "basic, advanced, all)\n");
      return 2;
    }
    return 0;
  }
  gen::SuiteRecipe recipe;
  recipe.name = absl::GetFlag(FLAGS_suite_name);
  recipe.seed = absl::GetFlag(FLAGS_seed);
  const int count = absl::GetFlag(FLAGS_count);
  for (absl::string_view name : absl::StrSplit(families, ',', absl::SkipEmpty())) {
    const bool all = name == "all";
    if (all || name == "basic" || name == "advanced") {
      for (const gen::Family& f : gen::Families()) {
        if (all || (f.style == gen::Style::kBasic) == (name == "basic")) {
          recipe.families.push_back({f.name, count});
        }
      }
    } else {
      recipe.families.push_back({std::string(name), count});
    }
  }
  recipe.source = absl::StrFormat("uavfarm suites generate --family %s --count %d --seed %d",
                                  families, count, recipe.seed);
  absl::StatusOr<v1::Suite> suite = gen::GenerateSuite(recipe);
  if (!suite.ok()) {
    std::fprintf(stderr, "uavfarm suites generate: %s\n",
                 std::string(suite.status().message()).c_str());
    return 2;
  }
  if (absl::GetFlag(FLAGS_validate)) {
    const skills::SuiteValidation result =
        skills::ValidateSuite(*suite, v1::SimSettings(), scoring::FindPreset("paper").value());
    for (const skills::TaskValidation& v : result.tasks) {
      if (!v.passed()) {
        std::fprintf(stderr, "%s: oracle flight fails (%s, completeness %.3f)\n",
                     v.task_id.c_str(), v.flight.ok() ? "flew" : v.flight.ToString().c_str(),
                     v.match.completeness);
      }
    }
    if (!result.all_passed()) return 1;
    std::fprintf(stderr, "all %d tasks pass their oracle flight\n", suite->tasks_size());
  }
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) {
    PrintSuite(*suite);
    return 0;
  }
  if (absl::Status s = datasets::WriteNativeSuite(*suite, out); !s.ok()) {
    std::fprintf(stderr, "uavfarm suites generate: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::printf("wrote %s (%d tasks)\n", out.c_str(), suite->tasks_size());
  return 0;
}

}  // namespace

int RunSuites(const Args& args) {
  const std::string verb = args.empty() ? "" : args[0];
  if (verb == "generate") return RunGenerate(args);
  if (verb != "show" && verb != "summary" && verb != "convert") {
    std::fprintf(stderr,
                 "usage: uavfarm suites show|summary|convert (--clgsce DIR [--set basic|advanced]"
                 " | --suite FILE) [--out FILE]\n"
                 "       uavfarm suites generate --family F[,F...]|list --count N --seed S"
                 " [--out FILE] [--validate]\n");
    return 2;
  }
  if (absl::GetFlag(FLAGS_clgsce).empty() == absl::GetFlag(FLAGS_suite).empty()) {
    std::fprintf(stderr, "uavfarm suites %s: give exactly one of --clgsce DIR or --suite FILE\n",
                 verb.c_str());
    return 2;
  }
  absl::StatusOr<std::vector<v1::Suite>> suites = SuitesFromFlags();
  if (!suites.ok()) {
    std::fprintf(stderr, "uavfarm suites: %s\n", std::string(suites.status().message()).c_str());
    return 1;
  }
  if (verb == "convert") {
    const std::string out = absl::GetFlag(FLAGS_out);
    if (out.empty() || suites->size() != 1) {
      std::fprintf(stderr, "uavfarm suites convert: needs --out FILE and exactly one suite\n");
      return 2;
    }
    if (absl::Status s = datasets::WriteNativeSuite(suites->front(), out); !s.ok()) {
      std::fprintf(stderr, "uavfarm suites convert: %s\n", std::string(s.message()).c_str());
      return 1;
    }
    std::printf("wrote %s (%d tasks)\n", out.c_str(), suites->front().tasks_size());
    return 0;
  }
  for (const v1::Suite& s : *suites) {
    if (verb == "show") {
      PrintSuite(s);
    } else {
      PrintSummary(s);
    }
  }
  return 0;
}

}  // namespace uavfarm::cli
