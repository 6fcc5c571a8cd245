// Placeholder until its issue lands: the subcommand is absent from the CLI.
#include "command.hpp"

namespace formsim::apps {
void AddRunCommand(CLI::App& /*app*/, CommandContext& /*ctx*/) {}
}  // namespace formsim::apps
