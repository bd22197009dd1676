#pragma once
// Unit-area normalisation (METHOD-NOTES "Scale"): every intrinsic quantity (geodesics, eigenvalues, heat
// times) then means the same on both shapes. Results are reported back in input units with `scale`.
#include "reodesic/core/mesh.h"

namespace reodesic {

struct NormalizedMesh {
  Mesh mesh;                 // V' = (V - centroid) / scale, so that the surface area of V' is 1
  Eigen::RowVector3d centroid;  // area-weighted centroid of the input surface
  double scale = 1.0;        // sqrt(input surface area): input length = normalised length * scale
};

// Total surface area (sum of triangle areas; degenerate triangles contribute 0).
double surface_area(const Mesh& mesh);

// Scales about the area-weighted centroid to unit surface area.
// Throws InvalidInputError when the area is zero or not finite.
NormalizedMesh normalize_unit_area(const Mesh& mesh);

}  // namespace reodesic
