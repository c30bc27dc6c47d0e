#pragma once
// Serial ports of the vehicle link: a real UART opened raw at any baud rate, and a pseudo-terminal pair that
// stands in for one (the `agi firmware --pty` vehicle process holds the master, the host opens the slave as if
// it were /dev/ttyUSB0).
//
// Raw mode: no line discipline (cfmakeraw: 8 data bits, no parity, no echo, no CR/LF translation, no signals),
// no flow control (neither RTS/CTS nor XON/XOFF), CLOCAL | CREAD, 2 stop bits when asked (the link's 8N2: 11 bit times a byte with the start bit), VMIN = 0,
// VTIME = 0, and O_NONBLOCK: read() returns what is there (or EAGAIN), write() what fits. Standard rates go
// through cfsetspeed; any other rate (1000000 included where B1000000 is missing, 2000000, ...) through termios2
// with BOTHER (Linux), in its own translation unit because <asm/termbits.h> clashes with <termios.h>.
// Set-up functions: allocate freely; errors are returned as values with the errno text, never thrown.
#include <string>

namespace agi::hardware {

struct PortResult {
  int fd{-1};          ///< -1 on error
  std::string error;   ///< what failed and why (empty on success)
  bool ok() const { return fd >= 0; }
};

struct PtyPair {
  int master{-1};
  int slave{-1};            ///< kept open by the owner so the master never reads EIO when no host is connected
  std::string slave_path;   ///< /dev/pts/N
  std::string error;
  bool ok() const { return master >= 0 && slave >= 0; }
};

/// Opens `device` raw, non-blocking, at `baud` [bit/s] with 1 or 2 stop bits.
PortResult openSerialPort(const std::string& device, int baud, int stop_bits = 2);

/// posix_openpt + grantpt + unlockpt, both ends raw and the master non-blocking.
PtyPair openPtyPair();

/// Raw mode (see above) on an open terminal; empty string on success, else the error.
std::string makeRaw(int fd, int stop_bits = 1);

/// The baud rate on `fd`, standard or not, through termios2 (Linux); empty string on success.
std::string setBaudRate(int fd, int baud);

/// Makes `link` a symbolic link to `target`, replacing an existing symbolic link (never a regular file).
std::string makeSymlink(const std::string& target, const std::string& link);

void closeFd(int& fd);

}  // namespace agi::hardware
