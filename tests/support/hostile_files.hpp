#pragma once
// Files no reader should read whole: a FIFO (its reader blocks until someone writes), a directory, a character
// device that never ends (/dev/zero), and a sparse file of any size (no disk used, so a test can hand a reader
// a file just over its limit cheaply). Made in a fresh folder, removed with the object.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace agi::test {

class HostileFiles {
 public:
  HostileFiles() {
    std::string templ = (std::filesystem::temp_directory_path() / "agi-hostile-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = templ;
  }
  ~HostileFiles() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  HostileFiles(const HostileFiles&) = delete;
  HostileFiles& operator=(const HostileFiles&) = delete;

  std::string dir() const { return dir_; }
  static std::string endless() { return "/dev/zero"; }
  std::string fifo() const {
    const std::string p = dir_ + "/pipe.yaml";
    if (!std::filesystem::exists(p) && ::mkfifo(p.c_str(), 0600) != 0) throw std::runtime_error("mkfifo failed");
    return p;
  }
  std::string directory() const {
    const std::string p = dir_ + "/folder.yaml";
    std::filesystem::create_directories(p);
    return p;
  }
  /// A file of `bytes` bytes without writing them (holes read as zeros).
  std::string sparse(std::uint64_t bytes, const std::string& name = "huge.yaml") const {
    const std::string p = dir_ + "/" + name;
    const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0 || ::ftruncate(fd, static_cast<off_t>(bytes)) != 0) throw std::runtime_error("ftruncate failed");
    ::close(fd);
    return p;
  }
  std::string text(const std::string& name, const std::string& content) const {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::string dir_;
};

}  // namespace agi::test
