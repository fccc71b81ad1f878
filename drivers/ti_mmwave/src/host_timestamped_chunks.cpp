#include "radcal/ti_mmwave/host_timestamped_chunks.hpp"

#include <optional>

namespace radcal::ti_mmwave {

Status ReplayHostTimestampedChunks(io::HostTimestampedChunkReader& reader,
                                   UartFrameDecoder& decoder) {
  for (;;) {
    Result<std::optional<io::HostTimestampedChunk>> chunk = reader.Next();
    if (!chunk) {
      decoder.Finish();
      return chunk.error();
    }
    if (!chunk->has_value()) break;
    decoder.Feed((*chunk)->bytes, (*chunk)->host_time);
  }
  decoder.Finish();
  return Status::Ok();
}

}  // namespace radcal::ti_mmwave
