#include "reodesic/geometry/edge_faces.h"

namespace reodesic {

std::unordered_map<std::uint64_t, EdgeFaces> edge_faces(const Mesh& mesh) {
  std::unordered_map<std::uint64_t, EdgeFaces> edges;
  edges.reserve(static_cast<std::size_t>(mesh.num_faces()) * 2);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      EdgeFaces& e = edges[edge_key(mesh.F(f, k), mesh.F(f, (k + 1) % 3))];
      if (e.count < 2) e.face[e.count] = f;
      ++e.count;
    }
  return edges;
}

}  // namespace reodesic
