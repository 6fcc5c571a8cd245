// formsim: the command-line front end. Thin: it parses arguments and calls the libraries.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>

#include "command.hpp"
#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/core/version.hpp"

int main(int argc, char** argv) {
  using namespace formsim::apps;
  CLI::App app{"formsim: physics-simulation testbed for multi-robot formation control (Nash DMPC)"};
  app.set_version_flag("--version", std::string("formsim ") + formsim::kVersion);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.require_subcommand(0, 1);
  // Global options also after the command (formsim run W --log-level warn), as users type them: a
  // subcommand hands the options it does not know to this one. Set before the subcommands, which inherit it.
  app.fallthrough();
  app.footer(
      "Exit codes: 0 success, 1 runtime failure, 2 bad input (nothing was run), 3 the run completed but missed\n"
      "a threshold of its world's expect: (or --expect), 130 interrupted (SIGINT), 143 terminated (SIGTERM).\n"
      "Run 'formsim COMMAND --help' for a command's options.");
  app.parse_complete_callback([&] { formsim::SetupLogging(log_level); });

  CommandContext ctx;
  AddRunCommand(app, ctx);
  AddModelCommand(app, ctx);
  AddDmpcSolveCommand(app, ctx);
  AddRenderCommand(app, ctx);
  AddPlotCommand(app, ctx);
  AddSweepCommand(app, ctx);
  AddReportCommand(app, ctx);
  AddViewCommand(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  } catch (const formsim::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "formsim: error: %s\n", e.what());
    return kExitFailure;
  }
  return ctx.exit_code;
}
