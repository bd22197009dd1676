#include "commands.h"

namespace reodesic::cli {

void register_demo(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "(not yet implemented)");
  sub->callback([] {});
}

}  // namespace reodesic::cli
