// FakeCanTransport: a scripted CanTransport for tests.
//
// The script is the sequence of things the transport will report, one per Receive call: frames,
// timeouts, errors. A frame the test wants "lost" is simply left out of the script, a duplicate
// written twice; after the script every call reports kEndOfStream. With a ManualClock attached,
// a timeout step advances the clock by the timeout the caller asked for, so that code with a
// duration (the recorder) runs in simulated time.
#pragma once

#include <cstddef>
#include <vector>

#include "radcal/can/can_transport.hpp"
#include "radcal/platform/clock.hpp"

namespace radcal::can {

class FakeCanTransport final : public CanTransport {
 public:
  struct Step {
    enum class Kind { kFrame, kTimeout, kError };
    Kind kind = Kind::kTimeout;
    io::CandumpRecord record;              // kFrame
    Error error{ErrorCode::kIoError, {}};  // kError
  };
  static Step Frame(io::CandumpRecord record);
  static Step Timeout();
  static Step Fail(Error error);
  /// One kFrame step per record.
  static std::vector<Step> Frames(const std::vector<io::CandumpRecord>& records);

  explicit FakeCanTransport(std::vector<Step> script, platform::ManualClock* clock = nullptr);

  Result<CanReception> Receive(Duration timeout) override;

  /// Steps handed out so far.
  std::size_t consumed() const { return next_; }

 private:
  std::vector<Step> script_;
  std::size_t next_ = 0;
  platform::ManualClock* clock_;
};

}  // namespace radcal::can
