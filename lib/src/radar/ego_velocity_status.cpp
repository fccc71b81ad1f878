#include "radcal/radar/ego_velocity_status.hpp"

#include <array>
#include <utility>

namespace radcal::radar {
namespace {

constexpr std::array<std::pair<EgoVelocityStatus, const char*>, 6> kNames{{
    {EgoVelocityStatus::kOk, "ok"},
    {EgoVelocityStatus::kZero, "zero"},
    {EgoVelocityStatus::kTooFewPoints, "too_few_points"},
    {EgoVelocityStatus::kTooFewInliers, "too_few_inliers"},
    {EgoVelocityStatus::kLowInlierRatio, "low_inlier_ratio"},
    {EgoVelocityStatus::kIllConditioned, "ill_conditioned"},
}};

}  // namespace

const char* ToString(EgoVelocityStatus status) {
  for (const auto& [value, name] : kNames) {
    if (value == status) return name;
  }
  return "unknown";
}

std::optional<EgoVelocityStatus> EgoVelocityStatusFromString(std::string_view text) {
  for (const auto& [value, name] : kNames) {
    if (text == name) return value;
  }
  return std::nullopt;
}

}  // namespace radcal::radar
