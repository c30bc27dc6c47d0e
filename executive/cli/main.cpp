// agi: the command-line entry of the flight stack. Subcommands are a table, not an if/else chain.
#include <sys/prctl.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "executive/cli/commands.hpp"
#include "executive/processes/camera_process.hpp"
#include "executive/flight/compare.hpp"
#include "executive/processes/estimator_process.hpp"
#include "executive/processes/betaflight_process.hpp"
#include "executive/processes/firmware_process.hpp"
#include "hardware/hardware_command.hpp"
#include "bench/system/ipc_bench_command.hpp"
#include "bench/system/latency_stand.hpp"
#include "executive/processes/perception_process.hpp"
#include "executive/replay/replay.hpp"
#include "executive/cli/roudi_command.hpp"
#include "rt_tools/trace/trace_command.hpp"
#include "modules/core/params.hpp"

namespace {

using agi::ConfigError;

int runCompare(const std::vector<std::string>& args) { return agi::runCompareCommand(args, AGI_SOURCE_DIR); }

int runLatencyStand(const std::vector<std::string>& args) {
  return agi::runLatencyStandCommand(args, AGI_SOURCE_DIR);
}

int runReplay(const std::vector<std::string>& args) { return agi::runReplayCommand(args); }
int runTrace(const std::vector<std::string>& args) { return agi::runTraceCommand(args, AGI_SOURCE_DIR); }
int runRouDi(const std::vector<std::string>& args) { return agi::runRouDiCommand(args); }
int runEstimator(const std::vector<std::string>& args) { return agi::runEstimatorCommand(args); }

int runIpcBench(const std::vector<std::string>& args) { return agi::runIpcBenchCommand(args, AGI_SOURCE_DIR); }

int runCamera(const std::vector<std::string>& args) { return agi::runCameraCommand(args); }

int runPerception(const std::vector<std::string>& args) { return agi::runPerceptionCommand(args); }

// One entry per subcommand: its name, one line for `agi --help`, and the function that takes the words after the
// name (it parses them itself, with rt_tools/command_line.hpp, and answers --help). README.md says how to add one.
struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

const Subcommand kSubcommands[] = {
    {"fly", "a simulated flight through the executive: summary, log, plot, optional trace and input log",
     &agi::cli::runFly},
    {"plan", "what the configuration's reference asks of the vehicle, before flying it; optionally as CSV",
     &agi::cli::runPlan},
    {"compare", "one mission, several pipelines: RMSE, max error, peak thrust, controller compute in one table",
     &runCompare},
    {"check", "load and validate configurations without flying", &agi::cli::runCheck},
    {"rt-check", "is this machine ready for real-time flight, and what to change", &agi::cli::runRtCheck},
    {"rt-bench", "the executive's wake-up latency against cyclictest in the same run", &agi::cli::runRtBench},
    {"latency-stand", "the paper's load-cell latency experiment: dead time and first-order lag per configuration",
     &runLatencyStand},
    {"replay", "re-run a recorded flight's pilot on its input log: every command bit-identical, or the first "
               "difference",
     &runReplay},
    {"trace", "a flight's execution trace: export it for Perfetto, or report its latencies", &runTrace},
    {"roudi", "the iceoryx daemon for the processes of a flight, until Ctrl-C", &runRouDi},
    {"ipc-bench", "one-way latency of iceoryx topics against a UNIX socket, 256 B to 4 MiB", &runIpcBench},
    {"estimator", "an EKF in its own process on the executive's sensor topics (needs agi roudi)", &runEstimator},
    {"camera", "synthetic depth frames of the track's gates from the executive's telemetry, on the camera topic",
     &runCamera},
    {"perception", "gate detections in the camera frames (zero-copy), on the detections topic", &runPerception},
    {"firmware", "the simulated vehicle with our firmware behind a serial line (pty or port), mocap over UDP",
     &agi::runFirmwareCommand},
    {"betaflight", "the simulated vehicle with the genuine Betaflight SITL behind a serial line (SBUS or offboard "
                   "radio packets in), mocap over UDP",
     &agi::runBetaflightCommand},
    {"hardware", "a platform's thrust, current and flight-time budget and its mass and inertia; serial-port check",
     &agi::runHardwareCommand},
    {"identify", "thrust map, torque coefficient and motor time constant from a thrust-stand CSV", &agi::runIdentifyCommand},
};

const Subcommand* find(std::string_view name) {
  for (const Subcommand& c : kSubcommands) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

void listCommands(std::FILE* out) {
  std::fprintf(out, "usage: agi COMMAND [ARGUMENTS]   (agi help COMMAND, or agi COMMAND --help: its options)\n\n"
                    "commands:\n");
  for (const Subcommand& c : kSubcommands) std::fprintf(out, "  %-14s %s\n", c.name, c.summary);
}

// `agi --help`: the commands, then every command's options (each command prints its own help).
int helpAll() {
  listCommands(stdout);
  for (const Subcommand& c : kSubcommands) {
    std::printf("\n---- agi %s\n", c.name);
    std::fflush(stdout);
    c.run({"--help-all"});  // with the options of a command's own subcommands (agi trace export|report)
  }
  std::fflush(stdout);
  return 0;
}

int dispatch(const Subcommand& c, const std::vector<std::string>& args) {
  try {
    return c.run(args);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "agi %s: configuration error: %s\n", c.name, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agi %s: error: %s\n", c.name, e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // A process that a flight started (ipc_session.hpp sets AGI_EXIT_WITH_PARENT for its children) stops when the
  // flight's process dies, even by kill -9 or abort: no daemon or estimator outlives the flight that needed it.
  if (const char* v = std::getenv("AGI_EXIT_WITH_PARENT"); v != nullptr && std::strcmp(v, "1") == 0) {
    ::unsetenv("AGI_EXIT_WITH_PARENT");  // not inherited further
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  }
  if (argc < 2) {
    listCommands(stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h") return helpAll();
  if (name == "help") {  // agi help [COMMAND]
    if (argc < 3) return helpAll();
    const Subcommand* c = find(argv[2]);
    if (c == nullptr) {
      std::fprintf(stderr, "agi help: unknown command '%s'\n", argv[2]);
      listCommands(stderr);
      return 2;
    }
    return dispatch(*c, {"--help"});
  }
  const Subcommand* c = find(name);
  if (c == nullptr) {
    std::fprintf(stderr, "agi: unknown command '%s'\n", argv[1]);
    listCommands(stderr);
    return 2;
  }
  return dispatch(*c, std::vector<std::string>(argv + 2, argv + argc));
}
