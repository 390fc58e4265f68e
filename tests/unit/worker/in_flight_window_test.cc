#include "sim_worker/worker/in_flight_window.h"

#include "gtest/gtest.h"

namespace uavfarm::worker {
namespace {

TEST(InFlightWindowTest, GrowsByTwoPerCallAdmittedAtOnceWhileTheCoresHaveRoom) {
  InFlightWindow window(2, 100);
  EXPECT_EQ(window.target(), 2);
  for (int i = 0; i < 10; ++i) window.OnLlmCall("gen", 0.0, /*cpu_has_room=*/true);
  EXPECT_EQ(window.target(), 22);
}

TEST(InFlightWindowTest, StopsGrowingWhenTheCoresAreBusy) {
  // A CPU-bound (synthetic) model: calls are admitted at once but the cores are the limit.
  InFlightWindow window(2, 100);
  for (int i = 0; i < 10; ++i) window.OnLlmCall("gen", 0.0, /*cpu_has_room=*/false);
  EXPECT_EQ(window.target(), 2);
}

TEST(InFlightWindowTest, AQueueingProfileHoldsGrowthUntilItAdmitsAtOnceAgain) {
  InFlightWindow window(2, 100);
  window.OnLlmCall("gen", 0.0, true);
  EXPECT_EQ(window.target(), 4);
  window.OnLlmCall("gen", 0.5, true);  // Held back by the gateway's limiter.
  EXPECT_EQ(window.target(), 4) << "a queued call never grows the window";
  // Another profile's calls go through at once, but the saturated one would only queue more.
  window.OnLlmCall("eval", 0.0, true);
  EXPECT_EQ(window.target(), 4);
  window.OnLlmCall("gen", 0.0, true);
  EXPECT_EQ(window.target(), 6);
  EXPECT_EQ(InFlightWindow::kQueuedS, 0.01);
  window.OnLlmCall("gen", InFlightWindow::kQueuedS / 2, true);  // Admission noise, not a queue.
  EXPECT_EQ(window.target(), 8);
}

TEST(InFlightWindowTest, NeverExceedsItsBoundAndNeverShrinks) {
  InFlightWindow window(2, 5);
  for (int i = 0; i < 10; ++i) window.OnLlmCall("gen", 0.0, true);
  EXPECT_EQ(window.target(), 5);
  for (int i = 0; i < 10; ++i) window.OnLlmCall("gen", 3.0, true);
  EXPECT_EQ(window.target(), 5);
  EXPECT_EQ(InFlightWindow(10, 4).target(), 4) << "the start is clamped to the bound";
}

TEST(InFlightWindowTest, TheObserverReadsTheResponsesQueueingAndTheSlots) {
  auto window = std::make_shared<InFlightWindow>(1, 10);
  auto cpu = std::make_shared<episode::CpuSlots>(1);
  auto observe = WindowObserver(window, cpu);
  v1::CompleteRequest request;
  request.set_profile("gen");
  v1::CompleteResponse response;
  observe(request, response);  // Admitted at once, the cores idle.
  EXPECT_EQ(window->target(), 3);
  response.set_queued_s(1);
  observe(request, response);
  EXPECT_EQ(window->target(), 3);
}

}  // namespace
}  // namespace uavfarm::worker
