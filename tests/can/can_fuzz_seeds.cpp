// Writes the seed corpora of the ti_can_reassembler and candump fuzz targets into a build folder:
// packets of the real SDK 3.3 capture cut into TI CAN frames (FD and classic, with and without a
// sensor offset, with injected faults), and candump logs of the same frames plus one line of
// every kind the candump format has. usage: radcal_can_fuzz_seeds OUT_DIR CAPTURE_FILE
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "ti_can_fuzz_input.hpp"

namespace {

using namespace radcal;

std::vector<std::vector<std::uint8_t>> CapturePackets(const std::filesystem::path& path,
                                                      std::size_t limit) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> stream((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  std::vector<std::vector<std::uint8_t>> packets;
  const auto& magic = ti_mmwave::kMagicWord;
  for (auto it = std::search(stream.begin(), stream.end(), magic.begin(), magic.end());
       it != stream.end() && packets.size() < limit;
       it = std::search(it + 1, stream.end(), magic.begin(), magic.end())) {
    const std::span<const std::uint8_t> rest(&*it, static_cast<std::size_t>(stream.end() - it));
    const auto header = ti_mmwave::DecodeFrameHeader(rest);
    if (!header.ok() || header->total_packet_len > rest.size()) continue;
    packets.emplace_back(rest.begin(), rest.begin() + header->total_packet_len);
  }
  return packets;
}

std::vector<io::CanFrame> Frames(const std::vector<std::vector<std::uint8_t>>& packets,
                                 const can::TiCanOptions& options) {
  std::vector<io::CanFrame> frames;
  for (const auto& packet : packets) {
    const auto encoded = can::EncodeTiCanFrames(packet, options);
    if (encoded.ok()) frames.insert(frames.end(), encoded->begin(), encoded->end());
  }
  return frames;
}

bool WriteFile(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

bool WriteFuzzInput(const std::filesystem::path& path, const can::TiCanOptions& options,
                    const std::vector<io::CanFrame>& frames) {
  const std::vector<std::uint8_t> bytes = can::fuzz::FormatFuzzInput(options, frames);
  return WriteFile(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUT_DIR CAPTURE_FILE\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out_dir = argv[1];
  std::filesystem::create_directories(out_dir);
  const auto packets = CapturePackets(argv[2], 12);
  if (packets.size() < 12) {
    std::fprintf(stderr, "%s: expected at least 12 packets in %s\n", argv[0], argv[2]);
    return 1;
  }
  bool ok = true;

  can::TiCanOptions fd;
  ok &= WriteFuzzInput(out_dir / "ti_can_capture_fd.bin", fd, Frames(packets, fd));

  can::TiCanOptions classic;
  classic.mode = can::TiCanMode::kClassic;
  classic.sensor_offset = 0x200;
  const std::vector<std::vector<std::uint8_t>> few(packets.begin(), packets.begin() + 3);
  ok &= WriteFuzzInput(out_dir / "ti_can_capture_classic.bin", classic, Frames(few, classic));

  // Faults: a lost frame, a duplicate, a foreign frame, a truncated end.
  std::vector<io::CanFrame> faulty = Frames(few, fd);
  faulty.erase(faulty.begin() + 3);
  faulty.insert(faulty.begin() + 8, faulty[8]);
  io::CanFrame foreign;
  foreign.id = can::fuzz::kForeignId;
  foreign.extended = true;
  foreign.fd = true;
  foreign.len = 8;
  faulty.insert(faulty.begin() + 12, foreign);
  faulty.pop_back();
  ok &= WriteFuzzInput(out_dir / "ti_can_faults_fd.bin", fd, faulty);

  // candump logs: the capture's CAN-FD frames, and one line of every kind.
  std::vector<io::CandumpRecord> records;
  std::int64_t stamp_us = 1'700'000'000'000'000;
  for (const io::CanFrame& frame : Frames(few, fd)) {
    records.push_back({Timestamp(stamp_us * 1000), "can0", frame});
    stamp_us += 137;
  }
  const auto log = io::FormatCandumpLog(records);
  ok &= log.ok() && WriteFile(out_dir / "candump_ti_canfd.log", *log);
  ok &= WriteFile(out_dir / "candump_kinds.log",
                  "(1436509052.249713) can0 123#DEADBEEF\n"
                  "(1436509052.249713) can0 123#\n"
                  "(1436509052.249713) can0 12345678#00\n"
                  "(1436509052.249713) can0 123#R\n"
                  "(1436509052.249713) can0 123#R5\n"
                  "(1436509052.249713) can0 1ABCDEF0#R8_9\n"
                  "(1436509052.249713) can0 123#1122334455667788_C\n"
                  "(1436509052.249713) can1 123##0\n"
                  "(1436509052.249713) can1 123##1DEADBEEF\n"
                  "(1436509052.249713) can1 000000C1##4112233445566778899AABBCC\n"
                  "(1436509052.249713) can1 000000C1##5112233445566778899AABBCCDD\n"
                  "(1436509052.249713) can0 20000080#0000000000000000\n"
                  "(1436509052.249713) can0 123#11.22.33\n"
                  "(1436509052.249713)   vcan10 7ff#aabb R\n"
                  "DROPCOUNT: 3\n"
                  "(1436509052.25) can0 123#11\n"
                  "(1436509052.249713) can0 12345#00\n");
  if (!ok) {
    std::fprintf(stderr, "%s: cannot write seeds into %s\n", argv[0], out_dir.c_str());
    return 1;
  }
  return 0;
}
