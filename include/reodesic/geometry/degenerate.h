#pragma once
// Zero-area triangles, relative to their own size so that the test does not depend on the units.
#include <algorithm>

#include <Eigen/Core>

namespace reodesic {

// Whether triangle (a, b, c), `twice_area` = |(b - a) x (c - a)|, has zero area but for rounding:
// twice its area at most 1e-12 times its longest edge squared (a height a trillionth of that edge).
// `reodesic info` counts such faces as degenerate, and the cotangent Laplacian leaves them out.
inline bool zero_area_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                               double twice_area) {
  const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return !(twice_area > 1e-12 * longest2);
}

}  // namespace reodesic
