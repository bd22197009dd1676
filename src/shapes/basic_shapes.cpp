// Procedural test shapes: icosphere and flat grid (the articulated figure lives in figure.cpp).
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {

Mesh icosphere(int subdivisions) {
  if (subdivisions < 0 || subdivisions > 9)
    throw InvalidInputError("icosphere: subdivisions must be in [0, 9]");

  // The regular icosahedron: vertices are the cyclic permutations of (0, +-1, +-phi).
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> verts = {
      {-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
      {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : verts) v.normalize();
  // Counter-clockwise seen from outside.
  std::vector<std::array<int, 3>> faces = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};

  for (int s = 0; s < subdivisions; ++s) {
    // Each edge gets one midpoint, shared by its two triangles (keyed by the sorted vertex pair).
    std::unordered_map<std::uint64_t, int> midpoint;
    midpoint.reserve(faces.size() * 2);
    auto mid = [&](int a, int b) {
      const std::uint64_t lo = static_cast<std::uint64_t>(std::min(a, b));
      const std::uint64_t hi = static_cast<std::uint64_t>(std::max(a, b));
      const std::uint64_t key = (lo << 32) | hi;
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      const int id = static_cast<int>(verts.size());
      verts.push_back((verts[a] + verts[b]).normalized());
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> refined;
    refined.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      refined.push_back({f[0], ab, ca});
      refined.push_back({f[1], bc, ab});
      refined.push_back({f[2], ca, bc});
      refined.push_back({ab, bc, ca});
    }
    faces = std::move(refined);
  }

  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(i), c) = faces[i][c];
  return mesh;
}

Mesh grid(int nx, int ny, double spacing) {
  if (nx < 2 || ny < 2) throw InvalidInputError("grid: need at least 2 by 2 vertices");
  if (!(spacing > 0.0) || !std::isfinite(spacing)) throw InvalidInputError("grid: spacing must be positive");
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(nx) * ny, 3);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) mesh.V.row(j * nx + i) << i * spacing, j * spacing, 0.0;
  mesh.F.resize(2 * static_cast<Eigen::Index>(nx - 1) * (ny - 1), 3);
  Eigen::Index f = 0;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int v00 = j * nx + i, v10 = v00 + 1, v01 = v00 + nx, v11 = v01 + 1;
      // Checkerboard diagonals ("union jack"): a vertex with i + j even has all eight neighbours, one
      // with i + j odd has four, so no direction is favoured globally. Counter-clockwise seen from +z.
      if ((i + j) % 2 == 0) {
        mesh.F.row(f++) << v00, v10, v11;
        mesh.F.row(f++) << v00, v11, v01;
      } else {
        mesh.F.row(f++) << v00, v10, v01;
        mesh.F.row(f++) << v10, v11, v01;
      }
    }
  }
  return mesh;
}

}  // namespace reodesic
