// Statistics for evaluation results: point estimates, intervals and paired tests.
//
// Everything random is driven by a caller-given 64-bit seed through std::mt19937_64, whose
// output sequence is fixed by the C++ standard, and an in-house rejection-sampled index draw
// (std::uniform_int_distribution is implementation-defined), so a result is byte-identical
// across runs, compilers and standard libraries. Sums are taken in index order. See
// docs/statistics.md for the definitions and the references.
//
// Conventions: Mean and SampleStdDev of an empty sample are NaN; functions returning
// StatusOr reject empty or non-finite input, confidence outside (0, 1) and resamples < 1
// with InvalidArgument saying which argument and why.
#ifndef UAVFARM_SCORING_STATS_H_
#define UAVFARM_SCORING_STATS_H_

#include <cstdint>
#include <random>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "base/random.h"

namespace uavfarm {
namespace scoring {

// A closed interval [lo, hi].
struct Interval {
  double lo = 0;
  double hi = 0;
};

struct BootstrapOptions {
  int resamples = 10000;     // B.
  double confidence = 0.95;  // Two-sided coverage; percentiles (1-c)/2 and (1+c)/2.
};

// Arithmetic mean; NaN when empty.
double Mean(absl::Span<const double> values);

// Sample standard deviation with the n-1 denominator; exactly 0 for one value or identical
// values, NaN when empty.
double SampleStdDev(absl::Span<const double> values);

// The q-quantile (0 <= q <= 1) of sorted values by linear interpolation between order
// statistics at position q*(n-1) (Hyndman-Fan type 7, numpy's default). NaN when empty.
double QuantileOfSorted(absl::Span<const double> sorted, double q);

// Standard normal quantile function, |error| < 1e-12 on (0, 1); +-inf at 0 and 1.
double NormalQuantile(double p);

// Student t cumulative distribution function with df > 0 degrees of freedom.
double StudentTCdf(double t, double df);

// Student t quantile function, inverse of StudentTCdf (bisection to ~1e-12).
double StudentTQuantile(double p, double df);

// Draws an index uniformly from [0, n) (n >= 1) from one or more mt19937_64 outputs by
// rejection; the documented draw every bootstrap here uses: take outputs r until
// r < 2^64 - 1 - (2^64 - 1) mod n, and return r mod n.
class SeededIndexSampler {
 public:
  explicit SeededIndexSampler(uint64_t seed) : engine_(seed) {}
  uint64_t Next(uint64_t n);

 private:
  std::mt19937_64 engine_;
};

// A stable seed for a sub-computation: splitmix64 of (seed XOR FNV-1a-64(label)) (base/random.h).
// Used to give each task its own bootstrap stream while staying reproducible from one sweep seed.
using base::DeriveSeed;

// 95% (or options.confidence) bootstrap percentile interval of the mean: options.resamples
// resamples of values.size() draws with replacement, each resample's mean, then the
// type-7 percentiles of those means.
absl::StatusOr<Interval> BootstrapMeanInterval(absl::Span<const double> values, uint64_t seed,
                                               const BootstrapOptions& options = {});

// Bootstrap percentile interval of the pooled mean when observations are clustered (e.g.
// repetitions within a task): each resample draws whole clusters with replacement and takes
// the mean over all observations of the drawn clusters. Every cluster must be non-empty.
absl::StatusOr<Interval> ClusterBootstrapMeanInterval(
    const std::vector<std::vector<double>>& clusters, uint64_t seed,
    const BootstrapOptions& options = {});

// Student t interval of the mean: mean +- t_{n-1,(1+c)/2} * s / sqrt(n). Needs n >= 2.
absl::StatusOr<Interval> TInterval(absl::Span<const double> values, double confidence = 0.95);

// Wilson score interval for a binomial proportion successes/trials (trials >= 1).
absl::StatusOr<Interval> WilsonInterval(int64_t successes, int64_t trials,
                                        double confidence = 0.95);

// The mean of clustered observations with the naive and the cluster-robust standard error.
struct ClusteredMean {
  double mean = 0;
  int observations = 0;
  int clusters = 0;
  double naive_se = 0;      // sqrt(s^2 / n), s the sample std over all observations.
  double clustered_se = 0;  // Miller (2024), eq. for SE_clustered; see docs/statistics.md.
  Interval normal_interval;  // mean +- z_{(1+c)/2} * clustered_se.
};

// Task-clustered standard error of the mean (cluster = task): SE_clustered^2 = SE_naive^2 +
// (1/n^2) * sum over clusters c of sum over i != j in c of (s_i - mean)(s_j - mean). Equals the
// naive SE when every cluster has one observation. Needs n >= 2 observations.
absl::StatusOr<ClusteredMean> ClusteredMeanStandardError(
    const std::vector<std::vector<double>>& clusters, double confidence = 0.95);

// Paired comparison of method A against method B on the same tasks.
struct PairedDifference {
  double mean_difference = 0;  // Mean over tasks of (mean_A(task) - mean_B(task)).
  Interval interval;           // Bootstrap percentile interval, tasks resampled.
  int tasks = 0;
};

// a_by_task[t] and b_by_task[t] are the per-repetition values of A and B on task t. Each task
// weighs equally; resampling draws tasks (the same draw for both methods, which is what makes
// it paired). Task counts must agree and every task needs at least one value per method.
absl::StatusOr<PairedDifference> PairedBootstrapDifference(
    const std::vector<std::vector<double>>& a_by_task,
    const std::vector<std::vector<double>>& b_by_task, uint64_t seed,
    const BootstrapOptions& options = {});

// Exact McNemar test on paired binary outcomes.
struct McNemarResult {
  int both = 0;     // A and B succeeded.
  int a_only = 0;   // A succeeded, B failed.
  int b_only = 0;   // B succeeded, A failed.
  int neither = 0;
  double p_value = 1;  // Two-sided exact p: min(1, 2 * P(X <= min(a_only, b_only))),
                       // X ~ Binomial(a_only + b_only, 1/2); 1 when there are no discordant pairs.
};

// Two-sided exact McNemar p-value from the discordant counts.
double McNemarExactPValue(int a_only, int b_only);

// a_success[k] and b_success[k] are the outcomes of the same episode slot (task, repetition)
// under A and B. Sizes must agree and be non-zero.
absl::StatusOr<McNemarResult> McNemarExact(const std::vector<bool>& a_success,
                                           const std::vector<bool>& b_success);

}  // namespace scoring
}  // namespace uavfarm

#endif  // UAVFARM_SCORING_STATS_H_
