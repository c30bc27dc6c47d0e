#pragma once
// The line end of a vehicle process (`agi firmware`, `agi betaflight`): a pseudo-terminal whose slave a symbolic
// link at PATH names (the host opens PATH as if it were /dev/ttyUSB0), or a real port.
//
// Why one class: both processes must create the pty the same way (both ends raw, the slave kept open so the master
// never reads EIO before the host connects) and remove their link at exit, also after an error.
#include <string>

namespace agi {

class VehiclePort {
 public:
  VehiclePort() = default;
  ~VehiclePort() { close(); }
  VehiclePort(const VehiclePort&) = delete;
  VehiclePort& operator=(const VehiclePort&) = delete;

  /// A pty pair, `link` a symbolic link to its slave. Empty string on success, else what failed.
  std::string openPty(const std::string& link);
  /// `device` raw, non-blocking, through `open` (e.g. hardware::openSerialPort at the line's baud, or the SBUS
  /// port set-up): it returns the fd or -1 with the error in `error`.
  template <typename Open>
  std::string openDevice(const std::string& device, Open&& open) {
    std::string error;
    fd_ = open(device, error);
    device_ = device;
    return fd_ >= 0 ? std::string() : error;
  }

  /// The fd this process reads and writes (the pty's master or the device), -1 before open.
  int fd() const { return fd_; }
  /// "pty PATH -> /dev/pts/N" or "serial DEVICE".
  std::string describe() const;
  /// Removes the link (if it still points at our slave) and closes every fd. Idempotent.
  void close();

 private:
  int fd_{-1};
  int slave_{-1};
  std::string link_;
  std::string slave_path_;
  std::string device_;
};

}  // namespace agi
