#include "base/rpc/status.h"

#include <string>

namespace uavfarm::rpc {

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  return StatusFromCode(static_cast<int>(status.error_code()), status.error_message());
}

absl::Status StatusFromCode(int code, absl::string_view message) {
  return absl::Status(static_cast<absl::StatusCode>(code), message);
}

}  // namespace uavfarm::rpc
