// Completeness and success per episode, and their aggregation over tasks x repetitions.
//
// An episode is one (task, repetition) of one method/configuration. Its completeness is
// correct / |ground truth| and it succeeds iff every ground-truth transition was matched
// (MatchResult). Aggregates follow the paper: overall completeness and success rate are means
// over all episodes (tasks x repetitions); per-task spread is the sample standard deviation
// over repetitions and a bootstrap percentile interval of the per-task mean. Inputs are
// validated: an empty set, a duplicate (task, repetition), or an inconsistent score is
// InvalidArgument naming the episode.
#ifndef UAVFARM_SCORING_METRICS_H_
#define UAVFARM_SCORING_METRICS_H_

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "scoring/match.h"
#include "scoring/stats.h"

namespace uavfarm {
namespace scoring {

// The score of one episode.
struct EpisodeScore {
  std::string task_id;
  int repetition = 0;
  int correct = 0;
  int expected = 0;
  double completeness = 0;  // correct / expected; 1 when expected == 0.
  bool success = false;     // correct == expected.
};

EpisodeScore MakeEpisodeScore(std::string task_id, int repetition, const MatchResult& match);

// An episode from just correct / expected (e.g. when results come from a file).
EpisodeScore MakeEpisodeScore(std::string task_id, int repetition, int correct, int expected);

// Checks one score is self-consistent: 0 <= correct <= expected, completeness and success
// agree with them.
absl::Status ValidateEpisode(const EpisodeScore& episode);

// The episodes of one task, ordered by repetition.
struct TaskEpisodes {
  std::string task_id;
  std::vector<EpisodeScore> episodes;
};

// Groups by task id in order of first appearance; episodes within a task are sorted by
// repetition. Validates every episode and rejects duplicate (task, repetition) pairs.
absl::StatusOr<std::vector<TaskEpisodes>> GroupByTask(const std::vector<EpisodeScore>& episodes);

// Groups by an arbitrary key (e.g. the task's complexity label), keys in order of first
// appearance, episodes in input order.
std::vector<std::pair<std::string, std::vector<EpisodeScore>>> GroupBy(
    const std::vector<EpisodeScore>& episodes,
    const std::function<std::string(const EpisodeScore&)>& key);

std::vector<double> Completeness(const std::vector<EpisodeScore>& episodes);

// Options shared by the summaries. Each task's bootstrap uses DeriveSeed(seed, task_id); the
// overall bootstraps use DeriveSeed(seed, "overall") and DeriveSeed(seed, "overall/tasks").
struct SummaryOptions {
  uint64_t seed = 0;
  BootstrapOptions bootstrap;
};

// Spread of one task over its repetitions (one row of the paper's Table IV).
struct TaskSummary {
  std::string task_id;
  int repetitions = 0;
  double mean_completeness = 0;
  double completeness_std = 0;     // Sample std (n-1) over repetitions; 0 for one repetition.
  Interval completeness_interval;  // Bootstrap percentile interval of the mean.
  int successes = 0;
  double success_rate = 0;
};

absl::StatusOr<std::vector<TaskSummary>> SummarizeTasks(const std::vector<EpisodeScore>& episodes,
                                                        const SummaryOptions& options = {});

// Everything the paper reports over a set of episodes, plus the clustered view.
struct Aggregate {
  int tasks = 0;
  int episodes = 0;
  bool balanced = false;            // Every task has the same number of repetitions.
  double completeness = 0;          // Mean over all episodes (tasks x repetitions).
  double completeness_std = 0;      // Sample std over all episodes (Table IV "Overall").
  Interval completeness_bootstrap;  // Episodes resampled (Table IV "Overall").
  Interval completeness_task_bootstrap;  // Tasks resampled with their repetitions.
  ClusteredMean completeness_clustered;  // Cluster = task; NaN fields when < 2 episodes.
  int successes = 0;
  double success_rate = 0;          // SR: mean of success over all episodes.
  Interval success_wilson;          // Wilson over episodes (treats episodes as independent).
  ClusteredMean success_clustered;  // Cluster = task.
  int failed_episodes = 0;
  int failed_tasks = 0;             // Tasks with at least one failed repetition.
  double failed_completeness = 0;   // Mean completeness of failed episodes (Table V); NaN if none.
};

absl::StatusOr<Aggregate> AggregateEpisodes(const std::vector<EpisodeScore>& episodes,
                                            const SummaryOptions& options = {});

// Method A against method B on the same (task, repetition) slots.
struct MethodComparison {
  PairedDifference completeness;  // A - B, tasks resampled.
  PairedDifference success_rate;  // A - B, tasks resampled.
  McNemarResult success;          // Exact McNemar on per-episode success.
};

// Pairs episodes by (task, repetition); every slot must be present in both sets.
absl::StatusOr<MethodComparison> CompareMethods(const std::vector<EpisodeScore>& a,
                                                const std::vector<EpisodeScore>& b,
                                                const SummaryOptions& options = {});

}  // namespace scoring
}  // namespace uavfarm

#endif  // UAVFARM_SCORING_METRICS_H_
