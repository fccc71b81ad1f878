// CandumpLogTransport: a candump log replayed as a CanTransport.
//
// Every frame is delivered with its logged time as the arrival stamp, so that a replay decodes to
// the same stamped radar frames as the live drive did. Two paces (platform::ReplayPace):
//   - kAsFastAsPossible: each Receive returns the next record at once (offline decoding, tests);
//   - kRecorded: each record when platform::ReplayPacer says it is due (the first at once, the
//     others at their logged offset from it divided by `speed`, stepped-back stamps at once).
//     Receive honours its timeout: if the next record is due later, it sleeps for the timeout and
//     reports kTimeout.
// The clock is a seam (clock.hpp): the default SteadyClock for real replay, a ManualClock in tests.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radcal/can/can_transport.hpp"
#include "radcal/core/result.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/platform/replay_pacer.hpp"

namespace radcal::can {

using platform::ReplayPace;

struct CandumpReplayOptions {
  ReplayPace pace = ReplayPace::kAsFastAsPossible;
  /// Speed factor of kRecorded (> 0, finite).
  double speed = 1.0;

  bool IsValid(std::string* why = nullptr) const;
};

class CandumpLogTransport final : public CanTransport {
 public:
  /// `options` must be valid (asserted). `clock` (if not null) must outlive the transport.
  CandumpLogTransport(std::vector<io::CandumpRecord> records, const CandumpReplayOptions& options,
                      platform::Clock* clock = nullptr);

  /// Reads a log with io::ReadCandumpLog (bad lines are collected, not fatal: see line_errors()).
  /// Errors: those of ReadCandumpLog (unreadable file), kInvalidArgument for invalid options.
  static Result<std::unique_ptr<CandumpLogTransport>> Open(const std::filesystem::path& path,
                                                           const CandumpReplayOptions& options,
                                                           platform::Clock* clock = nullptr);

  Result<CanReception> Receive(Duration timeout) override;

  /// The log's bad lines ("file:line: ..."), skipped by the replay.
  const std::vector<Error>& line_errors() const { return line_errors_; }
  std::size_t size() const { return records_.size(); }
  /// Records delivered so far.
  std::size_t delivered() const { return next_; }

 private:
  std::vector<io::CandumpRecord> records_;
  CandumpReplayOptions options_;
  platform::SteadyClock steady_clock_;
  platform::Clock* clock_;
  std::optional<platform::ReplayPacer> pacer_;  // kRecorded only
  std::size_t next_ = 0;
  std::vector<Error> line_errors_;
};

}  // namespace radcal::can
