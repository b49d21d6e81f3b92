#include "cli/commands.h"
#include "core/error.h"

namespace sagitta::cli {

// Placeholder until the run stage lands: the subcommand exists (so --help works) and fails
// clearly instead of pretending to work.
void AddRunCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("run", "run stage (not yet implemented in this build)");
  cmd->callback([] { throw ProcessingError("'sagitta run' is not implemented in this build"); });
}

}  // namespace sagitta::cli
