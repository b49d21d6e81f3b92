#include "cli/commands.h"
#include "core/error.h"

namespace sagitta::cli {

// Placeholder until the track stage lands: the subcommand exists (so --help works) and fails
// clearly instead of pretending to work.
void AddTrackCommand(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand("track", "track stage (not yet implemented in this build)");
  cmd->callback([] { throw ProcessingError("'sagitta track' is not implemented in this build"); });
}

}  // namespace sagitta::cli
