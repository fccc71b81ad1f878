#include "radcal/rosbag/point_cloud2.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "little_endian.hpp"
#include "radcal/rosbag/radar_scan_reader.hpp"
#include "ros_message_reader.hpp"

namespace radcal::rosbag {
namespace {

using internal::LoadLittleEndian;
using internal::RosMessageReader;

// sensor_msgs/PointField datatypes.
enum Datatype : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8,
};

std::size_t DatatypeBytes(std::uint8_t datatype) {
  switch (datatype) {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

struct PointField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 0;
};

// One scalar of a point, converted to float. float32 stays bit-exact.
float LoadScalar(const std::uint8_t* bytes, std::uint8_t datatype, bool big_endian) {
  std::array<std::uint8_t, 8> little{};
  const std::size_t size = DatatypeBytes(datatype);
  for (std::size_t i = 0; i < size; ++i) little[i] = bytes[big_endian ? size - 1 - i : i];
  switch (datatype) {
    case kInt8:
      return static_cast<float>(LoadLittleEndian<std::int8_t>(little.data()));
    case kUint8:
      return static_cast<float>(LoadLittleEndian<std::uint8_t>(little.data()));
    case kInt16:
      return static_cast<float>(LoadLittleEndian<std::int16_t>(little.data()));
    case kUint16:
      return static_cast<float>(LoadLittleEndian<std::uint16_t>(little.data()));
    case kInt32:
      return static_cast<float>(LoadLittleEndian<std::int32_t>(little.data()));
    case kUint32:
      return static_cast<float>(LoadLittleEndian<std::uint32_t>(little.data()));
    case kFloat32:
      return LoadLittleEndian<float>(little.data());
    case kFloat64:
      return static_cast<float>(LoadLittleEndian<double>(little.data()));
    default:
      break;
  }
  return 0;  // unreachable: datatypes are validated before any point is read
}

const PointField* FindColumn(const std::vector<PointField>& fields, std::string_view name) {
  const auto found = std::find_if(fields.begin(), fields.end(),
                                  [&](const PointField& f) { return f.name == name; });
  return found == fields.end() ? nullptr : &*found;
}

}  // namespace

Result<RadarFrame> DecodePointCloud2(std::span<const std::uint8_t> data, Timestamp receive_time) {
  RosMessageReader reader(data, kPointCloud2Type);
  const internal::RosHeader header = reader.Header();
  const auto height = reader.Read<std::uint32_t>("height");
  const auto width = reader.Read<std::uint32_t>("width");
  // A PointField takes at least 13 bytes: name length, offset, datatype, count.
  constexpr std::size_t kMinPointFieldBytes = 4 + 4 + 1 + 4;
  const std::uint32_t field_count = reader.ArrayLength("fields", kMinPointFieldBytes);
  std::vector<PointField> fields;
  fields.reserve(field_count);
  for (std::uint32_t i = 0; i < field_count && reader.ok(); ++i) {
    PointField field;
    field.name = reader.String("fields.name");
    field.offset = reader.Read<std::uint32_t>("fields.offset");
    field.datatype = reader.Read<std::uint8_t>("fields.datatype");
    field.count = reader.Read<std::uint32_t>("fields.count");
    fields.push_back(std::move(field));
  }
  const bool big_endian = reader.Bool("is_bigendian");
  const auto point_step = reader.Read<std::uint32_t>("point_step");
  const auto row_step = reader.Read<std::uint32_t>("row_step");
  const std::uint32_t data_length = reader.ArrayLength("data", 1);
  const std::span<const std::uint8_t> table = reader.Bytes("data", data_length);
  const bool is_dense = reader.Bool("is_dense");
  reader.ExpectEnd();
  if (!reader.ok()) return reader.error();

  const auto fail = [](std::string message) {
    return Error{ErrorCode::kParseError, std::string(kPointCloud2Type) + ": " + message};
  };
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const PointField& field = fields[i];
    const std::size_t size = DatatypeBytes(field.datatype);
    if (size == 0) {
      return fail("field '" + field.name + "' has datatype " + std::to_string(field.datatype) +
                  ", expected 1 (int8) .. 8 (float64)");
    }
    if (std::uint64_t{field.offset} + std::uint64_t{size} * field.count > point_step) {
      return fail("field '" + field.name + "' (offset " + std::to_string(field.offset) + ", " +
                  std::to_string(field.count) + " x " + std::to_string(size) +
                  " bytes) reaches beyond point_step " + std::to_string(point_step));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (fields[j].name == field.name) return fail("duplicate field '" + field.name + "'");
    }
  }
  const auto column = [&](std::string_view name) -> Result<const PointField*> {
    const PointField* field = FindColumn(fields, name);
    if (field != nullptr && field->count == 0) {
      return fail("field '" + std::string(name) + "' has count 0");
    }
    return field;
  };
  std::array<const PointField*, 6> columns{};  // x, y, z, velocity, snr, noise
  const std::array<std::string_view, 6> names = {"x", "y", "z", "velocity", "snr", "noise"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    Result<const PointField*> found = column(names[i]);
    if (!found.ok()) return found.error();
    columns[i] = *found;
  }
  for (const auto& [slot, fallback] : {std::pair<std::size_t, std::string_view>{3, "doppler"},
                                       std::pair<std::size_t, std::string_view>{4, "intensity"}}) {
    if (columns[slot] != nullptr) continue;
    Result<const PointField*> found = column(fallback);
    if (!found.ok()) return found.error();
    columns[slot] = *found;
  }
  for (std::size_t i = 0; i < 4; ++i) {
    if (columns[i] == nullptr) {
      std::string present;
      for (const PointField& field : fields) present += (present.empty() ? "" : ", ") + field.name;
      return fail(std::string("expected a field '") + std::string(names[i]) +
                  (i == 3 ? "' (or 'doppler')" : "'") + ", found fields [" + present + "]");
    }
  }
  if (std::uint64_t{width} * point_step > row_step) {
    return fail("width " + std::to_string(width) + " x point_step " + std::to_string(point_step) +
                " exceeds row_step " + std::to_string(row_step));
  }
  if (std::uint64_t{height} * row_step != table.size()) {
    return fail("expected height " + std::to_string(height) + " x row_step " +
                std::to_string(row_step) + " bytes of data, found " + std::to_string(table.size()));
  }

  RadarFrame frame;
  frame.stamp = header.stamp_is_zero ? receive_time : header.stamp;
  frame.frame_number = header.seq;
  frame.points.reserve(std::size_t{height} * width);
  for (std::uint32_t row = 0; row < height; ++row) {
    for (std::uint32_t col = 0; col < width; ++col) {
      const std::uint8_t* point =
          table.data() + std::size_t{row} * row_step + std::size_t{col} * point_step;
      const auto value = [&](std::size_t slot) {
        const PointField* field = columns[slot];
        return field == nullptr ? 0.0F
                                : LoadScalar(point + field->offset, field->datatype, big_endian);
      };
      const float ros_x = value(0);
      const float ros_y = value(1);
      const float ros_z = value(2);
      const float velocity = value(3);
      if (!std::isfinite(ros_x) || !std::isfinite(ros_y) || !std::isfinite(ros_z) ||
          !std::isfinite(velocity)) {
        if (!is_dense) continue;
        return fail("point " + std::to_string(std::size_t{row} * width + col) + " (row " +
                    std::to_string(row) + ", column " + std::to_string(col) +
                    ") has a non-finite x, y, z or velocity in a cloud marked is_dense");
      }
      RadarPoint out;
      out.x_m = -ros_y;
      out.y_m = ros_x;
      out.z_m = ros_z;
      out.doppler_mps = velocity;
      out.snr_db = value(4);
      out.noise_db = value(5);
      frame.points.push_back(out);
    }
  }
  return frame;
}

Result<RadarFrame> DecodePointCloud2(const BagMessage& message) {
  if (Status status = internal::CheckMessageType(message, kPointCloud2Type, kPointCloud2Md5sum);
      !status.ok()) {
    return status.error();
  }
  Result<RadarFrame> frame = DecodePointCloud2(message.data, message.receive_time);
  if (!frame.ok()) return internal::InMessage(message, frame.error());
  return frame;
}

Result<RadarScanReader> RadarScanReader::Open(const Bag& bag, std::string_view topic) {
  const std::vector<std::string> topics = bag.Topics();
  if (std::find(topics.begin(), topics.end(), topic) == topics.end()) {
    std::string present;
    for (const std::string& name : topics) present += (present.empty() ? "" : ", ") + name;
    std::string message = bag.source_name() + ": no topic " + std::string(topic) +
                          " in the bag, its topics are [" + present + "]";
    if (bag.damage()) message += " (the bag is damaged: " + bag.damage()->message + ")";
    return Error{ErrorCode::kNotFound, std::move(message)};
  }
  // A topic of another type or definition would fail message by message: say so once.
  for (const Connection& connection : bag.connections()) {
    if (connection.topic != topic) continue;
    if (connection.type != kPointCloud2Type) {
      return Error{ErrorCode::kInvalidArgument,
                   bag.source_name() + ": topic " + std::string(topic) + " carries " +
                       connection.type + ", expected " + std::string(kPointCloud2Type)};
    }
    if (connection.md5sum != kPointCloud2Md5sum) {
      return Error{ErrorCode::kUnsupported,
                   bag.source_name() + ": topic " + std::string(topic) + ": md5sum " +
                       connection.md5sum + " of " + connection.type + " differs from " +
                       std::string(kPointCloud2Md5sum) + ", the definition this decoder reads"};
    }
  }
  return RadarScanReader(bag.source_name(), bag.Read(MessageOrder::kTime, {std::string(topic)}));
}

Result<std::optional<RadarFrame>> RadarScanReader::Next() {
  Result<std::optional<BagMessage>> message = messages_.Next();
  if (!message.ok()) return message.error();
  if (!*message) return std::optional<RadarFrame>();
  Result<RadarFrame> frame = DecodePointCloud2(**message);
  if (!frame.ok()) return Error{frame.error().code, source_name_ + ": " + frame.error().message};
  return std::optional<RadarFrame>(std::move(*frame));
}

Result<std::vector<RadarFrame>> ReadRadarScans(const Bag& bag, std::string_view topic) {
  Result<RadarScanReader> reader = RadarScanReader::Open(bag, topic);
  if (!reader.ok()) return reader.error();
  std::vector<RadarFrame> frames;
  while (true) {
    Result<std::optional<RadarFrame>> frame = reader->Next();
    if (!frame.ok()) return frame.error();
    if (!*frame) return frames;
    frames.push_back(std::move(**frame));
  }
}

}  // namespace radcal::rosbag
