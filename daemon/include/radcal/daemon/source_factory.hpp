// The sources a configuration names, opened: one radar source per configured radar and the one
// camera-pose source, whatever their kind.
//
//   radar   serial   TI UART on a serial device (live, drop-oldest)
//           can      TI CAN / CAN-FD on SocketCAN, only this radar's sensor offset (live)
//           replay   a recording of any format, streamed as fast as it is consumed
//   camera  tum      a TUM pose file, streamed
//           lcm      radcal.pose_t on an LCM channel, mapped onto the host clock by arrival (live)
//           euroc, video-file      a recording of frames through `mode` (VO or a fiducial)
//           v4l2, gstreamer        a live camera through `mode` (drop-oldest)
// Queue capacities come from config.queues. Every stamp leaves on the daemon's one time base
// (host CLOCK_MONOTONIC for live sources, the recording's own stamps in replay; see the sources'
// headers). A source that cannot be opened (a missing device, a kernel without SocketCAN, an
// unreadable file) is an error that names the radar or the camera and says why.
#pragma once

#include <memory>

#include "radcal/core/result.hpp"
#include "radcal/daemon/daemon_config.hpp"
#include "radcal/sources/queued_source.hpp"

namespace radcal::daemon {

/// Opens and starts the source of `radar` (one of config.radars).
Result<std::unique_ptr<sources::RadarSource>> OpenRadarSource(const DaemonConfig& config,
                                                              const RadarConfig& radar);

/// Opens and starts the camera-pose source of config.camera.
Result<std::unique_ptr<sources::CameraPoseSource>> OpenCameraPoseSource(const DaemonConfig& config);

}  // namespace radcal::daemon
