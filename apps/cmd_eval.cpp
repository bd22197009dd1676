// reodesic eval TARGET MAP TRUTH [--json] [--curve CSV] [--html REPORT --source SOURCE] [--isometry --source SOURCE]:
// measures a map against ground truth.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "commands.h"
#include "reodesic/core/errors.h"
#include "reodesic/core/parallel.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/eval/reflection.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/match/truth_isometry.h"
#include "reodesic/viz/html_report.h"

namespace reodesic::cli {
namespace {

struct EvalArgs {
  std::string target, map, truth, curve, html, source, symmetry;
  bool json = false, isometry = false;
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
  sub->add_option("TARGET", args->target, "target mesh (OFF, OBJ, PLY or STL)")->required();
  sub->add_option("MAP", args->map, "map: one line per source vertex, the target vertex or -1")->required();
  sub->add_option("TRUTH", args->truth, "ground truth: lines \"i j\" (source vertex, target vertex)")->required();
  sub->add_flag("--json", args->json, "print the result as JSON");
  sub->add_option("--curve", args->curve, "write the error-fraction curve as CSV (threshold,fraction)");
  auto* html = sub->add_option("--html", args->html,
                               "write a self-contained HTML report: colours through the map, error heat map, curve");
  auto* source_option = sub->add_option("--source", args->source, "source mesh (required with --html and --isometry)");
  html->needs(source_option);
  sub->add_flag("--isometry", args->isometry,
                "also polish the source's 50 farthest-point samples from their true images and from the map's, and print "
                "both distortions: where the map's is lower, an isometry score prefers it to the truth")
      ->needs(source_option);
  sub->add_option("--symmetry", args->symmetry,
                  "the target's mirror symmetry (from `reodesic symmetry`): also D_grd against the mirrored truth, and "
                  "whether the map is flipped (nearer the mirrored truth)");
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
    nlohmann::json json = to_json(result);
    std::optional<EvalResult> mirrored;
    if (!args->symmetry.empty()) {
      const std::vector<int> symmetry = read_map(args->symmetry);
      if (static_cast<int>(symmetry.size()) != target.num_vertices())
        throw InvalidInputError(fmt::format("{}: {} lines, but the target {} has {} vertices", args->symmetry,
                                            symmetry.size(), args->target, target.num_vertices()));
      EvalOptions mo = options;
      mo.truth_name = args->truth + " mirrored by " + args->symmetry;
      mirrored = evaluate_map(target, map, mirrored_truth(truth, symmetry), mo);
      json["mirrored"] = to_json(*mirrored, false);
      json["flipped"] = mirrored->d_grd < result.d_grd;
    }
    std::optional<TruthIsometry> iso;
    if (args->isometry) {
      const Mesh source_mesh = read_mesh(args->source);
      try {
        iso = truth_isometry(source_mesh, target, map, truth);
      } catch (const InvalidInputError& e) {
        throw InvalidInputError(args->map + ": " + e.what());
      }
      json["isometry"] = {{"samples", iso->samples},         {"truth_seeded", iso->truth_seeded},
                          {"truth_polished", iso->truth_polished}, {"map_seeded", iso->map_seeded},
                          {"map_polished", iso->map_polished},     {"truth_polish_drift", iso->truth_polish_drift}};
    }
    if (args->json) {
      fmt::print("{}\n", json.dump(2));
      return;
    }
    print_text(result);
    if (mirrored)
      fmt::print("mirrored truth     D_grd {:.4f}: {}\n", mirrored->d_grd,
                 mirrored->d_grd < result.d_grd ? "flipped (nearer the mirrored truth)" : "not flipped");
    if (iso)
      fmt::print("sample distortion  truth {:.3f} -> {:.3f} polished, map {:.3f} -> {:.3f} polished (mean edge lengths, {} "
                 "samples): {}\n",
                 iso->truth_seeded, iso->truth_polished, iso->map_seeded, iso->map_polished, iso->samples,
                 iso->map_polished < iso->truth_polished ? "the map is the better isometry" : "the truth is the better isometry");
  });
}

}  // namespace reodesic::cli
