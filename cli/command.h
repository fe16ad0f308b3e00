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
  int (*run)();                    // flags are parsed before run() is called
};

const std::vector<Command>& Commands();

// Progress on stderr, prefixed with the seconds since the command started.
void Progress(const std::string& message);

// Registered commands (one file each).
Command SimulateCommand();

}  // namespace omma::cli

#endif  // OMMA_CLI_COMMAND_H_
