// From the configuration to the options of the parts radcald composes: one function per part,
// one assignment per configured field; everything the configuration does not name keeps the
// library's default.
#pragma once

#include <optional>
#include <string_view>

#include "radcal/core/result.hpp"
#include "radcal/daemon/daemon_config.hpp"
#include "radcal/daemon/radar_channel.hpp"
#include "radcal/online/calibration_estimate.hpp"
#include "radcal/replay/radar_log.hpp"

namespace radcal::daemon {

/// The factory / initial calibration of a radar (its file read, or its inline values), with the
/// prior's sigmas as its covariance; nullopt when the configuration gives none. Errors: the file
/// cannot be read or has no T_cam_radar.
Result<std::optional<online::CalibrationEstimate>> FactoryCalibrationOf(const DaemonConfig& config,
                                                                        const RadarConfig& radar);

/// Everything one radar's channel needs. Errors: those of FactoryCalibrationOf, and options
/// that the parts refuse.
Result<RadarChannelOptions> ChannelOptionsOf(const DaemonConfig& config, const RadarConfig& radar);

/// The format named as in the configuration ("auto", "csv", "ti-uart", ...), nullopt for none.
std::optional<ReplayFormat> ReplayFormatFromName(std::string_view name);

/// The replay options of a radar whose source is a recording.
replay::RadarLogOptions RadarLogOptionsOf(const RadarConfig& radar);

}  // namespace radcal::daemon
