#include "radcal/serial/serial_port.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <termios.h>

#include <algorithm>
#include <fstream>
#include <numeric>

#include "../support/temp_folder.hpp"
#include "pseudo_terminal.hpp"

namespace radcal::serial {
namespace {

using namespace std::chrono_literals;
using radcal::testing::TempFolder;
using ::testing::HasSubstr;
using testing::PseudoTerminal;

// Reads until `n` bytes arrived, waiting at most 5 s in total (one wait per loop pass).
std::vector<std::uint8_t> ReadExactly(const SerialPort& port, std::size_t n) {
  std::vector<std::uint8_t> out;
  std::vector<std::uint8_t> buffer(4096);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  for (int pass = 0; pass < 100000 && out.size() < n; ++pass) {
    if (std::chrono::steady_clock::now() >= deadline) break;
    Result<WaitResult> waited = port.Wait(100ms, nullptr);
    if (!waited || *waited != WaitResult::kReadable) continue;
    Result<std::size_t> got = port.ReadAvailable(buffer);
    if (!got) break;
    out.insert(out.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(*got));
  }
  return out;
}

TEST(SerialPort, ConfiguresRaw8N1WithoutFlowControlAt921600) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), SerialPortOptions{});
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  EXPECT_EQ(port->baud_rate(), 921600u);
  EXPECT_EQ(port->path(), pty.slave_path());

  // Termios settings belong to the terminal: the test's own slave descriptor sees them.
  termios tio{};
  ASSERT_EQ(::tcgetattr(pty.slave(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B921600));
  EXPECT_EQ(::cfgetospeed(&tio), static_cast<speed_t>(B921600));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_EQ(tio.c_cflag & (CLOCAL | CREAD), static_cast<tcflag_t>(CLOCAL | CREAD));
  EXPECT_EQ(tio.c_iflag & (IXON | IXOFF | IXANY | ICRNL | INLCR | IGNCR | ISTRIP | BRKINT), 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(tio.c_cc[VMIN], 0);
  EXPECT_EQ(tio.c_cc[VTIME], 0);
  int exclusive = 0;
  ASSERT_EQ(::ioctl(pty.slave(), TIOCGEXCL, &exclusive), 0);
  EXPECT_EQ(exclusive, 1);
}

TEST(SerialPort, ExclusiveModeIsOptionalAndClearedOnClose) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  int exclusive = -1;
  {
    Result<SerialPort> port = SerialPort::Open(pty.slave_path(), SerialPortOptions{});
    ASSERT_TRUE(port.ok()) << port.error().ToString();
  }
  // Closed while the test still holds the terminal: the flag must not outlive the port.
  ASSERT_EQ(::ioctl(pty.slave(), TIOCGEXCL, &exclusive), 0);
  EXPECT_EQ(exclusive, 0);

  SerialPortOptions shared;
  shared.exclusive = false;
  shared.baud_rate = 115200;
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), shared);
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  ASSERT_EQ(::ioctl(pty.slave(), TIOCGEXCL, &exclusive), 0);
  EXPECT_EQ(exclusive, 0);
  termios tio{};
  ASSERT_EQ(::tcgetattr(pty.slave(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B115200));
}

TEST(SerialPort, PassesEveryByteValueUnchanged) {
  // XON/XOFF (0x11, 0x13), CR/LF, ^C/^D/^Z, DEL and bytes with bit 8 set are exactly what a cooked
  // terminal would swallow or translate.
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), SerialPortOptions{});
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  std::vector<std::uint8_t> all(512);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(::write(pty.master(), all.data(), all.size()), static_cast<ssize_t>(all.size()));
  EXPECT_EQ(ReadExactly(*port, all.size()), all);
  // Raw mode does not echo: nothing comes back on the master.
  std::uint8_t echo = 0;
  EXPECT_EQ(::read(pty.master(), &echo, 1), -1);
  EXPECT_EQ(errno, EAGAIN);
}

TEST(SerialPort, WaitTimesOutWithoutData) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), SerialPortOptions{});
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  const auto start = std::chrono::steady_clock::now();
  Result<WaitResult> waited = port->Wait(50ms, nullptr);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(waited.ok()) << waited.error().ToString();
  EXPECT_EQ(*waited, WaitResult::kTimeout);
  EXPECT_GE(elapsed, 50ms);
  EXPECT_LT(elapsed, 2s);  // generous: a loaded machine may deschedule the test
  std::vector<std::uint8_t> buffer(64);
  Result<std::size_t> got = port->ReadAvailable(buffer);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(*got, 0u);
}

TEST(SerialPort, RaisedStopEndsWaitAtOnceEvenWithBytesQueued) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), SerialPortOptions{});
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  Result<platform::StopSignal> stop = platform::StopSignal::Create();
  ASSERT_TRUE(stop.ok());
  stop->Raise();
  const std::uint8_t byte = 0xA5;
  ASSERT_EQ(::write(pty.master(), &byte, 1), 1);
  const auto start = std::chrono::steady_clock::now();
  Result<WaitResult> waited = port->Wait(10s, &*stop);
  ASSERT_TRUE(waited.ok());
  EXPECT_EQ(*waited, WaitResult::kStopped);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
}

TEST(SerialPort, UnsupportedBaudRateIsRejectedWithTheRate) {
  EXPECT_TRUE(IsSupportedBaudRate(921600));
  EXPECT_TRUE(IsSupportedBaudRate(115200));
  EXPECT_FALSE(IsSupportedBaudRate(3125000));  // TI's high-speed rate needs termios2/BOTHER
  EXPECT_FALSE(IsSupportedBaudRate(0));
  EXPECT_TRUE(std::is_sorted(SupportedBaudRates().begin(), SupportedBaudRates().end()));

  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  SerialPortOptions options;
  options.baud_rate = 3125000;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("3125000"));
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), options);
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(port.error().message, HasSubstr(pty.slave_path()));
  EXPECT_THAT(port.error().message, HasSubstr("baud rate 3125000 is not a standard termios rate"));
}

TEST(SerialPort, MissingDeviceIsNotFoundWithPathAndErrnoText) {
  TempFolder dir;
  const std::string path = (dir.path() / "ttyUSB9").string();
  Result<SerialPort> port = SerialPort::Open(path, SerialPortOptions{});
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(port.error().message, "'" + path + "': open failed: No such file or directory");
}

TEST(SerialPort, RegularFileIsNotATerminal) {
  TempFolder dir;
  const std::string path = (dir.path() / "capture.bin").string();
  std::ofstream(path) << "not a tty";
  Result<SerialPort> port = SerialPort::Open(path, SerialPortOptions{});
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(port.error().message, "'" + path + "': not a terminal device");
}

TEST(SerialPort, ClosedMasterIsReportedAsHangUp) {
  PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  Result<SerialPort> port = SerialPort::Open(pty.slave_path(), SerialPortOptions{});
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  pty.CloseMaster();
  // The hang-up shows either in the wait (POLLHUP) or in the read right after it (EIO).
  Result<WaitResult> waited = port->Wait(1s, nullptr);
  if (waited.ok()) {
    ASSERT_EQ(*waited, WaitResult::kReadable);
    std::vector<std::uint8_t> buffer(16);
    Result<std::size_t> got = port->ReadAvailable(buffer);
    ASSERT_FALSE(got.ok());
    EXPECT_EQ(got.error().code, ErrorCode::kIoError);
    EXPECT_THAT(got.error().message, HasSubstr(pty.slave_path()));
  } else {
    EXPECT_EQ(waited.error().code, ErrorCode::kIoError);
    EXPECT_THAT(waited.error().message, HasSubstr("'" + pty.slave_path() + "': device hung up"));
  }
}

TEST(SerialPort, NoticesWhenThePathNamesAnotherDevice) {
  TempFolder dir;
  PseudoTerminal first;
  PseudoTerminal second;
  ASSERT_TRUE(first.ok() && second.ok());
  const auto link = dir.path() / "radar";
  ASSERT_TRUE(testing::PointSymlink(link, first.slave_path()));
  Result<SerialPort> port = SerialPort::Open(link.string(), SerialPortOptions{});
  ASSERT_TRUE(port.ok()) << port.error().ToString();
  EXPECT_TRUE(port->CheckPathStillNamesDevice().ok());

  ASSERT_TRUE(testing::PointSymlink(link, second.slave_path()));
  Status moved = port->CheckPathStillNamesDevice();
  ASSERT_FALSE(moved.ok());
  EXPECT_EQ(moved.error().code, ErrorCode::kIoError);
  EXPECT_THAT(moved.error().message, HasSubstr("names another device"));

  std::filesystem::remove(link);
  Status gone = port->CheckPathStillNamesDevice();
  ASSERT_FALSE(gone.ok());
  EXPECT_EQ(gone.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(gone.error().message, "'" + link.string() + "': device path no longer exists");
}

}  // namespace
}  // namespace radcal::serial
