// reodesic eval TARGET MAP TRUTH [--json] [--curve CSV] [--html REPORT --source SOURCE]: measures a map against ground truth.
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/core.h>

#include "commands.h"
#include "reodesic/core/parallel.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/viz/html_report.h"

namespace reodesic::cli {
namespace {

struct EvalArgs {
  std::string target, map, truth, curve, html, source;
  bool json = false;
  int threads = 0;
};

void print_text(const EvalResult& r) {
  fmt::print("truth lines        {}\n", r.truth_lines);
  if (r.measured_lines > 0) {
    fmt::print("D_grd              {:.4f}   mean geodesic error / target mean edge length (Eq. 14)\n", r.d_grd);
    fmt::print("error / sqrt(area) {:.5f}\n", r.d_area);
    fmt::print("mean error         {:.6g}   target units\n", r.mean_error);
  } else {
    fmt::print("D_grd              n/a      no truth line is matched\n");
  }
  fmt::print("unmatched          {:.2f} %  ({} of {} truth lines map to -1)\n", 100.0 * r.unmatched_share,
             r.truth_lines - r.matched_lines, r.truth_lines);
  if (r.unreachable_lines > 0)
    fmt::print("unreachable        {:.2f} %  ({} lines predicted on another component than the truth)\n",
               100.0 * r.unreachable_share, r.unreachable_lines);
  // A few points of the error-fraction curve (Kim et al. 2011).
  std::string curve;
  for (std::size_t s = 0; s < r.thresholds.size(); s += 5)
    curve += fmt::format("  {:.2f}: {:.3f}", r.thresholds[s], r.fractions[s]);
  fmt::print("within threshold  {}\n", curve);
}

}  // namespace

void register_eval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* sub = app.add_subcommand("eval", "Measure a map against ground truth (D_grd, Eq. 14; error-fraction curve)");
  sub->add_option("TARGET", args->target, "target mesh (OFF, OBJ or PLY)")->required();
  sub->add_option("MAP", args->map, "map: one line per source vertex, the target vertex or -1")->required();
  sub->add_option("TRUTH", args->truth, "ground truth: lines \"i j\" (source vertex, target vertex)")->required();
  sub->add_flag("--json", args->json, "print the result as JSON");
  sub->add_option("--curve", args->curve, "write the error-fraction curve as CSV (threshold,fraction)");
  auto* html = sub->add_option("--html", args->html,
                               "write a self-contained HTML report: colours through the map, error heat map, curve");
  html->needs(sub->add_option("--source", args->source, "source mesh (required with --html: the colours come from it)"));
  sub->add_option("--threads", args->threads, "worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  sub->callback([args] {
    if (!args->html.empty()) require_html_viewer();
    const ThreadLimit limit(args->threads);
    const Mesh target = read_mesh(args->target);
    const std::vector<int> map = read_map(args->map);
    const auto truth = read_truth(args->truth);
    EvalOptions options;
    options.map_name = args->map;
    options.truth_name = args->truth;
    const EvalResult result = evaluate_map(target, map, truth, options);
    if (!args->curve.empty()) write_curve_csv(args->curve, result);
    if (!args->html.empty()) {
      const Mesh source = read_mesh(args->source);
      const std::vector<double> errors = target_vertex_errors(target.num_vertices(), truth, result);
      HtmlReportInput report{&source, &target, &map, {}, &errors, result.thresholds, result.fractions,
                           args->map + " (" + args->source + " -> " + args->target + ")"};
      write_html_report(args->html, report);
    }
    if (args->json)
      fmt::print("{}\n", to_json(result).dump(2));
    else
      print_text(result);
  });
}

}  // namespace reodesic::cli
