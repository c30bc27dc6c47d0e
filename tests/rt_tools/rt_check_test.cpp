#include "rt_tools/rt_check.hpp"

#include <pthread.h>
#include <sched.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "rt_tools/child_process.hpp"

namespace agi::rt {
namespace {

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

RlimitValue limit(std::uint64_t soft, std::uint64_t hard) {
  RlimitValue r;
  r.known = true;
  r.soft = soft;
  r.hard = hard;
  return r;
}

RlimitValue unlimited() {
  RlimitValue r;
  r.known = true;
  r.soft_unlimited = true;
  r.hard_unlimited = true;
  return r;
}

ProbeResult probe(bool ok, const std::string& detail) {
  ProbeResult p;
  p.tried = true;
  p.ok = ok;
  p.detail = detail;
  return p;
}

// A fake root with sys/, proc/ and boot/ files, as the kernel would show them.
class FakeTree : public ::testing::Test {
 protected:
  void write(const std::string& relative, const std::string& content) {
    const std::filesystem::path p = std::filesystem::path(dir_.path()) / relative;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << content;
  }
  const std::string& root() const { return dir_.path(); }

  // A 4-core RT machine with cores 2-3 isolated and everything set as for production.
  void writeProductionMachine() {
    write("proc/sys/kernel/osrelease", "6.1.0-18-rt-amd64\n");
    write("proc/sys/kernel/version", "#1 SMP PREEMPT_RT Debian 6.1.76-1 (2024-02-01)\n");
    write("proc/sys/kernel/arch", "x86_64\n");
    write("sys/kernel/realtime", "1\n");
    write("sys/devices/system/cpu/online", "0-3\n");
    write("sys/devices/system/cpu/isolated", "2-3\n");
    write("sys/devices/system/cpu/nohz_full", "2-3\n");
    for (int c = 0; c < 4; ++c) {
      std::string path = "sys/devices/system/cpu/cpu";
      path += std::to_string(c);
      path += "/cpufreq/scaling_governor";
      write(path, "performance\n");
    }
    write("proc/self/status", "Name:\tagi\nVmLck:\t       0 kB\nCapEff:\t0000000000000000\n");
  }

  // Live-probe results as a privileged process would find them.
  static void grantProbes(RtCheckReport& r) {
    r.user = "pilot";
    r.rtprio = limit(95, 95);
    r.memlock = unlimited();
    r.sched_fifo = probe(true, "priority 80 on a test thread");
    r.mlockall = probe(true, "locked and released");
    r.cpu_dma_latency = probe(true, "writable");
    r.timer_slack_ns = 50000;
  }

  RtCheckReport evaluateTree(int cpu = -1, bool grant = true) {
    RtCheckReport r;
    r.cpu = cpu;
    readRtFacts(root(), r);
    if (grant) grantProbes(r);
    evaluateRtCheck(r);
    return r;
  }

  static const RtCheckItem& item(const RtCheckReport& r, const std::string& name) {
    for (const RtCheckItem& i : r.items) {
      if (i.name == name) return i;
    }
    static const RtCheckItem none{"<missing>", CheckLevel::kFail, ""};
    ADD_FAILURE() << "no item " << name;
    return none;
  }

  TempDir dir_{"agi_rt_check_test"};
};

TEST(ParseCpuList, ReadsRangesAndSingleCores) {
  EXPECT_EQ(parseCpuList("2-3\n"), (std::vector<int>{2, 3}));
  EXPECT_EQ(parseCpuList("0,2-4,7"), (std::vector<int>{0, 2, 3, 4, 7}));
  EXPECT_EQ(parseCpuList("5"), (std::vector<int>{5}));
}

TEST(ParseCpuList, TreatsEmptyAndNullAsNoCores) {
  EXPECT_EQ(parseCpuList(""), std::vector<int>{});
  EXPECT_EQ(parseCpuList("\n"), std::vector<int>{});
  EXPECT_EQ(parseCpuList("(null)\n"), std::vector<int>{});
}

TEST(ParseCpuList, RejectsMalformedText) {
  EXPECT_FALSE(parseCpuList("abc"));
  EXPECT_FALSE(parseCpuList("3-1"));
  EXPECT_FALSE(parseCpuList("1,,2"));
  EXPECT_FALSE(parseCpuList("1-"));
  EXPECT_FALSE(parseCpuList("-1"));
}

TEST(FormatCpuList, CompactsRuns) {
  EXPECT_EQ(formatCpuList({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
  EXPECT_EQ(formatCpuList({}), "none");
}

TEST(ParseDebugPreempt, TakesTheSelectedMode) {
  EXPECT_EQ(parseDebugPreempt("none voluntary (full) lazy\n"), PreemptModel::kFull);
  EXPECT_EQ(parseDebugPreempt("none (voluntary) full\n"), PreemptModel::kVoluntary);
  EXPECT_EQ(parseDebugPreempt("(none) voluntary full\n"), PreemptModel::kNone);
  EXPECT_EQ(parseDebugPreempt("none voluntary full (lazy)\n"), PreemptModel::kLazy);
  EXPECT_EQ(parseDebugPreempt("garbage here"), PreemptModel::kUnknown);
}

TEST_F(FakeTree, PreemptRtIsDetectedFromSysKernelRealtime) {
  write("sys/kernel/realtime", "1\n");
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT_DYNAMIC", source), PreemptModel::kRt);
  EXPECT_TRUE(has(source, "/sys/kernel/realtime"));
}

TEST_F(FakeTree, PreemptRtIsDetectedFromTheVersionText) {
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT_RT Debian 6.1.76-1", source), PreemptModel::kRt);
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT RT Tue Jan 1", source), PreemptModel::kRt);
}

TEST_F(FakeTree, PlainPreemptIsFullPreemption) {
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT Mon Jan 1 2024", source), PreemptModel::kFull);
  EXPECT_TRUE(has(source, "PREEMPT"));
}

TEST_F(FakeTree, ADynamicKernelTakesItsModeFromDebugfs) {
  write("sys/kernel/debug/sched/preempt", "none (voluntary) full\n");
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT_DYNAMIC", source), PreemptModel::kVoluntary);
  EXPECT_TRUE(has(source, "debug/sched/preempt"));
}

TEST_F(FakeTree, ADynamicKernelTakesItsModeFromTheCommandLine) {
  write("proc/cmdline", "root=/dev/sda1 quiet preempt=full\n");
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT_DYNAMIC", source), PreemptModel::kFull);
  EXPECT_TRUE(has(source, "preempt=full"));
}

TEST_F(FakeTree, ADynamicKernelTakesItsDefaultModeFromTheBootConfig) {
  write("proc/sys/kernel/osrelease", "6.1.0-18-amd64\n");
  write("boot/config-6.1.0-18-amd64", "CONFIG_PREEMPT_BUILD=y\nCONFIG_PREEMPT_VOLUNTARY=y\nCONFIG_PREEMPT_DYNAMIC=y\n");
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT_DYNAMIC", source), PreemptModel::kVoluntary);
  EXPECT_TRUE(has(source, "config-6.1.0-18-amd64"));
}

TEST_F(FakeTree, ADynamicKernelWithoutDebugfsIsUnknownAndSaysHowToFindOut) {
  std::string source;
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP PREEMPT_DYNAMIC", source), PreemptModel::kUnknown);
  EXPECT_TRUE(has(source, "debugfs"));
  EXPECT_EQ(readPreemptModel(root(), "#1 SMP Mon Jan 1", source), PreemptModel::kUnknown);
  EXPECT_TRUE(has(source, "voluntary or none"));
}

TEST_F(FakeTree, ReadsEveryFileFact) {
  writeProductionMachine();
  write("sys/devices/system/cpu/cpu1/cpufreq/scaling_governor", "powersave\n");
  write("proc/self/status", "VmLck:\t      12 kB\nCapEff:\t0000000000804000\n");
  RtCheckReport r;
  readRtFacts(root(), r);
  EXPECT_EQ(r.kernel_release, "6.1.0-18-rt-amd64");
  EXPECT_TRUE(has(r.kernel_version, "PREEMPT_RT"));
  EXPECT_EQ(r.machine, "x86_64");
  EXPECT_EQ(r.preempt, PreemptModel::kRt);
  EXPECT_EQ(r.online_cpus, 4);
  ASSERT_TRUE(r.isolated);
  EXPECT_EQ(*r.isolated, (std::vector<int>{2, 3}));
  ASSERT_TRUE(r.nohz_full);
  EXPECT_EQ(*r.nohz_full, (std::vector<int>{2, 3}));
  ASSERT_EQ(r.governors.size(), 4u);
  EXPECT_EQ(r.governors[0].governor, "performance");
  EXPECT_EQ(r.governors[1].governor, "powersave");
  ASSERT_TRUE(r.cap_sys_nice && r.cap_ipc_lock && r.locked_kb);
  EXPECT_TRUE(*r.cap_sys_nice);  // bit 23
  EXPECT_TRUE(*r.cap_ipc_lock);  // bit 14
  EXPECT_EQ(*r.locked_kb, 12);
}

TEST_F(FakeTree, MissingFilesAreUnknownNotErrors) {
  RtCheckReport r;
  readRtFacts(root(), r);  // an empty tree
  EXPECT_EQ(r.kernel_release, "unknown");
  EXPECT_EQ(r.preempt, PreemptModel::kUnknown);
  EXPECT_EQ(r.online_cpus, 0);
  EXPECT_FALSE(r.isolated);
  EXPECT_FALSE(r.nohz_full);
  EXPECT_TRUE(r.governors.empty());
  EXPECT_FALSE(r.cap_sys_nice);
  EXPECT_FALSE(r.locked_kb);
  evaluateRtCheck(r);  // no probes either
  EXPECT_FALSE(r.ready);
  EXPECT_TRUE(has(item(r, "isolated cores").value, "unknown"));
  EXPECT_TRUE(has(item(r, "nohz_full").value, "unknown"));
  EXPECT_TRUE(has(item(r, "RLIMIT_RTPRIO").value, "unknown"));
  EXPECT_TRUE(has(item(r, "SCHED_FIFO").value, "not probed"));
  EXPECT_TRUE(has(r.verdict, "not ready: "));
  EXPECT_FALSE(r.toText().empty());
}

TEST_F(FakeTree, AGovernorWithoutCpufreqIsUnknown) {
  writeProductionMachine();
  std::filesystem::remove_all(std::filesystem::path(root()) / "sys/devices/system/cpu/cpu0");
  RtCheckReport r;
  readRtFacts(root(), r);
  EXPECT_EQ(r.governors[0].governor, "unknown (no cpufreq)");
}

TEST_F(FakeTree, AProductionMachineIsReady) {
  writeProductionMachine();
  const RtCheckReport r = evaluateTree();
  EXPECT_TRUE(r.ready) << r.toText();
  EXPECT_EQ(r.verdict, "ready for production");
  for (const RtCheckItem& i : r.items) EXPECT_EQ(i.level, CheckLevel::kOk) << i.name << ": " << i.value;
}

TEST_F(FakeTree, APowersaveGovernorIsAdvisedToBePerformance) {
  writeProductionMachine();
  write("sys/devices/system/cpu/cpu2/cpufreq/scaling_governor", "powersave\n");
  const RtCheckReport r = evaluateTree();
  EXPECT_TRUE(r.ready);  // the governor does not block, but the verdict says what to set
  EXPECT_TRUE(has(r.verdict, "ready for production (also advised: set the CPU governor to performance"));
  EXPECT_EQ(item(r, "cpu governor").level, CheckLevel::kWarn);
  EXPECT_TRUE(has(item(r, "cpu governor").value, "cpu 2: powersave"));
}

TEST_F(FakeTree, ANonRtKernelNamesTheDebianPackageForTheArchitecture) {
  writeProductionMachine();
  write("sys/kernel/realtime", "0\n");
  write("proc/sys/kernel/version", "#1 SMP PREEMPT_DYNAMIC Debian 6.1.76-1\n");
  RtCheckReport r = evaluateTree();
  EXPECT_FALSE(r.ready);
  EXPECT_EQ(item(r, "preemption").level, CheckLevel::kFail);
  EXPECT_TRUE(has(r.verdict, "not ready: install a PREEMPT_RT kernel"));
  EXPECT_TRUE(has(r.verdict, "linux-image-rt-amd64"));
  write("proc/sys/kernel/arch", "aarch64\n");
  r = evaluateTree();
  EXPECT_TRUE(has(r.verdict, "linux-image-rt-arm64"));
}

TEST_F(FakeTree, NoIsolatedCoreAsksForIsolcpusAndNohzFullOnTheLastCore) {
  writeProductionMachine();
  write("sys/devices/system/cpu/isolated", "\n");
  const RtCheckReport r = evaluateTree();
  EXPECT_FALSE(r.ready);
  EXPECT_EQ(item(r, "isolated cores").level, CheckLevel::kFail);
  EXPECT_TRUE(has(r.verdict, "add isolcpus=3 nohz_full=3"));
}

TEST_F(FakeTree, TheConfiguredCoreMustBeTheIsolatedOne) {
  writeProductionMachine();
  RtCheckReport r = evaluateTree(1);
  EXPECT_FALSE(r.ready);
  EXPECT_TRUE(has(item(r, "isolated cores").value, "core 1 is not isolated (isolated: 2-3)"));
  EXPECT_TRUE(has(r.verdict, "isolcpus=1 nohz_full=1"));
  r = evaluateTree(3);
  EXPECT_TRUE(r.ready) << r.verdict;
}

TEST_F(FakeTree, AnOfflineCoreIsRefused) {
  writeProductionMachine();
  write("sys/devices/system/cpu/isolated", "2-3,6\n");
  const RtCheckReport r = evaluateTree(6);
  EXPECT_FALSE(r.ready);
  EXPECT_TRUE(has(r.verdict, "core 6 is not online"));
}

TEST_F(FakeTree, IsolationWithoutNohzFullIsAdvice) {
  writeProductionMachine();
  write("sys/devices/system/cpu/nohz_full", "(null)\n");
  const RtCheckReport r = evaluateTree();
  EXPECT_TRUE(r.ready);
  EXPECT_EQ(item(r, "nohz_full").level, CheckLevel::kWarn);
  EXPECT_TRUE(has(r.verdict, "add nohz_full=2"));
}

TEST_F(FakeTree, SchedFifoRefusedByTheLimitAsksForRtprioInLimitsConf) {
  writeProductionMachine();
  RtCheckReport r;
  readRtFacts(root(), r);
  grantProbes(r);
  r.rtprio = limit(0, 0);
  r.sched_fifo = probe(false, "Operation not permitted (errno 1)");
  evaluateRtCheck(r);
  EXPECT_FALSE(r.ready);
  EXPECT_EQ(item(r, "SCHED_FIFO").level, CheckLevel::kFail);
  EXPECT_EQ(item(r, "RLIMIT_RTPRIO").level, CheckLevel::kFail);
  EXPECT_TRUE(has(r.verdict, "not ready: allow RT priority 80: add 'pilot - rtprio 80' to /etc/security/limits.conf"));
  EXPECT_TRUE(has(r.verdict, "CAP_SYS_NICE"));
  // Said once, as a required fix, not again as advice.
  EXPECT_EQ(r.verdict.find("rtprio 80"), r.verdict.rfind("rtprio 80"));
}

TEST_F(FakeTree, CapSysNiceMakesALowRtprioLimitHarmless) {
  writeProductionMachine();
  write("proc/self/status", "VmLck:\t0 kB\nCapEff:\t0000000000800000\n");
  RtCheckReport r;
  readRtFacts(root(), r);
  grantProbes(r);
  r.rtprio = limit(0, 0);
  evaluateRtCheck(r);
  EXPECT_EQ(item(r, "RLIMIT_RTPRIO").level, CheckLevel::kOk);
  EXPECT_TRUE(has(item(r, "RLIMIT_RTPRIO").value, "CAP_SYS_NICE"));
  EXPECT_TRUE(r.ready);
}

TEST_F(FakeTree, AFiniteMemlockLimitIsAdviceAndAFailingMlockallIsAFix) {
  writeProductionMachine();
  RtCheckReport r;
  readRtFacts(root(), r);
  grantProbes(r);
  r.memlock = limit(8u << 20, 8u << 20);
  evaluateRtCheck(r);
  EXPECT_TRUE(r.ready);
  EXPECT_EQ(item(r, "RLIMIT_MEMLOCK").level, CheckLevel::kWarn);
  EXPECT_TRUE(has(item(r, "RLIMIT_MEMLOCK").value, "soft 8192 kB, hard 8192 kB"));
  EXPECT_TRUE(has(r.verdict, "also advised: allow locking memory: add 'pilot - memlock unlimited'"));
  r.mlockall = probe(false, "Cannot allocate memory (errno 12)");
  evaluateRtCheck(r);
  EXPECT_FALSE(r.ready);
  EXPECT_TRUE(has(r.verdict, "not ready: allow locking memory"));
}

TEST_F(FakeTree, TextLinesAreAlignedAndCarryALevel) {
  writeProductionMachine();
  write("sys/devices/system/cpu/isolated", "\n");
  const RtCheckReport r = evaluateTree();
  std::istringstream is(r.toText());
  std::string line;
  std::size_t column = std::string::npos;
  int lines = 0;
  while (std::getline(is, line)) {
    if (line.rfind("verdict: ", 0) == 0) {
      EXPECT_EQ(line, "verdict: " + r.verdict);
      continue;
    }
    ++lines;
    std::size_t at = std::string::npos;
    for (const char* level : {"  OK  ", "  WARN  ", "  FAIL  "}) at = std::min(at, line.find(level));
    ASSERT_NE(at, std::string::npos) << line;
    if (column == std::string::npos) column = at;
    EXPECT_EQ(at, column) << line;
  }
  EXPECT_EQ(lines, static_cast<int>(r.items.size()));
}

TEST_F(FakeTree, JsonIsOneLineWithEscapedStrings) {
  writeProductionMachine();
  write("proc/sys/kernel/version", "#1 SMP PREEMPT_RT \"quoted\" \\ build\n");
  const RtCheckReport r = evaluateTree();
  const std::string j = r.toJson();
  EXPECT_EQ(j.find('\n'), std::string::npos);
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  EXPECT_TRUE(has(j, "PREEMPT_RT \\\"quoted\\\" \\\\ build"));
  EXPECT_TRUE(has(j, "\"isolated\":\"2-3\""));
  EXPECT_TRUE(has(j, "\"preempt\":\"PREEMPT_RT\""));
  EXPECT_TRUE(has(j, "\"memlock_bytes\":{\"soft\":\"unlimited\""));
  EXPECT_TRUE(has(j, "\"ready\":true"));
  EXPECT_TRUE(has(j, "\"verdict\":\"ready for production\""));
}

std::int64_t lockedKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmLck:", 0) == 0) return std::stoll(line.substr(6));
  }
  return -1;
}

TEST(RunRtCheck, OnThisMachineLeavesTheCallerAsItWas) {
  int policy_before = -1;
  sched_param param_before{};
  ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy_before, &param_before), 0);
  const std::int64_t locked_before = lockedKb();

  const RtCheckReport r = runRtCheck();

  int policy_after = -1;
  sched_param param_after{};
  ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy_after, &param_after), 0);
  EXPECT_EQ(policy_after, policy_before);
  EXPECT_EQ(param_after.sched_priority, param_before.sched_priority);
  EXPECT_EQ(lockedKb(), locked_before);  // mlockall was undone
  EXPECT_TRUE(r.sched_fifo.tried);
  EXPECT_TRUE(r.rtprio.known);
  EXPECT_GT(r.online_cpus, 0);
  EXPECT_NE(r.kernel_release, "unknown");
  EXPECT_FALSE(r.verdict.empty());
  EXPECT_EQ(r.ready, r.verdict.rfind("ready for production", 0) == 0);
  std::cout << r.toText();
}

}  // namespace
}  // namespace agi::rt
