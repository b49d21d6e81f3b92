#include "cli/commands.h"
#include "core/error.h"

namespace sagitta::cli {

// Placeholder until the dynamics stage lands: the subcommand exists (so --help works) and fails
// clearly instead of pretending to work.
void AddDynamicsCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("dynamics", "dynamics stage (not yet implemented in this build)");
  cmd->callback([] { throw ProcessingError("'sagitta dynamics' is not implemented in this build"); });
}

}  // namespace sagitta::cli
