#include "coordinator/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "base/log.h"

namespace uavfarm::coordinator {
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

std::string FormatProgress(const v1::SweepStatus& s, int max_columns) {
  const int finished = s.done() + s.failed();
  const double frac = s.total() > 0 ? static_cast<double>(finished) / s.total() : 0;
  // The parts in the order they are given up when the line must fit a terminal: worker rates
  // first, then LLM usage, the elapsed time, the counts; bar, fraction and ETA always stay.
  const std::string count = absl::StrCat(absl::StrFormat("%3.0f%%", frac * 100), " ", finished,
                                         "/", s.total());
  const bool running = s.state() == v1::SWEEP_RUNNING;
  const std::string time =
      running ? absl::StrCat("ETA ", s.eta_s() > 0 ? FormatDuration(s.eta_s()) : "?")
              : absl::StrCat("took ", FormatDuration(s.elapsed_s()));
  std::vector<std::string> optional = {
      absl::StrCat("done ", s.done(), ", failed ", s.failed(), ", running ", s.running())};
  if (running) optional.push_back(absl::StrCat("elapsed ", FormatDuration(s.elapsed_s())));
  optional.insert(optional.end(), {
      absl::StrCat("LLM calls ", Compact(s.llm_calls()), ", tokens ", Compact(s.tokens()), ", $",
                   absl::StrFormat("%.2f", s.cost_usd()))});
  if (!s.worker_rates().empty()) {
    // Sorted for a stable line.
    std::vector<std::pair<std::string, double>> rates(s.worker_rates().begin(),
                                                      s.worker_rates().end());
    std::sort(rates.begin(), rates.end());
    std::string text;
    for (const auto& [worker, rate] : rates) {
      absl::StrAppend(&text, text.empty() ? "" : " ", worker, " ",
                      absl::StrFormat("%.0f", rate), "/min");
    }
    optional.push_back(std::move(text));
  }
  auto line_with = [&](int bar, size_t parts) {
    const int filled = std::clamp(static_cast<int>(frac * bar), 0, bar);
    std::string line = absl::StrCat("[", std::string(filled, '#'), std::string(bar - filled, '-'),
                                    "] ", count, "  ", time);
    for (size_t i = 0; i < parts; ++i) absl::StrAppend(&line, "  | ", optional[i]);
    return line;
  };
  constexpr int kBar = 30, kMinBar = 10;
  if (max_columns <= 0) return line_with(kBar, optional.size());
  for (size_t parts = optional.size() + 1; parts-- > 0;) {
    const std::string full = line_with(kBar, parts);
    if (static_cast<int>(full.size()) <= max_columns) return full;
    const int shorter = kBar - (static_cast<int>(full.size()) - max_columns);
    if (shorter >= kMinBar) return line_with(shorter, parts);
  }
  return line_with(kMinBar, 0).substr(0, static_cast<size_t>(max_columns));
}

ProgressPrinter::ProgressPrinter(FILE* out, double min_interval_s)
    : out_(out), tty_(isatty(fileno(out))), min_interval_s_(min_interval_s) {}

namespace {

// The terminal's width; a line one shorter never wraps (a wrapped line cannot be redrawn in
// place, so each update would scroll).
int TerminalColumns(FILE* out) {
  winsize size{};
  if (ioctl(fileno(out), TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  if (const char* columns = std::getenv("COLUMNS")) {
    const int n = std::atoi(columns);
    if (n > 0) return n;
  }
  return 80;
}

}  // namespace

void ProgressPrinter::Update(const v1::SweepStatus& status) {
  const std::string line = FormatProgress(status, tty_ ? TerminalColumns(out_) - 1 : 0);
  if (tty_) {
    base::ShowStatusLine(out_, line);  // Log lines written meanwhile clear and redraw it.
    return;
  }
  const double now = absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch());
  if (now - last_print_ < min_interval_s_ || line == last_line_) return;
  base::WriteProgressLine(out_, line);
  last_print_ = now;
  last_line_ = line;
}

void ProgressPrinter::Finish(const v1::SweepStatus& status) {
  const std::string line = FormatProgress(status, tty_ ? TerminalColumns(out_) - 1 : 0);
  if (!tty_ && line == last_line_) return;  // Already printed as the last update.
  if (tty_) {
    base::EndStatusLine(out_, line);
  } else {
    base::WriteProgressLine(out_, line);
  }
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

}  // namespace uavfarm::coordinator
