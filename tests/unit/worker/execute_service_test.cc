// SimWorker.Execute over real gRPC on 127.0.0.1 (port 0): a script flies and comes back as its
// trace, detected actions and semantic observation; a script that does not parse and one that
// never ends are results with their error, not failed calls or a hung worker.
#include "sim_worker/worker/execute_service.h"

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "uavfarm/v1/sim.grpc.pb.h"

namespace uavfarm::worker {
namespace {

using ::testing::HasSubstr;

class ExecuteServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port_, 0);
    stub_ = v1::SimWorker::NewStub(grpc::CreateChannel("127.0.0.1:" + std::to_string(port_),
                                                       grpc::InsecureChannelCredentials()));
  }
  void TearDown() override {
    if (server_) server_->Shutdown();
  }

  grpc::Status Execute(const v1::ExecuteRequest& request, v1::ExecuteResponse* response) {
    grpc::ClientContext context;
    // A bound on the call (not a timing assertion): a worker that hangs fails the test.
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    return stub_->Execute(&context, request, response);
  }

  ExecuteService service_;
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::SimWorker::Stub> stub_;
};

TEST_F(ExecuteServiceTest, FliesAScriptAndReturnsItsTraceActionsAndObservation) {
  v1::ExecuteRequest request;
  request.set_code(
      "aw.takeoff()\n"
      "x, y, z = aw.get_drone_position()\n"
      "print('airborne' if z < -1 else 'on the ground')\n"
      "aw.fly_to([x + 5, y, z])\n");
  v1::ExecuteResponse response;
  grpc::Status status = Execute(request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(response.extraction_error().empty());

  const v1::Trace& trace = response.trace();
  EXPECT_TRUE(trace.error().empty()) << trace.error();
  EXPECT_EQ(trace.error_line(), 0);
  EXPECT_FALSE(trace.collided());
  EXPECT_GT(trace.sim_time_s(), 0);
  EXPECT_EQ(trace.log(), "airborne\n");
  ASSERT_EQ(trace.calls_size(), 3);
  EXPECT_EQ(trace.calls(0).name(), "takeoff");
  EXPECT_EQ(trace.calls(0).line(), 1);
  EXPECT_EQ(trace.calls(1).name(), "get_drone_position");
  EXPECT_EQ(trace.calls(2).name(), "fly_to");
  EXPECT_EQ(trace.calls(2).line(), 4);
  // 5 m north: x grows by 5, y and the height stay.
  const v1::State& before = trace.calls(2).before();
  const v1::State& after = trace.calls(2).after();
  EXPECT_NEAR(after.x() - before.x(), 5.0, 0.2);
  EXPECT_NEAR(after.y() - before.y(), 0.0, 0.2);
  EXPECT_NEAR(after.z() - before.z(), 0.0, 0.2);

  ASSERT_EQ(response.actions_size(), 2);
  EXPECT_EQ(response.actions(0).kind(), "takeoff");
  EXPECT_EQ(response.actions(0).skill_call_index(), 0);
  EXPECT_EQ(response.actions(1).kind(), "move");
  EXPECT_EQ(response.actions(1).skill_call_index(), 2);
  EXPECT_NEAR(response.actions(1).transition().dx(), 5.0, 0.2);
  // The published wording, as the generator reads it next iteration.
  EXPECT_EQ(response.observation(),
            "Action 1: Take off.Action 2: Fly 5 meters North in the world axis while facing "
            "north. The drone moves to [5, 0]. ");
}

TEST_F(ExecuteServiceTest, AScriptThatDoesNotParseIsReportedNotCrashedOn) {
  v1::ExecuteRequest request;
  request.set_code("aw.takeoff()\nif True\n    aw.land()\n");
  v1::ExecuteResponse response;
  grpc::Status status = Execute(request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_THAT(response.trace().error(), HasSubstr("SyntaxError"));
  EXPECT_EQ(response.trace().error_line(), 2);
  EXPECT_EQ(response.trace().calls_size(), 0) << "nothing of a script that does not parse runs";
  EXPECT_EQ(response.observation(),
            "Action 1: Error in executing line 2 with error message SyntaxError: expected ':'. ");
  // The worker still serves.
  v1::ExecuteRequest fine;
  fine.set_code("aw.takeoff()\n");
  ASSERT_TRUE(Execute(fine, &response).ok());
  EXPECT_TRUE(response.trace().error().empty()) << response.trace().error();
}

TEST_F(ExecuteServiceTest, AScriptThatNeverEndsIsStoppedByItsLimits) {
  v1::ExecuteRequest busy;
  busy.set_code("aw.takeoff()\nx = 0\nwhile True:\n    x += 1\n");
  busy.mutable_limits()->set_max_steps(20000);
  v1::ExecuteResponse response;
  grpc::Status status = Execute(busy, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_THAT(response.trace().error(), HasSubstr("TimeoutError"));
  EXPECT_EQ(response.trace().calls_size(), 1);
  EXPECT_THAT(response.observation(), HasSubstr("Error in executing"));

  // An endless flight runs into the skill-call limit.
  v1::ExecuteRequest endless;
  endless.set_code("aw.takeoff()\nwhile True:\n    aw.set_yaw(aw.get_yaw() + 0.1)\n");
  endless.mutable_limits()->set_max_skill_calls(40);
  status = Execute(endless, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_THAT(response.trace().error(), HasSubstr("limit of 40 calls to aw"));
  EXPECT_LE(response.trace().calls_size(), 41);
}

TEST_F(ExecuteServiceTest, AReplyWithoutCodeAndAnUnknownFormatAreTold) {
  v1::ExecuteRequest prose;
  prose.set_code("I cannot help with flying drones.");
  v1::ExecuteResponse response;
  ASSERT_TRUE(Execute(prose, &response).ok());
  EXPECT_FALSE(response.extraction_error().empty());
  EXPECT_EQ(response.trace().calls_size(), 0);

  v1::ExecuteRequest klingon;
  klingon.set_code("aw.takeoff()\n");
  klingon.set_observation_format("semantic/klingon");
  grpc::Status status = Execute(klingon, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("semantic/klingon"));
}

}  // namespace
}  // namespace uavfarm::worker
