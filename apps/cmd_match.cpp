#include "commands.h"

namespace reodesic::cli {

void register_match(CLI::App& app) {
  auto* sub = app.add_subcommand("match", "(not yet implemented)");
  sub->callback([] {});
}

}  // namespace reodesic::cli
