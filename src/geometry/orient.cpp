// Breadth-first propagation of the winding over manifold edges, then the sign of the enclosed volume.
// Hand-written (about fifty lines): CGAL's Polygon_mesh_processing::orient needs a Surface_mesh copy and
// CGAL itself (with GMP and MPFR) is not otherwise a dependency of the project.
#include "reodesic/geometry/orient.h"

#include <algorithm>
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "reodesic/geometry/edge_faces.h"

namespace reodesic {

OrientStats orient_outward(Mesh& mesh) {
  OrientStats stats;
  const int F = mesh.num_faces();
  // Each undirected edge: the faces that use it (two kept; a count above two marks it non-manifold).
  const std::unordered_map<std::uint64_t, EdgeFaces> edges = edge_faces(mesh);
  // Does face f run from a to b (in its current winding)?
  std::vector<char> flip(static_cast<std::size_t>(F), 0);
  auto runs = [&](int f, int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) == a && mesh.F(f, (k + 1) % 3) == b) return !flip[static_cast<std::size_t>(f)];
    return static_cast<bool>(flip[static_cast<std::size_t>(f)]);  // runs b -> a originally
  };
  std::vector<int> patch(static_cast<std::size_t>(F), -1);
  std::vector<std::vector<int>> members;
  for (int seed = 0; seed < F; ++seed) {
    if (patch[static_cast<std::size_t>(seed)] >= 0) continue;
    const int id = stats.patches++;
    members.emplace_back();
    std::queue<int> todo;
    patch[static_cast<std::size_t>(seed)] = id;
    todo.push(seed);
    while (!todo.empty()) {
      const int f = todo.front();
      todo.pop();
      members.back().push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
        const EdgeFaces& e = edges.at(edge_key(a, b));
        if (e.count != 2) continue;  // a boundary or non-manifold edge joins nothing
        const int g = e.face[0] == f ? e.face[1] : e.face[0];
        if (g == f) continue;
        // Consistent winding: the neighbour runs the shared edge the other way.
        const bool same_direction = runs(f, a, b) == runs(g, a, b);
        if (patch[static_cast<std::size_t>(g)] < 0) {
          patch[static_cast<std::size_t>(g)] = id;
          if (same_direction) flip[static_cast<std::size_t>(g)] ^= 1;
          todo.push(g);
        } else if (same_direction) {
          ++stats.conflicts;
        }
      }
    }
  }
  // Outward: the signed volume of each patch about the centroid of all vertices (six times it, summed
  // per face). For a closed patch the reference point does not matter; for an open one (a scan with
  // holes) or a small patch hanging off a non-manifold edge, the mesh's centroid says which side faces
  // out where the patch's own centroid would not.
  const Eigen::RowVector3d centroid = mesh.V.colwise().mean();
  for (const std::vector<int>& faces : members) {
    double volume = 0;
    for (int f : faces) {
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k) p[k] = (mesh.V.row(mesh.F(f, k)) - centroid).transpose();
      const double v = p[0].dot(p[1].cross(p[2]));
      volume += flip[static_cast<std::size_t>(f)] ? -v : v;
    }
    if (volume < 0)
      for (int f : faces) flip[static_cast<std::size_t>(f)] ^= 1;
  }
  for (int f = 0; f < F; ++f)
    if (flip[static_cast<std::size_t>(f)]) {
      std::swap(mesh.F(f, 1), mesh.F(f, 2));
      ++stats.flipped_faces;
    }
  return stats;
}

}  // namespace reodesic
