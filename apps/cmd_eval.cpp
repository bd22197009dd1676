#include "commands.h"

namespace reodesic::cli {

void register_eval(CLI::App& app) {
  auto* sub = app.add_subcommand("eval", "(not yet implemented)");
  sub->callback([] {});
}

}  // namespace reodesic::cli
