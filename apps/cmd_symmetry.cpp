// `reodesic symmetry MESH... -o SYM`: the mirror symmetry of the most symmetric of the given poses (they
// share vertex ids), as a self-map: one line per vertex, its mirror vertex. For evaluating maps up to the
// left-right flip (eval/bench --symmetry).
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/core.h>

#include "commands.h"
#include "reodesic/core/errors.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/eval/reflection.h"
#include "reodesic/io/mesh_io.h"

namespace reodesic::cli {
namespace {

struct SymmetryArgs {
  std::vector<std::string> meshes;
  std::string out;
};

void run_symmetry(const SymmetryArgs& a) {
  std::optional<Reflection> best;
  std::string best_name;
  int vertices = -1;
  for (const std::string& name : a.meshes) {
    const Mesh mesh = read_mesh(name);
    if (vertices >= 0 && mesh.num_vertices() != vertices)
      throw InvalidInputError(fmt::format("{}: {} vertices, but {} has {}: the poses must share vertex ids", name,
                                          mesh.num_vertices(), a.meshes.front(), vertices));
    vertices = mesh.num_vertices();
    Reflection r;
    try {
      r = reflective_symmetry(mesh);
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(name + ": " + e.what());
    }
    if (a.meshes.size() > 1)
      fmt::print("{}: mean residual {:.2f} mean edge lengths, {:.1f} % of the vertices beyond 3\n", name, r.residual,
                 100 * r.far_share);
    if (!best || std::tie(r.far_share, r.residual) < std::tie(best->far_share, best->residual)) {
      best = std::move(r);
      best_name = name;
    }
  }
  write_map(a.out, best->map);
  fmt::print("{}: plane normal ({:.4f}, {:.4f}, {:.4f}) through ({:.4g}, {:.4g}, {:.4g}); mean residual {:.2f} mean edge "
             "lengths, {:.1f} % of the vertices beyond 3 -> {}\n",
             best_name, best->normal.x(), best->normal.y(), best->normal.z(), best->point.x(), best->point.y(),
             best->point.z(), best->residual, 100 * best->far_share, a.out);
  if (best->residual > 2.0 || best->far_share > 0.05)
    fmt::print("warning: this pose is not mirror-symmetric (mean residual above 2 edge lengths or more than 5 % of the "
               "vertices beyond 3), so the map is unreliable\n");
}

}  // namespace

void register_symmetry(CLI::App& app) {
  auto a = std::make_shared<SymmetryArgs>();
  auto* sub = app.add_subcommand("symmetry",
                                 "Mirror symmetry of the most symmetric given pose (ICP on the plane) as a self-map, for "
                                 "eval/bench --symmetry");
  sub->add_option("MESH", a->meshes, "one or more poses sharing vertex ids (OFF, OBJ, PLY or STL); the most symmetric is used")
      ->required();
  sub->add_option("-o,--out", a->out, "output: one line per vertex, its mirror vertex (-1 if no face uses it)")->required();
  sub->footer("Example: reodesic symmetry ../shared/data/faust/meshes/*.ply -o faust.sym");
  sub->callback([a] { run_symmetry(*a); });
}

}  // namespace reodesic::cli
