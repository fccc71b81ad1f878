#include "radcal/fiducial/fiducial_status.hpp"

#include <array>
#include <utility>

namespace radcal::fiducial {
namespace {

constexpr std::array<std::pair<FiducialStatus, const char*>, 6> kWords = {{
    {FiducialStatus::kOk, "ok"},
    {FiducialStatus::kInvalidImage, "invalid_image"},
    {FiducialStatus::kNotFound, "not_found"},
    {FiducialStatus::kTooFewPoints, "too_few_points"},
    {FiducialStatus::kPnpFailed, "pnp_failed"},
    {FiducialStatus::kResidualTooLarge, "residual_too_large"},
}};

}  // namespace

const char* ToString(FiducialStatus status) {
  for (const auto& [value, word] : kWords) {
    if (value == status) return word;
  }
  return "unknown";
}

std::optional<FiducialStatus> FiducialStatusFromString(std::string_view text) {
  for (const auto& [value, word] : kWords) {
    if (text == word) return value;
  }
  return std::nullopt;
}

}  // namespace radcal::fiducial
