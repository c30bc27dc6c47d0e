#include "executive/processes/vehicle_port.hpp"

#include <unistd.h>

#include "hardware/serial_port.hpp"

namespace agi {

std::string VehiclePort::openPty(const std::string& link) {
  hardware::PtyPair pair = hardware::openPtyPair();
  if (!pair.ok()) return pair.error;
  const std::string e = hardware::makeSymlink(pair.slave_path, link);
  if (!e.empty()) {
    hardware::closeFd(pair.slave);
    hardware::closeFd(pair.master);
    return e;
  }
  fd_ = pair.master;
  slave_ = pair.slave;
  slave_path_ = pair.slave_path;
  link_ = link;
  return {};
}

std::string VehiclePort::describe() const {
  if (!link_.empty()) return "pty " + link_ + " -> " + slave_path_;
  return "serial " + device_;
}

void VehiclePort::close() {
  if (!link_.empty()) {
    char target[256] = {};
    const ssize_t n = ::readlink(link_.c_str(), target, sizeof target - 1);
    if (n > 0 && slave_path_ == std::string(target, static_cast<std::size_t>(n))) ::unlink(link_.c_str());
    link_.clear();
  }
  hardware::closeFd(slave_);
  hardware::closeFd(fd_);
}

}  // namespace agi
