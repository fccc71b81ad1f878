#include "radcal/online/calibration_supervisor.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#include "format.hpp"
#include "radcal/core/result.hpp"

namespace radcal::online {
namespace {

using internal::Format;

constexpr double kRadToDeg = 57.29577951308232;

// Status, 3-sigma bound and progress of one group with standard deviation `sigma`.
GroupProgress GroupOf(double sigma, double limit, bool has_active, bool windows_fused,
                      bool windows_seen) {
  GroupProgress group;
  if (!has_active) {
    group.bound_3sigma = std::numeric_limits<double>::infinity();
    group.status = windows_seen ? GroupStatus::kConverging : GroupStatus::kNotAccepted;
    return group;
  }
  group.bound_3sigma = 3.0 * sigma;
  group.progress = sigma > 0.0 ? std::clamp(limit / sigma, 0.0, 1.0) : 1.0;
  if (!windows_seen) {
    group.status = GroupStatus::kNotAccepted;
  } else if (windows_fused && group.bound_3sigma < 3.0 * limit) {
    group.status = GroupStatus::kAccepted;
  } else {
    group.status = GroupStatus::kConverging;
  }
  return group;
}

std::string GroupText(const char* name, const GroupProgress& group, double unit,
                      const char* unit_name) {
  return Format("%s %s (3 sigma %.3g %s, %.0f %%)", name, ToString(group.status),
                group.bound_3sigma / unit, unit_name, 100.0 * group.progress);
}

}  // namespace

const char* ToString(SupervisorState state) {
  switch (state) {
    case SupervisorState::kUncalibrated:
      return "uncalibrated";
    case SupervisorState::kCalibrated:
      return "calibrated";
    case SupervisorState::kSuspect:
      return "suspect";
    case SupervisorState::kDrifted:
      return "drifted";
  }
  return "unknown";
}

const char* ToString(AdoptionPolicy policy) {
  switch (policy) {
    case AdoptionPolicy::kAdopt:
      return "adopt";
    case AdoptionPolicy::kHold:
      return "hold";
  }
  return "unknown";
}

const char* ToString(SupervisorEventKind kind) {
  switch (kind) {
    case SupervisorEventKind::kCalibrationAccepted:
      return "calibration_accepted";
    case SupervisorEventKind::kCalibrationRejected:
      return "calibration_rejected";
    case SupervisorEventKind::kDriftSuspected:
      return "drift_suspected";
    case SupervisorEventKind::kDriftConfirmed:
      return "drift_confirmed";
    case SupervisorEventKind::kCalibrationAdopted:
      return "calibration_adopted";
    case SupervisorEventKind::kRollback:
      return "rollback";
  }
  return "unknown";
}

const char* ToString(GroupStatus status) {
  switch (status) {
    case GroupStatus::kNotAccepted:
      return "not_accepted";
    case GroupStatus::kConverging:
      return "converging";
    case GroupStatus::kAccepted:
      return "accepted";
  }
  return "unknown";
}

std::string SupervisorEvent::Describe() const {
  std::string text = Format("%.3f s %s", time.seconds(), ToString(kind));
  if (kind == SupervisorEventKind::kCalibrationRejected) {
    text += Format(" (%s)", ToString(rejection));
  }
  text += Format(" -> %s: %s", ToString(state), reason.c_str());
  return text;
}

bool CalibrationSupervisorOptions::IsValid(std::string* error) const {
  if (!gate.IsValid(error) || !drift.IsValid(error)) return false;
  if (!(std::isfinite(max_scale_stddev_fraction) && max_scale_stddev_fraction > 0.0)) {
    return Fail(error, "supervisor: max_scale_stddev_fraction must be positive and finite");
  }
  return true;
}

std::string CalibrationSupervisorOptions::Describe() const {
  return gate.Describe() + "; " + drift.Describe() +
         Format("; policy %s, history %zu, scale stddev limit %.2f %%", ToString(policy),
                max_history, 100.0 * max_scale_stddev_fraction);
}

std::string CalibrationProgress::Describe() const {
  return GroupText("rotation", rotation, 1.0 / kRadToDeg, "deg") + ", " +
         GroupText("translation", translation, 1e-3, "mm") + ", " +
         GroupText("time offset", time_offset, 1e-3, "ms") + ", " +
         GroupText("scale", scale, 1.0, "");
}

CalibrationSupervisor::CalibrationSupervisor(const CalibrationSupervisorOptions& options,
                                             std::optional<CalibrationEstimate> factory)
    : options_(options), gate_(options.gate), drift_(options.drift), factory_(std::move(factory)) {
  [[maybe_unused]] std::string error;
  assert(options_.IsValid(&error));
  if (factory_) {
    active_ = CalibrationFusion(*factory_);
    state_ = SupervisorState::kCalibrated;
  }
}

const CalibrationEstimate* CalibrationSupervisor::active() const {
  return active_.empty() ? nullptr : &active_.estimate();
}

const CalibrationEstimate* CalibrationSupervisor::candidate() const {
  return drift_.candidate().empty() ? nullptr : &drift_.candidate().estimate();
}

SupervisorEvent CalibrationSupervisor::Event(SupervisorEventKind kind, Timestamp now,
                                             std::string reason,
                                             std::optional<CalibrationEstimate> estimate) const {
  SupervisorEvent event;
  event.kind = kind;
  event.time = now;
  event.state = state_;
  event.reason = std::move(reason);
  event.estimate = std::move(estimate);
  return event;
}

SupervisorEvent CalibrationSupervisor::Adopt(const CalibrationFusion& candidate,
                                             std::size_t windows, Timestamp now,
                                             std::string reason) {
  if (!active_.empty()) {
    history_.push_front(active_.estimate());
    if (history_.size() > options_.max_history) history_.pop_back();
  }
  active_ = candidate;
  active_windows_ = windows;
  drift_.Reset();
  state_ = SupervisorState::kCalibrated;
  return Event(SupervisorEventKind::kCalibrationAdopted, now, std::move(reason),
               active_.estimate());
}

std::vector<SupervisorEvent> CalibrationSupervisor::OnCalibration(
    const calib::CalibrationReport& report, Timestamp window_begin, Timestamp window_end,
    Timestamp now) {
  std::vector<SupervisorEvent> events;
  ++windows_seen_;
  Verdict verdict = gate_.Evaluate(report);
  Result<CalibrationEstimate> window = Error{ErrorCode::kInvalidArgument, ""};
  if (verdict.accepted) {
    window = EstimateFromReport(report, window_begin, window_end);
    if (!window.ok()) {
      verdict = Verdict{false, RejectionReason::kInvalidWindow, window.error().message};
    }
  }
  if (!verdict.accepted) {
    ++rejections_[static_cast<std::size_t>(verdict.reason)];
    SupervisorEvent event = Event(SupervisorEventKind::kCalibrationRejected, now,
                                  std::move(verdict.message), std::nullopt);
    event.rejection = verdict.reason;
    events.push_back(std::move(event));
    return events;
  }
  ++windows_accepted_;
  const CalibrationEstimate& estimate = *window;

  if (state_ == SupervisorState::kUncalibrated) {
    events.push_back(Event(SupervisorEventKind::kCalibrationAccepted, now,
                           std::move(verdict.message), estimate));
    events.push_back(Adopt(CalibrationFusion(estimate), 1, now,
                           "the first accepted window: " + estimate.Describe()));
    return events;
  }

  const SupervisorState before = state_;
  const DriftUpdate update = drift_.Update(estimate, active_.estimate());
  switch (update.decision) {
    case DriftDecision::kConsistent:
    case DriftDecision::kCleared: {
      const double fraction = active_.Add(estimate);
      ++active_windows_;
      state_ = SupervisorState::kCalibrated;
      std::string reason = verdict.message + "; consistent with the active calibration (" +
                           update.test.Describe() +
                           Format("), fused with %.0f %% of its information", 100.0 * fraction);
      if (update.decision == DriftDecision::kCleared) {
        reason += before == SupervisorState::kDrifted ? "; the confirmed drift is cleared"
                                                      : "; the suspicion is cleared";
      }
      events.push_back(
          Event(SupervisorEventKind::kCalibrationAccepted, now, std::move(reason), estimate));
      return events;
    }
    case DriftDecision::kSuspected:
      events.push_back(Event(SupervisorEventKind::kCalibrationAccepted, now,
                             std::move(verdict.message), estimate));
      state_ = SupervisorState::kSuspect;
      events.push_back(Event(
          SupervisorEventKind::kDriftSuspected, now,
          Format("window %d of %d differing: ", update.suspects, options_.drift.confirmations) +
              update.test.Describe(),
          estimate));
      return events;
    case DriftDecision::kConfirmed:
      break;
  }

  // Confirmed: this window differs and agrees with the earlier suspects.
  events.push_back(
      Event(SupervisorEventKind::kCalibrationAccepted, now, std::move(verdict.message), estimate));
  if (before == SupervisorState::kDrifted) {
    events.back().reason += "; fused into the candidate waiting for approval";
    return events;
  }
  if (update.suspects == 1) {
    // A single window confirms (confirmations = 1): it is a suspect too.
    state_ = SupervisorState::kSuspect;
    events.push_back(Event(SupervisorEventKind::kDriftSuspected, now,
                           "window 1 of 1 differing: " + update.test.Describe(), estimate));
  }
  state_ = SupervisorState::kDrifted;
  const CalibrationFusion& candidate = drift_.candidate();
  events.push_back(
      Event(SupervisorEventKind::kDriftConfirmed, now,
            Format("%d agreeing windows differ: ", update.suspects) + update.test.Describe(),
            candidate.estimate()));
  if (options_.policy == AdoptionPolicy::kAdopt) {
    const CalibrationFusion adopted = candidate;
    events.push_back(Adopt(adopted, static_cast<std::size_t>(update.suspects), now,
                           "the post-drift windows, fused: " + adopted.estimate().Describe()));
  }
  return events;
}

Result<SupervisorEvent> CalibrationSupervisor::Approve(Timestamp now) {
  if (state_ != SupervisorState::kDrifted || drift_.candidate().empty()) {
    return Error{ErrorCode::kFailedPrecondition,
                 std::string("no candidate waits for approval (state ") + ToString(state_) + ")"};
  }
  const CalibrationFusion adopted = drift_.candidate();
  return Adopt(adopted, static_cast<std::size_t>(drift_.suspects()), now,
               "approved: " + adopted.estimate().Describe());
}

Result<SupervisorEvent> CalibrationSupervisor::Reject(Timestamp now) {
  if (state_ != SupervisorState::kDrifted || drift_.candidate().empty()) {
    return Error{ErrorCode::kFailedPrecondition,
                 std::string("no candidate waits for approval (state ") + ToString(state_) + ")"};
  }
  const CalibrationEstimate discarded = drift_.candidate().estimate();
  drift_.Reset();
  state_ = SupervisorState::kCalibrated;
  ++rejections_[static_cast<std::size_t>(RejectionReason::kRejectedByOperator)];
  SupervisorEvent event = Event(
      SupervisorEventKind::kCalibrationRejected, now,
      "rejected by the operator, the active calibration stays; discarded: " + discarded.Describe(),
      discarded);
  event.rejection = RejectionReason::kRejectedByOperator;
  return event;
}

Result<SupervisorEvent> CalibrationSupervisor::Rollback(std::size_t n, Timestamp now) {
  if (n > history_.size()) {
    return Error{
        ErrorCode::kOutOfRange,
        Format("rollback %zu: only %zu previous calibrations are kept", n, history_.size())};
  }
  std::optional<CalibrationEstimate> target;
  if (n == 0) {
    target = factory_;
  } else {
    target = history_[n - 1];
  }
  if (!active_.empty()) {
    history_.push_front(active_.estimate());
    if (history_.size() > options_.max_history) history_.pop_back();
  }
  drift_.Reset();
  active_windows_ = 0;
  if (!target) {
    active_ = CalibrationFusion();
    state_ = SupervisorState::kUncalibrated;
    return Event(SupervisorEventKind::kRollback, now,
                 "rolled back to the factory calibration: there is none", std::nullopt);
  }
  active_ = CalibrationFusion(*target);
  state_ = SupervisorState::kCalibrated;
  const std::string which =
      n == 0 ? std::string("the factory calibration") : Format("previous calibration %zu", n);
  return Event(SupervisorEventKind::kRollback, now,
               "rolled back to " + which + ": " + target->Describe(), *target);
}

Status CalibrationSupervisor::Restore(const std::optional<CalibrationEstimate>& active,
                                      SupervisorState state,
                                      const std::optional<CalibrationEstimate>& candidate) {
  if ((state == SupervisorState::kUncalibrated) == active.has_value()) {
    return Error{ErrorCode::kInvalidArgument,
                 std::string("restore: state ") + ToString(state) +
                     (active ? " with an active calibration" : " without an active calibration")};
  }
  if (state == SupervisorState::kDrifted &&
      (!candidate || options_.policy != AdoptionPolicy::kHold)) {
    return Error{ErrorCode::kInvalidArgument,
                 "restore: state drifted needs a candidate and the hold policy"};
  }
  if (state != SupervisorState::kDrifted && candidate) {
    return Error{ErrorCode::kInvalidArgument, "restore: a candidate only in state drifted"};
  }
  active_ = active ? CalibrationFusion(*active) : CalibrationFusion();
  active_windows_ = 0;
  history_.clear();
  drift_.Reset();
  windows_seen_ = 0;
  windows_accepted_ = 0;
  rejections_.fill(0);
  state_ = state == SupervisorState::kSuspect ? SupervisorState::kCalibrated : state;
  if (state == SupervisorState::kDrifted) drift_.Resume(*candidate, options_.drift.confirmations);
  return Status::Ok();
}

CalibrationProgress CalibrationSupervisor::Progress() const {
  CalibrationProgress progress;
  const CalibrationEstimate* estimate = active();
  const bool has_active = estimate != nullptr;
  const bool fused = active_windows_ > 0;
  const bool seen = windows_seen_ > 0;
  const Tangent sigma = has_active ? estimate->Stddev() : Tangent::Zero();
  const AcceptanceGateOptions& gate = options_.gate;
  progress.rotation =
      GroupOf(sigma.head<3>().maxCoeff(), gate.max_rotation_stddev_rad, has_active, fused, seen);
  progress.translation = GroupOf(sigma.segment<3>(3).maxCoeff(), gate.max_translation_stddev_m,
                                 has_active, fused, seen);
  progress.time_offset = GroupOf(sigma[6], gate.max_time_offset_stddev_s, has_active, fused, seen);
  const double scale_sigma = has_active && estimate->scale_estimated
                                 ? std::sqrt(std::max(estimate->scale_variance, 0.0))
                                 : 0.0;
  const double scale_limit =
      options_.max_scale_stddev_fraction * (has_active ? std::abs(estimate->scale) : 1.0);
  progress.scale = GroupOf(scale_sigma, scale_limit, has_active, fused, seen);
  return progress;
}

std::string CalibrationSupervisor::Describe() const {
  std::string text = Format("%s (%s policy), windows seen %zu, accepted %zu", ToString(state_),
                            ToString(options_.policy), windows_seen_, windows_accepted_);
  std::string rejected;
  for (int i = 1; i < kRejectionReasonCount; ++i) {
    if (rejections_[static_cast<std::size_t>(i)] == 0) continue;
    rejected +=
        Format("%s%s %zu", rejected.empty() ? "" : ", ", ToString(static_cast<RejectionReason>(i)),
               rejections_[static_cast<std::size_t>(i)]);
  }
  if (!rejected.empty()) text += " (rejected: " + rejected + ")";
  if (drift_.suspects() > 0) text += Format(", %d differing", drift_.suspects());
  text += Format(", %zu windows in the active calibration", active_windows_);
  text += active_.empty() ? std::string(", no active calibration")
                          : "; active: " + active_.estimate().Describe();
  return text;
}

}  // namespace radcal::online
