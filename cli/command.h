// The omma subcommands: each a thin call into the libraries.
#ifndef OMMA_CLI_COMMAND_H_
#define OMMA_CLI_COMMAND_H_

#include <string>
#include <vector>

namespace omma::cli {

struct Command {
  std::string name;
  std::string summary;  // one line for `omma --help`
  std::string usage;    // synopsis and description for `omma NAME --help`
  std::vector<std::string> flags;  // the gflags this command reads
  // Flags are parsed before run() is called; `positional` holds the
  // arguments that are not flags (e.g. the mode of `omma eval calib`).
  int (*run)(const std::vector<std::string>& positional);
  bool takes_positional = false;
};

const std::vector<Command>& Commands();

// Progress on stderr, prefixed with the seconds since the command started.
void Progress(const std::string& message);

// Registered commands (one file each).
Command SimulateCommand();
Command BoardCommand();
Command CalibrateCommand();
Command DetectCommand();
Command EvalCommand();
Command InfoCommand();
Command MeasureCommand();
Command ReconstructCommand();
Command RenderSceneCommand();
Command RenderSpotCommand();

}  // namespace omma::cli

#endif  // OMMA_CLI_COMMAND_H_
