#include "datasets/generator/generator.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "datasets/generator/complexity.h"
#include "datasets/generator/families.h"
#include "datasets/generator/rng.h"

namespace uavfarm::datasets::gen {
namespace {

// The draws allowed for one task before the generator gives up on finding a distinct one.
constexpr int kMaxAttempts = 200;

std::string GroundTruthKey(const v1::Task& t) {
  std::string key;
  for (const v1::Action& a : t.ground_truth()) {
    absl::StrAppendFormat(&key, "%.2f %.2f %.2f %.2f;", a.dx(), a.dy(), a.dz(), a.dyaw());
  }
  return key;
}

std::string DescribeRecipe(const SuiteRecipe& r) {
  std::vector<std::string> parts;
  for (const auto& [family, count] : r.families) parts.push_back(absl::StrCat(family, "=", count));
  return absl::StrCat("uavfarm procedural generator, seed ", r.seed, ", families ",
                      absl::StrJoin(parts, ","));
}

}  // namespace

absl::Status CheckGeneratedTask(const v1::Task& task) {
  if (task.text().empty()) return absl::InternalError(absl::StrCat(task.id(), ": empty text"));
  if (task.ground_truth().empty()) {
    return absl::InternalError(absl::StrCat(task.id(), ": empty ground truth"));
  }
  if (!task.has_start() || !task.start_airborne()) {
    return absl::InternalError(absl::StrCat(task.id(), ": no airborne start state"));
  }
  for (int k = 0; k < task.ground_truth_size(); ++k) {
    const v1::Action& a = task.ground_truth(k);
    const bool moves = a.dx() != 0 || a.dy() != 0 || a.dz() != 0;
    const bool turns = a.dyaw() != 0;
    if (moves == turns) {
      return absl::InternalError(absl::StrFormat(
          "%s: transition %d [%g, %g, %g, %g] must be exactly one move or one turn", task.id(),
          k + 1, a.dx(), a.dy(), a.dz(), a.dyaw()));
    }
    // The published code's detection thresholds: |dx|,|dy| > 2 m, |dz| > 1 m, |dyaw| > 30.
    const bool detected = std::abs(a.dx()) > 2 || std::abs(a.dy()) > 2 || std::abs(a.dz()) > 1 ||
                          std::abs(a.dyaw()) > 30;
    if (!detected) {
      return absl::InternalError(absl::StrFormat(
          "%s: transition %d [%g, %g, %g, %g] is below the detection thresholds", task.id(),
          k + 1, a.dx(), a.dy(), a.dz(), a.dyaw()));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<v1::Suite> GenerateSuite(const SuiteRecipe& recipe) {
  if (recipe.name.empty()) return absl::InvalidArgumentError("generated suite needs a name");
  if (recipe.families.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("suite '", recipe.name, "': no families to generate from"));
  }
  v1::Suite suite;
  suite.set_name(recipe.name);
  suite.set_source(recipe.source.empty() ? DescribeRecipe(recipe) : recipe.source);
  std::set<std::string> seen;
  for (const auto& [name, count] : recipe.families) {
    absl::StatusOr<const Family*> family = FindFamily(name);
    if (!family.ok()) return family.status();
    if (count <= 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("family '", name, "': count must be positive, got ", count));
    }
    for (int index = 0; index < count; ++index) {
      bool placed = false;
      for (int attempt = 0; attempt < kMaxAttempts && !placed; ++attempt) {
        Rng rng(TaskDrawSeed(recipe.seed, name, index, attempt));
        absl::StatusOr<v1::Task> task = (*family)->draw(rng);
        if (!task.ok()) {
          return absl::InternalError(absl::StrCat("family '", name, "' task ", index, ": ",
                                                  task.status().message()));
        }
        if (!seen.insert(GroundTruthKey(*task)).second) continue;
        task->set_id(absl::StrCat(recipe.name, "/", suite.tasks_size() + 1));
        if ((*family)->style == Style::kAdvanced) {
          task->set_complexity(ComplexityOfGroundTruth(task->ground_truth()));
        }
        if (absl::Status s = CheckGeneratedTask(*task); !s.ok()) return s;
        *suite.add_tasks() = *std::move(task);
        placed = true;
      }
      if (!placed) {
        return absl::InternalError(absl::StrCat("family '", name, "': no distinct task found for ",
                                                "index ", index, " after ", kMaxAttempts,
                                                " draws; the family has fewer distinct tasks than "
                                                "requested"));
      }
    }
  }
  return suite;
}

const std::vector<SuiteRecipe>& ShippedRecipes() {
  static const auto* k = new std::vector<SuiteRecipe>{
      {"uavfarm-basic",
       20240601,
       {{"vertical", 24}, {"turn_move", 40}, {"diagonal", 24}, {"world_move", 32}},
       "scripts/generate-suites (uavfarm procedural generator, recipe uavfarm-basic)"},
      {"uavfarm-advanced",
       20240602,
       {{"scan", 20},
        {"body_scan", 16},
        {"heading_scan", 16},
        {"examine", 20},
        {"repeat", 20},
        {"shift_repeat", 24},
        {"climb_repeat", 24},
        {"reverse", 24},
        {"mirror", 24},
        {"figure8", 32}},
       "scripts/generate-suites (uavfarm procedural generator, recipe uavfarm-advanced)"},
  };
  return *k;
}

std::string ShippedSuitePath(absl::string_view name) {
  return absl::StrCat("datasets/suites/", name, ".textproto");
}

const std::vector<Family>& Families() {
  static const auto* k = [] {
    auto* all = new std::vector<Family>(BasicFamilies());
    for (Family& f : PatternFamilies()) all->push_back(std::move(f));
    return all;
  }();
  return *k;
}

absl::StatusOr<const Family*> FindFamily(absl::string_view name) {
  std::vector<std::string> names;
  for (const Family& f : Families()) {
    if (f.name == name) return &f;
    names.push_back(f.name);
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown task family '", name, "'; known: ",
                                                 absl::StrJoin(names, ", ")));
}

}  // namespace uavfarm::datasets::gen
