// Shared pieces of the CAN tests: random radar frames that survive the TI packet bit-exactly,
// their CAN streams, and a private temporary folder.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "../support/temp_folder.hpp"
#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/can/ti_can_options.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can::testing {

/// A frame whose every field the packet carries exactly: float positions and Doppler, SNR and
/// noise on the 0.1 dB grid of TLV 7. Stamps are whole microseconds (candump resolution).
inline RadarFrame RandomRadarFrame(std::mt19937_64& rng, std::uint32_t frame_number,
                                   std::size_t num_points) {
  std::uniform_real_distribution<float> position(-40.0F, 40.0F);
  std::uniform_real_distribution<float> doppler(-20.0F, 20.0F);
  std::uniform_int_distribution<int> tenths(-300, 600);
  RadarFrame frame;
  frame.frame_number = frame_number;
  frame.stamp = Timestamp(1'700'000'000'000'000'000 + std::int64_t{frame_number} * 50'000'000);
  for (std::size_t i = 0; i < num_points; ++i) {
    RadarPoint point;
    point.x_m = position(rng);
    point.y_m = position(rng);
    point.z_m = position(rng);
    point.doppler_mps = doppler(rng);
    point.snr_db = ti_mmwave::DecibelsFromTenths(static_cast<std::int16_t>(tenths(rng)));
    point.noise_db = ti_mmwave::DecibelsFromTenths(static_cast<std::int16_t>(tenths(rng)));
    frame.points.push_back(point);
  }
  return frame;
}

/// The candump records of one frame: header at frame.stamp, then one frame every 100 us.
inline std::vector<io::CandumpRecord> RecordsOf(const RadarFrame& frame,
                                                const TiCanOptions& options) {
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(frame);
  Result<std::vector<io::CandumpRecord>> records =
      EncodeTiCanRecords(packet, options, frame.stamp, std::chrono::microseconds(100), "can0");
  if (!records.ok()) std::abort();
  return std::move(records).value();
}

using radcal::testing::TempFolder;

}  // namespace radcal::can::testing
