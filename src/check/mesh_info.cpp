#include "reodesic/check/mesh_info.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include "reodesic/core/disjoint_sets.h"
#include "reodesic/core/errors.h"
#include "reodesic/geometry/degenerate.h"
#include "reodesic/geometry/edge_faces.h"
#include "reodesic/geometry/orient.h"
#include "reodesic/geometry/weld.h"

namespace reodesic {
namespace {

int key_lo(std::uint64_t k) { return static_cast<int>(k >> 32); }
int key_hi(std::uint64_t k) { return static_cast<int>(k & 0xffffffffu); }

// The number of closed boundary walks. Each walk starts on an unused boundary edge and ends when it
// comes back to its start vertex, so two loops that touch at one vertex (a bowtie) count as two;
// undirected, so inconsistently oriented faces do not break the walk. A walk that gets stuck (only
// possible around non-manifold edges) still counts as one loop. `perimeters` receives the length of
// every simple loop (closed, and through vertices with exactly two boundary edges), `spurs` that of
// every walk that got stuck.
int count_boundary_loops(const Eigen::MatrixXd& V, const std::vector<std::uint64_t>& boundary,
                         std::vector<double>& perimeters, std::vector<double>& spurs) {
  const int num_vertices = static_cast<int>(V.rows());
  const int nb = static_cast<int>(boundary.size());
  std::vector<int> start(num_vertices + 1, 0);
  for (std::uint64_t k : boundary) {
    ++start[key_lo(k) + 1];
    ++start[key_hi(k) + 1];
  }
  for (int v = 0; v < num_vertices; ++v) start[v + 1] += start[v];
  std::vector<int> incident(2 * nb);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int e = 0; e < nb; ++e) {
    incident[fill[key_lo(boundary[e])]++] = e;
    incident[fill[key_hi(boundary[e])]++] = e;
  }
  std::vector<char> used(nb, 0);
  std::vector<int> cursor(start.begin(), start.end() - 1);  // first possibly unused incident edge
  auto next_unused = [&](int v) {
    int& c = cursor[v];
    while (c < start[v + 1] && used[incident[c]]) ++c;
    return c < start[v + 1] ? incident[c] : -1;
  };
  auto length = [&](std::uint64_t k) { return (V.row(key_lo(k)) - V.row(key_hi(k))).norm(); };
  auto boundary_degree = [&](int v) { return start[v + 1] - start[v]; };
  int loops = 0;
  for (int e0 = 0; e0 < nb; ++e0) {
    if (used[e0]) continue;
    used[e0] = 1;
    const int first = key_lo(boundary[e0]);
    int v = key_hi(boundary[e0]);
    double perimeter = length(boundary[e0]);
    bool simple = boundary_degree(first) == 2;
    while (v != first) {
      simple = simple && boundary_degree(v) == 2;
      const int e = next_unused(v);
      if (e < 0) break;
      used[e] = 1;
      const std::uint64_t k = boundary[e];
      perimeter += length(k);
      v = key_lo(k) == v ? key_hi(k) : key_lo(k);
    }
    if (v != first) spurs.push_back(perimeter);
    else if (simple) perimeters.push_back(perimeter);
    ++loops;
  }
  return loops;
}

}  // namespace

MeshInfo mesh_info(const Mesh& mesh) {
  const Eigen::MatrixXd& V = mesh.V;
  const Eigen::MatrixXi& F = mesh.F;
  if (V.cols() != 3 || (F.size() > 0 && F.cols() != 3))
    throw InvalidInputError("mesh_info: the mesh must be #V by 3 positions and #F by 3 triangles");
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv))
    throw InvalidInputError("mesh_info: a face index is out of range");

  MeshInfo info;
  info.vertices = nv;
  info.faces = nf;

  // Referenced vertices, components, and the vertex-to-face incidence.
  std::vector<int> valence(nv, 0);
  DisjointSets components(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      ++valence[F(f, k)];
      components.unite(F(f, k), F(f, (k + 1) % 3));
    }
  int referenced = 0;
  for (int v = 0; v < nv; ++v)
    if (valence[v] > 0) {
      ++referenced;
      if (components.find(v) == v) ++info.connected_components;
    }
  info.unreferenced_vertices = nv - referenced;

  // Undirected edges with the number of faces on each (a face's corner pair that repeats a vertex is
  // no edge).
  std::vector<std::uint64_t> half;
  half.reserve(3 * nf);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a != b) half.push_back(edge_key(a, b));
    }
  std::sort(half.begin(), half.end());
  std::vector<std::uint64_t> boundary;
  double length_sum = 0;
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && half[j] == half[i]) ++j;
    const std::size_t faces_on_edge = j - i;
    ++info.edges;
    if (faces_on_edge == 1) boundary.push_back(half[i]);
    if (faces_on_edge > 2) ++info.non_manifold_edges;
    length_sum += (V.row(key_lo(half[i])) - V.row(key_hi(half[i]))).norm();
    i = j;
  }
  info.boundary_edges = static_cast<int>(boundary.size());
  info.boundary_loops = count_boundary_loops(V, boundary, info.loop_perimeters, info.spur_lengths);
  info.mean_edge_length = info.edges > 0 ? length_sum / info.edges : 0.0;
  for (std::vector<double>* lengths : {&info.loop_perimeters, &info.spur_lengths}) {
    for (double& p : *lengths) p = info.mean_edge_length > 0 ? p / info.mean_edge_length : 0.0;
    std::sort(lengths->begin(), lengths->end());
  }
  info.euler_characteristic = referenced - info.edges + nf;
  info.genus = (2.0 * info.connected_components - info.euler_characteristic - info.boundary_loops) / 2.0;

  // Areas and degenerate faces: zero area relative to the face's own size (zero_area_triangle), or a
  // corner repeated.
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double twice_area = (b - a).cross(c - a).norm();
    info.surface_area += 0.5 * twice_area;
    const bool repeated = F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2);
    if (repeated || zero_area_triangle(a, b, c, twice_area)) ++info.degenerate_faces;
  }

  const std::vector<char> pinched = pinched_vertices(mesh);
  info.non_manifold_vertices = static_cast<int>(std::count(pinched.begin(), pinched.end(), 1));

  if (nv > 0) {
    const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
    for (int k = 0; k < 3; ++k) {
      info.bbox_min[k] = lo(k);
      info.bbox_max[k] = hi(k);
    }
  }
  Mesh oriented = mesh;
  info.inward_faces = orient_outward(oriented).flipped_faces;
  info.seam_vertices = weld_coincident(mesh).merged;
  return info;
}

int pinholes(const MeshInfo& info, double max_perimeter_edges) {
  return static_cast<int>(std::count_if(info.loop_perimeters.begin(), info.loop_perimeters.end(),
                                        [&](double p) { return p <= max_perimeter_edges; }));
}

int spurs(const MeshInfo& info, double max_length_edges) {
  return static_cast<int>(std::count_if(info.spur_lengths.begin(), info.spur_lengths.end(),
                                        [&](double p) { return p <= max_length_edges; }));
}

nlohmann::json to_json(const MeshInfo& info) {
  return nlohmann::json{{"vertices", info.vertices},
                        {"faces", info.faces},
                        {"edges", info.edges},
                        {"connected_components", info.connected_components},
                        {"boundary_loops", info.boundary_loops},
                        {"boundary_edges", info.boundary_edges},
                        {"loop_perimeters", info.loop_perimeters},
                        {"spur_lengths", info.spur_lengths},
                        {"euler_characteristic", info.euler_characteristic},
                        {"genus", info.genus},
                        {"non_manifold_edges", info.non_manifold_edges},
                        {"non_manifold_vertices", info.non_manifold_vertices},
                        {"degenerate_faces", info.degenerate_faces},
                        {"inward_faces", info.inward_faces},
                        {"seam_vertices", info.seam_vertices},
                        {"unreferenced_vertices", info.unreferenced_vertices},
                        {"surface_area", info.surface_area},
                        {"mean_edge_length", info.mean_edge_length},
                        {"bbox_min", info.bbox_min},
                        {"bbox_max", info.bbox_max}};
}

}  // namespace reodesic
