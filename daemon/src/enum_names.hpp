// The YAML names of the configuration's enums, in enumerator order: one table per enum that
// ToString(), the schema's choices and the loader all read, so a name is spelled in one place.
#pragma once

#include <array>
#include <string_view>

#include "radcal/daemon/daemon_config.hpp"

namespace radcal::daemon::detail {

template <typename Enum>
struct EnumNames;

#define RADCAL_DAEMON_ENUM_NAMES(Enum, ...)                                        \
  template <>                                                                      \
  struct EnumNames<Enum> {                                                         \
    static constexpr auto kNames = std::to_array<std::string_view>({__VA_ARGS__}); \
  }

RADCAL_DAEMON_ENUM_NAMES(LogLevel, "trace", "debug", "info", "warn", "error", "critical", "off");
RADCAL_DAEMON_ENUM_NAMES(CameraSource, "tum", "euroc", "video-file", "v4l2", "gstreamer", "lcm");
RADCAL_DAEMON_ENUM_NAMES(CameraPoseMode, "vo", "chessboard", "apriltag");
RADCAL_DAEMON_ENUM_NAMES(RadarSource, "serial", "can", "replay");
RADCAL_DAEMON_ENUM_NAMES(SerialFraming, "out-of-box-demo", "people-counting");
RADCAL_DAEMON_ENUM_NAMES(CanMode, "fd", "classic");
RADCAL_DAEMON_ENUM_NAMES(ReplayFormat, "auto", "csv", "ti-uart", "ti-chunks", "candump", "rosbag");
RADCAL_DAEMON_ENUM_NAMES(ReplayPace, "recorded", "as-fast-as-possible");
RADCAL_DAEMON_ENUM_NAMES(EgoVelocityModel, "auto", "spatial", "planar");
RADCAL_DAEMON_ENUM_NAMES(EgoVelocityFit, "ls", "odr");
RADCAL_DAEMON_ENUM_NAMES(RadarResidual, "doppler", "ego-velocity");
RADCAL_DAEMON_ENUM_NAMES(DriftPolicy, "adopt", "hold");

#undef RADCAL_DAEMON_ENUM_NAMES

/// The name of `value`; every enumerator has one (asserted by the table sizes in the tests).
template <typename Enum>
constexpr const char* NameOf(Enum value) {
  const auto index = static_cast<std::size_t>(value);
  return index < EnumNames<Enum>::kNames.size() ? EnumNames<Enum>::kNames[index].data() : "?";
}

/// AprilTag families that fiducial::AprilTagFamily::Create knows.
inline constexpr auto kAprilTagFamilies = std::to_array<std::string_view>(
    {"tag36h11", "tag36h10", "tag25h9", "tag16h5", "tagCircle21h7", "tagCircle49h12",
     "tagCustom48h12", "tagStandard41h12", "tagStandard52h13"});

}  // namespace radcal::daemon::detail
