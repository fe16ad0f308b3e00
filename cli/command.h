// The omma subcommands: each a thin call into the libraries.
#ifndef OMMA_CLI_COMMAND_H_
#define OMMA_CLI_COMMAND_H_

#include <string>
#include <vector>

namespace omma::cli {

// One mode of a command (`omma eval calib`, `omma calibrate --method
// zhang-pairs`): its own help page and the flags it reads besides the
// command's own.
struct Mode {
  std::string name;
  std::string spelled;             // how a command line selects it
  std::string usage;               // for `omma COMMAND <spelled> --help`
  std::vector<std::string> flags;  // read by this mode only
};

struct Command {
  std::string name;
  std::string summary;  // one line for `omma --help`
  std::string usage;    // synopsis and description for `omma NAME --help`
  std::vector<std::string> flags;  // the gflags every mode reads
  // Flags are parsed before run() is called; `positional` holds the
  // arguments that are not flags (e.g. the mode of `omma eval calib`).
  int (*run)(const std::vector<std::string>& positional);
  bool takes_positional = false;
  // A command with modes: `selected_mode` tells, after the flags are
  // parsed, which mode the command line names ("" when it names none, then
  // `default_mode` applies when set); `mode_key` names the choice in
  // messages ("--method", "the mode"). Every flag set on the command line
  // must be in `flags` or the selected mode's flags.
  std::vector<Mode> modes;
  std::string (*selected_mode)(const std::vector<std::string>& positional) =
      nullptr;
  std::string default_mode;
  std::string mode_key;
};

const std::vector<Command>& Commands();

// Progress on stderr, prefixed with the seconds since the command started.
void Progress(const std::string& message);

// Registered commands (one file each).
Command SimulateCommand();
Command DesignCommand();
Command BoardCommand();
Command CalibrateCommand();
Command DetectCommand();
Command EvalCommand();
Command ExportCommand();
Command InfoCommand();
Command InspectCommand();
Command MeasureCommand();
Command ReconstructCommand();
Command RenderSceneCommand();
Command RenderSpotCommand();
Command PlanCommand();

}  // namespace omma::cli

#endif  // OMMA_CLI_COMMAND_H_
