#include "cli/commands.h"
#include "core/error.h"

namespace sagitta::cli {

// Placeholder until the calibrate stage lands: the subcommand exists (so --help works) and fails
// clearly instead of pretending to work.
void AddCalibrateCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("calibrate", "calibrate stage (not yet implemented in this build)");
  cmd->callback([] { throw ProcessingError("'sagitta calibrate' is not implemented in this build"); });
}

}  // namespace sagitta::cli
