#include "rt_tools/rt_check.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <pwd.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <sstream>
#include <thread>

#include "rt_tools/text_util.hpp"

namespace agi::rt {

using detail::concat;
using detail::jsonString;
using detail::readFile;
using detail::trim;

namespace {

std::string joinPath(const std::string& root, const std::string& relative) {
  if (root.empty()) return concat({"/", relative});
  if (root.back() == '/') return concat({root, relative});
  return concat({root, "/", relative});
}

bool isLiveRoot(const std::string& root) { return root == "/" || root.empty(); }

std::string errnoText(int err) {
  std::string s = std::strerror(err);
  s += " (errno ";
  s += std::to_string(err);
  s += ')';
  return s;
}

std::vector<std::string> tokens(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

PreemptModel modelFromName(const std::string& name) {
  if (name == "none") return PreemptModel::kNone;
  if (name == "voluntary") return PreemptModel::kVoluntary;
  if (name == "full") return PreemptModel::kFull;
  if (name == "lazy") return PreemptModel::kLazy;
  if (name == "rt") return PreemptModel::kRt;
  return PreemptModel::kUnknown;
}

// The Kconfig preemption choice in a kernel config file (Debian installs /boot/config-<release>).
PreemptModel modelFromConfig(const std::string& text) {
  std::istringstream is(text);
  std::string line;
  PreemptModel m = PreemptModel::kUnknown;
  while (std::getline(is, line)) {
    if (line == "CONFIG_PREEMPT_RT=y") return PreemptModel::kRt;
    if (line == "CONFIG_PREEMPT=y") m = PreemptModel::kFull;
    if (line == "CONFIG_PREEMPT_LAZY=y" && m == PreemptModel::kUnknown) m = PreemptModel::kLazy;
    if (line == "CONFIG_PREEMPT_VOLUNTARY=y" && m == PreemptModel::kUnknown) m = PreemptModel::kVoluntary;
    if (line == "CONFIG_PREEMPT_NONE=y" && m == PreemptModel::kUnknown) m = PreemptModel::kNone;
  }
  return m;
}

std::optional<std::vector<int>> readCpuListFile(const std::string& path) {
  std::string text;
  if (!readFile(path, text)) return std::nullopt;
  return parseCpuList(text);
}

std::string debianArch(const std::string& machine) {
  if (machine == "x86_64") return "amd64";
  if (machine == "aarch64" || machine == "arm64") return "arm64";
  if (machine.rfind("armv7", 0) == 0) return "armmp";
  return "";
}

std::string formatLimit(const RlimitValue& r, bool bytes) {
  if (!r.known) return "unknown";
  auto one = [bytes](std::uint64_t v, bool unlimited) {
    if (unlimited) return std::string("unlimited");
    if (bytes) {
      std::string s = std::to_string(v / 1024);
      s += " kB";
      return s;
    }
    return std::to_string(v);
  };
  std::string s = "soft ";
  s += one(r.soft, r.soft_unlimited);
  s += ", hard ";
  s += one(r.hard, r.hard_unlimited);
  return s;
}

std::string limitJson(const RlimitValue& r) {
  if (!r.known) return "null";
  std::string s = "{\"soft\":";
  s += r.soft_unlimited ? std::string("\"unlimited\"") : std::to_string(r.soft);
  s += ",\"hard\":";
  s += r.hard_unlimited ? std::string("\"unlimited\"") : std::to_string(r.hard);
  s += '}';
  return s;
}

std::string probeJson(const ProbeResult& p) {
  std::string s = "{\"tried\":";
  s += p.tried ? "true" : "false";
  s += ",\"ok\":";
  s += p.ok ? "true" : "false";
  s += ",\"detail\":";
  s += jsonString(p.detail);
  s += '}';
  return s;
}

std::string stringsJson(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += jsonString(v[i]);
  }
  s += ']';
  return s;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += sep;
    s += v[i];
  }
  return s;
}

void addUnique(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

RlimitValue readLimit(int resource) {
  RlimitValue r;
  rlimit l{};
  if (getrlimit(resource, &l) != 0) return r;
  r.known = true;
  r.soft_unlimited = l.rlim_cur == RLIM_INFINITY;
  r.hard_unlimited = l.rlim_max == RLIM_INFINITY;
  r.soft = r.soft_unlimited ? 0 : static_cast<std::uint64_t>(l.rlim_cur);
  r.hard = r.hard_unlimited ? 0 : static_cast<std::uint64_t>(l.rlim_max);
  return r;
}

}  // namespace

const char* toString(PreemptModel m) {
  switch (m) {
    case PreemptModel::kUnknown: return "unknown";
    case PreemptModel::kNone: return "none";
    case PreemptModel::kVoluntary: return "voluntary";
    case PreemptModel::kFull: return "PREEMPT";
    case PreemptModel::kLazy: return "lazy";
    case PreemptModel::kRt: return "PREEMPT_RT";
  }
  return "unknown";
}

const char* toString(CheckLevel l) {
  switch (l) {
    case CheckLevel::kOk: return "OK";
    case CheckLevel::kWarn: return "WARN";
    case CheckLevel::kFail: return "FAIL";
  }
  return "FAIL";
}

// ----------------------------------------------------------------------------------------------------------- parsers

std::optional<std::vector<int>> parseCpuList(const std::string& text) {
  const std::string t = trim(text);
  std::vector<int> cpus;
  if (t.empty() || t == "(null)") return cpus;
  std::istringstream is(t);
  std::string part;
  while (std::getline(is, part, ',')) {
    part = trim(part);
    if (part.empty()) return std::nullopt;
    const std::size_t dash = part.find('-');
    try {
      std::size_t used = 0;
      if (dash == std::string::npos) {
        const int c = std::stoi(part, &used);
        if (used != part.size() || c < 0) return std::nullopt;
        cpus.push_back(c);
      } else {
        const std::string a = part.substr(0, dash);
        std::string b = part.substr(dash + 1);
        // Kernels accept "0-7:2/4" (stride) on the command line but print plain ranges; reject the rest.
        const int lo = std::stoi(a, &used);
        if (used != a.size()) return std::nullopt;
        const int hi = std::stoi(b, &used);
        if (used != b.size() || lo < 0 || hi < lo || hi - lo > 65535) return std::nullopt;
        for (int c = lo; c <= hi; ++c) cpus.push_back(c);
      }
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  std::sort(cpus.begin(), cpus.end());
  cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
  return cpus;
}

std::string formatCpuList(const std::vector<int>& cpus) {
  if (cpus.empty()) return "none";
  std::string s;
  for (std::size_t i = 0; i < cpus.size();) {
    std::size_t j = i;
    while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) ++j;
    if (!s.empty()) s += ',';
    s += std::to_string(cpus[i]);
    if (j > i) {
      s += '-';
      s += std::to_string(cpus[j]);
    }
    i = j + 1;
  }
  return s;
}

PreemptModel parseDebugPreempt(const std::string& text) {
  for (const std::string& t : tokens(text)) {
    if (t.size() > 2 && t.front() == '(' && t.back() == ')') return modelFromName(t.substr(1, t.size() - 2));
  }
  // A kernel built without PREEMPT_DYNAMIC may print just the one mode.
  const auto all = tokens(text);
  if (all.size() == 1) return modelFromName(all[0]);
  return PreemptModel::kUnknown;
}

PreemptModel readPreemptModel(const std::string& root, const std::string& version_text, std::string& source) {
  std::string text;
  if (readFile(joinPath(root, "sys/kernel/realtime"), text) && trim(text) == "1") {
    source = "/sys/kernel/realtime = 1";
    return PreemptModel::kRt;
  }
  const auto version = tokens(version_text);
  bool dynamic = false;
  bool preempt = false;
  bool lazy = false;
  for (std::size_t i = 0; i < version.size(); ++i) {
    const std::string& t = version[i];
    // Older -rt kernels wrote "PREEMPT RT", current ones "PREEMPT_RT".
    if (t == "PREEMPT_RT" || (t == "PREEMPT" && i + 1 < version.size() && version[i + 1] == "RT")) {
      source = "uname -v says PREEMPT_RT";
      return PreemptModel::kRt;
    }
    if (t == "PREEMPT_DYNAMIC") dynamic = true;
    if (t == "PREEMPT") preempt = true;
    if (t == "PREEMPT_LAZY") lazy = true;
  }
  if (readFile(joinPath(root, "sys/kernel/debug/sched/preempt"), text)) {
    const PreemptModel m = parseDebugPreempt(text);
    if (m != PreemptModel::kUnknown) {
      source = "/sys/kernel/debug/sched/preempt: ";
      source += trim(text);
      return m;
    }
  }
  if (dynamic && readFile(joinPath(root, "proc/cmdline"), text)) {
    for (const std::string& t : tokens(text)) {
      if (t.rfind("preempt=", 0) == 0) {
        const PreemptModel m = modelFromName(t.substr(8));
        if (m != PreemptModel::kUnknown) {
          source = concat({"PREEMPT_DYNAMIC kernel, ", t, " on the kernel command line"});
          return m;
        }
      }
    }
  }
  if (preempt && !dynamic) {
    source = "uname -v says PREEMPT";
    return PreemptModel::kFull;
  }
  if (lazy && !dynamic) {
    source = "uname -v says PREEMPT_LAZY";
    return PreemptModel::kLazy;
  }
  // The build's default mode, from its config (for a dynamic kernel: the mode used without preempt=).
  std::string release;
  std::string config = "boot/config-";
  if (readFile(joinPath(root, "proc/sys/kernel/osrelease"), release)) config += trim(release);
  if (!release.empty() && readFile(joinPath(root, config), text)) {
    const PreemptModel m = modelFromConfig(text);
    if (m != PreemptModel::kUnknown) {
      source = "/";
      source += config;
      if (dynamic) source += " (PREEMPT_DYNAMIC default, no preempt= given)";
      return m;
    }
  }
  if (dynamic) {
    source = "PREEMPT_DYNAMIC kernel, mode not readable (mount debugfs for /sys/kernel/debug/sched/preempt)";
  } else if (version_text.empty()) {
    source = "kernel version text not found";
  } else {
    source = "no PREEMPT in uname -v: voluntary or none";
  }
  return PreemptModel::kUnknown;
}

// ------------------------------------------------------------------------------------------------------------ facts

void readRtFacts(const std::string& root, RtCheckReport& report) {
  const bool live = isLiveRoot(root);
  utsname uts{};
  const bool have_uts = live && uname(&uts) == 0;

  std::string text;
  report.kernel_release = readFile(joinPath(root, "proc/sys/kernel/osrelease"), text) ? trim(text)
                          : have_uts                                                  ? std::string(uts.release)
                                                                                      : std::string("unknown");
  report.kernel_version = readFile(joinPath(root, "proc/sys/kernel/version"), text) ? trim(text)
                          : have_uts                                               ? std::string(uts.version)
                                                                                   : std::string();
  report.machine = readFile(joinPath(root, "proc/sys/kernel/arch"), text) ? trim(text)
                   : have_uts                                            ? std::string(uts.machine)
                                                                         : std::string("unknown");
  report.preempt = readPreemptModel(root, report.kernel_version, report.preempt_source);

  const auto online = readCpuListFile(joinPath(root, "sys/devices/system/cpu/online"));
  if (online) {
    report.online = *online;
  } else if (live) {
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    for (long c = 0; c < n; ++c) report.online.push_back(static_cast<int>(c));
  }
  report.online_cpus = static_cast<int>(report.online.size());
  report.isolated = readCpuListFile(joinPath(root, "sys/devices/system/cpu/isolated"));
  report.nohz_full = readCpuListFile(joinPath(root, "sys/devices/system/cpu/nohz_full"));

  report.governors.clear();
  for (const int cpu : report.online) {
    std::string rel = "sys/devices/system/cpu/cpu";
    rel += std::to_string(cpu);
    rel += "/cpufreq/scaling_governor";
    CpuGovernor g;
    g.cpu = cpu;
    g.governor = readFile(joinPath(root, rel), text) && !trim(text).empty() ? trim(text)
                                                                             : std::string("unknown (no cpufreq)");
    report.governors.push_back(g);
  }

  report.cap_sys_nice.reset();
  report.cap_ipc_lock.reset();
  report.locked_kb.reset();
  if (readFile(joinPath(root, "proc/self/status"), text)) {
    std::istringstream is(text);
    std::string line;
    while (std::getline(is, line)) {
      try {
        if (line.rfind("CapEff:", 0) == 0) {
          const unsigned long long caps = std::stoull(trim(line.substr(7)), nullptr, 16);
          report.cap_sys_nice = ((caps >> 23) & 1ULL) != 0;  // CAP_SYS_NICE
          report.cap_ipc_lock = ((caps >> 14) & 1ULL) != 0;  // CAP_IPC_LOCK
        } else if (line.rfind("VmLck:", 0) == 0) {
          report.locked_kb = std::stoll(trim(line.substr(6)));
        }
      } catch (const std::exception&) {
        // A malformed line leaves the fact unknown.
      }
    }
  }
}

// ----------------------------------------------------------------------------------------------------------- probes

void probeRtProcess(RtCheckReport& report) {
  if (const passwd* pw = getpwuid(geteuid()); pw != nullptr && pw->pw_name != nullptr) report.user = pw->pw_name;
  report.rtprio = readLimit(RLIMIT_RTPRIO);
  report.memlock = readLimit(RLIMIT_MEMLOCK);

  // SCHED_FIFO on a throw-away thread: the caller's own policy must not change as a side effect of a check.
  {
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    const int prio = std::clamp(report.priority, lo, hi);
    int rc = -1;
    try {
      std::thread t([&rc, prio] {
        sched_param sp{};
        sp.sched_priority = prio;
        rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
      });
      t.join();
      report.sched_fifo.tried = true;
      report.sched_fifo.ok = rc == 0;
      std::string d = "priority ";
      d += std::to_string(prio);
      d += " on a test thread";
      if (rc != 0) {
        d += ": ";
        d += errnoText(rc);
      }
      report.sched_fifo.detail = d;
    } catch (const std::exception& e) {
      report.sched_fifo.tried = false;
      report.sched_fifo.detail = std::string("could not start a test thread: ") + e.what();
    }
  }

  // mlockall, then munlockall. If memory is already locked (the executive locked it), munlockall would undo that.
  if (report.locked_kb && *report.locked_kb > 0) {
    report.mlockall.tried = false;
    report.mlockall.ok = true;
    std::string d = "memory already locked (VmLck ";
    d += std::to_string(*report.locked_kb);
    d += " kB): not probed, munlockall would undo that";
    report.mlockall.detail = d;
  } else {
    report.mlockall.tried = true;
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      ::munlockall();
      report.mlockall.ok = true;
      report.mlockall.detail = "MCL_CURRENT|MCL_FUTURE locked and released";
    } else {
      report.mlockall.ok = false;
      report.mlockall.detail = errnoText(errno);
    }
  }

  report.cpu_dma_latency.tried = true;
  const int fd = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::close(fd);  // closing drops the (default-valued) request the open made
    report.cpu_dma_latency.ok = true;
    report.cpu_dma_latency.detail = "writable";
  } else {
    report.cpu_dma_latency.ok = false;
    report.cpu_dma_latency.detail = errnoText(errno);
  }

  const int slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
  if (slack >= 0) {
    report.timer_slack_ns = slack;
  } else {
    report.timer_slack_ns.reset();
  }
}

// ------------------------------------------------------------------------------------------------------- evaluation

void evaluateRtCheck(RtCheckReport& r) {
  r.items.clear();
  r.required_fixes.clear();
  r.advice.clear();
  auto item = [&r](const std::string& name, CheckLevel level, const std::string& value) {
    r.items.push_back({name, level, value});
  };
  const std::string user = r.user.empty() ? std::string("<user>") : r.user;
  const std::string prio = std::to_string(r.priority);

  // Kernel and preemption model.
  {
    std::string v = r.kernel_release;
    if (!r.kernel_version.empty()) {
      v += " (";
      v += r.kernel_version;
      v += ')';
    }
    if (!r.machine.empty() && r.machine != "unknown") {
      v += ' ';
      v += r.machine;
    }
    item("kernel", CheckLevel::kOk, v);
  }
  {
    std::string v = toString(r.preempt);
    v += " (";
    v += r.preempt_source;
    v += ')';
    const bool rt = r.preempt == PreemptModel::kRt;
    item("preemption", rt ? CheckLevel::kOk : CheckLevel::kFail, v);
    if (!rt) {
      const std::string arch = debianArch(r.machine);
      std::string fix = "install a PREEMPT_RT kernel and boot it (apt-get install ";
      fix += arch.empty() ? std::string("linux-image-rt-amd64 or linux-image-rt-arm64") : concat({"linux-image-rt-", arch});
      fix += ')';
      r.required_fixes.push_back(fix);
    }
  }

  // Cores: the loop's core (or a candidate) must be isolated; nohz_full on it removes the tick.
  std::string core_text = r.cpu >= 0 ? std::to_string(r.cpu)
                          : r.online.size() > 1 ? std::to_string(r.online.back())
                                                : std::string("N");
  bool isolated_ok = false;
  {
    std::string v;
    CheckLevel level = CheckLevel::kFail;
    if (!r.isolated) {
      v = "unknown (no /sys/devices/system/cpu/isolated)";
    } else if (r.cpu >= 0) {
      isolated_ok = contains(*r.isolated, r.cpu);
      v = "core ";
      v += std::to_string(r.cpu);
      v += isolated_ok ? " is isolated" : " is not isolated";
      v += " (isolated: ";
      v += formatCpuList(*r.isolated);
      v += ')';
    } else {
      isolated_ok = !r.isolated->empty();
      v = formatCpuList(*r.isolated);
      if (isolated_ok) core_text = std::to_string(r.isolated->front());
    }
    if (isolated_ok) level = CheckLevel::kOk;
    item("isolated cores", level, v);
    if (!isolated_ok) {
      if (r.online_cpus == 1) {
        r.required_fixes.push_back("use a machine with at least 2 online cores, so that one can be isolated");
      } else {
        std::string fix = "add isolcpus=";
        fix += core_text;
        fix += " nohz_full=";
        fix += core_text;
        fix += " irqaffinity=<the other cores> to the kernel command line (GRUB_CMDLINE_LINUX in "
               "/etc/default/grub, then update-grub and reboot)";
        r.required_fixes.push_back(fix);
      }
    }
  }
  {
    std::string v;
    CheckLevel level = CheckLevel::kWarn;
    if (!r.nohz_full) {
      v = "unknown (no /sys/devices/system/cpu/nohz_full: kernel without NO_HZ_FULL)";
    } else {
      const bool on_core = r.cpu >= 0 ? contains(*r.nohz_full, r.cpu)
                                      : (r.isolated && std::any_of(r.isolated->begin(), r.isolated->end(),
                                                                   [&](int c) { return contains(*r.nohz_full, c); }));
      v = formatCpuList(*r.nohz_full);
      if (on_core) level = CheckLevel::kOk;
    }
    item("nohz_full", level, v);
    // With isolation missing, the isolcpus fix above already says nohz_full.
    if (level != CheckLevel::kOk && isolated_ok) {
      std::string a = "add nohz_full=";
      a += core_text;
      a += " to the kernel command line (no scheduler tick on the loop's core)";
      r.advice.push_back(a);
    }
  }

  // Governor: of the loop's core when given, else of all.
  {
    std::vector<std::string> parts;
    bool all_performance = !r.governors.empty();
    bool any_cpufreq = false;
    // Group consecutive CPUs with the same governor: "0-1 performance".
    for (std::size_t i = 0; i < r.governors.size();) {
      std::size_t j = i;
      std::vector<int> group{r.governors[i].cpu};
      while (j + 1 < r.governors.size() && r.governors[j + 1].governor == r.governors[i].governor) {
        ++j;
        group.push_back(r.governors[j].cpu);
      }
      std::string p = "cpu ";
      p += formatCpuList(group);
      p += ": ";
      p += r.governors[i].governor;
      parts.push_back(p);
      i = j + 1;
    }
    for (const CpuGovernor& g : r.governors) {
      if (r.cpu >= 0 && g.cpu != r.cpu) continue;
      const bool known = g.governor.rfind("unknown", 0) != 0;
      any_cpufreq = any_cpufreq || known;
      if (g.governor != "performance") all_performance = false;
    }
    const std::string v = parts.empty() ? std::string("unknown (no CPUs listed)") : join(parts, ", ");
    item("cpu governor", all_performance ? CheckLevel::kOk : CheckLevel::kWarn, v);
    if (!all_performance) {
      if (any_cpufreq) {
        r.advice.push_back(
            "set the CPU governor to performance (cpupower frequency-set -g performance, or write performance to "
            "/sys/devices/system/cpu/cpu*/cpufreq/scaling_governor)");
      } else {
        r.advice.push_back(
            "no cpufreq here: frequency scaling is up to the firmware or hypervisor; fix it at the maximum there");
      }
    }
  }

  // Limits and what they allow.
  const bool fifo_ok = r.sched_fifo.tried && r.sched_fifo.ok;
  const bool nice_cap = r.cap_sys_nice.value_or(false);
  const bool lock_cap = r.cap_ipc_lock.value_or(false);
  const std::string rtprio_fix =
      concat({"allow RT priority ", prio, ": add '", user, " - rtprio ", prio,
              "' to /etc/security/limits.conf and log in again, or give the binary CAP_SYS_NICE "
              "(setcap cap_sys_nice,cap_ipc_lock+ep build/bin/agi)"});
  const std::string memlock_fix =
      concat({"allow locking memory: add '", user,
              " - memlock unlimited' to /etc/security/limits.conf and log in again, or give the binary "
              "CAP_IPC_LOCK"});
  {
    const bool enough = r.rtprio.known && (r.rtprio.soft_unlimited || r.rtprio.soft >= static_cast<std::uint64_t>(r.priority));
    std::string v = formatLimit(r.rtprio, false);
    if (!enough && nice_cap) v += " (CAP_SYS_NICE: the limit does not apply)";
    CheckLevel level = enough || nice_cap ? CheckLevel::kOk : (r.rtprio.known ? CheckLevel::kFail : CheckLevel::kWarn);
    if (!enough && !nice_cap && fifo_ok) level = CheckLevel::kOk;  // allowed some other way; the probe is the truth
    item("RLIMIT_RTPRIO", level, v);
    if (level != CheckLevel::kOk) addUnique(r.advice, rtprio_fix);
  }
  {
    const bool unlimited = r.memlock.known && r.memlock.soft_unlimited;
    std::string v = formatLimit(r.memlock, true);
    if (!unlimited && lock_cap) v += " (CAP_IPC_LOCK: the limit does not apply)";
    const CheckLevel level = unlimited || lock_cap ? CheckLevel::kOk : CheckLevel::kWarn;
    if (level != CheckLevel::kOk) {
      v += ": with a finite limit, allocations after mlockall(MCL_FUTURE) fail once it is reached";
      addUnique(r.advice, memlock_fix);
    }
    item("RLIMIT_MEMLOCK", level, v);
  }
  {
    std::string v = fifo_ok ? "works" : r.sched_fifo.tried ? "fails" : "not probed";
    if (!r.sched_fifo.detail.empty()) {
      v += " (";
      v += r.sched_fifo.detail;
      v += ')';
    }
    item("SCHED_FIFO", fifo_ok ? CheckLevel::kOk : CheckLevel::kFail, v);
    if (!fifo_ok) {
      if (!r.sched_fifo.tried) {
        r.required_fixes.push_back("run the check with its probes to see whether SCHED_FIFO works");
      } else if (r.rtprio.known && !nice_cap &&
                 !(r.rtprio.soft_unlimited || r.rtprio.soft >= static_cast<std::uint64_t>(r.priority))) {
        r.required_fixes.push_back(rtprio_fix);
        r.advice.erase(std::remove(r.advice.begin(), r.advice.end(), rtprio_fix), r.advice.end());
      } else {
        r.required_fixes.push_back(
            "SCHED_FIFO is refused although the limit allows it: check the cgroup's RT budget "
            "(CONFIG_RT_GROUP_SCHED, cpu.rt_runtime_us) or the container's capabilities");
      }
    }
  }
  {
    const bool ok = r.mlockall.ok;
    std::string v = ok ? "works" : r.mlockall.tried ? "fails" : "not probed";
    if (!r.mlockall.detail.empty()) {
      v += " (";
      v += r.mlockall.detail;
      v += ')';
    }
    item("mlockall", ok ? CheckLevel::kOk : CheckLevel::kFail, v);
    if (!ok) {
      if (!r.mlockall.tried) {
        r.required_fixes.push_back("run the check with its probes to see whether mlockall works");
      } else {
        r.required_fixes.push_back(memlock_fix);
        r.advice.erase(std::remove(r.advice.begin(), r.advice.end(), memlock_fix), r.advice.end());
      }
    }
  }
  {
    std::string v = r.cpu_dma_latency.ok ? "writable (the loop can hold C-states shallow)"
                    : r.cpu_dma_latency.tried ? concat({"not writable: ", r.cpu_dma_latency.detail})
                                              : std::string("not probed");
    item("/dev/cpu_dma_latency", r.cpu_dma_latency.ok ? CheckLevel::kOk : CheckLevel::kWarn, v);
    if (!r.cpu_dma_latency.ok && r.cpu_dma_latency.tried) {
      r.advice.push_back(
          "give the loop's user write access to /dev/cpu_dma_latency (a udev rule) so it can hold exit latency at 0");
    }
  }
  {
    std::string v = r.online_cpus > 0 ? std::to_string(r.online_cpus) : std::string("unknown");
    if (!r.online.empty()) {
      v += " (";
      v += formatCpuList(r.online);
      v += ')';
    }
    item("online CPUs", r.online_cpus > 1 ? CheckLevel::kOk : CheckLevel::kWarn, v);
    if (r.cpu >= 0 && !r.online.empty() && !contains(r.online, r.cpu)) {
      std::string fix = "core ";
      fix += std::to_string(r.cpu);
      fix += " is not online: choose one of ";
      fix += formatCpuList(r.online);
      r.required_fixes.push_back(fix);
    }
  }
  {
    // The kernel ignores timer slack for SCHED_FIFO threads; it only matters for the SCHED_OTHER fallback.
    if (!r.timer_slack_ns) {
      item("timer slack", fifo_ok ? CheckLevel::kOk : CheckLevel::kWarn, "unknown");
    } else {
      std::string v = std::to_string(*r.timer_slack_ns);
      v += " ns";
      const bool small = *r.timer_slack_ns <= 1000;
      if (fifo_ok) v += " (ignored for SCHED_FIFO threads)";
      item("timer slack", small || fifo_ok ? CheckLevel::kOk : CheckLevel::kWarn, v);
      if (!small && !fifo_ok) {
        r.advice.push_back("without SCHED_FIFO, the loop thread should set its timer slack to 1 ns "
                           "(prctl PR_SET_TIMERSLACK)");
      }
    }
  }

  r.ready = r.preempt == PreemptModel::kRt && isolated_ok && fifo_ok && r.mlockall.ok && r.required_fixes.empty();
  if (r.ready) {
    r.verdict = "ready for production";
    if (!r.advice.empty()) {
      r.verdict += " (also advised: ";
      r.verdict += join(r.advice, "; ");
      r.verdict += ')';
    }
  } else {
    r.verdict = "not ready: ";
    r.verdict += join(r.required_fixes, "; ");
    if (!r.advice.empty()) {
      r.verdict += "; also advised: ";
      r.verdict += join(r.advice, "; ");
    }
  }
}

RtCheckReport runRtCheck(const RtCheckOptions& options) {
  RtCheckReport report;
  report.priority = options.priority;
  report.cpu = options.cpu;
  readRtFacts(options.root, report);
  if (options.probe) probeRtProcess(report);
  evaluateRtCheck(report);
  return report;
}

// ---------------------------------------------------------------------------------------------------------- output

std::string RtCheckReport::toText() const {
  std::size_t width = 0;
  for (const RtCheckItem& i : items) width = std::max(width, i.name.size());
  std::string out;
  for (const RtCheckItem& i : items) {
    out += "  ";
    out += i.name;
    out.append(width - i.name.size() + 2, ' ');
    const std::string level = toString(i.level);
    out += level;
    out.append(6 - level.size(), ' ');
    out += i.value;
    out += '\n';
  }
  out += "verdict: ";
  out += verdict;
  out += '\n';
  return out;
}

std::string RtCheckReport::toJson() const {
  auto optList = [](const std::optional<std::vector<int>>& l) {
    return l ? jsonString(l->empty() ? std::string() : formatCpuList(*l)) : std::string("null");
  };
  std::string s = "{\"kernel_release\":";
  s += jsonString(kernel_release);
  s += ",\"kernel_version\":";
  s += jsonString(kernel_version);
  s += ",\"machine\":";
  s += jsonString(machine);
  s += ",\"preempt\":";
  s += jsonString(toString(preempt));
  s += ",\"preempt_source\":";
  s += jsonString(preempt_source);
  s += ",\"online_cpus\":";
  s += std::to_string(online_cpus);
  s += ",\"isolated\":";
  s += optList(isolated);
  s += ",\"nohz_full\":";
  s += optList(nohz_full);
  s += ",\"governors\":[";
  for (std::size_t i = 0; i < governors.size(); ++i) {
    if (i) s += ',';
    s += "{\"cpu\":";
    s += std::to_string(governors[i].cpu);
    s += ",\"governor\":";
    s += jsonString(governors[i].governor);
    s += '}';
  }
  s += "],\"rtprio\":";
  s += limitJson(rtprio);
  s += ",\"memlock_bytes\":";
  s += limitJson(memlock);
  s += ",\"cap_sys_nice\":";
  s += cap_sys_nice ? (*cap_sys_nice ? "true" : "false") : "null";
  s += ",\"cap_ipc_lock\":";
  s += cap_ipc_lock ? (*cap_ipc_lock ? "true" : "false") : "null";
  s += ",\"sched_fifo\":";
  s += probeJson(sched_fifo);
  s += ",\"mlockall\":";
  s += probeJson(mlockall);
  s += ",\"cpu_dma_latency\":";
  s += probeJson(cpu_dma_latency);
  s += ",\"timer_slack_ns\":";
  s += timer_slack_ns ? std::to_string(*timer_slack_ns) : std::string("null");
  s += ",\"priority\":";
  s += std::to_string(priority);
  s += ",\"cpu\":";
  s += std::to_string(cpu);
  s += ",\"items\":[";
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) s += ',';
    s += "{\"name\":";
    s += jsonString(items[i].name);
    s += ",\"level\":";
    s += jsonString(toString(items[i].level));
    s += ",\"value\":";
    s += jsonString(items[i].value);
    s += '}';
  }
  s += "],\"ready\":";
  s += ready ? "true" : "false";
  s += ",\"required_fixes\":";
  s += stringsJson(required_fixes);
  s += ",\"advice\":";
  s += stringsJson(advice);
  s += ",\"verdict\":";
  s += jsonString(verdict);
  s += '}';
  return s;
}

}  // namespace agi::rt
