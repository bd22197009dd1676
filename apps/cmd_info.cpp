// `reodesic info MESH [--json]`: what the reader made of a mesh file, and how awkward the mesh is.
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/ranges.h>

#include "commands.h"
#include "reodesic/check/mesh_info.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/match/matcher.h"

namespace reodesic::cli {
namespace {

struct InfoOptions {
  std::string mesh;
  bool json = false;
};

void run_info(const InfoOptions& opt) {
  const MeshInfo info = mesh_info(read_mesh(opt.mesh));
  if (opt.json) {
    nlohmann::json j = to_json(info);
    j["file"] = opt.mesh;
    fmt::print("{}\n", j.dump(2));
    return;
  }
  auto row = [](const char* label, const std::string& value) { fmt::print("{:<24}{}\n", label, value); };
  auto count = [&](const char* label, int n) { row(label, fmt::format("{}", n)); };
  row("file", opt.mesh);
  count("vertices", info.vertices);
  count("faces", info.faces);
  count("edges", info.edges);
  count("connected components", info.connected_components);
  count("boundary loops", info.boundary_loops);
  count("boundary edges", info.boundary_edges);
  // The matcher counts the shortest holes as closed, and as short walks as no loop (pinhole_edges).
  const double pin = MatchOptions{}.pinhole_edges;
  auto lengths = [](const std::vector<double>& l) {
    std::vector<std::string> shown;
    for (std::size_t k = 0; k < l.size() && k < 8; ++k) shown.push_back(fmt::format("{:.1f}", l[k]));
    return fmt::format("{}{} mean edges", fmt::join(shown, ", "), l.size() > 8 ? ", ..." : "");
  };
  if (const int n = pinholes(info, pin); !info.loop_perimeters.empty())
    row("hole perimeters", lengths(info.loop_perimeters) +
                               (n > 0 ? fmt::format(" ({} pinhole{} of at most {:g}: the matcher counts {} as closed)", n,
                                                    n > 1 ? "s" : "", pin, n > 1 ? "them" : "it")
                                      : ""));
  if (const int n = spurs(info, pin); !info.spur_lengths.empty())
    row("open boundary walks", lengths(info.spur_lengths) + " (stuck at a non-manifold edge)" +
                                   (n > 0 ? fmt::format("; the matcher counts {} of at most {:g} as no boundary loop", n, pin) : ""));
  count("euler characteristic", info.euler_characteristic);
  // (2C - chi - B) / 2 counts handles on a manifold; a non-manifold vertex or edge (two sheets pinched
  // together, as on SCAPE mesh008) shifts chi, and the formula then gives no whole number.
  const bool manifold = info.non_manifold_edges == 0 && info.non_manifold_vertices == 0;
  row("genus", manifold ? fmt::format("{:g}", info.genus)
                        : fmt::format("{:g} (the manifold formula; the mesh is not a manifold)", info.genus));
  count("non-manifold edges", info.non_manifold_edges);
  count("non-manifold vertices", info.non_manifold_vertices);
  count("degenerate faces", info.degenerate_faces);
  count("inward faces", info.inward_faces);
  count("seam vertices", info.seam_vertices);
  count("unreferenced vertices", info.unreferenced_vertices);
  row("surface area", fmt::format("{:.6g}", info.surface_area));
  row("mean edge length", fmt::format("{:.6g}", info.mean_edge_length));
  row("bounding box min", fmt::format("{:.6g} {:.6g} {:.6g}", info.bbox_min[0], info.bbox_min[1], info.bbox_min[2]));
  row("bounding box max", fmt::format("{:.6g} {:.6g} {:.6g}", info.bbox_max[0], info.bbox_max[1], info.bbox_max[2]));
}

}  // namespace

void register_info(CLI::App& app) {
  auto opt = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info", "Print the topology and geometry statistics of a mesh (OFF, OBJ, PLY, STL)");
  sub->add_option("mesh", opt->mesh, "Mesh file (.off, .obj, .ply or .stl)")->required();
  sub->add_flag("--json", opt->json, "Print one JSON object instead of aligned text");
  sub->callback([opt] { run_info(*opt); });
}

}  // namespace reodesic::cli
