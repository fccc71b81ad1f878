// sensor_msgs/PointCloud2 radar scans -> RadarFrame.
//
// PointCloud2 is a self-describing table: `fields` lists each column (name, byte offset in the
// point, datatype, count), `point_step` is the size of one point, `row_step` of one row of
// `width` points, `height` the number of rows, `data` the table itself, `is_bigendian` its byte
// order. The decoder reads that layout from every message and assumes none of it:
//   - x, y, z are required, and `velocity` (or `doppler` when there is no `velocity`);
//   - `snr` becomes snr_db; without it `intensity` does (ti_mmwave_rospkg publishes the TI
//     point SNR in dB as `intensity`); `noise` becomes noise_db; absent columns give 0;
//   - any datatype (int8 .. float64) is accepted and converted to float; a column with count > 1
//     contributes its first element; a column that reaches beyond point_step, an unknown datatype
//     or a duplicate name is an error;
//   - big-endian clouds are byte-swapped;
//   - data must be exactly height x row_step bytes, with width x point_step <= row_step;
//   - a point with a non-finite x, y, z or velocity is an error in a cloud marked is_dense and
//     skipped otherwise (that is how an unorganised ROS cloud marks invalid points).
//
// Axes: the cloud is in ROS body axes as ti_mmwave_rospkg publishes it (x forward = TI
// boresight, y left, z up); radcal's radar frame is TI's (x right, y boresight, z up), so
// TI x = -ROS y, TI y = ROS x, TI z = ROS z. The velocity is TI's radial velocity, unchanged
// (positive = range increasing).
//
// Time: stamp = header.stamp; when the header stamp is zero (ti_mmwave_rospkg leaves it unset,
// as in the sample bag), the bag's receive time of the message is used instead.
// frame_number = header.seq.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/bag_message.hpp"

namespace radcal::rosbag {

inline constexpr std::string_view kPointCloud2Type = "sensor_msgs/PointCloud2";
inline constexpr std::string_view kPointCloud2Md5sum = "1158d486dd51d683ce2f1be655c3c181";

/// Decodes a serialized PointCloud2. kParseError names the field or point and the byte offset.
Result<RadarFrame> DecodePointCloud2(std::span<const std::uint8_t> data, Timestamp receive_time);

/// Checks the connection's type and md5sum first (kInvalidArgument for another type,
/// kUnsupported for another definition of PointCloud2); errors name the message's position.
Result<RadarFrame> DecodePointCloud2(const BagMessage& message);

/// Every message on `topic`, in receive-time order, decoded: RadarScanReader
/// (radar_scan_reader.hpp) read to its end, for bags that fit in memory. kNotFound when the bag
/// has no such topic (the message lists the topics it has); the first error otherwise.
Result<std::vector<RadarFrame>> ReadRadarScans(const Bag& bag, std::string_view topic);

}  // namespace radcal::rosbag
