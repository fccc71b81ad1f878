// Runs a libFuzzer entry point once on each file named on the command line (whole file as one
// input, then again cut into 1 KiB pieces, as a stream decoder receives it), so that fuzz seeds
// are a regression test in builds without libFuzzer.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SEED_FILE...\n", argv[0]);
    return 2;
  }
  for (int i = 1; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "cannot open seed %s\n", argv[i]);
      return 1;
    }
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    constexpr std::size_t kPiece = 1024;
    for (std::size_t offset = 0; offset < bytes.size(); offset += kPiece) {
      const std::size_t size = std::min(kPiece, bytes.size() - offset);
      LLVMFuzzerTestOneInput(bytes.data() + offset, size);
    }
    std::printf("%s: %zu bytes\n", argv[i], bytes.size());
  }
  return 0;
}
