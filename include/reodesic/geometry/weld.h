#pragma once
// Coincident vertices joined. Meshes exported with texture coordinates or normals per corner often
// repeat a vertex along a seam (same position, two indices): to the edge graph the seam is then a
// cut, and geodesics, the Laplacian and the samples go around it. The matcher and the evaluation work
// on the welded mesh and report in the file's vertex indices. Not in the paper.
#include <vector>

#include "reodesic/core/mesh.h"

namespace reodesic {

struct WeldedMesh {
  Mesh mesh;                        // coincident boundary vertices as one (in order of first occurrence)
  std::vector<int> to_welded;       // per input vertex: its vertex in `mesh`
  std::vector<int> representative;  // per welded vertex: the lowest input vertex at that position
  int merged = 0;                   // input vertices joined to an earlier one (0: `mesh` is the input)
  int dropped_faces = 0;            // faces left with a repeated corner by the join (removed)
};

// Joins boundary vertices (on an edge of one face) with bit-identical positions: no tolerance, so
// distinct points are never merged, and vertices inside the surface never, so no edge gains faces.
WeldedMesh weld_coincident(const Mesh& mesh);

}  // namespace reodesic
