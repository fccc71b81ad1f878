#include "radcal/serial/serial_byte_source.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <functional>
#include <future>
#include <iostream>
#include <thread>

#include "../support/temp_folder.hpp"
#include "pseudo_terminal.hpp"

namespace radcal::serial {
namespace {

using namespace std::chrono_literals;
using radcal::testing::TempFolder;
using ::testing::HasSubstr;
using testing::PseudoTerminal;
using SteadyClock = std::chrono::steady_clock;

struct Chunk {
  Timestamp arrival;
  std::size_t size = 0;
};

// Collects what the source delivers.
struct Received {
  std::vector<std::uint8_t> bytes;
  std::vector<Chunk> chunks;

  SerialByteSource::Sink Sink() {
    return [this](Timestamp arrival, std::span<const std::uint8_t> data) {
      bytes.insert(bytes.end(), data.begin(), data.end());
      chunks.push_back({arrival, data.size()});
    };
  }
};

SerialByteSourceOptions FastOptions(const std::string& path) {
  SerialByteSourceOptions options;
  options.device_path = path;
  options.initial_backoff = 5ms;
  options.max_backoff = 20ms;
  options.backoff_factor = 2.0;
  return options;
}

std::unique_ptr<SerialByteSource> MakeSource(
    const SerialByteSourceOptions& options, Received& received,
    SerialByteSource::Clock clock = platform::MonotonicNow) {
  Result<std::unique_ptr<SerialByteSource>> source =
      SerialByteSource::Create(options, received.Sink(), std::move(clock));
  EXPECT_TRUE(source.ok()) << source.error().ToString();
  return source.ok() ? std::move(source).value() : nullptr;
}

// Polls until `event` happens: at most `limit` passes and 10 s. True when it happened.
bool PollUntil(SerialByteSource& source, SourceEvent event, int limit = 10000) {
  const auto deadline = SteadyClock::now() + 10s;
  for (int pass = 0; pass < limit && SteadyClock::now() < deadline; ++pass) {
    if (source.Poll(50ms) == event) return true;
  }
  return false;
}

// Polls until `n` bytes in total were received: at most 100000 passes and 30 s.
bool PollUntilBytes(SerialByteSource& source, const Received& received, std::size_t n) {
  const auto deadline = SteadyClock::now() + 30s;
  for (int pass = 0; pass < 100000 && SteadyClock::now() < deadline; ++pass) {
    if (received.bytes.size() >= n) return true;
    const SourceEvent event = source.Poll(50ms);
    if (event == SourceEvent::kDisconnected || event == SourceEvent::kStopped) return false;
  }
  return received.bytes.size() >= n;
}

// Writes `payload` on `master` from another thread while polling the source until it arrived;
// the writer gives up after 30 s, so a stuck reader cannot hang the test.
bool SendWhilePolling(SerialByteSource& source, const Received& received, int master,
                      const std::vector<std::uint8_t>& payload, std::size_t max_chunk,
                      std::uint32_t seed) {
  const std::size_t target = received.bytes.size() + payload.size();
  std::future<bool> written = std::async(std::launch::async, [&] {
    return testing::WriteInRandomChunks(master, payload, max_chunk, seed, SteadyClock::now() + 30s);
  });
  const bool complete = PollUntilBytes(source, received, target);
  return written.get() && complete;
}

// Captures the default logger's messages for the lifetime of the object.
class CapturedLog {
 public:
  CapturedLog()
      : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256)),
        previous_(spdlog::default_logger()) {
    auto logger = std::make_shared<spdlog::logger>("serial_test", sink_);
    logger->set_level(spdlog::level::debug);
    spdlog::set_default_logger(logger);
  }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  ~CapturedLog() { spdlog::set_default_logger(previous_); }

  std::vector<std::string> At(spdlog::level::level_enum level) const {
    std::vector<std::string> out;
    for (const auto& msg : sink_->last_raw()) {
      if (msg.level == level) out.emplace_back(msg.payload.begin(), msg.payload.end());
    }
    return out;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST(SerialByteSourceOptions, DefaultsAreDocumentedValuesAndEveryViolationIsListed) {
  SerialByteSourceOptions options;
  EXPECT_EQ(options.port.baud_rate, 921600u);
  EXPECT_TRUE(options.port.exclusive);
  EXPECT_EQ(options.initial_backoff, 100ms);
  EXPECT_EQ(options.max_backoff, 5s);
  EXPECT_DOUBLE_EQ(options.backoff_factor, 2.0);
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));  // no device path yet
  EXPECT_EQ(why, "device_path is empty");
  options.device_path = "/dev/ttyUSB0";
  EXPECT_TRUE(options.IsValid(&why));
  EXPECT_EQ(why, "");

  options.port.baud_rate = 12345;
  options.initial_backoff = 0ms;
  options.backoff_factor = 0.5;
  options.read_buffer_bytes = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("baud rate 12345"));
  EXPECT_THAT(why, HasSubstr("initial_backoff must be > 0"));
  EXPECT_THAT(why, HasSubstr("backoff_factor must be >= 1"));
  EXPECT_THAT(why, HasSubstr("read_buffer_bytes must be > 0"));

  Received received;
  Result<std::unique_ptr<SerialByteSource>> source =
      SerialByteSource::Create(options, received.Sink());
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(source.error().message, HasSubstr("initial_backoff"));
}

TEST(SerialByteSource, DeliversRandomPayloadExactlyAndInOrderAt921600) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Received received;
  auto source = MakeSource(FastOptions(pty.slave_path()), received);
  ASSERT_NE(source, nullptr);
  ASSERT_EQ(source->Poll(1s), SourceEvent::kConnected);

  std::mt19937 rng(20250314);
  const std::vector<std::uint8_t> payload = testing::RandomBytes(384 * 1024, rng);
  const Timestamp before = platform::MonotonicNow();
  const bool complete = SendWhilePolling(*source, received, pty.master(), payload, 4096, 7);
  const Timestamp after = platform::MonotonicNow();
  ASSERT_TRUE(complete) << "received " << received.bytes.size() << " of " << payload.size();
  ASSERT_EQ(received.bytes.size(), payload.size());
  EXPECT_TRUE(received.bytes == payload) << "bytes differ";

  ASSERT_FALSE(received.chunks.empty());
  for (std::size_t i = 1; i < received.chunks.size(); ++i) {
    ASSERT_LE(received.chunks[i - 1].arrival, received.chunks[i].arrival) << "chunk " << i;
  }
  // Stamps come from CLOCK_MONOTONIC: they lie between the test's own readings of it.
  EXPECT_GE(received.chunks.front().arrival, before);
  EXPECT_LE(received.chunks.back().arrival, after);

  const SerialByteSourceStats stats = source->stats();
  EXPECT_EQ(stats.bytes, payload.size());
  EXPECT_EQ(stats.chunks, received.chunks.size());
  EXPECT_EQ(stats.disconnects, 0u);
  EXPECT_EQ(stats.reconnects, 0u);
  EXPECT_EQ(stats.open_failures, 0u);
  EXPECT_TRUE(stats.connected);
  std::cout << "[ info     ] " << payload.size() << " bytes in " << stats.chunks << " chunks, "
            << ToSeconds(after - before) << " s\n";
}

TEST(SerialByteSource, StampsEachChunkWithTheInjectedClockBeforeReading) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Received received;
  std::int64_t ticks = 0;
  auto source = MakeSource(FastOptions(pty.slave_path()), received,
                           [&ticks] { return Timestamp(1'000'000'000 + 1000 * ++ticks); });
  ASSERT_NE(source, nullptr);
  ASSERT_EQ(source->Poll(1s), SourceEvent::kConnected);
  for (int i = 0; i < 3; ++i) {
    const std::uint8_t bytes[] = {static_cast<std::uint8_t>(i), 0x02, 0x01};
    ASSERT_EQ(::write(pty.master(), bytes, sizeof(bytes)), 3);
    ASSERT_TRUE(PollUntilBytes(*source, received, 3 * static_cast<std::size_t>(i + 1)));
  }
  // One clock reading per delivered chunk, in order.
  ASSERT_EQ(received.chunks.size(), static_cast<std::size_t>(ticks));
  for (std::size_t i = 0; i < received.chunks.size(); ++i) {
    EXPECT_EQ(received.chunks[i].arrival.ns(), 1'000'000'000 + 1000 * static_cast<int>(i + 1));
  }
}

TEST(SerialByteSource, TimeoutReturnsWithoutData) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Received received;
  auto source = MakeSource(FastOptions(pty.slave_path()), received);
  ASSERT_NE(source, nullptr);
  ASSERT_EQ(source->Poll(1s), SourceEvent::kConnected);
  const auto start = SteadyClock::now();
  EXPECT_EQ(source->Poll(50ms), SourceEvent::kTimeout);
  const auto elapsed = SteadyClock::now() - start;
  EXPECT_GE(elapsed, 50ms);
  EXPECT_LT(elapsed, 2s);
  EXPECT_TRUE(received.chunks.empty());
  EXPECT_EQ(source->Poll(0ms), SourceEvent::kTimeout);
  EXPECT_TRUE(source->stats().connected);
}

TEST(SerialByteSource, WaitsForAMissingDeviceWithGrowingBackoff) {
  TempFolder dir;
  const auto link = dir.path() / "radar";
  Received received;
  SerialByteSourceOptions options = FastOptions(link.string());
  options.initial_backoff = 10ms;
  options.max_backoff = 40ms;
  auto source = MakeSource(options, received);
  ASSERT_NE(source, nullptr);

  // Record, for each failed attempt, the interval of time in which it must have happened.
  struct Window {
    SteadyClock::time_point earliest, latest;
  };
  std::vector<Window> attempts;
  const auto give_up = SteadyClock::now() + 10s;
  while (attempts.size() < 6 && SteadyClock::now() < give_up) {
    const auto before = SteadyClock::now();
    const std::uint64_t failures = source->stats().open_failures;
    ASSERT_EQ(source->Poll(2ms), SourceEvent::kTimeout);
    if (source->stats().open_failures > failures) attempts.push_back({before, SteadyClock::now()});
  }
  ASSERT_EQ(attempts.size(), 6u);
  ASSERT_TRUE(source->last_error().has_value());
  EXPECT_EQ(source->last_error()->code, ErrorCode::kNotFound);
  EXPECT_THAT(source->last_error()->message, HasSubstr(link.string()));

  // Delays 10, 20, 40, 40, 40 ms: never shorter; longer only by scheduling (bound generously).
  const Duration expected[] = {10ms, 20ms, 40ms, 40ms, 40ms};
  for (std::size_t k = 1; k < attempts.size(); ++k) {
    EXPECT_GE(attempts[k].latest - attempts[k - 1].earliest, expected[k - 1]) << "attempt " << k;
    EXPECT_LE(attempts[k].earliest - attempts[k - 1].latest, expected[k - 1] + 500ms)
        << "attempt " << k;
  }

  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  ASSERT_TRUE(testing::PointSymlink(link, pty.slave_path()));
  ASSERT_TRUE(PollUntil(*source, SourceEvent::kConnected));
  const SerialByteSourceStats stats = source->stats();
  EXPECT_TRUE(stats.connected);
  EXPECT_EQ(stats.reconnects, 0u);  // a first open is not a reconnect
  EXPECT_EQ(stats.disconnects, 0u);
  EXPECT_GE(stats.open_failures, 6u);
  EXPECT_FALSE(source->last_error().has_value());
}

TEST(SerialByteSource, ReconnectsWhenTheDeviceVanishesAndReturns) {
  CapturedLog log;
  TempFolder dir;
  const auto link = dir.path() / "ttyRadar";
  auto first = std::make_unique<PseudoTerminal>();
  ASSERT_TRUE(first->ok());
  ASSERT_TRUE(testing::PointSymlink(link, first->slave_path()));

  Received received;
  auto source = MakeSource(FastOptions(link.string()), received);
  ASSERT_NE(source, nullptr);
  ASSERT_EQ(source->Poll(1s), SourceEvent::kConnected);

  std::mt19937 rng(42);
  const std::vector<std::uint8_t> before_loss = testing::RandomBytes(20000, rng);
  ASSERT_TRUE(SendWhilePolling(*source, received, first->master(), before_loss, 1000, 1));

  // Unplug: the master goes away (the slave reports EIO/POLLHUP) and so does the udev symlink.
  first->CloseMaster();
  first->CloseSlave();
  std::filesystem::remove(link);
  ASSERT_TRUE(PollUntil(*source, SourceEvent::kDisconnected));
  EXPECT_EQ(source->stats().disconnects, 1u);
  EXPECT_FALSE(source->stats().connected);
  ASSERT_TRUE(source->last_error().has_value());
  EXPECT_EQ(source->last_error()->code, ErrorCode::kIoError);
  EXPECT_THAT(source->last_error()->message, HasSubstr(link.string()));
  std::cout << "[ info     ] loss seen as: " << source->last_error()->message << "\n";

  // While unplugged: attempts fail and are counted, nothing is delivered.
  const auto unplugged_until = SteadyClock::now() + 150ms;
  for (int pass = 0; pass < 1000 && SteadyClock::now() < unplugged_until; ++pass) {
    ASSERT_EQ(source->Poll(10ms), SourceEvent::kTimeout);
  }
  // 150 ms at 5, 10, 20, 20, ... ms of backoff: at least 3 attempts even on a slow host.
  EXPECT_GE(source->stats().open_failures, 3u);
  EXPECT_EQ(source->stats().reconnects, 0u);
  EXPECT_EQ(received.bytes.size(), before_loss.size());

  // Replug: a new terminal behind the same symlink.
  PseudoTerminal second;
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(testing::PointSymlink(link, second.slave_path()));
  ASSERT_TRUE(PollUntil(*source, SourceEvent::kConnected));
  EXPECT_EQ(source->stats().reconnects, 1u);
  EXPECT_TRUE(source->stats().connected);

  const std::vector<std::uint8_t> after_return = testing::RandomBytes(30000, rng);
  ASSERT_TRUE(SendWhilePolling(*source, received, second.master(), after_return, 1000, 2));
  std::vector<std::uint8_t> expected = before_loss;
  expected.insert(expected.end(), after_return.begin(), after_return.end());
  EXPECT_TRUE(received.bytes == expected);
  EXPECT_EQ(source->stats().disconnects, 1u);

  // One warning for the whole outage, however many attempts failed; one line for the return.
  const std::vector<std::string> warnings = log.At(spdlog::level::warn);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("lost"));
  EXPECT_THAT(warnings[0], HasSubstr(link.string()));
  std::size_t reconnect_lines = 0;
  for (const std::string& line : log.At(spdlog::level::info)) {
    reconnect_lines += line.find("reconnected") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(reconnect_lines, 1u);
  EXPECT_EQ(log.At(spdlog::level::debug).size(), source->stats().open_failures);
}

TEST(SerialByteSource, FollowsASymlinkRepointedWhileTheOldDeviceIsQuiet) {
  TempFolder dir;
  const auto link = dir.path() / "ttyRadar";
  PseudoTerminal old_device;
  PseudoTerminal new_device;
  ASSERT_TRUE(old_device.ok() && new_device.ok());
  ASSERT_TRUE(testing::PointSymlink(link, old_device.slave_path()));
  Received received;
  auto source = MakeSource(FastOptions(link.string()), received);
  ASSERT_NE(source, nullptr);
  ASSERT_EQ(source->Poll(1s), SourceEvent::kConnected);

  ASSERT_TRUE(testing::PointSymlink(link, new_device.slave_path()));
  EXPECT_EQ(source->Poll(20ms), SourceEvent::kDisconnected);  // noticed on the idle timeout
  ASSERT_TRUE(PollUntil(*source, SourceEvent::kConnected));
  const std::uint8_t bytes[] = {0x02, 0x01, 0x04, 0x03, 0x06, 0x05, 0x08, 0x07};
  ASSERT_EQ(::write(new_device.master(), bytes, sizeof(bytes)), 8);
  ASSERT_TRUE(PollUntilBytes(*source, received, sizeof(bytes)));
  EXPECT_EQ(received.bytes, std::vector<std::uint8_t>(std::begin(bytes), std::end(bytes)));
  EXPECT_EQ(source->stats().disconnects, 1u);
  EXPECT_EQ(source->stats().reconnects, 1u);
}

// Runs `body` on a thread and waits for it at most `limit`. If it did not finish, the thread is
// detached (the process ends it) so that a broken stop fails the test instead of hanging it.
bool FinishesWithin(std::function<void()> body, Duration limit) {
  auto done = std::make_shared<std::promise<void>>();
  std::future<void> finished = done->get_future();
  std::thread worker([body = std::move(body), done] {
    body();
    done->set_value();
  });
  if (finished.wait_for(limit) == std::future_status::ready) {
    worker.join();
    return true;
  }
  worker.detach();
  return false;
}

TEST(SerialByteSource, StopWakesABlockedPollImmediately) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Received received;
  auto source = MakeSource(FastOptions(pty.slave_path()), received);
  ASSERT_NE(source, nullptr);
  ASSERT_EQ(source->Poll(1s), SourceEvent::kConnected);

  std::promise<SourceEvent> result;
  std::future<SourceEvent> event = result.get_future();
  SteadyClock::time_point stop_requested;
  // A single Poll with a 5 s timeout: without a working stop it returns kTimeout after 5 s.
  std::thread poller([&] { result.set_value(source->Poll(5s)); });
  std::this_thread::sleep_for(50ms);  // let it block in ppoll
  stop_requested = SteadyClock::now();
  source->RequestStop();
  ASSERT_EQ(event.wait_for(10s), std::future_status::ready);
  const auto woke = SteadyClock::now() - stop_requested;
  poller.join();
  EXPECT_EQ(event.get(), SourceEvent::kStopped);
  EXPECT_LT(woke, 500ms);  // microseconds in practice; generous for a loaded host
  EXPECT_EQ(source->Poll(5s), SourceEvent::kStopped);  // latched
}

TEST(SerialByteSource, StopWakesRunDuringBackoff) {
  TempFolder dir;
  Received received;
  SerialByteSourceOptions options = FastOptions((dir.path() / "absent").string());
  options.initial_backoff = 30s;  // the first failed open leaves Run() in a 30 s backoff sleep
  options.max_backoff = 30s;
  auto source = MakeSource(options, received);
  ASSERT_NE(source, nullptr);
  SerialByteSource* raw = source.get();
  const bool finished = FinishesWithin(
      [raw] {
        std::thread stopper([raw] {
          std::this_thread::sleep_for(50ms);
          raw->RequestStop();
        });
        raw->Run(10s);
        stopper.join();
      },
      5s);
  if (!finished) {
    (void)source.release();  // still in use by the detached thread
    FAIL() << "Run() did not return after RequestStop()";
  }
  EXPECT_EQ(source->stats().open_failures, 1u);
  EXPECT_FALSE(source->stats().connected);
}

}  // namespace
}  // namespace radcal::serial
