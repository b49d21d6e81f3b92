#include "cli/commands.h"
#include "core/error.h"

namespace sagitta::cli {

// Placeholder until the synth stage lands: the subcommand exists (so --help works) and fails
// clearly instead of pretending to work.
void AddSynthCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("synth", "synth stage (not yet implemented in this build)");
  cmd->callback([] { throw ProcessingError("'sagitta synth' is not implemented in this build"); });
}

}  // namespace sagitta::cli
