// RadarFrame: one radar measurement cycle, the unit that every radar source produces
// (TI UART and CAN-FD decoders, candump and capture replay, CSV files, the simulator).
#pragma once

#include <cstdint>
#include <vector>

#include "radcal/core/time.hpp"

namespace radcal {

/// One detection in the radar frame r (TI convention: x right, y boresight, z up).
/// Fields are float because that is what the sensor sends; keeping them float makes every
/// transport (UART, CAN-FD, CSV) round-trip bit-exactly.
struct RadarPoint {
  float x_m = 0;
  float y_m = 0;
  float z_m = 0;
  /// Radial velocity, positive = range increasing. A static target at unit direction u
  /// has doppler = -u . v_r.
  float doppler_mps = 0;
  float snr_db = 0;
  float noise_db = 0;

  friend bool operator==(const RadarPoint&, const RadarPoint&) = default;
};

struct RadarFrame {
  /// When the measurement happened, on the radar's clock domain (see the time offset in METHOD).
  Timestamp stamp;
  /// The sensor's own frame counter (wraps at 2^32).
  std::uint32_t frame_number = 0;
  std::vector<RadarPoint> points;

  friend bool operator==(const RadarFrame&, const RadarFrame&) = default;
};

}  // namespace radcal
