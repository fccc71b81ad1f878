// Replay of a host-timestamped chunk container (io/host_timestamped_chunks.hpp) into the TI UART
// decoder: each record's bytes arrive at the record's host time, as they did from the port.
#pragma once

#include "radcal/core/result.hpp"
#include "radcal/io/host_timestamped_chunks.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace radcal::ti_mmwave {

/// Feeds every record to the decoder with its host time, then calls decoder.Finish(). Returns the
/// reader's error, if any (the frames decoded before it have been emitted).
Status ReplayHostTimestampedChunks(io::HostTimestampedChunkReader& reader,
                                   UartFrameDecoder& decoder);

}  // namespace radcal::ti_mmwave
