#pragma once
// RT readiness check (`agi rt-check`): what this machine and this process allow a fixed-rate SCHED_FIFO loop, and
// what to change for a production deployment.
//
// Two kinds of fact:
//   - read from files under a root directory (default "/"; tests point it at a fake tree): kernel release and
//     version text (proc/sys/kernel/{osrelease,version}), the preemption model (sys/kernel/realtime,
//     sys/kernel/debug/sched/preempt, the kernel command line's preempt=, the PREEMPT_RT/PREEMPT tokens of the
//     version text), isolated cores and nohz_full (sys/devices/system/cpu/{isolated,nohz_full}), online CPUs,
//     the scaling governor per CPU, the effective capabilities and locked memory of this process
//     (proc/self/status), and, for a PREEMPT_DYNAMIC kernel without the debugfs file, boot/config-<release>;
//   - probed live in this process: RLIMIT_RTPRIO and RLIMIT_MEMLOCK (getrlimit), SCHED_FIFO (set on a short-lived
//     test thread, never on the caller), mlockall (locked, then unlocked again; skipped when memory is already
//     locked, since munlockall would undo the caller's lock), opening /dev/cpu_dma_latency for writing (closed at
//     once, which drops the request), the timer slack (prctl).
// Nothing throws: a missing or unreadable file is reported as "unknown". Units: timer slack in ns, memlock in bytes.
//
// Verdict: "ready for production" only with PREEMPT_RT, an isolated core (the configured one when a core is
// given), SCHED_FIFO and mlockall working; otherwise "not ready: " followed by concrete fixes. Advice that does not
// block (governor, nohz_full, memlock limit, ...) is appended in both cases.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace agi::rt {

enum class PreemptModel { kUnknown, kNone, kVoluntary, kFull, kLazy, kRt };
const char* toString(PreemptModel m);

enum class CheckLevel { kOk, kWarn, kFail };
const char* toString(CheckLevel l);

/// One line of the report.
struct RtCheckItem {
  std::string name;   ///< e.g. "preemption"
  CheckLevel level = CheckLevel::kOk;
  std::string value;  ///< what was found, e.g. "PREEMPT_RT (/sys/kernel/realtime = 1)"
};

/// A resource limit; `known` false when getrlimit failed.
struct RlimitValue {
  bool known = false;
  std::uint64_t soft = 0;
  std::uint64_t hard = 0;
  bool soft_unlimited = false;
  bool hard_unlimited = false;
};

/// Outcome of a live probe. `tried` false when it was skipped (then `detail` says why).
struct ProbeResult {
  bool tried = false;
  bool ok = false;
  std::string detail;  ///< errno text on failure, or why it was skipped
};

struct CpuGovernor {
  int cpu = 0;
  std::string governor;  ///< "performance", ..., or "unknown (no cpufreq)"
};

struct RtCheckOptions {
  std::string root = "/";  ///< where sys/, proc/ and boot/ are read from (the probes are always live)
  int priority = 80;       ///< SCHED_FIFO priority to probe and to require of RLIMIT_RTPRIO
  int cpu = -1;            ///< core the loop will run on (-1: any isolated core will do)
  bool probe = true;       ///< run the live probes (getrlimit, SCHED_FIFO, mlockall, cpu_dma_latency, slack)
};

struct RtCheckReport {
  // Kernel.
  std::string kernel_release;          ///< e.g. "6.1.0-18-rt-amd64"; "unknown" when not found
  std::string kernel_version;          ///< the `uname -v` text
  std::string machine;                 ///< uname machine, e.g. "x86_64"
  PreemptModel preempt = PreemptModel::kUnknown;
  std::string preempt_source;          ///< where the model was read, or why it is unknown
  // CPUs.
  int online_cpus = 0;                 ///< 0 when unknown
  std::vector<int> online;             ///< online CPU numbers
  std::optional<std::vector<int>> isolated;   ///< nullopt when the file is missing
  std::optional<std::vector<int>> nohz_full;  ///< nullopt when the file is missing (kernel without NO_HZ_FULL)
  std::vector<CpuGovernor> governors;
  // Process.
  std::string user;                    ///< effective user name, for the limits.conf advice ("<user>" when unknown)
  std::optional<bool> cap_sys_nice;    ///< from CapEff in proc/self/status
  std::optional<bool> cap_ipc_lock;
  std::optional<std::int64_t> locked_kb;  ///< VmLck in proc/self/status
  RlimitValue rtprio;
  RlimitValue memlock;                 ///< bytes
  ProbeResult sched_fifo;
  ProbeResult mlockall;
  ProbeResult cpu_dma_latency;
  std::optional<std::int64_t> timer_slack_ns;
  // Inputs of the evaluation.
  int priority = 80;
  int cpu = -1;
  // Evaluation (filled by evaluateRtCheck).
  std::vector<RtCheckItem> items;
  bool ready = false;
  std::vector<std::string> required_fixes;  ///< blocking: each makes the verdict "not ready"
  std::vector<std::string> advice;          ///< non-blocking improvements
  std::string verdict;

  /// Aligned lines "  <name>  OK|WARN|FAIL  <value>", then "verdict: ...".
  std::string toText() const;
  /// One line of JSON with every fact, the items and the verdict.
  std::string toJson() const;
};

/// Reads the file facts under options.root, runs the live probes when options.probe, then evaluates.
RtCheckReport runRtCheck(const RtCheckOptions& options = {});

/// The file facts only (no probes, no evaluation).
void readRtFacts(const std::string& root, RtCheckReport& report);
/// The live probes only (uses report.priority).
void probeRtProcess(RtCheckReport& report);
/// Items, fixes and verdict from the facts in `report`.
void evaluateRtCheck(RtCheckReport& report);

// Parsers, exposed for tests.
/// Linux CPU list ("0-2,5,7-8") to numbers; empty or "(null)" is the empty list; nullopt when malformed.
std::optional<std::vector<int>> parseCpuList(const std::string& text);
/// Compact CPU list text ("0-2,5"); "none" for the empty list.
std::string formatCpuList(const std::vector<int>& cpus);
/// Preemption model from the kernel's files under root (see the file comment); `source` says where it came from.
PreemptModel readPreemptModel(const std::string& root, const std::string& version_text, std::string& source);
/// The selected model of sys/kernel/debug/sched/preempt text, e.g. "none voluntary (full) lazy" -> kFull.
PreemptModel parseDebugPreempt(const std::string& text);

}  // namespace agi::rt
