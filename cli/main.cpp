// sagitta: side-view gait video -> joint kinematics and joint loads.
#include <exception>
#include <iostream>
#include <new>
#include <string_view>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "core/process_memory.h"

int main(int argc, char** argv) {
  using namespace sagitta;
  KeepFrameBuffersAllocated();  // page faults on every frame's buffers otherwise (core/process_memory.h)
  CLI::App app{"sagitta: side-view (sagittal) gait video -> joint kinematics and joint loads.\n"
               "Exit codes: 0 ok, 1 internal error (a bug), 2 usage error, 3 bad input, "
               "4 processing failed.",
               "sagitta"};
  app.set_version_flag("--version", std::string("sagitta ") + SAGITTA_VERSION);
  app.require_subcommand(1);
  cli::AddSynthCommand(app);
  cli::AddCalibrateCommand(app);
  cli::AddTrackCommand(app);
  cli::AddKinematicsCommand(app);
  cli::AddDynamicsCommand(app);
  cli::AddRunCommand(app);
  cli::AddBatchCommand(app);
  // One mistake, one exit code in every command (README "Exit codes"):
  //   2 usage: unknown option or command, missing required option/argument, a flag given a value;
  //   3 bad input: an option value that is not a valid number / choice, a missing or bad input
  //     file, bad data, an output path that is refused;
  //   4 processing failed on valid input; 1 a bug (an internal check), never for user mistakes.
  // Every message is one line, the file (or option) first.
  auto fail = [](const char* prefix, std::string_view what, int code) {
    std::cout.flush();
    std::cerr << "sagitta: " << prefix << OneLine(what) << "\n";
    return code;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ValidationError& e) {
    return fail("error: ", e.what(), kExitBadInput);  // e.g. --subject: File does not exist: s.yml
  } catch (const CLI::ConversionError& e) {
    return fail("error: ", e.what(), kExitBadInput);  // e.g. --cutoff abc
  } catch (const CLI::Success& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;  // --help, --version
  } catch (const CLI::ParseError& e) {
    std::string cmd = "sagitta";
    for (const CLI::App* sub : app.get_subcommands()) cmd += " " + sub->get_name();
    return fail("usage error: ", std::string(e.what()) + " (see '" + cmd + " --help')", kExitUsage);
  } catch (const UsageError& e) {
    return fail("usage error: ", e.what(), kExitUsage);
  } catch (const InputError& e) {
    return fail("error: ", e.what(), kExitBadInput);
  } catch (const ProcessingError& e) {
    return fail("processing failed: ", e.what(), kExitProcessing);
  } catch (const std::bad_alloc&) {
    return fail("processing failed: ", "out of memory", kExitProcessing);
  } catch (const std::exception& e) {
    return fail("internal error (please report): ", e.what(), kExitInternalError);
  }
  return kExitOk;
}
