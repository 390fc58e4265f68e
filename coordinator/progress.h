// A one-line progress bar for sweeps: done/failed/running, ETA, LLM usage, per-worker rates.
//
// On a terminal the line is redrawn in place, fitted to the terminal's width so it never wraps
// (a wrapped line scrolls on every update); otherwise (CI logs, pipes) a full line is
// printed at most every `min_interval_s` and at the end, so logs stay readable. Both go through
// the log (base/log.h): a log line written while the bar is drawn clears it and draws it again
// below, and with --log_format=json a piped progress line on stderr is an info event of
// component "progress", so stderr stays one JSON object per line.
#ifndef UAVFARM_COORDINATOR_PROGRESS_H_
#define UAVFARM_COORDINATOR_PROGRESS_H_

#include <cstdio>
#include <string>

#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator {

// The text of one progress line (no newline): bar, fraction, ETA, then the counts, LLM usage and
// worker rates. With `max_columns` > 0 the line fits that many columns: the bar shrinks (to 10)
// and the trailing parts are left out, in reverse order, until it does.
std::string FormatProgress(const v1::SweepStatus& status, int max_columns = 0);

// What failed, for the end of a sweep: "" when nothing did, else a line with the count of
// episodes that failed on every attempt and one line per reason (the ten most frequent),
// each ending in a newline.
std::string FormatFailures(const v1::SweepStatus& status);

// "1h02m", "3m05s", "42s".
std::string FormatDuration(double seconds);

class ProgressPrinter {
 public:
  explicit ProgressPrinter(FILE* out, double min_interval_s = 10);
  void Update(const v1::SweepStatus& status);
  // Prints the final line and a newline.
  void Finish(const v1::SweepStatus& status);

 private:
  FILE* out_;
  bool tty_;
  double min_interval_s_;
  double last_print_ = -1e9;
  std::string last_line_;
};

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_PROGRESS_H_
