#pragma once
// The matcher's parameters and ablation switches as command-line options, shared by `match` and
// `bench` (which passes the words after `--` through them).
#include <CLI/CLI.hpp>

#include "reodesic/match/matcher.h"

namespace reodesic::cli {

struct MatchFlags {
  bool no_refine = false, no_flip = false, no_reodesic_filter = false, no_hks_filter = false;
  bool no_consistency = false, plain_geodesics = false, complete = false, dense_geodesic = false, dense_heat = false;
  bool no_polish = false;
  double dense_ratio_slack = -1;  // < 0: the same as --ratio-slack
  int threads = 0;
};

void add_match_options(CLI::App& app, MatchOptions& options, MatchFlags& flags);
// Folds the switches into the options (call after parsing).
void apply_flags(MatchOptions& options, const MatchFlags& flags);

}  // namespace reodesic::cli
