#include "hardware/serial_port.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace agi::hardware {

namespace {
std::string errnoText(const std::string& what) { return what + ": " + std::strerror(errno); }
}  // namespace

std::string makeRaw(int fd, int stop_bits) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return errnoText("tcgetattr");
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  // No flow control of either kind: the flight controller's UART has no RTS/CTS wired, and XON/XOFF bytes are
  // payload in COBS frames (cfmakeraw clears IXON only).
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  if (stop_bits == 2) {
    t.c_cflag |= CSTOPB;
  } else {
    t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB);
  }
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &t) != 0) return errnoText("tcsetattr");
  return {};
}

PortResult openSerialPort(const std::string& device, int baud, int stop_bits) {
  PortResult r;
  if (baud <= 0) {
    r.error = "baud rate must be positive";
    return r;
  }
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    r.error = errnoText("open " + device);
    return r;
  }
  std::string e = makeRaw(fd, stop_bits);
  if (e.empty()) e = setBaudRate(fd, baud);
  if (!e.empty()) {
    ::close(fd);
    r.error = device + ": " + e;
    return r;
  }
  tcflush(fd, TCIOFLUSH);
  r.fd = fd;
  return r;
}

PtyPair openPtyPair() {
  PtyPair p;
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0) {
    p.error = errnoText("posix_openpt");
    return p;
  }
  if (grantpt(master) != 0 || unlockpt(master) != 0) {
    p.error = errnoText("grantpt/unlockpt");
    ::close(master);
    return p;
  }
  char name[128];
  if (ptsname_r(master, name, sizeof name) != 0) {
    p.error = errnoText("ptsname_r");
    ::close(master);
    return p;
  }
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) {
    p.error = errnoText(std::string("open ") + name);
    ::close(master);
    return p;
  }
  std::string e = makeRaw(slave);
  if (e.empty()) e = makeRaw(master);
  const int flags = fcntl(master, F_GETFL);
  if (e.empty() && (flags < 0 || fcntl(master, F_SETFL, flags | O_NONBLOCK) != 0)) e = errnoText("fcntl O_NONBLOCK");
  if (e.empty() && fcntl(master, F_SETFD, FD_CLOEXEC) != 0) e = errnoText("fcntl FD_CLOEXEC");
  if (!e.empty()) {
    p.error = e;
    ::close(slave);
    ::close(master);
    return p;
  }
  p.master = master;
  p.slave = slave;
  p.slave_path = name;
  return p;
}

std::string makeSymlink(const std::string& target, const std::string& link) {
  struct stat st {};
  if (::lstat(link.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) return link + " exists and is not a symbolic link: not replaced";
    if (::unlink(link.c_str()) != 0) return errnoText("unlink " + link);
  }
  if (::symlink(target.c_str(), link.c_str()) != 0) return errnoText("symlink " + link + " -> " + target);
  return {};
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace agi::hardware
