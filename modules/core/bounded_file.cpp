#include "modules/core/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace agi {
namespace {

std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string humanLimit(std::uint64_t limit) {
  if (limit >= (std::uint64_t{1} << 30) && limit % (std::uint64_t{1} << 30) == 0)
    return std::to_string(limit >> 30) + " GiB";
  if (limit >= (std::uint64_t{1} << 20) && limit % (std::uint64_t{1} << 20) == 0)
    return std::to_string(limit >> 20) + " MiB";
  return std::to_string(limit) + " bytes";
}

[[noreturn]] void tooLarge(const std::string& path, const std::string& what, const std::string& size,
                           std::uint64_t limit) {
  throw FileReadError(path + ": " + what + " has " + size + " bytes: expected at most " + std::to_string(limit) +
                      " bytes (" + humanLimit(limit) + ")");
}

// Closes the descriptor on every way out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string readBoundedFile(const std::string& path, std::uint64_t limit, const std::string& what) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer before fstat could refuse it.
  const Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (f.fd < 0) throw FileReadError(path + ": cannot open " + what + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) throw FileReadError(path + ": cannot stat " + what + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw FileReadError(path + ": " + what + " is " + kindOf(st.st_mode) + ": expected a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > limit) tooLarge(path, what, std::to_string(st.st_size), limit);
  std::string out;
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t have = 0;
  for (;;) {
    // Past the size stat reported, read in small steps: the file may have grown, or report 0 (/proc).
    if (have == out.size()) {
      if (out.size() > limit) tooLarge(path, what, "more than " + std::to_string(limit), limit);
      out.resize(out.size() + 4096);
    }
    const ssize_t n = ::read(f.fd, out.data() + have, out.size() - have);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw FileReadError(path + ": reading " + what + " failed: " + std::strerror(errno));
    }
    if (n == 0) break;
    have += static_cast<std::size_t>(n);
  }
  if (have > limit) tooLarge(path, what, "more than " + std::to_string(limit), limit);
  out.resize(have);
  return out;
}

bool stripUtf8Bom(std::string& line) {
  if (line.rfind("\xEF\xBB\xBF", 0) != 0) return false;
  line.erase(0, 3);
  return true;
}

}  // namespace agi
