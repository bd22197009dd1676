#pragma once
// Joining two closed vertex rings with a band of triangles, shared by the figure's tunnel and the
// noise generator's tubes and glue.
#include <array>
#include <vector>

namespace reodesic {

// Zips ring P (in the orientation of the hole it closes) to ring Q, both starting at aligned points,
// with tp and tq their cumulative arc-length fractions (size |ring| + 1, from 0 to 1): each triangle
// advances along whichever ring is behind in arc-length fraction. Appends the triangles to `faces`.
inline void zip_rings(const std::vector<int>& P, const std::vector<double>& tp, const std::vector<int>& Q,
                      const std::vector<double>& tq, std::vector<std::array<int, 3>>& faces) {
  const int np = static_cast<int>(P.size()), nq = static_cast<int>(Q.size());
  int i = 0, j = 0;
  while (i < np || j < nq) {
    if (j == nq || (i < np && tp[static_cast<std::size_t>(i) + 1] <= tq[static_cast<std::size_t>(j) + 1])) {
      faces.push_back({P[static_cast<std::size_t>(i)], P[static_cast<std::size_t>((i + 1) % np)], Q[static_cast<std::size_t>(j % nq)]});
      ++i;
    } else {
      faces.push_back({P[static_cast<std::size_t>(i % np)], Q[static_cast<std::size_t>((j + 1) % nq)], Q[static_cast<std::size_t>(j)]});
      ++j;
    }
  }
}

}  // namespace reodesic
