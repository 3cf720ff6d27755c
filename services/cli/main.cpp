// srq: the command-line tool. Subcommands live in services/cli/*_cmd.cpp and register themselves.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iostream>

#include "srq/base/errors.hpp"
#include "srq/base/heap.hpp"
#include "srq/services/cli_registry.hpp"

namespace srq::cli {

std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

CommandRegistrar::CommandRegistrar(int order, std::string name, CommandFactory factory) {
  commandRegistry().push_back({order, std::move(name), std::move(factory)});
}

}  // namespace srq::cli

int main(int argc, char** argv) {
  srq::keepFreedHeapMemory();  // frame buffers reuse their pages (srq/base/heap.hpp)
  CLI::App app{
      "srq: occlusion-aware risk assessment with simplified reachability quantification "
      "(Park et al., RA-L 2023)"};
  app.require_subcommand(1);
  auto& registry = srq::cli::commandRegistry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) {
    return a.order != b.order ? a.order < b.order : a.name < b.name;
  });
  for (const auto& entry : registry) {
    entry.factory(app);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const srq::cli::ExitStatus& status) {
    return status.code;
  } catch (const srq::Error& e) {
    // Subcommand callbacks run inside parse(); srq errors name their input.
    std::cerr << "srq: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "srq: unexpected error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
