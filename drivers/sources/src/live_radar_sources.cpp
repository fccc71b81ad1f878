#include "radcal/sources/live_radar_sources.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <utility>
#include <vector>

#include "radcal/can/ti_can_radar_decoder.hpp"
#include "radcal/platform/backoff.hpp"

namespace radcal::sources {

namespace {

// The first few problems of each kind are logged in full, later ones only counted, so that a
// broken cable cannot flood the journal.
constexpr std::uint64_t kLoggedProblems = 5;

void AddReason(std::string* reasons, const std::string& why) {
  if (why.empty()) return;
  if (!reasons->empty()) *reasons += "; ";
  *reasons += why;
}

const char* ToString(ti_mmwave::DroppedPacket::Reason reason) {
  switch (reason) {
    case ti_mmwave::DroppedPacket::Reason::kTruncated:
      return "truncated";
    case ti_mmwave::DroppedPacket::Reason::kMalformed:
      return "malformed";
    case ti_mmwave::DroppedPacket::Reason::kBadHeader:
      return "bad header";
    case ti_mmwave::DroppedPacket::Reason::kEndOfStream:
      return "cut by a disconnect";
  }
  return "dropped";
}

void PublishSerialCounters(const ti_mmwave::UartDecoderStats& decoder,
                           const serial::SerialByteSourceStats& port,
                           Emitter<RadarFrame>& emitter) {
  emitter.SetErrorCount("garbage_bytes", decoder.garbage_bytes);
  emitter.SetErrorCount("resyncs", decoder.resyncs);
  emitter.SetErrorCount("truncated_frames", decoder.truncated_frames + decoder.truncated_tail);
  emitter.SetErrorCount("malformed_frames", decoder.malformed_frames);
  emitter.SetErrorCount("bad_headers", decoder.bad_headers);
  emitter.SetErrorCount("checksum_errors", decoder.checksum_errors);
  emitter.SetErrorCount("missing_frames", decoder.missing_frames);
  emitter.SetErrorCount("disconnects", port.disconnects);
  emitter.SetErrorCount("open_failures", port.open_failures);
}

void PublishCanCounters(const can::TiCanRadarDecoderStats& stats, std::uint64_t implausible_stamps,
                        Emitter<RadarFrame>& emitter) {
  const can::TiCanReassemblerStats& r = stats.reassembly;
  emitter.SetErrorCount("duplicate_frames", r.duplicate_frames);
  emitter.SetErrorCount("orphan_frames", r.orphan_frames);
  emitter.SetErrorCount("bad_headers", r.bad_headers);
  emitter.SetErrorCount("sequence_errors", r.sequence_errors);
  emitter.SetErrorCount("inconsistent_tlvs", r.inconsistent_tlvs);
  emitter.SetErrorCount("interrupted_packets", r.interrupted_packets);
  emitter.SetErrorCount("truncated_packets", r.truncated_packets);
  emitter.SetErrorCount("decode_errors", stats.decode_errors);
  emitter.SetErrorCount("missing_frames", stats.frame_number_gaps);
  emitter.SetErrorCount("implausible_stamps", implausible_stamps);
}

}  // namespace

RealtimeStampMapper::RealtimeStampMapper(HostClocks clocks, Duration max_age)
    : clocks_(std::move(clocks)), max_age_(max_age) {}

Timestamp RealtimeStampMapper::Map(Timestamp realtime_stamp) {
  // The realtime clock read between two monotonic reads, against their mean: a preemption between
  // the reads shows as at most half its length.
  const Timestamp before = clocks_.monotonic();
  const Timestamp wall = clocks_.realtime();
  const Timestamp after = clocks_.monotonic();
  const Timestamp now = before + (after - before) / 2;
  const Timestamp mapped = realtime_stamp - (wall - now);
  if (mapped > after || mapped < now - max_age_) {
    ++implausible_stamps_;
    return now;
  }
  return mapped;
}

// --- serial -----------------------------------------------------------------------------------

bool SerialRadarSourceOptions::IsValid(std::string* error) const {
  std::string reasons;
  std::string why;
  if (!serial.IsValid(&why)) AddReason(&reasons, why);
  why.clear();
  if (!decoder.IsValid(&why)) AddReason(&reasons, why);
  if (poll_timeout <= Duration::zero()) AddReason(&reasons, "poll_timeout must be > 0");
  if (capacity == 0) AddReason(&reasons, "capacity must be >= 1");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

Result<std::unique_ptr<RadarSource>> OpenSerialRadarSource(SerialRadarSourceOptions options,
                                                           serial::SerialByteSource::Clock clock) {
  const std::string& path = options.serial.device_path;
  if (std::string why; !options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "serial " + path + ": " + why};
  }
  // A wrong path or a device without permission is a configuration error, said at start-up; the
  // byte source then opens the device itself and waits for it whenever it is lost.
  if (Result<serial::SerialPort> probe = serial::SerialPort::Open(path, options.serial.port);
      !probe.ok()) {
    return Error{probe.error().code, "serial " + path + ": " + probe.error().message};
  }

  // The decoder's frames wait here until the poll step that completed them returns.
  auto decoded = std::make_shared<std::vector<RadarFrame>>();
  auto dropped_logged = std::make_shared<std::uint64_t>(0);
  auto decoder = std::make_shared<ti_mmwave::UartFrameDecoder>(
      options.decoder,
      [decoded](ti_mmwave::UartFrame&& frame) { decoded->push_back(std::move(frame.frame)); },
      [path, dropped_logged](const ti_mmwave::DroppedPacket& dropped) {
        if (++*dropped_logged <= kLoggedProblems) {
          spdlog::warn("serial {}: packet {}: {}", path, ToString(dropped.reason), dropped.message);
        }
      });
  Result<std::unique_ptr<serial::SerialByteSource>> created = serial::SerialByteSource::Create(
      options.serial,
      [decoder](Timestamp arrival, std::span<const std::uint8_t> bytes) {
        decoder->Feed(bytes, arrival);
      },
      std::move(clock));
  if (!created.ok())
    return Error{created.error().code, "serial " + path + ": " + created.error().message};
  std::shared_ptr<serial::SerialByteSource> bytes = std::move(*created);

  const std::string description =
      "serial " + path + " at " + std::to_string(options.serial.port.baud_rate) + " Bd";
  const Duration poll_timeout = options.poll_timeout;
  return RadarSource::Start(
      description, options.capacity, platform::OverflowPolicy::kDropOldest,
      [bytes, decoder, decoded, poll_timeout](Emitter<RadarFrame>& emitter) -> std::string {
        while (!emitter.stop_requested()) {
          const serial::SourceEvent event = bytes->Poll(poll_timeout);
          // A packet cut by a disconnect can never complete: the reopened port is a new stream.
          if (event == serial::SourceEvent::kDisconnected) decoder->Finish();
          for (RadarFrame& frame : *decoded) emitter.Emit(std::move(frame));
          decoded->clear();
          PublishSerialCounters(decoder->stats(), bytes->stats(), emitter);
        }
        return "stopped";
      });
}

// --- CAN --------------------------------------------------------------------------------------

bool CanRadarSourceOptions::IsValid(std::string* error) const {
  std::string reasons;
  std::string why;
  if (!ti_can.IsValid(&why)) AddReason(&reasons, why);
  if (!open_transport) AddReason(&reasons, "no transport opener");
  if (!clocks.monotonic || !clocks.realtime) AddReason(&reasons, "both host clocks are needed");
  if (receive_timeout <= Duration::zero()) AddReason(&reasons, "receive_timeout must be > 0");
  platform::CheckBackoff(initial_backoff, max_backoff, backoff_factor,
                         [&reasons](const std::string& problem) { AddReason(&reasons, problem); });
  if (capacity == 0) AddReason(&reasons, "capacity must be >= 1");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

Result<std::unique_ptr<RadarSource>> OpenCanRadarSource(CanRadarSourceOptions options) {
  if (std::string why; !options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, options.description + ": " + why};
  }
  Result<std::unique_ptr<can::CanTransport>> first = options.open_transport();
  if (!first.ok()) {
    return Error{first.error().code, options.description + ": " + first.error().message};
  }
  auto transport = std::make_shared<std::unique_ptr<can::CanTransport>>(std::move(*first));
  const std::string description = options.description;
  const std::size_t capacity = options.capacity;
  return RadarSource::Start(
      description, capacity, platform::OverflowPolicy::kDropOldest,
      [transport, options = std::move(options)](Emitter<RadarFrame>& emitter) -> std::string {
        can::TiCanRadarDecoder decoder(options.ti_can);
        RealtimeStampMapper mapper(options.clocks);
        std::unique_ptr<can::CanTransport>& link = *transport;
        Duration backoff = options.initial_backoff;
        std::uint64_t decode_errors_logged = 0;
        const auto emit = [&](std::optional<ti_mmwave::DecodedPacket> packet) {
          if (packet) emitter.Emit(std::move(packet->frame));
          const can::TiCanRadarDecoderStats stats = decoder.stats();
          if (stats.decode_errors > decode_errors_logged && decoder.last_decode_error()) {
            decode_errors_logged = stats.decode_errors;
            if (decode_errors_logged <= kLoggedProblems) {
              spdlog::warn("{}: packet not decoded: {}", options.description,
                           decoder.last_decode_error()->message);
            }
          }
          PublishCanCounters(stats, mapper.implausible_stamps(), emitter);
        };
        while (!emitter.stop_requested()) {
          if (!link) {
            // Waiting out the back-off; a stop request ends the wait at once.
            if (emitter.stop_signal().WaitFor(backoff)) break;
            Result<std::unique_ptr<can::CanTransport>> reopened = options.open_transport();
            if (!reopened.ok()) {
              emitter.CountError("open_failures");
              spdlog::debug("{}: reopen failed: {}", options.description, reopened.error().message);
              backoff = platform::GrowBackoff(backoff, options.max_backoff, options.backoff_factor);
              continue;
            }
            spdlog::info("{}: transport reopened", options.description);
            link = std::move(*reopened);
            backoff = options.initial_backoff;
          }
          Result<can::CanReception> received = link->Receive(options.receive_timeout);
          if (!received.ok()) {
            emitter.CountError("transport_errors");
            spdlog::warn("{}: {}; reopening with back-off up to {:.1f} s", options.description,
                         received.error().message, ToSeconds(options.max_backoff));
            link.reset();
            // The packet in progress cannot be completed by a new socket's frames.
            emit(decoder.Finish());
            continue;
          }
          switch (received->kind) {
            case can::CanReception::Kind::kTimeout:
              continue;
            case can::CanReception::Kind::kEndOfStream:
              emit(decoder.Finish());
              return "end of stream";
            case can::CanReception::Kind::kFrame: {
              const Timestamp stamp = options.realtime_stamps ? mapper.Map(received->record.stamp)
                                                              : received->record.stamp;
              emit(decoder.Push(received->record.frame, stamp));
              break;
            }
          }
        }
        return "stopped";
      });
}

}  // namespace radcal::sources
