// The reply of radcald's status command in words, for the technician at the vehicle: per radar
// its state, the active calibration with its 3-sigma bounds, how far each parameter group is,
// what motion is still needed, the counters that say what went wrong, and how old the last
// samples are.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace radcal::control {

/// The text of a status reply (control_handler.hpp's StatusJson); members it lacks are left out.
std::string FormatStatus(const nlohmann::json& status);

}  // namespace radcal::control
