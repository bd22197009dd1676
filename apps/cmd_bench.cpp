#include "commands.h"

namespace reodesic::cli {

void register_bench(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "(not yet implemented)");
  sub->callback([] {});
}

}  // namespace reodesic::cli
