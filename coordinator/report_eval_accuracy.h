// The evaluation-accuracy experiment in the report: its figure (accuracy on correct and
// incorrect observations and in total per evaluator configuration, with Wilson intervals over
// judgements). Reading the experiment's JSON and its table are report.h's
// (ParseEvalAccuracyJson, EvalAccuracyTable); both live in report_eval_accuracy.cc.
//
// Internal to the report (report.h is the contract).
#ifndef UAVFARM_COORDINATOR_REPORT_EVAL_ACCURACY_H_
#define UAVFARM_COORDINATOR_REPORT_EVAL_ACCURACY_H_

#include "absl/status/statusor.h"
#include "coordinator/report.h"

namespace uavfarm::coordinator::report_internal {

// The "eval-accuracy-bars" figure; it carries the synthetic banner when the sweep is synthetic
// or the verdicts came from the synthetic provider.
absl::StatusOr<Figure> EvalAccuracyFigure(const EvalAccuracyData& data, bool synthetic);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_EVAL_ACCURACY_H_
