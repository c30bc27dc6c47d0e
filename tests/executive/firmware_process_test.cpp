// `agi firmware` as a host meets it: the real binary as a child process on a pseudo-terminal, this test in the
// serial bridge's place (protocol library only) and in the mocap receiver's (UDP on 127.0.0.1). Every test owns its
// processes and files: a private temporary folder, the child stopped and the folder removed at the end.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "firmware/protocol/container.hpp"
#include "firmware/protocol/frame_decoder.hpp"
#include "firmware/protocol/messages.hpp"
#include "hardware/serial_port.hpp"
#include "modules/bridges/mocap_packet.hpp"
#include "rt_tools/child_process.hpp"

namespace agi {
namespace {

namespace pr = firmware::protocol;
using Clock = std::chrono::steady_clock;

std::string repo(const std::string& relative) {
  const char* root = std::getenv("AGI_SOURCE_DIR");
  return std::string(root != nullptr ? root : AGI_SOURCE_DIR_DEFAULT) + "/" + relative;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// A UDP receiver on 127.0.0.1 at a free port.
struct MocapReceiver {
  int fd{-1};
  int port{0};
  MocapReceiver() {
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      socklen_t n = sizeof a;
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
      port = ntohs(a.sin_port);
    }
  }
  ~MocapReceiver() { ::close(fd); }
};

std::vector<std::uint8_t> frameOf(const pr::Message& m) {
  std::array<std::uint8_t, pr::kMaxFrameSize> buf{};
  const pr::ContainerResult r = pr::write_frame(pr::make_container(m), buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.size)};
}

TEST(FirmwareProcess, HostArmsOverThePtyGetsFeedbackAt500HzAndMocapAndTheVehicleLiftsOff) {
  rt::TempDir dir("agi_firmware_test");
  ASSERT_TRUE(dir.error().empty()) << dir.error();
  MocapReceiver mocap;
  ASSERT_GT(mocap.port, 0);
  const std::string tty = dir.file("tty");
  rt::ChildProcess child;
  std::string error;
  ASSERT_TRUE(child.start({AGI_BINARY, "firmware", repo("configs/vehicles/firmware.yaml"), "--pty", tty,
                           "--mocap-port", std::to_string(mocap.port), "--duration", "30", "--quiet"},
                          dir.file("out.txt"), dir.file("err.txt"), error))
      << error;
  const auto t_start = Clock::now();
  while (!exists(tty) && seconds(Clock::now() - t_start) < 20.0 && child.running())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(exists(tty)) << slurp(dir.file("err.txt"));

  const int fd = ::open(tty.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(hardware::makeRaw(fd), "");

  const float hover = 0.75F * 9.81F / 4.0F;
  pr::FrameDecoder decoder;
  std::array<pr::Container, 16> out{};
  std::size_t feedback_total = 0;
  std::size_t feedback_in_window = 0;
  std::size_t mocap_in_window = 0;
  std::size_t mocap_total = 0;
  bool saw_thrust_mode = false;
  bool saw_armed_mode = false;
  double max_truth_z = -1.0;
  double max_measured_z = -1.0;
  double truth_lead_min = 1e9;   // [s] truth_t - t_vehicle: the truth is the sending moment's, the pose is older
  double truth_lead_max = -1e9;
  std::uint64_t last_seq = 0;
  bool seq_increasing = true;
  const auto t0 = Clock::now();
  auto next_send = t0;
  for (;;) {
    const double t = seconds(Clock::now() - t0);
    if (t > 4.0) break;
    if (Clock::now() >= next_send) {  // the host's command stream at 100 Hz
      next_send += std::chrono::milliseconds(10);
      std::vector<std::uint8_t> f;
      if (t < 0.3) f = frameOf(pr::make_off_message(0));
      else if (t < 0.6) f = frameOf(pr::make_opaque_message(pr::Mode::kArm, 0, {}));
      else f = frameOf(pr::make_rotor_message(pr::Mode::kRotorThrust, 0, {{1.3F * hover, 1.3F * hover, 1.3F * hover,
                                                                           1.3F * hover}}));
      ASSERT_EQ(::write(fd, f.data(), f.size()), static_cast<ssize_t>(f.size()));
    }
    std::array<std::uint8_t, 4096> rx{};
    const ssize_t n = ::read(fd, rx.data(), rx.size());
    if (n > 0) {
      std::span<const std::uint8_t> rest(rx.data(), static_cast<std::size_t>(n));
      while (!rest.empty()) {
        const pr::FeedResult r = decoder.feed(rest, out);
        for (std::size_t c = 0; c < r.containers_written; ++c) {
          for (std::size_t m = 0; m < out[c].count; ++m) {
            const pr::Message& msg = out[c].messages[m];
            if (msg.mode != pr::Mode::kFeedback) continue;
            ++feedback_total;
            if (t >= 1.0 && t < 3.0) ++feedback_in_window;
            saw_armed_mode |= msg.payload.feedback.control_mode == static_cast<std::uint8_t>(pr::Mode::kArm);
            saw_thrust_mode |= msg.payload.feedback.control_mode == static_cast<std::uint8_t>(pr::Mode::kRotorThrust);
          }
        }
        rest = rest.subspan(r.bytes_consumed);
      }
    }
    std::array<std::uint8_t, 512> dgram{};
    for (;;) {
      const ssize_t k = ::recv(mocap.fd, dgram.data(), dgram.size(), 0);
      if (k <= 0) break;
      bridges::MocapPacket p;
      ASSERT_EQ(bridges::decode_mocap_packet(std::span<const std::uint8_t>(dgram.data(), static_cast<std::size_t>(k)), p),
                bridges::MocapDecodeStatus::kOk);
      ++mocap_total;
      if (t >= 1.0 && t < 3.0) ++mocap_in_window;
      if (mocap_total > 1 && p.sequence <= last_seq) seq_increasing = false;
      last_seq = p.sequence;
      max_truth_z = std::max(max_truth_z, p.truth_p[2]);
      truth_lead_min = std::min(truth_lead_min, p.truth_t - p.t_vehicle);
      truth_lead_max = std::max(truth_lead_max, p.truth_t - p.t_vehicle);
      if (p.measured_valid()) max_measured_z = std::max(max_measured_z, p.measured_p[2]);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ::close(fd);
  child.terminate(5.0);
  const std::string stdout_text = slurp(dir.file("out.txt"));
  std::printf("host saw %zu feedback (%zu in 2 s), %zu mocap (%zu in 2 s), max z truth %.2f m measured %.2f m\n%s",
              feedback_total, feedback_in_window, mocap_total, mocap_in_window, max_truth_z, max_measured_z,
              stdout_text.c_str());
  EXPECT_EQ(child.exitCode(), 0) << child.exitDescription() << slurp(dir.file("err.txt"));
  // 500 Hz and 400 Hz of the vehicle's clock, counted in 2 s of the host's: a loaded machine can make the vehicle
  // process fall behind its timeline (it re-anchors after 50 ms), hence the lower margin.
  EXPECT_GT(feedback_in_window, 700U);
  EXPECT_LT(feedback_in_window, 1100U);
  EXPECT_GT(mocap_in_window, 560U);
  EXPECT_LT(mocap_in_window, 880U);
  EXPECT_TRUE(saw_armed_mode);
  EXPECT_TRUE(saw_thrust_mode);
  EXPECT_TRUE(seq_increasing);
  EXPECT_GT(max_truth_z, 0.5);  // 1.3 x hover thrust for 3.4 s: it lifts off
  EXPECT_GT(max_measured_z, 0.5);
  EXPECT_NEAR(truth_lead_min, 0.005, 1.5e-3) << "the pose is measured the mocap latency (5 ms) before it is sent";
  EXPECT_NEAR(truth_lead_max, 0.005, 1.5e-3);
  EXPECT_EQ(decoder.counters().frames_rejected(), 0U);
  EXPECT_NE(stdout_text.find("link load"), std::string::npos);
  EXPECT_FALSE(exists(tty));  // the link is removed at exit
}

TEST(FirmwareProcess, ConfigurationErrorNamesFileAndKey) {
  rt::TempDir dir("agi_firmware_test");
  const std::string cfg = dir.file("bad.yaml");
  std::ofstream(cfg) << "quadrotor: " << repo("hardware/quads/kingfisher.yaml")
                     << "\nsimulator: " << repo("configs/common/simulator_firmware.yaml") << "\nlink: {baud: -5}\n";
  rt::ChildProcess child;
  std::string error;
  ASSERT_TRUE(child.start({AGI_BINARY, "firmware", cfg, "--pty", dir.file("tty")}, dir.file("out.txt"),
                          dir.file("err.txt"), error));
  ASSERT_TRUE(child.waitFor(20.0));
  EXPECT_EQ(child.exitCode(), 2);
  const std::string err = slurp(dir.file("err.txt"));
  EXPECT_NE(err.find("bad.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("link.baud"), std::string::npos) << err;
  EXPECT_FALSE(exists(dir.file("tty")));
}

TEST(FirmwareProcess, HelpListsTheOptions) {
  rt::TempDir dir("agi_firmware_test");
  rt::ChildProcess child;
  std::string error;
  ASSERT_TRUE(child.start({AGI_BINARY, "firmware", "--help"}, dir.file("out.txt"), dir.file("err.txt"), error));
  ASSERT_TRUE(child.waitFor(20.0));
  EXPECT_EQ(child.exitCode(), 0);
  const std::string out = slurp(dir.file("out.txt"));
  for (const char* opt : {"--pty", "--serial", "--baud", "--mocap-port", "--duration"})
    EXPECT_NE(out.find(opt), std::string::npos) << opt << "\n" << out;
}

}  // namespace
}  // namespace agi
