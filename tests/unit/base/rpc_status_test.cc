// absl::Status <-> grpc::Status: what a service returns is what its client sees, code and message.
#include "base/rpc/status.h"

#include <grpcpp/support/status.h>

#include "absl/status/status.h"
#include "gtest/gtest.h"

namespace uavfarm::rpc {
namespace {

// Every canonical code with its gRPC counterpart, named on both sides so a mapping that
// shifted or swapped codes fails here rather than at a client that branches on them.
struct CodePair {
  absl::StatusCode absl_code;
  grpc::StatusCode grpc_code;
};
constexpr CodePair kCodes[] = {
    {absl::StatusCode::kCancelled, grpc::StatusCode::CANCELLED},
    {absl::StatusCode::kUnknown, grpc::StatusCode::UNKNOWN},
    {absl::StatusCode::kInvalidArgument, grpc::StatusCode::INVALID_ARGUMENT},
    {absl::StatusCode::kDeadlineExceeded, grpc::StatusCode::DEADLINE_EXCEEDED},
    {absl::StatusCode::kNotFound, grpc::StatusCode::NOT_FOUND},
    {absl::StatusCode::kAlreadyExists, grpc::StatusCode::ALREADY_EXISTS},
    {absl::StatusCode::kPermissionDenied, grpc::StatusCode::PERMISSION_DENIED},
    {absl::StatusCode::kResourceExhausted, grpc::StatusCode::RESOURCE_EXHAUSTED},
    {absl::StatusCode::kFailedPrecondition, grpc::StatusCode::FAILED_PRECONDITION},
    {absl::StatusCode::kAborted, grpc::StatusCode::ABORTED},
    {absl::StatusCode::kOutOfRange, grpc::StatusCode::OUT_OF_RANGE},
    {absl::StatusCode::kUnimplemented, grpc::StatusCode::UNIMPLEMENTED},
    {absl::StatusCode::kInternal, grpc::StatusCode::INTERNAL},
    {absl::StatusCode::kUnavailable, grpc::StatusCode::UNAVAILABLE},
    {absl::StatusCode::kDataLoss, grpc::StatusCode::DATA_LOSS},
    {absl::StatusCode::kUnauthenticated, grpc::StatusCode::UNAUTHENTICATED},
};

TEST(RpcStatus, OkIsOkBothWays) {
  const grpc::Status to_wire = ToGrpcStatus(absl::OkStatus());
  EXPECT_TRUE(to_wire.ok());
  EXPECT_EQ(to_wire.error_message(), "");
  EXPECT_TRUE(FromGrpcStatus(grpc::Status::OK).ok());
}

TEST(RpcStatus, EveryErrorCodeAndItsMessageReachTheWire) {
  for (const CodePair& c : kCodes) {
    const grpc::Status wire = ToGrpcStatus(absl::Status(c.absl_code, "spec: tasks[3] has no id"));
    EXPECT_EQ(wire.error_code(), c.grpc_code) << absl::StatusCodeToString(c.absl_code);
    EXPECT_EQ(wire.error_message(), "spec: tasks[3] has no id");
  }
}

TEST(RpcStatus, EveryErrorCodeAndItsMessageComeBackFromTheWire) {
  for (const CodePair& c : kCodes) {
    const absl::Status back = FromGrpcStatus(grpc::Status(c.grpc_code, "gateway: profile 'x'"));
    EXPECT_EQ(back.code(), c.absl_code) << absl::StatusCodeToString(c.absl_code);
    EXPECT_EQ(back.message(), "gateway: profile 'x'");
  }
}

TEST(RpcStatus, RoundTripKeepsCodeAndMessage) {
  const absl::Status original = absl::ResourceExhaustedError("tokens/min of profile 'gpt' spent");
  EXPECT_EQ(FromGrpcStatus(ToGrpcStatus(original)), original);
}

TEST(RpcStatus, CodeCarriedInAMessageField) {
  // A per-item check reports its outcome as an integer code beside an error string.
  EXPECT_TRUE(StatusFromCode(0, "").ok());
  EXPECT_EQ(StatusFromCode(static_cast<int>(grpc::StatusCode::NOT_FOUND), "no profile 'x'"),
            absl::NotFoundError("no profile 'x'"));
  EXPECT_EQ(StatusFromCode(static_cast<int>(absl::StatusCode::kInvalidArgument), "bad"),
            absl::InvalidArgumentError("bad"));
}

}  // namespace
}  // namespace uavfarm::rpc
