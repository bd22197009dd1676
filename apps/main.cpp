// reodesic: dense correspondence between nearly isometric shapes under topological noise
// (Sahillioglu & Horsman, "Augmented Paths and Reodesics for Topologically-Stable Matching").
#include <cstdio>
#include <exception>

#include <fmt/core.h>

#include "commands.h"
#include "reodesic/core/errors.h"

int main(int argc, char** argv) {
  CLI::App app{"reodesic: dense point-to-point correspondence between nearly isometric triangle meshes,\n"
               "robust to topological noise (Sahillioglu & Horsman, augmented paths and reodesics)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "reodesic 0.1.0");
  reodesic::cli::register_info(app);
  reodesic::cli::register_eval(app);
  reodesic::cli::register_demo(app);
  reodesic::cli::register_match(app);
  reodesic::cli::register_bench(app);
  reodesic::cli::register_perturb(app);
  reodesic::cli::register_symmetry(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const reodesic::Error& e) {
    fmt::print(stderr, "reodesic: error: {}\n", e.what());
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "reodesic: error: out of memory\n");
    return 5;
  } catch (const std::exception& e) {
    fmt::print(stderr, "reodesic: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
