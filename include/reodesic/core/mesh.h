#pragma once
// A triangle mesh as plain data: #V by 3 vertex positions and #F by 3 triangle corner indices (0-based,
// counter-clockwise seen from outside where the file says so). The file's vertex order is kept exactly:
// ground-truth correspondences refer to it.
#include <Eigen/Core>

namespace reodesic {

struct Mesh {
  Eigen::MatrixXd V;  // #V by 3 vertex positions
  Eigen::MatrixXi F;  // #F by 3 triangles, indices into the rows of V

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
};

}  // namespace reodesic
