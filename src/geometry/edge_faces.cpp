#include "reodesic/geometry/edge_faces.h"

#include <algorithm>
#include <utility>

#include "reodesic/core/disjoint_sets.h"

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

std::vector<char> pinched_vertices(const Mesh& mesh) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const Eigen::MatrixXi& F = mesh.F;
  std::vector<int> first(static_cast<std::size_t>(nv) + 1, 0);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++first[static_cast<std::size_t>(F(f, k)) + 1];
  for (int v = 0; v < nv; ++v) first[static_cast<std::size_t>(v) + 1] += first[static_cast<std::size_t>(v)];
  std::vector<int> incident_faces(static_cast<std::size_t>(3) * static_cast<std::size_t>(nf));
  {
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) incident_faces[static_cast<std::size_t>(fill[static_cast<std::size_t>(F(f, k))]++)] = f;
  }
  std::vector<char> pinched(static_cast<std::size_t>(nv), 0);
  std::vector<int> neighbours;
  std::vector<std::pair<int, int>> link;
  for (int v = 0; v < nv; ++v) {
    neighbours.clear();
    link.clear();
    for (int i = first[static_cast<std::size_t>(v)]; i < first[static_cast<std::size_t>(v) + 1]; ++i) {
      const int f = incident_faces[static_cast<std::size_t>(i)];
      int k = 0;
      while (F(f, k) != v) ++k;
      const int a = F(f, (k + 1) % 3), b = F(f, (k + 2) % 3);
      if (a == v || b == v || a == b) continue;
      link.emplace_back(a, b);
      neighbours.push_back(a);
      neighbours.push_back(b);
    }
    if (link.size() < 2) continue;
    std::sort(neighbours.begin(), neighbours.end());
    neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
    auto local = [&](int w) {
      return static_cast<int>(std::lower_bound(neighbours.begin(), neighbours.end(), w) - neighbours.begin());
    };
    DisjointSets fans(static_cast<int>(neighbours.size()));
    for (const auto& [a, b] : link) fans.unite(local(a), local(b));
    int count = 0;
    for (int w = 0; w < static_cast<int>(neighbours.size()) && count < 2; ++w)
      if (fans.find(w) == w) ++count;
    pinched[static_cast<std::size_t>(v)] = count > 1;
  }
  return pinched;
}

}  // namespace reodesic
