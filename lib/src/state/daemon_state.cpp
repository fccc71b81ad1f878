#include "radcal/state/daemon_state.hpp"

#include <array>
#include <utility>

namespace radcal::state {
namespace {

constexpr std::array<std::pair<DaemonState, std::string_view>, 4> kStateNames{{
    {DaemonState::kUncalibrated, "uncalibrated"},
    {DaemonState::kCalibrated, "calibrated"},
    {DaemonState::kSuspect, "suspect"},
    {DaemonState::kDrifted, "drifted"},
}};

constexpr std::array<std::pair<HistoryEvent, std::string_view>, 6> kEventNames{{
    {HistoryEvent::kCalibrationAccepted, "calibration_accepted"},
    {HistoryEvent::kCalibrationRejected, "calibration_rejected"},
    {HistoryEvent::kDriftSuspected, "drift_suspected"},
    {HistoryEvent::kDriftConfirmed, "drift_confirmed"},
    {HistoryEvent::kCalibrationAdopted, "calibration_adopted"},
    {HistoryEvent::kRollback, "rollback"},
}};

template <typename Enum, std::size_t N>
std::string_view NameOf(const std::array<std::pair<Enum, std::string_view>, N>& names, Enum value) {
  for (const auto& [candidate, name] : names) {
    if (candidate == value) return name;
  }
  return "unknown";
}

template <typename Enum, std::size_t N>
std::optional<Enum> ValueOf(const std::array<std::pair<Enum, std::string_view>, N>& names,
                            std::string_view text) {
  for (const auto& [value, name] : names) {
    if (name == text) return value;
  }
  return std::nullopt;
}

}  // namespace

std::string_view ToString(DaemonState state) {
  return NameOf(kStateNames, state);
}

std::optional<DaemonState> DaemonStateFromString(std::string_view text) {
  return ValueOf(kStateNames, text);
}

std::string_view ToString(HistoryEvent event) {
  return NameOf(kEventNames, event);
}

std::optional<HistoryEvent> HistoryEventFromString(std::string_view text) {
  return ValueOf(kEventNames, text);
}

bool IsValidRadarName(std::string_view name) {
  constexpr std::size_t kMaxFileNameLength = 255;
  if (name.empty() || name.size() > kMaxFileNameLength) return false;
  for (const char c : name) {
    const bool allowed = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!allowed) return false;
  }
  return true;
}

}  // namespace radcal::state
