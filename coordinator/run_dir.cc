#include "coordinator/run_dir.h"

#include <filesystem>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/journal.h"
#include "coordinator/planner.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"

namespace uavfarm::coordinator {
namespace {

namespace fs = std::filesystem;

// Deterministic bytes of `message` with only `field` kept.
std::string FieldBytes(const v1::SweepSpec& message, const google::protobuf::FieldDescriptor* field) {
  v1::SweepSpec only;
  const google::protobuf::Reflection* reflection = only.GetReflection();
  only = message;
  std::vector<const google::protobuf::FieldDescriptor*> set;
  reflection->ListFields(only, &set);
  for (const google::protobuf::FieldDescriptor* f : set) {
    if (f != field) reflection->ClearField(&only, f);
  }
  std::string bytes;
  google::protobuf::io::StringOutputStream stream(&bytes);
  google::protobuf::io::CodedOutputStream out(&stream);
  out.SetSerializationDeterministic(true);
  only.SerializeToCodedStream(&out);
  out.Trim();
  return bytes;
}

// The top-level fields in which two specs differ, in declaration order.
std::vector<std::string> DifferingFields(const v1::SweepSpec& a, const v1::SweepSpec& b) {
  std::vector<std::string> out;
  const google::protobuf::Descriptor* d = v1::SweepSpec::descriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    if (FieldBytes(a, d->field(i)) != FieldBytes(b, d->field(i))) out.push_back(d->field(i)->name());
  }
  return out;
}

// Deletes everything inside `dir`, keeping the directory itself.
absl::Status ClearDirectory(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    fs::remove_all(it->path(), ec);
    if (ec) return absl::PermissionDeniedError(absl::StrCat(it->path().string(), ": ", ec.message()));
  }
  if (ec) return absl::PermissionDeniedError(absl::StrCat(dir.string(), ": ", ec.message()));
  return absl::OkStatus();
}

}  // namespace

absl::Status ClaimRunDir(const std::string& run_dir, const v1::SweepSpec& spec, bool replace) {
  const fs::path dir(run_dir);
  const std::string leaf = dir.filename().string();
  if (leaf.empty() || leaf == "." || leaf == "..") {
    return absl::InvalidArgumentError(absl::StrCat("'", run_dir, "' cannot be a run directory"));
  }
  const fs::path journal_path = dir / kRunJournalFile;
  std::error_code ec;
  // A directory without a journal holds no run, so there is nothing to own or replace.
  if (fs::exists(journal_path, ec)) {
    if (replace) {
      if (absl::Status s = ClearDirectory(dir); !s.ok()) return s;
    } else {
      absl::StatusOr<std::unique_ptr<Journal>> journal = Journal::Open(journal_path.string());
      if (!journal.ok()) {
        return absl::Status(journal.status().code(),
                            absl::StrCat(journal.status().message(),
                                         " (--replace deletes that run and starts afresh)"));
      }
      absl::StatusOr<std::vector<SweepRow>> sweeps = (*journal)->ListSweeps();
      if (!sweeps.ok()) return sweeps.status();
      const std::string sweep_id = SweepIdFor(spec);
      for (const SweepRow& row : *sweeps) {
        if (row.sweep_id == sweep_id) continue;
        const std::vector<std::string> fields = DifferingFields(row.spec, spec);
        return absl::FailedPreconditionError(absl::StrCat(
            run_dir, "/ holds sweep ", row.sweep_id, " of another spec named '", row.spec.name(),
            "'", fields.empty() ? "" : absl::StrCat(" (it differs in ", absl::StrJoin(fields, ", "), ")"),
            "; this spec runs as sweep ", sweep_id,
            ". Nothing was changed. To keep that run, pass --run_root DIR or give this spec "
            "another name; to delete it and start afresh, pass --replace."));
      }
    }
  }
  fs::create_directories(dir, ec);
  if (ec) return absl::PermissionDeniedError(absl::StrCat(run_dir, ": ", ec.message()));
  return absl::OkStatus();
}

}  // namespace uavfarm::coordinator
