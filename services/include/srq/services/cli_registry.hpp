#pragma once
// Subcommands of the `srq` command-line tool register themselves here, one file each under
// services/cli/, so adding a subcommand never touches main.cpp.

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace srq::cli {

/// Adds one subcommand (with its options and callback) to the top-level app.
using CommandFactory = std::function<void(CLI::App& app)>;

struct CommandEntry {
  int order = 0;  ///< position in `srq --help`
  std::string name;
  CommandFactory factory;
};

/// All registered subcommands, sorted by order then name.
std::vector<CommandEntry>& commandRegistry();

/// Static registrar: `const CommandRegistrar kReg{10, "visibility", &addVisibilityCommand};`
struct CommandRegistrar {
  CommandRegistrar(int order, std::string name, CommandFactory factory);
};

}  // namespace srq::cli

namespace srq::cli {

/// Thrown by a subcommand callback to end `srq` with a specific exit status (for example 1 when
/// some frames of a recording failed but the rest were processed).
struct ExitStatus {
  int code = 0;
};

}  // namespace srq::cli
