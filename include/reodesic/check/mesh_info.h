#pragma once
// Mesh checks (`reodesic info`): topology and geometry statistics of a mesh as loaded.
#include <array>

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
nlohmann::json to_json(const MeshInfo& info);

}  // namespace reodesic
