// absl::Status inside every component, gRPC status on the wire: the one conversion between them.
//
// Contract: the code is carried unchanged (absl::StatusCode and grpc::StatusCode number the
// canonical codes alike) and so is the message; payloads of an absl::Status are not sent.
// Round trip: FromGrpcStatus(ToGrpcStatus(s)) has the code and message of s, and an OK status
// maps to an OK status (with an empty message) both ways.
#ifndef UAVFARM_BASE_RPC_STATUS_H_
#define UAVFARM_BASE_RPC_STATUS_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace uavfarm::rpc {

grpc::Status ToGrpcStatus(const absl::Status& status);

absl::Status FromGrpcStatus(const grpc::Status& status);

// A status whose canonical code travels as a plain integer inside a message (a proto field
// that holds a status code) rather than as the call's own status.
absl::Status StatusFromCode(int code, absl::string_view message);

}  // namespace uavfarm::rpc

#endif  // UAVFARM_BASE_RPC_STATUS_H_
