#include "reodesic/geometry/weld.h"

#include <array>
#include <map>

#include "reodesic/geometry/edge_faces.h"

namespace reodesic {

WeldedMesh weld_coincident(const Mesh& mesh) {
  WeldedMesh out;
  const int n = mesh.num_vertices();
  // Boundary vertices: on an edge that only one face uses. A seam's copies always are; a duplicate
  // inside a closed surface (a remesher's double fan) or an unused one is not, and joining it would
  // make edges with four faces and change the Euler characteristic, which the matcher reads as
  // topological noise (FAUST remeshed: 6 of 10 pairs changed rules).
  std::vector<char> boundary(static_cast<std::size_t>(n), 0);
  for (const auto& [key, e] : edge_faces(mesh))
    if (e.count == 1) boundary[key >> 32] = boundary[key & 0xffffffffu] = 1;
  out.to_welded.resize(static_cast<std::size_t>(n));
  std::map<std::array<double, 3>, int> first;  // boundary position -> welded index (ordered: deterministic)
  for (int v = 0; v < n; ++v) {
    const int next = static_cast<int>(out.representative.size());
    int w = next;
    if (boundary[static_cast<std::size_t>(v)]) w = first.emplace(std::array<double, 3>{mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)}, next).first->second;
    if (w == next) out.representative.push_back(v);
    else ++out.merged;
    out.to_welded[static_cast<std::size_t>(v)] = w;
  }
  if (out.merged == 0) {
    out.mesh = mesh;
    return out;
  }
  out.mesh.V.resize(static_cast<Eigen::Index>(out.representative.size()), 3);
  for (std::size_t w = 0; w < out.representative.size(); ++w)
    out.mesh.V.row(static_cast<Eigen::Index>(w)) = mesh.V.row(out.representative[w]);
  std::vector<Eigen::RowVector3i> faces;
  faces.reserve(static_cast<std::size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    Eigen::RowVector3i t;
    for (int k = 0; k < 3; ++k) t[k] = out.to_welded[static_cast<std::size_t>(mesh.F(f, k))];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++out.dropped_faces;
      continue;
    }
    faces.push_back(t);
  }
  out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) out.mesh.F.row(static_cast<Eigen::Index>(f)) = faces[f];
  return out;
}

}  // namespace reodesic
