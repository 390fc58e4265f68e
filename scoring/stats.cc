#include "scoring/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace uavfarm {
namespace scoring {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

absl::Status CheckConfidence(double confidence) {
  if (!(confidence > 0 && confidence < 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("confidence must be in (0, 1), got ", confidence));
  }
  return absl::OkStatus();
}

absl::Status CheckValues(absl::Span<const double> values, const char* what, size_t min_size) {
  if (values.size() < min_size) {
    return absl::InvalidArgumentError(absl::StrCat(what, " needs at least ", min_size,
                                                   " value(s), got ", values.size()));
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ": value ", i, " is not finite (", values[i], ")"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckBootstrap(const BootstrapOptions& options) {
  if (options.resamples < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("bootstrap resamples must be >= 1, got ", options.resamples));
  }
  return CheckConfidence(options.confidence);
}

// QuantileOfSorted(sorted, q) of `values` in any order: only the two order statistics it
// reads are put in place (a full sort of 10 000 resample means cost more than drawing them).
// The search starts at `from`, below which every value is no larger than the rest; *placed is
// the index this call put in place, the `from` for a higher quantile next.
double QuantileOfUnsorted(std::vector<double>& values, size_t from, double q, size_t* placed) {
  const double position = std::min(1.0, std::max(0.0, q)) * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const auto at = [&](size_t k) { return values.begin() + static_cast<long>(k); };
  std::nth_element(at(std::min(from, below)), at(below), values.end());
  const size_t above = std::min(below + 1, values.size() - 1);
  const double pair[2] = {values[below],
                          above == below ? values[below] : *std::min_element(at(above), values.end())};
  *placed = below;
  return QuantileOfSorted(absl::MakeConstSpan(pair, 2), position - static_cast<double>(below));
}

Interval PercentileInterval(std::vector<double> statistics, double confidence) {
  const double alpha = 1 - confidence;
  size_t placed = 0;
  const double lo = QuantileOfUnsorted(statistics, 0, alpha / 2, &placed);
  return Interval{lo, QuantileOfUnsorted(statistics, placed, 1 - alpha / 2, &placed)};
}

// Continued fraction for the regularized incomplete beta function (modified Lentz).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-16;
  const double qab = a + b;
  const double qap = a + 1;
  const double qam = a - 1;
  double c = 1;
  double d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 1000; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < kEps) break;
  }
  return h;
}

// lgamma(a + b) - lgamma(a). For large a the two lgammas are ~a·log(a) and their difference
// loses ~log10(a·log a) digits (1e-9 at a = 5e5, the t CDF at 10^6 degrees of freedom); there
// the difference of Stirling's series is taken term by term instead.
double LogGammaRatio(double a, double b) {
  if (a < 100) return std::lgamma(a + b) - std::lgamma(a);
  const auto series = [](double z) {
    const double z2 = z * z;
    return 1 / (12 * z) - 1 / (360 * z * z2) + 1 / (1260 * z * z2 * z2);
  };
  return (a - 0.5) * std::log1p(b / a) + b * std::log(a + b) - b + series(a + b) - series(a);
}

// I_x(a, b), given x and y = 1 - x each computed without cancellation (near x = 1 a y derived
// from x keeps only 1e-16 / y of its digits).
double RegularizedIncompleteBeta(double a, double b, double x, double y) {
  if (x <= 0) return 0;
  if (y <= 0) return 1;
  // log of the larger of x and y from the smaller: log(1 - 4e-6) straight loses 1e-11.
  const double log_x = y < 0.5 ? std::log1p(-y) : std::log(x);
  const double log_y = x < 0.5 ? std::log1p(-x) : std::log(y);
  const double log_front = LogGammaRatio(a, b) - std::lgamma(b) + a * log_x + b * log_y;
  const double front = std::exp(log_front);
  if (x < (a + 1) / (a + b + 2)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1 - front * BetaContinuedFraction(b, a, y) / b;
}

}  // namespace

double Mean(absl::Span<const double> values) {
  if (values.empty()) return kNaN;
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double SampleStdDev(absl::Span<const double> values) {
  if (values.empty()) return kNaN;
  // Identical values have no spread; the rounding in the mean would otherwise leave ~1e-16.
  if (std::all_of(values.begin(), values.end(), [&](double v) { return v == values[0]; })) {
    return 0;
  }
  const double mean = Mean(values);
  double sum_sq = 0;
  for (double v : values) sum_sq += (v - mean) * (v - mean);
  return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

double QuantileOfSorted(absl::Span<const double> sorted, double q) {
  if (sorted.empty()) return kNaN;
  q = std::min(1.0, std::max(0.0, q));
  const double position = q * static_cast<double>(sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  if (fraction == 0 || sorted[below] == sorted[above]) return sorted[below];
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

double NormalQuantile(double p) {
  if (!(p >= 0 && p <= 1)) return kNaN;
  if (p == 0) return -std::numeric_limits<double>::infinity();
  if (p == 1) return std::numeric_limits<double>::infinity();
  // Acklam's rational approximation (relative error < 1.2e-9) ...
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                             -2.759285104469687e+02, 1.383577518672690e+02,
                             -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                             -1.556989798598866e+02, 6.680131188771972e+01,
                             -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                             -2.400758277161838e+00, -2.549732539343734e+00,
                             4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                             2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - kLow) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  // ... refined by Halley steps on the exact CDF to full double precision.
  for (int step = 0; step < 2; ++step) {
    const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
    const double u = e * std::sqrt(2 * kPi) * std::exp(x * x / 2);
    x = x - u / (1 + x * u / 2);
  }
  return x;
}

double StudentTCdf(double t, double df) {
  if (std::isnan(t) || !(df > 0)) return kNaN;
  if (std::isinf(t)) return t > 0 ? 1 : 0;
  const double x = df / (df + t * t);
  const double tail = 0.5 * RegularizedIncompleteBeta(df / 2, 0.5, x, t * t / (df + t * t));
  return t > 0 ? 1 - tail : tail;
}

double StudentTQuantile(double p, double df) {
  if (!(p >= 0 && p <= 1) || !(df > 0)) return kNaN;
  if (p == 0) return -std::numeric_limits<double>::infinity();
  if (p == 1) return std::numeric_limits<double>::infinity();
  if (p == 0.5) return 0;
  if (p < 0.5) return -StudentTQuantile(1 - p, df);
  double lo = 0;
  double hi = 1;
  while (StudentTCdf(hi, df) < p && hi < 1e300) {
    lo = hi;
    hi *= 2;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-13 * (1 + hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    if (StudentTCdf(mid, df) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

uint64_t SeededIndexSampler::Next(uint64_t n) {
  // Accept only outputs below the largest multiple of n, so every index is equally likely.
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  const uint64_t limit = max - max % n;
  uint64_t r;
  do {
    r = engine_();
  } while (r >= limit);
  return r % n;
}

absl::StatusOr<Interval> BootstrapMeanInterval(absl::Span<const double> values, uint64_t seed,
                                               const BootstrapOptions& options) {
  absl::Status status = CheckValues(values, "bootstrap interval", 1);
  if (status.ok()) status = CheckBootstrap(options);
  if (!status.ok()) return status;
  const uint64_t n = values.size();
  if (std::all_of(values.begin(), values.end(), [&](double v) { return v == values[0]; })) {
    // Every resample is the same multiset, so its mean is the interval (no draws needed).
    double sum = 0;
    for (uint64_t k = 0; k < n; ++k) sum += values[0];
    const double mean = sum / static_cast<double>(n);
    return Interval{mean, mean};
  }
  SeededIndexSampler sampler(seed);
  std::vector<double> means(options.resamples);
  for (double& mean : means) {
    double sum = 0;
    for (uint64_t k = 0; k < n; ++k) sum += values[sampler.Next(n)];
    mean = sum / static_cast<double>(n);
  }
  return PercentileInterval(std::move(means), options.confidence);
}

absl::StatusOr<Interval> ClusterBootstrapMeanInterval(
    const std::vector<std::vector<double>>& clusters, uint64_t seed,
    const BootstrapOptions& options) {
  if (clusters.empty()) {
    return absl::InvalidArgumentError("cluster bootstrap needs at least one cluster");
  }
  std::vector<double> sums(clusters.size());
  std::vector<double> sizes(clusters.size());
  for (size_t c = 0; c < clusters.size(); ++c) {
    absl::Status status =
        CheckValues(clusters[c], absl::StrCat("cluster bootstrap, cluster ", c).c_str(), 1);
    if (!status.ok()) return status;
    for (double v : clusters[c]) sums[c] += v;
    sizes[c] = static_cast<double>(clusters[c].size());
  }
  absl::Status status = CheckBootstrap(options);
  if (!status.ok()) return status;
  const uint64_t k = clusters.size();
  bool all_alike = true;
  for (uint64_t c = 1; c < k; ++c) all_alike &= sums[c] == sums[0] && sizes[c] == sizes[0];
  if (all_alike) {
    // Every resample draws k copies of the same cluster: one mean, no draws needed.
    double sum = 0;
    double count = 0;
    for (uint64_t draw = 0; draw < k; ++draw) {
      sum += sums[0];
      count += sizes[0];
    }
    return Interval{sum / count, sum / count};
  }
  SeededIndexSampler sampler(seed);
  std::vector<double> means(options.resamples);
  for (double& mean : means) {
    double sum = 0;
    double count = 0;
    for (uint64_t draw = 0; draw < k; ++draw) {
      const uint64_t c = sampler.Next(k);
      sum += sums[c];
      count += sizes[c];
    }
    mean = sum / count;
  }
  return PercentileInterval(std::move(means), options.confidence);
}

absl::StatusOr<Interval> TInterval(absl::Span<const double> values, double confidence) {
  absl::Status status = CheckValues(values, "t interval", 2);
  if (status.ok()) status = CheckConfidence(confidence);
  if (!status.ok()) return status;
  const double n = static_cast<double>(values.size());
  const double mean = Mean(values);
  const double half =
      StudentTQuantile((1 + confidence) / 2, n - 1) * SampleStdDev(values) / std::sqrt(n);
  return Interval{mean - half, mean + half};
}

absl::StatusOr<Interval> WilsonInterval(int64_t successes, int64_t trials, double confidence) {
  if (trials < 1 || successes < 0 || successes > trials) {
    return absl::InvalidArgumentError(absl::StrCat(
        "Wilson interval needs 0 <= successes <= trials and trials >= 1, got ", successes,
        " of ", trials));
  }
  absl::Status status = CheckConfidence(confidence);
  if (!status.ok()) return status;
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z = NormalQuantile((1 + confidence) / 2);
  const double z2 = z * z;
  const double denom = 1 + z2 / n;
  const double center = (p + z2 / (2 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // The bounds are exactly 0 and 1 at the extremes; rounding would otherwise leave 1e-17s.
  const double lo = successes == 0 ? 0.0 : std::max(0.0, center - half);
  const double hi = successes == trials ? 1.0 : std::min(1.0, center + half);
  return Interval{lo, hi};
}

absl::StatusOr<ClusteredMean> ClusteredMeanStandardError(
    const std::vector<std::vector<double>>& clusters, double confidence) {
  absl::Status status = CheckConfidence(confidence);
  if (!status.ok()) return status;
  std::vector<double> all;
  for (size_t c = 0; c < clusters.size(); ++c) {
    status = CheckValues(clusters[c], absl::StrCat("clustered SE, cluster ", c).c_str(), 1);
    if (!status.ok()) return status;
    all.insert(all.end(), clusters[c].begin(), clusters[c].end());
  }
  if (all.size() < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("clustered SE needs at least 2 observations, got ", all.size()));
  }
  ClusteredMean result;
  const double n = static_cast<double>(all.size());
  result.observations = static_cast<int>(all.size());
  result.clusters = static_cast<int>(clusters.size());
  result.mean = Mean(all);
  const double s = SampleStdDev(all);
  const double naive_var = s * s / n;
  // sum_{i != j in c} d_i d_j = (sum_i d_i)^2 - sum_i d_i^2.
  double cross = 0;
  for (const std::vector<double>& cluster : clusters) {
    double sum = 0;
    double sum_sq = 0;
    for (double v : cluster) {
      const double dev = v - result.mean;
      sum += dev;
      sum_sq += dev * dev;
    }
    cross += sum * sum - sum_sq;
  }
  result.naive_se = std::sqrt(naive_var);
  result.clustered_se = std::sqrt(std::max(0.0, naive_var + cross / (n * n)));
  const double half = NormalQuantile((1 + confidence) / 2) * result.clustered_se;
  result.normal_interval = Interval{result.mean - half, result.mean + half};
  return result;
}

absl::StatusOr<PairedDifference> PairedBootstrapDifference(
    const std::vector<std::vector<double>>& a_by_task,
    const std::vector<std::vector<double>>& b_by_task, uint64_t seed,
    const BootstrapOptions& options) {
  if (a_by_task.size() != b_by_task.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("paired comparison needs the same tasks for both methods, got ",
                     a_by_task.size(), " and ", b_by_task.size(), " tasks"));
  }
  if (a_by_task.empty()) {
    return absl::InvalidArgumentError("paired comparison needs at least one task");
  }
  std::vector<double> differences(a_by_task.size());
  for (size_t t = 0; t < a_by_task.size(); ++t) {
    absl::Status status =
        CheckValues(a_by_task[t], absl::StrCat("paired comparison, method A, task ", t).c_str(), 1);
    if (status.ok()) {
      status = CheckValues(b_by_task[t],
                           absl::StrCat("paired comparison, method B, task ", t).c_str(), 1);
    }
    if (!status.ok()) return status;
    differences[t] = Mean(a_by_task[t]) - Mean(b_by_task[t]);
  }
  absl::StatusOr<Interval> interval = BootstrapMeanInterval(differences, seed, options);
  if (!interval.ok()) return interval.status();
  PairedDifference result;
  result.mean_difference = Mean(differences);
  result.interval = *interval;
  result.tasks = static_cast<int>(differences.size());
  return result;
}

double McNemarExactPValue(int a_only, int b_only) {
  const int n = a_only + b_only;
  if (n <= 0) return 1.0;
  const int k = std::min(a_only, b_only);
  const double log_half_n = -n * std::log(2.0);
  const double log_n_fact = std::lgamma(n + 1.0);
  double tail = 0;
  for (int i = 0; i <= k; ++i) {
    tail += std::exp(log_n_fact - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + log_half_n);
  }
  return std::min(1.0, 2 * tail);
}

absl::StatusOr<McNemarResult> McNemarExact(const std::vector<bool>& a_success,
                                           const std::vector<bool>& b_success) {
  if (a_success.size() != b_success.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "McNemar test needs paired outcomes, got ", a_success.size(), " for A and ",
        b_success.size(), " for B"));
  }
  if (a_success.empty()) return absl::InvalidArgumentError("McNemar test needs outcomes");
  McNemarResult result;
  for (size_t k = 0; k < a_success.size(); ++k) {
    if (a_success[k] && b_success[k]) {
      ++result.both;
    } else if (a_success[k]) {
      ++result.a_only;
    } else if (b_success[k]) {
      ++result.b_only;
    } else {
      ++result.neither;
    }
  }
  result.p_value = McNemarExactPValue(result.a_only, result.b_only);
  return result;
}

}  // namespace scoring
}  // namespace uavfarm
