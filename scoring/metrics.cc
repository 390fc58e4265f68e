#include "scoring/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace uavfarm {
namespace scoring {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Describe(const EpisodeScore& e) {
  return absl::StrCat("episode (task \"", e.task_id, "\", repetition ", e.repetition, ")");
}

ClusteredMean UndefinedClusteredMean(const std::vector<std::vector<double>>& clusters) {
  ClusteredMean result;
  result.observations = 0;
  for (const auto& c : clusters) result.observations += static_cast<int>(c.size());
  result.clusters = static_cast<int>(clusters.size());
  result.mean = result.observations == 1 ? clusters.front().front() : kNaN;
  result.naive_se = kNaN;
  result.clustered_se = kNaN;
  result.normal_interval = Interval{kNaN, kNaN};
  return result;
}

}  // namespace

EpisodeScore MakeEpisodeScore(std::string task_id, int repetition, const MatchResult& match) {
  EpisodeScore score;
  score.task_id = std::move(task_id);
  score.repetition = repetition;
  score.correct = match.correct;
  score.expected = match.expected;
  score.completeness = match.completeness;
  score.success = match.success;
  return score;
}

EpisodeScore MakeEpisodeScore(std::string task_id, int repetition, int correct, int expected) {
  EpisodeScore score;
  score.task_id = std::move(task_id);
  score.repetition = repetition;
  score.correct = correct;
  score.expected = expected;
  score.completeness = expected == 0 ? 1.0 : static_cast<double>(correct) / expected;
  score.success = correct == expected;
  return score;
}

absl::Status ValidateEpisode(const EpisodeScore& e) {
  if (e.expected < 0 || e.correct < 0 || e.correct > e.expected) {
    return absl::InvalidArgumentError(absl::StrCat(Describe(e), ": needs 0 <= correct <= expected, got ",
                                                   e.correct, " of ", e.expected));
  }
  const double completeness =
      e.expected == 0 ? 1.0 : static_cast<double>(e.correct) / e.expected;
  if (!(std::fabs(e.completeness - completeness) <= 1e-12)) {
    return absl::InvalidArgumentError(absl::StrCat(Describe(e), ": completeness ", e.completeness,
                                                   " disagrees with ", e.correct, "/", e.expected));
  }
  if (e.success != (e.correct == e.expected)) {
    return absl::InvalidArgumentError(
        absl::StrCat(Describe(e), ": success flag disagrees with ", e.correct, "/", e.expected));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<TaskEpisodes>> GroupByTask(const std::vector<EpisodeScore>& episodes) {
  std::vector<TaskEpisodes> groups;
  std::map<std::string, size_t> index_of;
  std::set<std::pair<std::string, int>> seen;
  for (const EpisodeScore& e : episodes) {
    absl::Status status = ValidateEpisode(e);
    if (!status.ok()) return status;
    if (!seen.insert({e.task_id, e.repetition}).second) {
      return absl::InvalidArgumentError(absl::StrCat("duplicate ", Describe(e)));
    }
    auto it = index_of.find(e.task_id);
    if (it == index_of.end()) {
      it = index_of.emplace(e.task_id, groups.size()).first;
      groups.push_back(TaskEpisodes{e.task_id, {}});
    }
    groups[it->second].episodes.push_back(e);
  }
  for (TaskEpisodes& group : groups) {
    std::stable_sort(group.episodes.begin(), group.episodes.end(),
                     [](const EpisodeScore& x, const EpisodeScore& y) {
                       return x.repetition < y.repetition;
                     });
  }
  return groups;
}

std::vector<std::pair<std::string, std::vector<EpisodeScore>>> GroupBy(
    const std::vector<EpisodeScore>& episodes,
    const std::function<std::string(const EpisodeScore&)>& key) {
  std::vector<std::pair<std::string, std::vector<EpisodeScore>>> groups;
  std::map<std::string, size_t> index_of;
  for (const EpisodeScore& e : episodes) {
    std::string k = key(e);
    auto it = index_of.find(k);
    if (it == index_of.end()) {
      it = index_of.emplace(k, groups.size()).first;
      groups.emplace_back(std::move(k), std::vector<EpisodeScore>{});
    }
    groups[it->second].second.push_back(e);
  }
  return groups;
}

std::vector<double> Completeness(const std::vector<EpisodeScore>& episodes) {
  std::vector<double> values;
  values.reserve(episodes.size());
  for (const EpisodeScore& e : episodes) values.push_back(e.completeness);
  return values;
}

absl::StatusOr<std::vector<TaskSummary>> SummarizeTasks(const std::vector<EpisodeScore>& episodes,
                                                        const SummaryOptions& options) {
  absl::StatusOr<std::vector<TaskEpisodes>> groups = GroupByTask(episodes);
  if (!groups.ok()) return groups.status();
  std::vector<TaskSummary> summaries;
  for (const TaskEpisodes& group : *groups) {
    const std::vector<double> values = Completeness(group.episodes);
    absl::StatusOr<Interval> interval =
        BootstrapMeanInterval(values, DeriveSeed(options.seed, group.task_id), options.bootstrap);
    if (!interval.ok()) return interval.status();
    TaskSummary summary;
    summary.task_id = group.task_id;
    summary.repetitions = static_cast<int>(values.size());
    summary.mean_completeness = Mean(values);
    summary.completeness_std = SampleStdDev(values);
    summary.completeness_interval = *interval;
    for (const EpisodeScore& e : group.episodes) summary.successes += e.success ? 1 : 0;
    summary.success_rate = static_cast<double>(summary.successes) / summary.repetitions;
    summaries.push_back(std::move(summary));
  }
  return summaries;
}

absl::StatusOr<Aggregate> AggregateEpisodes(const std::vector<EpisodeScore>& episodes,
                                            const SummaryOptions& options) {
  if (episodes.empty()) return absl::InvalidArgumentError("no episodes to aggregate");
  absl::StatusOr<std::vector<TaskEpisodes>> groups = GroupByTask(episodes);
  if (!groups.ok()) return groups.status();

  Aggregate result;
  result.tasks = static_cast<int>(groups->size());
  result.episodes = static_cast<int>(episodes.size());
  result.balanced = true;
  std::vector<double> all_completeness;
  std::vector<std::vector<double>> completeness_by_task;
  std::vector<std::vector<double>> success_by_task;
  double failed_sum = 0;
  for (const TaskEpisodes& group : *groups) {
    if (group.episodes.size() != groups->front().episodes.size()) result.balanced = false;
    std::vector<double> completeness;
    std::vector<double> success;
    bool task_failed = false;
    for (const EpisodeScore& e : group.episodes) {
      completeness.push_back(e.completeness);
      success.push_back(e.success ? 1.0 : 0.0);
      all_completeness.push_back(e.completeness);
      if (e.success) {
        ++result.successes;
      } else {
        ++result.failed_episodes;
        failed_sum += e.completeness;
        task_failed = true;
      }
    }
    if (task_failed) ++result.failed_tasks;
    completeness_by_task.push_back(std::move(completeness));
    success_by_task.push_back(std::move(success));
  }
  result.completeness = Mean(all_completeness);
  result.completeness_std = SampleStdDev(all_completeness);
  result.success_rate = static_cast<double>(result.successes) / result.episodes;
  result.failed_completeness =
      result.failed_episodes == 0 ? kNaN : failed_sum / result.failed_episodes;

  absl::StatusOr<Interval> interval = BootstrapMeanInterval(
      all_completeness, DeriveSeed(options.seed, "overall"), options.bootstrap);
  if (!interval.ok()) return interval.status();
  result.completeness_bootstrap = *interval;
  interval = ClusterBootstrapMeanInterval(
      completeness_by_task, DeriveSeed(options.seed, "overall/tasks"), options.bootstrap);
  if (!interval.ok()) return interval.status();
  result.completeness_task_bootstrap = *interval;
  interval = WilsonInterval(result.successes, result.episodes, options.bootstrap.confidence);
  if (!interval.ok()) return interval.status();
  result.success_wilson = *interval;

  if (result.episodes >= 2) {
    absl::StatusOr<ClusteredMean> clustered =
        ClusteredMeanStandardError(completeness_by_task, options.bootstrap.confidence);
    if (!clustered.ok()) return clustered.status();
    result.completeness_clustered = *clustered;
    clustered = ClusteredMeanStandardError(success_by_task, options.bootstrap.confidence);
    if (!clustered.ok()) return clustered.status();
    result.success_clustered = *clustered;
  } else {
    result.completeness_clustered = UndefinedClusteredMean(completeness_by_task);
    result.success_clustered = UndefinedClusteredMean(success_by_task);
  }
  return result;
}

absl::StatusOr<MethodComparison> CompareMethods(const std::vector<EpisodeScore>& a,
                                                const std::vector<EpisodeScore>& b,
                                                const SummaryOptions& options) {
  absl::StatusOr<std::vector<TaskEpisodes>> a_groups = GroupByTask(a);
  if (!a_groups.ok()) return a_groups.status();
  absl::StatusOr<std::vector<TaskEpisodes>> b_groups = GroupByTask(b);
  if (!b_groups.ok()) return b_groups.status();
  if (a_groups->empty()) return absl::InvalidArgumentError("no episodes to compare");

  std::map<std::string, const TaskEpisodes*> b_by_id;
  for (const TaskEpisodes& group : *b_groups) b_by_id[group.task_id] = &group;
  if (b_by_id.size() != a_groups->size()) {
    return absl::InvalidArgumentError(absl::StrCat("methods cover different tasks: ",
                                                   a_groups->size(), " vs ", b_by_id.size()));
  }

  std::vector<std::vector<double>> a_completeness, b_completeness, a_success, b_success;
  std::vector<bool> a_outcomes, b_outcomes;
  for (const TaskEpisodes& a_group : *a_groups) {
    auto it = b_by_id.find(a_group.task_id);
    if (it == b_by_id.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("task \"", a_group.task_id, "\" is scored for method A but not B"));
    }
    const std::vector<EpisodeScore>& b_episodes = it->second->episodes;
    if (b_episodes.size() != a_group.episodes.size()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "task \"", a_group.task_id, "\" has ", a_group.episodes.size(),
          " repetitions for method A and ", b_episodes.size(), " for B"));
    }
    a_completeness.emplace_back();
    b_completeness.emplace_back();
    a_success.emplace_back();
    b_success.emplace_back();
    for (size_t k = 0; k < b_episodes.size(); ++k) {
      const EpisodeScore& x = a_group.episodes[k];
      const EpisodeScore& y = b_episodes[k];
      if (x.repetition != y.repetition) {
        return absl::InvalidArgumentError(absl::StrCat(
            "task \"", a_group.task_id, "\": repetition ", x.repetition,
            " of method A has no counterpart in method B (found repetition ", y.repetition, ")"));
      }
      a_completeness.back().push_back(x.completeness);
      b_completeness.back().push_back(y.completeness);
      a_success.back().push_back(x.success ? 1.0 : 0.0);
      b_success.back().push_back(y.success ? 1.0 : 0.0);
      a_outcomes.push_back(x.success);
      b_outcomes.push_back(y.success);
    }
  }

  MethodComparison result;
  absl::StatusOr<PairedDifference> difference =
      PairedBootstrapDifference(a_completeness, b_completeness,
                                DeriveSeed(options.seed, "compare/completeness"), options.bootstrap);
  if (!difference.ok()) return difference.status();
  result.completeness = *difference;
  difference = PairedBootstrapDifference(a_success, b_success,
                                         DeriveSeed(options.seed, "compare/success"),
                                         options.bootstrap);
  if (!difference.ok()) return difference.status();
  result.success_rate = *difference;
  absl::StatusOr<McNemarResult> mcnemar = McNemarExact(a_outcomes, b_outcomes);
  if (!mcnemar.ok()) return mcnemar.status();
  result.success = *mcnemar;
  return result;
}

}  // namespace scoring
}  // namespace uavfarm
