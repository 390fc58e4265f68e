// Who a run directory (runs/NAME/ of `uavfarm run`) belongs to.
//
// A run directory belongs to one sweep: the spec as it runs, identified by its sweep id (the
// spec's name and a SHA-256 prefix of its deterministic serialisation, SweepIdFor). The owner
// is read from the directory's journal, so there is no second record that could disagree
// with it. Running the owner's spec again resumes or re-reports it; any other spec of the same
// name is refused before anything in the directory changes, because its journal, reply cache
// and report would otherwise mix with the owner's.
#ifndef UAVFARM_COORDINATOR_RUN_DIR_H_
#define UAVFARM_COORDINATOR_RUN_DIR_H_

#include <string>

#include "absl/status/status.h"
#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator {

// The journal's file name inside a run directory.
inline constexpr char kRunJournalFile[] = "journal.db";

// Makes `run_dir` ready to hold the sweep of `spec` (the spec as it runs, after PrepareSpec):
// creates it if missing. When the directory's journal holds a sweep of another spec,
// FailedPrecondition names both sweeps, the top-level spec fields that differ and the ways
// out (another --run_root, another `name`, or --replace), and nothing is changed.
// With `replace`, everything in the directory is deleted first and the run starts afresh.
// A directory without a journal (e.g. one holding only eval-accuracy.json) belongs to nobody
// yet and is used as it is.
absl::Status ClaimRunDir(const std::string& run_dir, const v1::SweepSpec& spec, bool replace);

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_RUN_DIR_H_
