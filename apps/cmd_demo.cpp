// `reodesic demo [--write DIR] [--resolution N]`: the embedded example. Builds the procedural
// articulated figure in its rest pose (source), its bent pose (target) and the bent pose with a
// hand-to-hip tunnel (a second source, topological noise), checks them like `reodesic info`, and with
// --write stores them as a data set laid out like ../shared/data/<set>/ (meshes/, truth/, pairs.tsv).
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/core.h>
#include <fmt/ostream.h>

#include "commands.h"
#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"
#include "reodesic/io/atomic_file.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/match/matcher.h"
#include "reodesic/shapes/procedural.h"
#include "reodesic/viz/html_report.h"

namespace reodesic::cli {
namespace {

struct DemoArgs {
  std::string write_dir;
  int resolution = 2;
};

struct NamedMesh {
  std::string name;
  Mesh mesh;
};

struct Pair {
  const NamedMesh* source;
  const NamedMesh* target;
  std::vector<std::pair<int, int>> truth;  // "i i" over the source's referenced original vertices
};

// One line per mesh: the figures of `reodesic info` that say whether the mesh is what it should be.
void print_summary(const std::string& role, const NamedMesh& m) {
  const MeshInfo info = mesh_info(m.mesh);
  fmt::print("  {:<7}{:<15}{:>6} vertices {:>6} faces  components {}  genus {:g}  boundary edges {}  "
             "non-manifold {}/{}  unreferenced {}  area {:.4g}  mean edge {:.4g}\n",
             role, m.name, info.vertices, info.faces, info.connected_components, info.genus, info.boundary_edges,
             info.non_manifold_edges, info.non_manifold_vertices, info.unreferenced_vertices, info.surface_area,
             info.mean_edge_length);
}

void write_demo(const std::filesystem::path& dir, const std::vector<const NamedMesh*>& meshes,
                const std::vector<Pair>& pairs) {
  std::error_code ec;
  for (const char* sub : {"meshes", "truth"}) {
    std::filesystem::create_directories(dir / sub, ec);
    if (ec) throw IOError(fmt::format("{}: cannot create folder: {}", (dir / sub).string(), ec.message()));
  }
  for (const NamedMesh* m : meshes) write_mesh(dir / "meshes" / (m->name + ".off"), m->mesh);
  for (const Pair& p : pairs)
    write_file_atomically(dir / "truth" / (p.source->name + "__" + p.target->name + ".txt"), [&](std::ostream& out) {
      for (const auto& [i, j] : p.truth) fmt::print(out, "{} {}\n", i, j);
    });
  write_file_atomically(dir / "pairs.tsv", [&](std::ostream& out) {
    fmt::print(out, "source\ttarget\ttruth\n");
    for (const Pair& p : pairs)
      fmt::print(out, "meshes/{}.off\tmeshes/{}.off\ttruth/{}__{}.txt\n", p.source->name, p.target->name,
                 p.source->name, p.target->name);
  });
}

// The pair's HTML report (README "Seeing the map"): in DIR/reports/ with --write, else in the temporary
// folder. Skipped with a note when the viewer was not built into this binary.
void write_report(const DemoArgs& args, const Pair& p, const MatchResult& m, const EvalResult& e) {
  if (!html_viewer_available()) {
    fmt::print("  report: not written (the HTML viewer was not built: node/npm were missing)\n");
    return;
  }
  const std::filesystem::path dir = args.write_dir.empty() ? std::filesystem::temp_directory_path() / "reodesic-demo"
                                                           : std::filesystem::path(args.write_dir) / "reports";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IOError(fmt::format("{}: cannot create folder: {}", dir.string(), ec.message()));
  const std::string name = p.source->name + "__" + p.target->name;
  fmt::print("  report: {}\n", write_demo_report(dir / (name + ".html"), p.source->mesh, p.target->mesh, m, p.truth, e,
                                                 p.source->name + " -> " + p.target->name));
}

void run_demo(const DemoArgs& args) {
  FigureOptions options;
  options.resolution = args.resolution;
  options.pose = 0.0;
  const NamedMesh rest{"figure_pose0", articulated_figure(options)};
  options.pose = 1.0;
  const NamedMesh bent{"figure_pose1", articulated_figure(options)};
  options.tunnel = true;
  const NamedMesh tunnel{"figure_tunnel", articulated_figure(options)};

  auto identity = [](const Mesh& source) {
    std::vector<std::pair<int, int>> truth;
    for (int v : referenced_vertices(source)) truth.emplace_back(v, v);
    return truth;
  };
  // Vertex i is the same body point in every pose; tube vertices (appended) and removed disc interiors
  // (unreferenced) have no counterpart.
  std::vector<std::pair<int, int>> tunnel_truth;
  for (const auto& [i, j] : identity(tunnel.mesh))
    if (i < bent.mesh.num_vertices()) tunnel_truth.emplace_back(i, j);
  const std::vector<Pair> pairs{{&rest, &bent, identity(rest.mesh)}, {&tunnel, &bent, tunnel_truth}};

  fmt::print("reodesic demo: procedural articulated figure, resolution {}\n", args.resolution);
  print_summary("source", rest);
  print_summary("target", bent);
  print_summary("source", tunnel);
  fmt::print("pairs (ground truth: the identity on shared vertices)\n");
  for (const Pair& p : pairs)
    fmt::print("  {} -> {}: {} truth lines\n", p.source->name, p.target->name, p.truth.size());

  if (!args.write_dir.empty()) {
    write_demo(args.write_dir, {&rest, &bent, &tunnel}, pairs);
    fmt::print("wrote {}/{{meshes,truth}}/ and pairs.tsv\n", args.write_dir);
  }

  // The main job: match each pair from scratch and evaluate against the known truth.
  for (const Pair& p : pairs) {
    MatchOptions match_options;
    match_options.progress = [](const std::string& line) { fmt::print("    {}\n", line); };
    fmt::print("match {} -> {}\n", p.source->name, p.target->name);
    const MatchResult m = match(p.source->mesh, p.target->mesh, match_options);
    const EvalResult e = evaluate_map(p.target->mesh, m.map, p.truth);
    fmt::print("  D_grd {:.3f} mean edge lengths, error/sqrt(area) {:.4f}, unmatched {:.1f} %, {:.2f} s\n", e.d_grd,
               e.d_area, 100.0 * e.unmatched_share, m.times.total);
    if (!args.write_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(std::filesystem::path(args.write_dir) / "maps", ec);
      if (ec) throw IOError(fmt::format("{}/maps: cannot create folder: {}", args.write_dir, ec.message()));
      const auto path = std::filesystem::path(args.write_dir) / "maps" / (p.source->name + "__" + p.target->name + ".txt");
      write_map(path, m.map);
      fmt::print("  map written to {}\n", path.string());
    }
    write_report(args, p, m, e);
  }
}

}  // namespace

void register_demo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  auto* sub = app.add_subcommand("demo", "Build the embedded example (procedural figure: two poses and a tunnel variant)");
  sub->add_option("--write", args->write_dir, "write the meshes (OFF), truth files and pairs.tsv into this folder");
  sub->add_option("--resolution", args->resolution, "figure resolution (Catmull-Clark levels, 0-4)")
      ->check(CLI::Range(0, 4));
  sub->callback([args] { run_demo(*args); });
}

}  // namespace reodesic::cli
