#include <filesystem>
#include <memory>
#include <string>

#include <fmt/core.h>

#include "commands.h"
#include "match_options.h"
#include "reodesic/core/parallel.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/io/atomic_file.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/viz/html_report.h"

namespace reodesic::cli {

void register_match(CLI::App& app) {
  struct Args {
    std::string source, target, map, report, html, ply_out;
    bool quiet = false;
    bool verbose = false;
    MatchOptions options;
    MatchFlags flags;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("match", "Dense correspondence from SOURCE to TARGET, computed from scratch");
  sub->add_option("SOURCE", args->source, "source mesh (OFF, OBJ, PLY or STL)")->required();
  sub->add_option("TARGET", args->target, "target mesh (OFF, OBJ, PLY or STL)")->required();
  sub->add_option("-o,--output", args->map, "MAP: one line per source vertex, its target vertex or -1")->required();
  sub->add_option("--report", args->report, "JSON report: parameters, brute-force/sparse/robust maps, D_iso, stage times");
  sub->add_option("--html", args->html, "write a self-contained HTML report: both shapes in 3D, colours carried through the map");
  sub->add_option("--ply-out", args->ply_out, "write DIR/source.ply and DIR/target.ply coloured like the HTML report");
  sub->add_flag("-q,--quiet", args->quiet, "no progress lines on stderr");
  sub->add_flag("-v,--verbose", args->verbose, "also one line per candidate of the selection (orientation agreement, polished distortion)");
  add_match_options(*sub, args->options, args->flags);
  sub->callback([args] {
    apply_flags(args->options, args->flags);
    if (!args->html.empty()) require_html_viewer();  // before the match, not after it
    ThreadLimit limit(args->flags.threads);
    if (!args->quiet) args->options.progress = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
    if (!args->quiet && args->verbose) args->options.detail = args->options.progress;
    const Mesh source = read_mesh(args->source);
    const Mesh target = read_mesh(args->target);
    args->options.source_name = args->source;
    args->options.target_name = args->target;
    const MatchResult result = match(source, target, args->options);
    write_map(args->map, result.map);
    if (!args->report.empty()) {
      nlohmann::json report = match_report(result, args->options);
      report["source"] = args->source;
      report["target"] = args->target;
      write_file_atomically(args->report, [&](std::ostream& out) { out << report.dump(2) << '\n'; });
    }
    if (!args->html.empty()) {
      HtmlReportInput html{&source, &target, &result.map, robust_pairs(result), nullptr, {}, {},
                           args->source + " -> " + args->target};
      write_html_report(args->html, html);
    }
    if (!args->ply_out.empty()) write_coloured_meshes(args->ply_out, source, target, result.map);
    if (!args->quiet)
      fmt::print(stderr, "matched {} of {} source vertices in {:.2f} s -> {}\n",
                 result.source_vertices - result.dense.unmatched, result.source_vertices, result.times.total, args->map);
  });
}

}  // namespace reodesic::cli
