#pragma once
// Each subcommand lives in its own apps/cmd_<name>.cpp: it parses its options and calls the library.
#include <CLI/CLI.hpp>

namespace reodesic::cli {

void register_info(CLI::App& app);
void register_eval(CLI::App& app);
void register_demo(CLI::App& app);
void register_match(CLI::App& app);
void register_bench(CLI::App& app);
void register_perturb(CLI::App& app);
void register_symmetry(CLI::App& app);

}  // namespace reodesic::cli
