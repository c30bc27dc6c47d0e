#include "ipc/daemon.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace agi::ipc {

DaemonStatus daemonStatus() {
  const std::string path = kRouDiSocketPath;
  struct stat st {};
  if (::lstat(kRouDiSocketPath, &st) != 0) {
    return {false, "no RouDi: " + path + " does not exist"};
  }
  if (!S_ISSOCK(st.st_mode)) {
    return {false, "no RouDi: " + path + " is not a socket"};
  }
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    return {false, "cannot probe " + path + ": socket(): " + why};
  }
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, kRouDiSocketPath, sizeof(addr.sun_path) - 1);
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
  const int err = errno;
  ::close(fd);
  if (rc == 0) return {true, "RouDi answers on " + path};
  if (err == ECONNREFUSED) {
    return {false, "no RouDi: " + path + " is left over from a RouDi that died (connection refused)"};
  }
  const std::string why = std::strerror(err);
  return {false, "no RouDi: connect(" + path + "): " + why};
}

std::string howToStartDaemon() {
  return "start the iceoryx daemon first, in another terminal: `agi roudi --config configs/iceoryx/roudi.toml` "
         "(or run RouDi inside this process with ipc::ScopedRouDi)";
}

}  // namespace agi::ipc
