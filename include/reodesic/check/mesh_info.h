#pragma once
// Mesh checks (`reodesic info`): topology and geometry statistics of a mesh as loaded.
#include <array>
#include <vector>

#include <nlohmann/json.hpp>

#include "reodesic/core/mesh.h"

namespace reodesic {

struct MeshInfo {
  int vertices = 0;
  int faces = 0;
  int edges = 0;                   // undirected
  int connected_components = 0;    // over referenced vertices
  int boundary_loops = 0;
  int boundary_edges = 0;
  // Per simple boundary loop (a walk that closes on itself through vertices with two boundary edges
  // each: a hole, not a fin on a non-manifold edge), its length in mean edge lengths, ascending.
  std::vector<double> loop_perimeters;
  // Per boundary walk that does not close (it ends at a non-manifold edge: a stray triangle hanging
  // off one), its length in mean edge lengths, ascending. Each is one of boundary_loops; chi has no
  // part in it.
  std::vector<double> spur_lengths;
  int euler_characteristic = 0;    // V - E + F over referenced vertices
  double genus = 0;                // (2C - chi - B) / 2 per the usual formula; meaningful for manifolds
  int non_manifold_edges = 0;      // edges with more than two incident faces
  int non_manifold_vertices = 0;   // vertices whose incident faces form more than one fan
  int degenerate_faces = 0;        // zero area (or repeated corner)
  int inward_faces = 0;            // faces the matcher reverses for a consistent, outward winding (orient.h)
  int seam_vertices = 0;           // boundary vertices at another's exact position, joined by the matcher (weld.h)
  int unreferenced_vertices = 0;
  double surface_area = 0;
  double mean_edge_length = 0;
  std::array<double, 3> bbox_min{}, bbox_max{};
};

MeshInfo mesh_info(const Mesh& mesh);

// 2C - chi - B: twice the genus, summed over the components (a tunnel or a glued contact adds 2, a
// hole nothing; a non-manifold vertex or edge takes 1 off).
inline int twice_genus(const MeshInfo& info) {
  return 2 * info.connected_components - info.euler_characteristic - info.boundary_loops;
}
// Holes whose boundary is at most `max_perimeter_edges` mean edge lengths long: a missing triangle
// (3), a missing vertex star (about 6). A geodesic detours round such a hole by at most half its
// perimeter, so the matcher counts them as closed (MatchOptions::pinhole_edges).
int pinholes(const MeshInfo& info, double max_perimeter_edges);
// Spurs (spur_lengths) at most `max_length_edges` mean edge lengths long.
int spurs(const MeshInfo& info, double max_length_edges);

nlohmann::json to_json(const MeshInfo& info);

}  // namespace reodesic
