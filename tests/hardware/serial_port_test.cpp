// hardware/serial_port on a pseudo-terminal pair (no hardware): raw both ways (every byte value crosses as it is,
// control characters included), no flow control, 8N2 when asked, any baud, and errors that name the device.
#include "hardware/serial_port.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace agi::hardware {
namespace {

// Reads from `fd` until `n` bytes arrived or 1 s passed (the fds are non-blocking).
std::vector<std::uint8_t> readN(int fd, std::size_t n) {
  std::vector<std::uint8_t> got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  std::array<std::uint8_t, 512> buf{};
  while (got.size() < n && std::chrono::steady_clock::now() < until) {
    const ssize_t k = ::read(fd, buf.data(), buf.size());
    if (k > 0) {
      got.insert(got.end(), buf.begin(), buf.begin() + k);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return got;
}

TEST(SerialPort, APtyPairCarriesEveryByteValueUnchangedBothWays) {
  PtyPair pty = openPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error;
  EXPECT_EQ(pty.slave_path.rfind("/dev/pts/", 0), 0U) << pty.slave_path;
  // 0x03 (^C), 0x0A/0x0D (newline, CR), 0x11/0x13 (XON/XOFF), 0x7C (the protocol's delimiter): a line discipline
  // or software flow control would eat or translate some of them.
  std::vector<std::uint8_t> all(256);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(::write(pty.master, all.data(), all.size()), static_cast<ssize_t>(all.size()));
  EXPECT_EQ(readN(pty.slave, all.size()), all);
  ASSERT_EQ(::write(pty.slave, all.data(), all.size()), static_cast<ssize_t>(all.size()));
  EXPECT_EQ(readN(pty.master, all.size()), all);
  closeFd(pty.master);
  closeFd(pty.slave);
  EXPECT_EQ(pty.master, -1);
}

TEST(SerialPort, OpenedByPathItIsRawNonBlockingWithoutFlowControlAnd8N2) {
  PtyPair pty = openPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error;
  const PortResult port = openSerialPort(pty.slave_path, 1000000, 2);
  ASSERT_TRUE(port.ok()) << port.error;
  termios t{};
  ASSERT_EQ(tcgetattr(port.fd, &t), 0);
  EXPECT_NE(t.c_cflag & CSTOPB, 0U) << "2 stop bits";
  EXPECT_EQ(t.c_cflag & CRTSCTS, 0U) << "no RTS/CTS";
  EXPECT_EQ(t.c_iflag & (IXON | IXOFF | IXANY), 0U) << "no XON/XOFF";
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG), 0U) << "no line discipline";
  EXPECT_EQ(t.c_cflag & PARENB, 0U);
  EXPECT_EQ(t.c_cc[VMIN], 0);
  EXPECT_EQ(t.c_cc[VTIME], 0);
  std::array<std::uint8_t, 16> buf{};
  EXPECT_NE(::fcntl(port.fd, F_GETFL) & O_NONBLOCK, 0);
  // Nothing there: read() returns at once (0 with VMIN = VTIME = 0, or EAGAIN), it never waits for a byte.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_LE(::read(port.fd, buf.data(), buf.size()), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(50));
  EXPECT_EQ(makeRaw(port.fd, 1), "");
  ASSERT_EQ(tcgetattr(port.fd, &t), 0);
  EXPECT_EQ(t.c_cflag & CSTOPB, 0U) << "1 stop bit when asked";
  int fd = port.fd;
  closeFd(fd);
  closeFd(pty.master);
  closeFd(pty.slave);
}

TEST(SerialPort, ABadDeviceOrBaudIsAnErrorNamingIt) {
  const PortResult missing = openSerialPort("/nonexistent/ttyAGI0", 1000000);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.error.find("/nonexistent/ttyAGI0"), std::string::npos) << missing.error;
  const PortResult zero = openSerialPort("/dev/null", 0);
  EXPECT_FALSE(zero.ok());
  EXPECT_NE(zero.error.find("baud"), std::string::npos) << zero.error;
}

}  // namespace
}  // namespace agi::hardware
