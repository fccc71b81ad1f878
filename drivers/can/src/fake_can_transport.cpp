#include "radcal/can/fake_can_transport.hpp"

#include <utility>

namespace radcal::can {

FakeCanTransport::Step FakeCanTransport::Frame(io::CandumpRecord record) {
  Step step;
  step.kind = Step::Kind::kFrame;
  step.record = std::move(record);
  return step;
}

FakeCanTransport::Step FakeCanTransport::Timeout() {
  return Step{};
}

FakeCanTransport::Step FakeCanTransport::Fail(Error error) {
  Step step;
  step.kind = Step::Kind::kError;
  step.error = std::move(error);
  return step;
}

std::vector<FakeCanTransport::Step> FakeCanTransport::Frames(
    const std::vector<io::CandumpRecord>& records) {
  std::vector<Step> steps;
  steps.reserve(records.size());
  for (const io::CandumpRecord& record : records) steps.push_back(Frame(record));
  return steps;
}

FakeCanTransport::FakeCanTransport(std::vector<Step> script, platform::ManualClock* clock)
    : script_(std::move(script)), clock_(clock) {}

Result<CanReception> FakeCanTransport::Receive(Duration timeout) {
  if (next_ == script_.size()) return CanReception{CanReception::Kind::kEndOfStream, {}};
  const Step& step = script_[next_++];
  switch (step.kind) {
    case Step::Kind::kFrame:
      return CanReception{CanReception::Kind::kFrame, step.record};
    case Step::Kind::kTimeout:
      if (clock_ != nullptr) clock_->Advance(timeout);
      return CanReception{CanReception::Kind::kTimeout, {}};
    case Step::Kind::kError:
      return step.error;
  }
  return CanReception{CanReception::Kind::kEndOfStream, {}};
}

}  // namespace radcal::can
