#include "reodesic/match/shape_data.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <tbb/parallel_for.h>

#include "reodesic/core/errors.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/geometry/orient.h"
#include "reodesic/spectral/laplacian.h"

namespace reodesic {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Connected components of the edge graph: a label per vertex (the lowest vertex index of its
// component) and the label of the largest component (by vertex count; unreferenced vertices are
// components of size one and never win).
struct Components {
  std::vector<int> label;
  int largest = 0;
  int largest_size = 0;
};

Components connected_components(const EdgeGraph& graph) {
  const int n = graph.num_vertices();
  Components c;
  c.label.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> stack;
  for (int v = 0; v < n; ++v) {
    if (c.label[static_cast<std::size_t>(v)] >= 0) continue;
    int size = 0;
    stack.assign(1, v);
    c.label[static_cast<std::size_t>(v)] = v;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      ++size;
      for (int e = graph.offsets[static_cast<std::size_t>(x)]; e < graph.offsets[static_cast<std::size_t>(x) + 1]; ++e) {
        const int y = graph.neighbors[static_cast<std::size_t>(e)];
        if (c.label[static_cast<std::size_t>(y)] < 0) {
          c.label[static_cast<std::size_t>(y)] = v;
          stack.push_back(y);
        }
      }
    }
    if (size > c.largest_size) {
      c.largest_size = size;
      c.largest = v;
    }
  }
  return c;
}

// The seed of farthest-point sampling (the paper's "arbitrary initial vertex", Section 4.5): the vertex
// of the largest connected component farthest (in space) from that component's vertex centroid. Unlike
// "vertex 0" this does not depend on the vertex order, so re-ordering a mesh's vertices re-orders the
// map and nothing else.
int seed_vertex(const Mesh& mesh, const Components& c) {
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (c.label[static_cast<std::size_t>(v)] == c.largest) centroid += mesh.V.row(v);
  centroid /= c.largest_size;
  int seed = c.largest;
  double far = -1;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (c.label[static_cast<std::size_t>(v)] == c.largest) {
      const double d = (mesh.V.row(v) - centroid).squaredNorm();
      if (d > far) {
        far = d;
        seed = v;
      }
    }
  return seed;
}

// Area of the faces of one component.
double component_area(const Mesh& mesh, const Components& c) {
  double area = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (c.label[static_cast<std::size_t>(mesh.F(f, 0))] != c.largest) continue;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), d = mesh.V.row(mesh.F(f, 2));
    area += 0.5 * (b - a).cross(d - a).norm();
  }
  return area;
}

constexpr int kNormalSmoothingRounds = 40;

}  // namespace

ShapeData::ShapeData(const Mesh& input, const ShapeOptions& options) {
  auto start = std::chrono::steady_clock::now();
  NormalizedMesh normalized = normalize_unit_area(input);
  mesh = std::move(normalized.mesh);
  scale = normalized.scale;
  // The normals below (the flip check, the reflected twins) follow the face winding: wound the other
  // way, a right map would look like a mirror image (orient.h).
  turned_faces = orient_outward(mesh).flipped_faces;
  graph = build_edge_graph(mesh);
  // Unit area for the component that is matched (the largest): small debris or a second body must
  // not shrink it, or the two shapes' distances would no longer be comparable.
  const Components components = connected_components(graph);
  // The method's own minimum, said in its terms before any stage trips over it: the samples are drawn
  // on the largest component, and the Laplacian needs more vertices than eigenpairs.
  if (components.largest_size < options.num_samples)
    throw InvalidInputError(fmt::format("its largest connected component has {} vertices, fewer than the {} samples "
                                        "(-N) the method draws on it",
                                        components.largest_size, options.num_samples));
  if (mesh.num_vertices() <= options.spectrum.num_eigenpairs)
    throw InvalidInputError(fmt::format("{} vertices, too few for {} Laplacian eigenpairs (-E)", mesh.num_vertices(),
                                        options.spectrum.num_eigenpairs));
  const double main_area = component_area(mesh, components);
  if (main_area > 0 && main_area < 1.0 - 1e-9) {
    const double grow = 1.0 / std::sqrt(main_area);
    mesh.V *= grow;
    scale /= grow;
    graph = build_edge_graph(mesh);
  }
  mean_edge = graph.mean_edge_length();
  const Eigen::SparseMatrix<double> L = cotan_laplacian(mesh);
  mass = lumped_mass(mesh);
  normals = Eigen::MatrixXd::Zero(mesh.num_vertices(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();  // twice the area, along the normal
    for (int k = 0; k < 3; ++k) normals.row(mesh.F(f, k)) += n;
  }
  // Smooth the normal field by repeated neighbour averaging (about sqrt(rounds) edges of reach), so
  // that the orientation test does not hinge on the normal at one vertex of a fingertip.
  for (int round = 0; round < kNormalSmoothingRounds; ++round) {
    Eigen::MatrixXd next = normals;
    for (int v = 0; v < mesh.num_vertices(); ++v)
      for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e)
        next.row(v) += normals.row(graph.neighbors[static_cast<std::size_t>(e)]);
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const double n = next.row(v).norm();
      normals.row(v) = n > 0 ? Eigen::RowVector3d(next.row(v) / n) : Eigen::RowVector3d::Zero();
    }
  }
  times.laplacian = seconds_since(start);

  start = std::chrono::steady_clock::now();
  spectrum = laplacian_spectrum(L, mass, options.spectrum);
  times.eigen = seconds_since(start);

  start = std::chrono::steady_clock::now();
  SamplingOptions sampling;
  sampling.num_samples = options.num_samples;
  sampling.seed_vertex = seed_vertex(mesh, components);
  samples = farthest_point_sampling(graph, sampling);
  if (options.extremity_rule != ExtremityRule::Farthest && options.num_extremities > 0) {
    // Both rules start from the local maxima of AGD (within a sampling radius) of a first
    // farthest-point pass, and draw the samples again from the extremities they choose (AGD below is
    // then that of the final samples).
    const double radius = reodesic::sampling_radius(samples);
    const Eigen::VectorXd first_agd = average_geodesic_distance(samples);
    const int M = options.num_extremities;
    const bool snap = options.extremity_rule == ExtremityRule::FarthestSnapped;
    const std::vector<int> maxima = agd_extremities(graph, first_agd, snap ? 4 * M + 16 : M, options.extremity_radius * radius,
                                                       !snap && options.extremity_persistence,
                                                       snap ? 0.0 : options.extremity_tip_radius * radius);
    // Every maximum of the same field, for the extremity rigidity's snap (rigidity.h).
    agd_maxima = agd_extremities(graph, first_agd, mesh.num_vertices(), options.extremity_radius * radius);
    if (!snap) {
      sampling.first = maxima;  // AgdMaxima: the largest M (or the most persistent)
    } else {
      // FarthestSnapped: the paper's extremities, each moved to the nearest AGD maximum within
      // snap_radius. Which limbs they are stays the farthest-point rule's; where on the limb's tip
      // becomes AGD's, which does not depend on the order of the draw (a hand's fingertips).
      auto taken = [&](int v) { return std::find(sampling.first.begin(), sampling.first.end(), v) != sampling.first.end(); };
      for (int r = 0; r < std::min(M, samples.num_sources()); ++r) {
        int best = samples.sources[static_cast<std::size_t>(r)];
        double best_d = options.snap_radius * radius;
        for (int m : maxima)
          if (const double d = samples.dist(r, m); d <= best_d && !taken(m)) {
            best_d = d;
            best = m;
          }
        if (!taken(best)) sampling.first.push_back(best);
      }
    }
    samples = farthest_point_sampling(graph, sampling);
  }
  sample_row_.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  for (int r = 0; r < samples.num_sources(); ++r) sample_row_[static_cast<std::size_t>(sample_vertex(r))] = r;
  agd = average_geodesic_distance(samples);
  barycentric = std::make_unique<BarycentricGeodesic>(samples);
  sampling_radius = barycentric->sigma();
  max_geodesic = 0;
  for (Eigen::Index i = 0; i < samples.dist.size(); ++i) {
    const double d = samples.dist.data()[i];
    if (std::isfinite(d)) max_geodesic = std::max(max_geodesic, d);
  }
  times.sampling = seconds_since(start);
}

void ShapeData::set_heat_times(const std::vector<double>& t) {
  heat_times = t;
  hks = heat_kernel_signature(spectrum, heat_times);
}

void ShapeData::add_row(int vertex, std::vector<double> row) {
  if (sample_row(vertex) >= 0 || extra_rows_.count(vertex)) return;
  if (row.size() != static_cast<std::size_t>(num_vertices())) throw Error("internal: geodesic row of the wrong size");
  extra_rows_.emplace(vertex, std::move(row));
}

void ShapeData::retain_rows(std::span<const int> keep) {
  std::vector<int> wanted(keep.begin(), keep.end());
  std::sort(wanted.begin(), wanted.end());
  for (auto it = extra_rows_.begin(); it != extra_rows_.end();)
    it = std::binary_search(wanted.begin(), wanted.end(), it->first) ? std::next(it) : extra_rows_.erase(it);
}

std::vector<int> ShapeData::extra_row_vertices() const {
  std::vector<int> out;
  for (const auto& [v, row] : extra_rows_) out.push_back(v);
  return out;
}

bool ShapeData::has_row(int vertex) const { return sample_row(vertex) >= 0 || extra_rows_.count(vertex) > 0; }

const double* ShapeData::row(int vertex) const {
  const int r = sample_row(vertex);
  if (r >= 0) return samples.dist.row(r).data();
  auto it = extra_rows_.find(vertex);
  if (it == extra_rows_.end())
    throw Error("internal: no geodesic row for anchor vertex " + std::to_string(vertex));
  return it->second.data();
}

void ShapeData::ensure_rows(std::span<const int> vertices) {
  std::vector<int> missing;
  for (int v : vertices)
    if (sample_row(v) < 0 && !extra_rows_.count(v)) missing.push_back(v);
  std::sort(missing.begin(), missing.end());
  missing.erase(std::unique(missing.begin(), missing.end()), missing.end());
  std::vector<std::vector<double>> rows(missing.size());
  tbb::parallel_for(std::size_t{0}, missing.size(), [&](std::size_t i) { rows[i] = dijkstra(graph, missing[i]); });
  for (std::size_t i = 0; i < missing.size(); ++i) extra_rows_.emplace(missing[i], std::move(rows[i]));
}

}  // namespace reodesic
