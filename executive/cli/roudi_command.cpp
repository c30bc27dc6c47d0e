#include "executive/cli/roudi_command.hpp"

#include <cstdio>

#include "ipc/daemon.hpp"
#include "ipc/memory_config.hpp"
#include "ipc/roudi.hpp"
#include "rt_tools/command_line.hpp"

namespace agi {

int runRouDiCommand(const std::vector<std::string>& args) {
  auto app = cli::makeApp("agi roudi", "The iceoryx daemon (RouDi) for the processes of a flight, in the foreground "
                                       "until Ctrl-C or SIGTERM; or whether one runs; or its memory configuration.");
  ipc::RouDiOptions options;
  bool status = false;
  bool print = false;
  app->add_option("--config", options.config_path, "an iceoryx 2.0 RouDi TOML file, e.g. configs/iceoryx/roudi.toml "
                                                   "(default: the same pools, built in)")
      ->type_name("FILE");
  app->add_option("--wait", options.lock_wait_s, "wait up to S seconds for another RouDi of agi to stop first")
      ->check(cli::inRange(0.0, 3600.0))->type_name("S");
  CLI::Option* status_flag = app->add_flag("--status", status, "is a RouDi running? (exit code 0: yes, 1: no)");
  app->add_flag("--print-config", print, "the memory configuration as iceoryx TOML")->excludes(status_flag);
  if (const std::optional<int> code = cli::parse(*app, args)) return *code;
  if (status) {
    const ipc::DaemonStatus s = ipc::daemonStatus();
    std::printf("%s\n", s.detail.c_str());
    return s.running ? 0 : 1;
  }
  if (print) {
    std::vector<ipc::MemPoolSpec> pools = ipc::agiMemPools();
    std::string error;
    if (!options.config_path.empty() && !ipc::readRouDiToml(options.config_path, &pools, &error)) {
      std::fprintf(stderr, "agi roudi: %s\n", error.c_str());
      return 2;
    }
    std::printf("%s", ipc::toRouDiToml(pools).c_str());
    return 0;
  }
  return ipc::runRouDiUntilSignal(options);
}

}  // namespace agi
