// omma: calibration and 3D measurement for a curved compound-eye camera.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/flags.h"
#include "model/file_io.h"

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

// A flag's default as a reader writes it: 0.2, not 0.20000000000000001.
std::string DefaultText(const gflags::CommandLineFlagInfo& info) {
  if (info.type == "double") {
    return FormatNumber(std::strtod(info.default_value.c_str(), nullptr));
  }
  return info.default_value;
}

void PrintFlags(const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    std::printf("  --%s (%s, default \"%s\")\n      %s\n", info.name.c_str(),
                info.type.c_str(), DefaultText(info).c_str(),
                info.description.c_str());
  }
}

std::string ModeNames(const Command& command) {
  std::string names;
  for (const Mode& m : command.modes) {
    names += (names.empty() ? "" : ", ") + m.name;
  }
  return names;
}

// The mode the command line selects (or the default one); null for a
// command without modes or when none is named and there is no default.
const Mode* SelectedMode(const Command& command,
                         const std::vector<std::string>& positional,
                         bool for_help) {
  if (command.modes.empty() || command.selected_mode == nullptr) {
    return nullptr;
  }
  std::string name = command.selected_mode(positional);
  if (name.empty() && !for_help) name = command.default_mode;
  if (name.empty()) return nullptr;
  for (const Mode& m : command.modes) {
    if (m.name == name) return &m;
  }
  throw std::invalid_argument(command.mode_key + ": expected one of " +
                              ModeNames(command) + ", got \"" + name + "\"");
}

void PrintCommandHelp(const Command& command, const Mode* mode) {
  if (mode != nullptr) {
    std::printf("%s\n\nFlags:\n", mode->usage.c_str());
    PrintFlags(command.flags);
    PrintFlags(mode->flags);
    return;
  }
  std::printf("%s\n", command.usage.c_str());
  if (!command.flags.empty()) {
    std::printf("\nFlags%s:\n", command.modes.empty() ? "" : " of every mode");
    PrintFlags(command.flags);
  }
  for (const Mode& m : command.modes) {
    std::printf("\nFlags of omma %s %s:\n", command.name.c_str(),
                m.spelled.c_str());
    PrintFlags(m.flags);
  }
  if (!command.modes.empty()) {
    std::printf("\nOne mode's page: omma %s %s --help\n", command.name.c_str(),
                command.modes.front().spelled.c_str());
  }
}

// The flags the command line may set: the command's, and the selected
// mode's (every mode's when none is selected: run() then says which is
// missing).
std::vector<std::string> ApplicableFlags(const Command& command,
                                         const Mode* mode) {
  std::vector<std::string> names = command.flags;
  for (const Mode& m : command.modes) {
    if (mode == nullptr || mode == &m) {
      names.insert(names.end(), m.flags.begin(), m.flags.end());
    }
  }
  return names;
}

// Rejects flags that were set but mean nothing to this command or mode.
void CheckFlagsApply(const Command& command, const Mode* mode) {
  const std::vector<std::string> names = ApplicableFlags(command, mode);
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  for (const gflags::CommandLineFlagInfo& info : all) {
    if (info.is_default) continue;
    if (std::find(names.begin(), names.end(), info.name) != names.end()) {
      continue;
    }
    const std::string where =
        "omma " + command.name + (mode == nullptr ? "" : " " + mode->spelled);
    throw std::invalid_argument("--" + info.name + " does not apply to `" +
                                where + "` (see " + where + " --help)");
  }
}

// One line: library messages (OpenCV's among them) may hold newlines.
std::string FlattenMessage(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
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
  // gflags sees "omma-NAME --flags ..." and leaves positional arguments.
  // Flag names may be written with dashes (--allow-missing) or, as gflags
  // defines them, underscores (--allow_missing). --help is taken out and
  // answered once the flags (which may select a mode) are parsed.
  std::string program = std::string("omma ") + command->name;
  bool help = false;
  std::vector<std::string> spelled;
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help = true;
      continue;
    }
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

  std::string message;
  try {
    CheckFlagSyntax(spelled);
    gflags::ParseCommandLineNonHelpFlags(&count, &flag_argv, true);
    std::vector<std::string> positional(flag_argv + 1, flag_argv + count);
    if (help) {
      PrintCommandHelp(*command, SelectedMode(*command, positional, true));
      return 0;
    }
    if (!positional.empty() && !command->takes_positional) {
      throw std::invalid_argument("unexpected argument \"" + positional[0] +
                                  "\" (flags are --name=value)");
    }
    const Mode* mode = SelectedMode(*command, positional, false);
    CheckFlagsApply(*command, mode);
    CheckFlagValues(ApplicableFlags(*command, mode));
    // The libraries' own logs (Ceres' warnings and errors) are not omma's
    // messages: every failure reaches the user as one line below.
    FLAGS_minloglevel = google::GLOG_FATAL;
    google::InitGoogleLogging(program.c_str());
    return command->run(positional);
  } catch (const std::bad_alloc&) {
    message =
        "out of memory: the input asks for more memory than this machine "
        "has (check its sizes and counts)";
  } catch (const std::filesystem::filesystem_error& e) {
    message = e.path1().string() + ": " + e.code().message();
  } catch (const std::exception& e) {
    message = e.what();
  }
  std::fprintf(stderr, "omma %s: error: %s\n", command->name.c_str(),
               FlattenMessage(message).c_str());
  return 1;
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
      SimulateCommand(),    DesignCommand(),    BoardCommand(),
      DetectCommand(),      CalibrateCommand(), EvalCommand(),
      ExportCommand(),      InfoCommand(),      InspectCommand(),
      MeasureCommand(),     PlanCommand(),      ReconstructCommand(),
      RenderSceneCommand(), RenderSpotCommand()};
  return commands;
}

}  // namespace omma::cli

int main(int argc, char** argv) { return omma::cli::Main(argc, argv); }
