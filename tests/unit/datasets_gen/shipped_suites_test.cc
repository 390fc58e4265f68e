// The shipped suites: the committed files are exactly what their recipes generate, they have
// the promised size and levels, and their tasks fly to full completeness in the simulator.
#include <cstdio>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "base/file.h"
#include "datasets/generator/complexity.h"
#include "datasets/generator/generator.h"
#include "datasets/suite_io.h"
#include "gtest/gtest.h"
#include "scoring/match.h"
#include "sim_worker/oracle/oracle.h"

namespace uavfarm::datasets::gen {
namespace {

std::string SourcePath(const std::string& name) {
  return absl::StrCat(UAVFARM_SOURCE_DIR, "/", ShippedSuitePath(name));
}

const v1::Suite& Shipped(const std::string& name) {
  static auto* cache = new std::map<std::string, v1::Suite>;
  auto it = cache->find(name);
  if (it == cache->end()) {
    absl::StatusOr<v1::Suite> s = ReadNativeSuite(SourcePath(name));
    EXPECT_TRUE(s.ok()) << s.status();
    it = cache->emplace(name, s.ok() ? *s : v1::Suite()).first;
  }
  return it->second;
}

TEST(ShippedSuitesTest, FilesAreByteIdenticalToWhatTheirRecipesGenerate) {
  ASSERT_EQ(ShippedRecipes().size(), 2u);
  for (const SuiteRecipe& recipe : ShippedRecipes()) {
    absl::StatusOr<v1::Suite> fresh = GenerateSuite(recipe);
    ASSERT_TRUE(fresh.ok()) << fresh.status();
    const std::string tmp = absl::StrCat(::testing::TempDir(), "/", recipe.name, ".textproto");
    ASSERT_TRUE(WriteNativeSuite(*fresh, tmp).ok());
    absl::StatusOr<std::string> want = base::ReadFile(tmp);
    absl::StatusOr<std::string> have = base::ReadFile(SourcePath(recipe.name));
    std::remove(tmp.c_str());
    ASSERT_TRUE(want.ok() && have.ok()) << have.status();
    EXPECT_TRUE(*want == *have) << SourcePath(recipe.name)
                                << " is stale: run scripts/generate-suites";
  }
}

TEST(ShippedSuitesTest, BasicSuiteHasAtLeastAHundredOneOrTwoActionTasks) {
  const v1::Suite& s = Shipped("uavfarm-basic");
  EXPECT_EQ(s.name(), "uavfarm-basic");
  EXPECT_GE(s.tasks_size(), 100);
  std::set<std::string> families;
  for (const v1::Task& t : s.tasks()) {
    EXPECT_GE(t.ground_truth_size(), 1);
    EXPECT_LE(t.ground_truth_size(), 2);
    EXPECT_EQ(t.complexity(), v1::COMPLEXITY_UNSPECIFIED) << t.id();
    families.insert(t.family());
  }
  EXPECT_EQ(families.size(), 4u);
}

TEST(ShippedSuitesTest, AdvancedSuiteHasAtLeastTwoHundredTasksOnAllFourLevels) {
  const v1::Suite& s = Shipped("uavfarm-advanced");
  EXPECT_GE(s.tasks_size(), 200);
  std::map<v1::Complexity, int> levels;
  std::set<std::string> families;
  for (const v1::Task& t : s.tasks()) {
    ++levels[t.complexity()];
    families.insert(t.family());
    // The stored label is the rule's reading of the stored ground truth.
    EXPECT_EQ(t.complexity(), ComplexityOfGroundTruth(t.ground_truth())) << t.id();
  }
  EXPECT_EQ(families.size(), 10u);
  for (v1::Complexity c : {v1::COMPLEXITY_LOW, v1::COMPLEXITY_MEDIUM, v1::COMPLEXITY_HIGH,
                           v1::COMPLEXITY_VERY_HIGH}) {
    EXPECT_GE(levels[c], 20) << ComplexityName(c);
  }
  EXPECT_EQ(levels.count(v1::COMPLEXITY_UNSPECIFIED), 0u);
}

// Every shipped task is flown by the oracle under both noise profiles (about 16 s for the 340
// tasks on the reference machine) and reaches full completeness.
class OracleFlightTest : public ::testing::TestWithParam<const char*> {};

TEST_P(OracleFlightTest, ShippedTasksReachFullCompleteness) {
  const v1::Suite& suite = Shipped(GetParam());
  ASSERT_GT(suite.tasks_size(), 0);
  const scoring::Preset preset = scoring::FindPreset("paper").value();
  for (const char* noise : {"off", "airsim-like"}) {
    v1::SimSettings settings;
    settings.set_noise_profile(noise);
    settings.set_seed(2024);
    const skills::SuiteValidation result = skills::ValidateSuite(suite, settings, preset);
    EXPECT_EQ(result.passed, suite.tasks_size()) << noise;
    for (const skills::TaskValidation& v : result.tasks) {
      EXPECT_TRUE(v.passed()) << v.task_id << " (noise " << noise << "): " << v.flight
                              << " completeness " << v.match.completeness << ", "
                              << v.detected.size() << " detected for " << v.match.expected;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, OracleFlightTest,
                         ::testing::Values("uavfarm-basic", "uavfarm-advanced"),
                         [](const auto& info) {
                           return std::string(info.param) == "uavfarm-basic" ? "basic"
                                                                             : "advanced";
                         });

}  // namespace
}  // namespace uavfarm::datasets::gen
