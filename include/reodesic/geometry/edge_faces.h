#pragma once
// The faces on each undirected edge of a triangle mesh: what the winding (orient.h), the seams
// (weld.h) and the mesh checks (mesh_info.h) all read.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "reodesic/core/mesh.h"

namespace reodesic {

// One key per undirected edge {a, b}: the lower index in the high 32 bits.
inline std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(a < b ? a : b), hi = static_cast<std::uint64_t>(a < b ? b : a);
  return (lo << 32) | hi;
}

struct EdgeFaces {
  int face[2] = {-1, -1};  // the first two faces that use the edge
  int count = 0;           // all of them: 1 on a boundary, 2 inside a manifold, more where non-manifold
};

// Every edge of every face (in face order, so face[] holds the lowest-numbered faces).
std::unordered_map<std::uint64_t, EdgeFaces> edge_faces(const Mesh& mesh);

// Per vertex, 1 where its faces form more than one fan (a pinch: two cones of faces meeting at the
// vertex). Two faces round v are of one fan when they share an edge (v, w); in v's link (the graph
// whose edges are the opposite sides of its faces) each fan is one component. Faces that repeat v are
// left out. `reodesic info` counts them; the handle search passes them over.
std::vector<char> pinched_vertices(const Mesh& mesh);

}  // namespace reodesic
