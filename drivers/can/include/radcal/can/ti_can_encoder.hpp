// Encoding a TI frame packet into the CAN frames of the TI CAN scheme (ti_can_options.hpp).
//
// The encoder works on packet bytes, not on a RadarFrame: whatever produced the packet (the
// firmware, ti_mmwave::EncodeFramePacket, a capture) is sent exactly, header, every TLV and the
// padding, so that reassembly gives back the same bytes. It only reads the packet's framing
// (header lengths, TLV headers); decoding the contents is ti_mmwave's job.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "radcal/can/ti_can_options.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/io/can_frame.hpp"
#include "radcal/io/candump.hpp"

namespace radcal::can {

/// Cuts one packet (starting with the magic word; bytes after totalPacketLen are ignored) into the
/// scheme's frames, in sending order: 29-bit extended identifiers, FD frames with options.fd_flags
/// (FD mode) or classic frames, remainders rounded up and filled with options.fill_byte.
/// `options` must be valid (asserted). Errors: kParseError when the header does not decode, the
/// buffer is shorter than totalPacketLen or the TLVs overrun it; kUnsupported for a TLV type above
/// options.max_tlv_type (it has no identifier).
Result<std::vector<io::CanFrame>> EncodeTiCanFrames(std::span<const std::uint8_t> packet,
                                                    const TiCanOptions& options);

/// EncodeTiCanFrames, stamped as a candump log would show them: the first frame (the header) at
/// `first_stamp`, each further frame `spacing` later, all on `interface`. A replay then stamps the
/// decoded RadarFrame with `first_stamp`; candump logs keep whole microseconds, so a stamp that is
/// not a multiple of 1 us does not survive a log round trip.
Result<std::vector<io::CandumpRecord>> EncodeTiCanRecords(std::span<const std::uint8_t> packet,
                                                          const TiCanOptions& options,
                                                          Timestamp first_stamp, Duration spacing,
                                                          std::string_view interface);

}  // namespace radcal::can
