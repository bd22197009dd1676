// `reodesic perturb IN OUT --tunnels K [--glue K] [--seed S] [--truth-out FILE]`: adds synthetic
// topological noise (shortcut tunnels, glued contacts) and writes the ground truth to the input.
#include <chrono>
#include <memory>
#include <string>

#include <fmt/core.h>

#include "commands.h"
#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"
#include "reodesic/io/atomic_file.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/noise/perturb.h"

namespace reodesic::cli {

void register_perturb(CLI::App& app) {
  struct Args {
    std::string in, out, truth_out;
    PerturbOptions options;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("perturb", "Add shortcut tunnels or glued contacts between parts that nearly touch");
  sub->add_option("IN", args->in, "input mesh (.off, .obj, .ply)")->required();
  sub->add_option("OUT", args->out, "output mesh (.off or .ply); IN's vertices keep their indices")->required();
  sub->add_option("--tunnels", args->options.tunnels, "number of tunnels (each raises the genus by one)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--glue", args->options.glue, "number of glued contacts (each raises the genus by one)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", args->options.seed, "random seed for the choice of sites")->capture_default_str();
  sub->add_option("--radius", args->options.disc_radius, "hole radius in mean edge lengths")->capture_default_str();
  sub->add_option("--min-ratio", args->options.min_ratio, "minimum geodesic / Euclidean ratio of a site")
      ->capture_default_str();
  sub->add_option("--max-gap", args->options.max_gap, "largest gap of a site in mean edge lengths")->capture_default_str();
  sub->add_option("--glue-gap", args->options.glue_max_gap, "largest gap of a glue site in mean edge lengths")
      ->capture_default_str();
  sub->add_option("--truth-out", args->truth_out, "write lines \"i j\": vertex i of OUT is vertex j of IN");
  sub->callback([args] {
    if (args->options.tunnels + args->options.glue < 1)
      throw InvalidInputError("perturb: give --tunnels K or --glue K with K >= 1");
    const Mesh in = read_mesh(args->in);
    const auto start = std::chrono::steady_clock::now();
    // The shape that has no site (or other trouble) is named, as every input error is.
    const PerturbResult r = [&] {
      try {
        return perturb(in, args->options);
      } catch (const InvalidInputError& e) {
        throw InvalidInputError(args->in + ": " + e.what());
      }
    }();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_mesh(args->out, r.mesh);
    if (!args->truth_out.empty())
      write_file_atomically(args->truth_out, [&](std::ostream& out) {
        for (const auto& [i, j] : r.truth) out << i << ' ' << j << '\n';
      });
    const MeshInfo before = mesh_info(in), after = mesh_info(r.mesh);
    fmt::print("{}: {} tunnels, {} glued; {} -> {} vertices, genus {:g} -> {:g}, {} boundary edges, {} non-manifold "
               "edges; {:.2f} s\n",
               args->out, args->options.tunnels, args->options.glue, in.num_vertices(), r.mesh.num_vertices(),
               before.genus, after.genus, after.boundary_edges, after.non_manifold_edges, secs);
    for (const auto& [a, b] : r.sites)
      fmt::print("  site {} - {}: gap {:.2f} mean edge lengths\n", a, b,
                 (in.V.row(a) - in.V.row(b)).norm() / before.mean_edge_length);
  });
}

}  // namespace reodesic::cli
