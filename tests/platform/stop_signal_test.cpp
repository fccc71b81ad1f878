#include "radcal/platform/stop_signal.hpp"

#include <gtest/gtest.h>

#include <future>
#include <thread>

namespace radcal::platform {
namespace {

using namespace std::chrono_literals;

TEST(StopSignal, LatchesAndWakesAWaitFromAnotherThread) {
  Result<StopSignal> stop = StopSignal::Create();
  ASSERT_TRUE(stop.ok()) << stop.error().ToString();
  EXPECT_FALSE(stop->raised());
  EXPECT_FALSE(stop->WaitFor(10ms));

  // The waiting thread's own timeout (5 s) bounds the test even if Raise() failed to wake it.
  std::promise<std::chrono::steady_clock::time_point> woke;
  std::future<std::chrono::steady_clock::time_point> woke_at = woke.get_future();
  std::promise<void> waiting;
  std::thread waiter([&] {
    waiting.set_value();
    const bool raised = stop->WaitFor(5s);
    EXPECT_TRUE(raised);
    woke.set_value(std::chrono::steady_clock::now());
  });
  waiting.get_future().wait();
  std::this_thread::sleep_for(20ms);  // let the waiter enter ppoll
  const auto raised_at = std::chrono::steady_clock::now();
  stop->Raise();
  const auto woke_time = woke_at.get();
  waiter.join();
  EXPECT_LT(woke_time - raised_at, 500ms);  // immediate in practice; generous for a loaded host

  // Latched: later waits return at once, and raising twice is harmless.
  stop->Raise();
  EXPECT_TRUE(stop->raised());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(stop->WaitFor(5s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 500ms);
}

}  // namespace
}  // namespace radcal::platform
