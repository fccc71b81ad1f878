#include "ros_message_reader.hpp"

#include <cassert>

namespace radcal::rosbag::internal {

bool RosMessageReader::Need(std::string_view field, std::size_t count) {
  if (!ok()) return false;
  const std::size_t remaining = data_.size() - position_;
  if (count <= remaining) return true;
  error_ = std::string(type_) + ": byte " + std::to_string(position_) + " ('" + std::string(field) +
           "'): expected " + std::to_string(count) + " bytes, found " + std::to_string(remaining);
  return false;
}

void RosMessageReader::Fail(std::string message) {
  if (!ok()) return;
  error_ = std::string(type_) + ": " + message;
}

bool RosMessageReader::Bool(std::string_view field) {
  const std::size_t at = position_;
  const auto value = Read<std::uint8_t>(field);
  if (value > 1) {
    Fail("byte " + std::to_string(at) + " ('" + std::string(field) +
         "'): expected a bool 0 or 1, found " + std::to_string(value));
  }
  return value == 1;
}

std::span<const std::uint8_t> RosMessageReader::Bytes(std::string_view field, std::size_t count) {
  if (!Need(field, count)) return {};
  const std::span<const std::uint8_t> bytes = data_.subspan(position_, count);
  position_ += count;
  return bytes;
}

std::string RosMessageReader::String(std::string_view field) {
  const auto length = Read<std::uint32_t>(field);
  const std::span<const std::uint8_t> bytes = Bytes(field, length);
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

std::uint32_t RosMessageReader::ArrayLength(std::string_view field, std::size_t min_element_bytes) {
  assert(min_element_bytes > 0);
  const std::size_t at = position_;
  const auto count = Read<std::uint32_t>(field);
  if (!ok()) return 0;
  const std::size_t remaining = data_.size() - position_;
  if (count > remaining / min_element_bytes) {
    Fail("byte " + std::to_string(at) + " ('" + std::string(field) + "'): " +
         std::to_string(count) + " elements of at least " + std::to_string(min_element_bytes) +
         " bytes cannot fit in the " + std::to_string(remaining) + " bytes that remain");
    return 0;
  }
  return count;
}

Timestamp RosMessageReader::Time(std::string_view field, bool* is_zero) {
  const std::size_t at = position_;
  const auto sec = Read<std::uint32_t>(field);
  const auto nsec = Read<std::uint32_t>(field);
  constexpr std::uint32_t kNanosecondsPerSecond = 1'000'000'000;
  if (nsec >= kNanosecondsPerSecond) {
    Fail("byte " + std::to_string(at) + " ('" + std::string(field) + "'): " + std::to_string(nsec) +
         " nanoseconds, expected fewer than 1e9");
  }
  *is_zero = sec == 0 && nsec == 0;
  return Timestamp(std::int64_t{sec} * kNanosecondsPerSecond + nsec);
}

RosHeader RosMessageReader::Header() {
  RosHeader header;
  header.seq = Read<std::uint32_t>("header.seq");
  header.stamp = Time("header.stamp", &header.stamp_is_zero);
  header.frame_id = String("header.frame_id");
  return header;
}

void RosMessageReader::ExpectEnd() {
  if (!ok() || position_ == data_.size()) return;
  Fail(std::to_string(data_.size() - position_) + " bytes follow the end of the message at byte " +
       std::to_string(position_));
}

Status CheckMessageType(const BagMessage& message, std::string_view type, std::string_view md5sum) {
  assert(message.connection != nullptr);
  const Connection& connection = *message.connection;
  if (connection.type != type) {
    return Error{ErrorCode::kInvalidArgument, DescribeMessage(message) + ": expected a " +
                                                  std::string(type) + " message, found " +
                                                  connection.type};
  }
  if (connection.md5sum != md5sum) {
    return Error{ErrorCode::kUnsupported, DescribeMessage(message) + ": md5sum " +
                                              connection.md5sum + " of " + connection.type +
                                              " differs from " + std::string(md5sum) +
                                              ", the definition this decoder reads"};
  }
  return Status::Ok();
}

Error InMessage(const BagMessage& message, const Error& error) {
  return Error{error.code, DescribeMessage(message) + ": " + error.message};
}

}  // namespace radcal::rosbag::internal
