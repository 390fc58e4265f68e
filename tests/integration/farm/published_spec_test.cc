// specs/paper-published.textproto as shipped, on the embedded farm with the synthetic LLM (its
// first task of each set, one repetition, for time): it runs with no file of the user's, its
// methods grid uses main.py's evaluator prompt and its configuration grid the ablation's, and
// the report says which prompt pack and files, with hashes, the numbers came from.
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "base/hash.h"
#include "coordinator/embedded.h"
#include "coordinator/spec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace uavfarm::coordinator {
namespace {

using ::testing::HasSubstr;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(PublishedSpecTest, RunsOnTheSyntheticLlmAndTheReportNamesThePublishedPrompts) {
  absl::StatusOr<v1::SweepSpec> spec =
      ReadSweepSpec(absl::StrCat(UAVFARM_SOURCE_DIR, "/specs/paper-published.textproto"));
  ASSERT_TRUE(spec.ok()) << spec.status();
  const std::string dir = UAVFARM_CLGSCE_DIR;
  for (v1::SuiteRef& s : *spec->mutable_suites()) s.mutable_clgsce()->set_directory(dir);
  for (v1::MethodSpec& m : *spec->mutable_methods()) {
    ASSERT_EQ(m.prompt_pack(), "clgsce:../shared/clgsce") << m.name();
    m.set_prompt_pack("clgsce:" + dir);
  }
  spec->set_task_filter("1");
  spec->set_repetitions(1);

  EmbeddedOptions options;
  options.run_root = (std::filesystem::path(::testing::TempDir()) / "published-spec").string();
  std::filesystem::remove_all(options.run_root);
  options.workers = 2;
  options.progress = nullptr;
  absl::StatusOr<EmbeddedResult> r = RunEmbedded(*spec, options);
  ASSERT_TRUE(r.ok()) << r.status();
  // Methods grid: 4 methods x 2 sets; configuration grid: 4 more; the cap curve shares the
  // methods grid's CLGSCE episode.
  EXPECT_EQ(r->status.done(), 12);
  EXPECT_EQ(r->status.failed(), 0);

  const std::string pack = "pack clgsce:" + dir;
  EXPECT_THAT(r->report_md, HasSubstr(absl::StrCat(
                                "Prompts: ", pack,
                                " (the published prompt files and the published main.py's "
                                "sentences) for gsce, self_refine, numerical, clgsce.")));
  const std::string page = Slurp(r->run_dir + "/report.md");
  EXPECT_THAT(page, HasSubstr("- Prompts: " + pack));

  // The prompts table: per method each text, its file (or main.py line) and hash.
  const std::string csv = Slurp(r->run_dir + "/report/prompts.csv");
  ASSERT_FALSE(csv.empty());
  // By the header's names (no cell here holds a comma or a quote).
  std::map<std::string, size_t> column;
  std::map<std::string, std::map<std::string, std::string>> row;  // "method|text" -> cells
  for (absl::string_view line : absl::StrSplit(csv, '\n')) {
    std::vector<std::string> cells = absl::StrSplit(line, ',');
    if (column.empty()) {
      for (size_t i = 0; i < cells.size(); ++i) column[cells[i]] = i;
      if (!column.count("Method") || !column.count("Source")) column.clear();
      continue;
    }
    if (cells.size() < column.size()) continue;
    std::map<std::string, std::string> named;
    for (const auto& [name, i] : column) named[name] = cells[i];
    row[named["Method"] + "|" + named["Text"]] = named;
  }
  auto expect_file = [&](const std::string& key, const std::string& file) {
    ASSERT_TRUE(row.count(key)) << key << "\n" << csv;
    EXPECT_EQ(row[key]["Source"], dir + "/" + file) << key;
    // Of the text as sent: read as Python's text mode reads it, CRLF as LF.
    EXPECT_EQ(row[key]["FNV-1a 64"],
              base::Fnv1a64Hex(absl::StrReplaceAll(Slurp(dir + "/" + file), {{"\r\n", "\n"}})))
        << key;
  };
  // main.py's evaluator prompt for the methods grid, the ablation's for the configurations.
  expect_file("clgsce|evaluator system prompt (configuration own)", "system_prompts/evaluator.txt");
  expect_file("clgsce|evaluator system prompt (configuration 4)",
              "evaluator_configuration/system_prompts/role_rule_reference.txt");
  expect_file("clgsce|evaluator system prompt (configuration 1)",
              "evaluator_configuration/system_prompts/role.txt");
  expect_file("numerical|evaluator system prompt (configuration own)",
              "system_prompts/numerical_evaluator.txt");
  expect_file("gsce|generator system prompt", "system_prompts/airsim_drone.txt");
  for (const std::string key : {"clgsce|correction message", "numerical|correction message",
                                "self_refine|self-evaluation request",
                                "self_refine|regeneration request"}) {
    ASSERT_TRUE(row.count(key)) << key << "\n" << csv;
    EXPECT_THAT(row[key]["Source"], ::testing::MatchesRegex(".*/code/main\\.py:[0-9]+")) << key;
  }
}

}  // namespace
}  // namespace uavfarm::coordinator
