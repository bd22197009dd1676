#pragma once
// Ground truth up to the left-right symmetry, for evaluation. The paper's Table 2 counts "% flips" (SCAPE:
// 15.9 % of the maps flipped even with flip alleviation) while its Table 1 gives SCAPE a mean D_grd of
// 1.13; a flipped SCAPE map is 25-60 edges off, so the flips cannot be in that mean as plain errors.
// To report the same two figures, a set needs the symmetry of its targets: vertex v's mirror image.
// For a set whose shapes share vertex ids (SCAPE, FAUST, TOPKIDS' reference) one symmetric pose gives
// it for all: the extrinsic reflective symmetry of that pose, found here by ICP on the plane.
#include <vector>

#include <Eigen/Core>

#include "reodesic/core/mesh.h"

namespace reodesic {

struct ReflectionOptions {
  int iterations = 50;       // ICP rounds per starting plane (stops earlier once the plane settles)
  double keep = 0.9;         // share of the nearest-point pairs (the closest) that fit the plane
};

struct Reflection {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit normal of the symmetry plane
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // a point of the plane
  // Mean distance from a reflected vertex to the nearest vertex, in mean edge lengths: about 0.5 for a
  // symmetric mesh, several for a pose that is not symmetric.
  double residual = 0;
  // Share of the vertices whose reflection lies farther than 3 mean edge lengths from every vertex: the
  // asymmetric parts (a few spikes barely move the mean residual, but they show here).
  double far_share = 0;
  // Per vertex: the vertex nearest its reflection (-1 for vertices no face uses).
  std::vector<int> map;
};

// The best of three ICP runs started from the planes through the centroid normal to the principal
// axes; a plane that maps most vertices onto themselves (a flat mesh's own plane) does not count.
// Throws InvalidInputError for a mesh with fewer than 4 referenced vertices or no other plane.
Reflection reflective_symmetry(const Mesh& mesh, const ReflectionOptions& options = {});

// The truth composed with a symmetry of the target: line (i, j) becomes (i, symmetry[j]). Lines whose
// target has no mirror (-1) are dropped. Throws InvalidInputError for a target index beyond the symmetry.
std::vector<std::pair<int, int>> mirrored_truth(const std::vector<std::pair<int, int>>& truth,
                                                const std::vector<int>& symmetry);

}  // namespace reodesic
