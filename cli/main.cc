// omma: calibration and 3D measurement for a curved compound-eye camera.
#include <gflags/gflags.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"

namespace omma::cli {
namespace {

const auto kStart = std::chrono::steady_clock::now();

void PrintMainHelp() {
  std::printf(
      "omma %s: calibrate a curved compound-eye camera and measure 3D with "
      "it.\n\nUsage: omma COMMAND [--flag=value ...]\n\nCommands:\n",
      OMMA_VERSION);
  for (const Command& c : Commands()) {
    std::printf("  %-12s %s\n", c.name.c_str(), c.summary.c_str());
  }
  std::printf(
      "\n`omma COMMAND --help` explains a command and its flags; flag names\n"
      "may be written with dashes or underscores (--allow-missing).\n");
}

void PrintCommandHelp(const Command& command) {
  std::printf("%s\n\nFlags:\n", command.usage.c_str());
  for (const std::string& name : command.flags) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    std::printf("  --%s (%s, default \"%s\")\n      %s\n", info.name.c_str(),
                info.type.c_str(), info.default_value.c_str(),
                info.description.c_str());
  }
}

// Rejects flags that were set but mean nothing to this command.
void CheckFlagsApply(const Command& command) {
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  for (const gflags::CommandLineFlagInfo& info : all) {
    if (info.is_default) continue;
    bool known = false;
    for (const std::string& name : command.flags) known |= name == info.name;
    if (!known) {
      throw std::invalid_argument("--" + info.name +
                                  " does not apply to `omma " + command.name +
                                  "` (see omma " + command.name + " --help)");
    }
  }
}

int Main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") ||
      !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    PrintMainHelp();
    return argc < 2 ? 1 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("omma %s\n", OMMA_VERSION);
    return 0;
  }
  const Command* command = nullptr;
  for (const Command& c : Commands()) {
    if (c.name == argv[1]) command = &c;
  }
  if (command == nullptr) {
    std::fprintf(stderr, "omma: unknown command \"%s\"; try omma --help\n",
                 argv[1]);
    return 2;
  }
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      PrintCommandHelp(*command);
      return 0;
    }
  }
  // gflags sees "omma-NAME --flags ..." and leaves positional arguments.
  std::string program = std::string("omma ") + command->name;
  // Flag names may be written with dashes (--allow-missing) or, as gflags
  // defines them, underscores (--allow_missing).
  std::vector<std::string> spelled;
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) == 0) {
      const size_t end = std::min(arg.find('='), arg.size());
      std::replace(arg.begin() + 2, arg.begin() + end, '-', '_');
    }
    spelled.push_back(arg);
  }
  std::vector<char*> args = {program.data()};
  for (std::string& arg : spelled) args.push_back(arg.data());
  int count = static_cast<int>(args.size());
  char** flag_argv = args.data();
  gflags::SetUsageMessage(command->usage);
  gflags::ParseCommandLineNonHelpFlags(&count, &flag_argv, true);
  try {
    std::vector<std::string> positional(flag_argv + 1, flag_argv + count);
    if (!positional.empty() && !command->takes_positional) {
      throw std::invalid_argument("unexpected argument \"" + positional[0] +
                                  "\" (flags are --name=value)");
    }
    CheckFlagsApply(*command);
    return command->run(positional);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omma %s: error: %s\n", command->name.c_str(),
                 e.what());
    return 1;
  }
}

}  // namespace

void Progress(const std::string& message) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - kStart)
          .count();
  std::fprintf(stderr, "[%6.1f s] %s\n", seconds, message.c_str());
}

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      SimulateCommand(),    BoardCommand(),       DetectCommand(),
      CalibrateCommand(),   EvalCommand(),        InfoCommand(),
      MeasureCommand(),     ReconstructCommand(), RenderSceneCommand(),
      RenderSpotCommand()};
  return commands;
}

}  // namespace omma::cli

int main(int argc, char** argv) { return omma::cli::Main(argc, argv); }
