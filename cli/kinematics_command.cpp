#include "cli/commands.h"
#include "core/error.h"

namespace sagitta::cli {

// Placeholder until the kinematics stage lands: the subcommand exists (so --help works) and fails
// clearly instead of pretending to work.
void AddKinematicsCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("kinematics", "kinematics stage (not yet implemented in this build)");
  cmd->callback([] { throw ProcessingError("'sagitta kinematics' is not implemented in this build"); });
}

}  // namespace sagitta::cli
