#include "coordinator/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"

namespace uavfarm::cli {
namespace {

std::string Compact(int64_t n) {
  if (n >= 10'000'000) return absl::StrFormat("%.0fM", n / 1e6);
  if (n >= 1'000'000) return absl::StrFormat("%.1fM", n / 1e6);
  if (n >= 10'000) return absl::StrFormat("%.0fk", n / 1e3);
  return absl::StrCat(n);
}

}  // namespace

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  if (s >= 3600) return absl::StrFormat("%dh%02dm", s / 3600, (s % 3600) / 60);
  if (s >= 60) return absl::StrFormat("%dm%02ds", s / 60, s % 60);
  return absl::StrFormat("%ds", s);
}

std::string FormatProgress(const v1::SweepStatus& s, int width) {
  const int finished = s.done() + s.failed();
  const double frac = s.total() > 0 ? static_cast<double>(finished) / s.total() : 0;
  const int filled = std::clamp(static_cast<int>(frac * width), 0, width);
  std::string line = absl::StrCat("[", std::string(filled, '#'), std::string(width - filled, '-'),
                                  "] ", absl::StrFormat("%3.0f%%", frac * 100), " ", finished, "/",
                                  s.total());
  absl::StrAppend(&line, "  done ", s.done(), ", failed ", s.failed(), ", running ", s.running());
  if (s.state() == v1::SWEEP_RUNNING) {
    absl::StrAppend(&line, "  elapsed ", FormatDuration(s.elapsed_s()), ", ETA ",
                    s.eta_s() > 0 ? FormatDuration(s.eta_s()) : "?");
  } else {
    absl::StrAppend(&line, "  took ", FormatDuration(s.elapsed_s()));
  }
  absl::StrAppend(&line, "  | LLM calls ", Compact(s.llm_calls()), ", tokens ",
                  Compact(s.tokens()), ", $", absl::StrFormat("%.2f", s.cost_usd()));
  if (!s.worker_rates().empty()) {
    // Sorted for a stable line.
    std::vector<std::pair<std::string, double>> rates(s.worker_rates().begin(),
                                                      s.worker_rates().end());
    std::sort(rates.begin(), rates.end());
    absl::StrAppend(&line, "  |");
    for (const auto& [worker, rate] : rates) {
      absl::StrAppend(&line, " ", worker, " ", absl::StrFormat("%.0f", rate), "/min");
    }
  }
  return line;
}

ProgressPrinter::ProgressPrinter(FILE* out, double min_interval_s)
    : out_(out), tty_(isatty(fileno(out))), min_interval_s_(min_interval_s) {}

void ProgressPrinter::Update(const v1::SweepStatus& status) {
  const std::string line = FormatProgress(status);
  if (tty_) {
    std::fprintf(out_, "\r%s\033[K", line.c_str());
    std::fflush(out_);
    return;
  }
  const double now = absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch());
  if (now - last_print_ < min_interval_s_ || line == last_line_) return;
  std::fprintf(out_, "%s\n", line.c_str());
  last_print_ = now;
  last_line_ = line;
}

void ProgressPrinter::Finish(const v1::SweepStatus& status) {
  const std::string line = FormatProgress(status);
  if (!tty_ && line == last_line_) return;  // Already printed as the last update.
  std::fprintf(out_, tty_ ? "\r%s\033[K\n" : "%s\n", line.c_str());
  std::fflush(out_);
}

std::string FormatFailures(const v1::SweepStatus& status) {
  if (status.failed() == 0) return "";
  constexpr int kShown = 10;
  std::string out = absl::StrCat(status.failed(), " of ", status.total(),
                                 " episodes failed on every attempt:\n");
  for (int i = 0; i < status.failures_size() && i < kShown; ++i) {
    absl::StrAppend(&out, "  ", status.failures(i).episodes(), " x ",
                    status.failures(i).reason(), "\n");
  }
  if (status.failures_size() > kShown) {
    int rest = 0;
    for (int i = kShown; i < status.failures_size(); ++i) rest += status.failures(i).episodes();
    absl::StrAppend(&out, "  ", rest, " more, for ", status.failures_size() - kShown,
                    " other reasons\n");
  }
  return out;
}

}  // namespace uavfarm::cli
