#include "commands.h"

namespace reodesic::cli {

void register_info(CLI::App& app) {
  auto* sub = app.add_subcommand("info", "(not yet implemented)");
  sub->callback([] {});
}

}  // namespace reodesic::cli
