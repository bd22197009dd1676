#pragma once
// Everything the matcher precomputes on one shape (Algorithm 1's inputs): the unit-area mesh, its edge
// graph, cotangent spectrum, farthest-point samples with their geodesic table, AGD, the barycentric
// geodesic estimate, and heat kernels to the samples. Nothing quadratic in #V is stored: the largest
// tables are N by #V (geodesics) and #V by N per heat time (heat kernel to the samples).
#include <map>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "reodesic/core/mesh.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/sampling/farthest_point.h"
#include "reodesic/spectral/spectrum.h"

namespace reodesic {

// Which samples come first, as the extremities the brute force permutes (Section 4.5).
enum class ExtremityRule {
  Farthest,   // the paper: the first M farthest-point samples
  AgdMaxima,  // the local maxima of AGD, largest first; the farthest-point rule continues from them
  FarthestSnapped,  // the paper's, each moved to the nearest AGD maximum within snap_radius
};

struct ShapeOptions {
  int num_samples = 50;       // N = 50 farthest-point samples (Section 4.5)
  SpectrumOptions spectrum;   // E = 15 eigenpairs (Section 4.4)
  // The paper's rule by default; the matcher chooses per pair (MatchOptions::extremities).
  ExtremityRule extremity_rule = ExtremityRule::Farthest;
  int num_extremities = 5;      // how many AGD maxima lead the samples (the matcher sets M plus spares)
  double extremity_radius = 1.0;  // a maximum beats every vertex within this many sampling radii
  // AgdMaxima: the most persistent maxima (agd_persistence), not the largest. Off: TOPKIDS 13.92 ->
  // 14.65 (kid14's five extremities right, 29.6 -> 59.5 all the same; kid15 53.9 -> 34.9), SCAPE with
  // 3 tunnels 11.10 -> 12.95, shortcut 2.08 -> 2.09 (NOTES.md section 52).
  bool extremity_persistence = false;
  // AgdMaxima: a maximum with a handle through its geodesic ball of this many sampling radii (two
  // fronts that meet again outside it: ball_fronts) is no tip but the middle of a tunnel's tube, and
  // is passed over (agd_extremities); 0: every maximum counts. Not in the paper. SCAPE with 3 tunnels
  // (seed 3) 004->005: two of the noisy shape's five maxima lay on tubes, 75.7 -> 7.1. Mean D_grd at
  // 0 / 0.5 / 0.75, SCAPE with 3 tunnels seed 1 11.10 / 13.60 / 17.99 (two more flips), seed 2 16.32 /
  // 16.32 / 9.96, seed 3 23.64 / 15.00 / 11.15, pairs under 10 edges over the three 19 / 17 / 24 of
  // 35; TOPKIDS (no maximum there has a handle through its ball), the shortcut set, SHREC'19, TOSCA
  // and the demo the same at 0.75. Counting fronts alone (without the handle) also passed over the
  // kids' fingertips (a ball across the base of the fingers): TOPKIDS 13.92 -> 24.41 (NOTES.md 55).
  double extremity_tip_radius = 0.75;
  double snap_radius = 1.0;       // FarthestSnapped: how far (sampling radii) an extremity may move
};

struct ShapeTimes {
  double laplacian = 0, eigen = 0, sampling = 0;  // seconds
};

class ShapeData {
 public:
  // Normalises to unit area, builds the graph, Laplacian and spectrum, and samples N points. Several
  // connected components: the largest one (by vertex count) is scaled to unit area and sampled, so the
  // other components are unreachable from every sample; the matcher leaves their vertices unmatched (or, with
  // --complete, maps them by heat vector alone). Throws InvalidInputError when the largest component
  // has fewer vertices than N or the shape has no area.
  ShapeData(const Mesh& input, const ShapeOptions& options);

  // Heat times are shared by both shapes (unit area makes them comparable); the matcher sets them once
  // both spectra are known. Computes the HKS descriptor f (the heat kernel to the samples, Eq. 9, is
  // kept only at the sample paths' vertices: SamplePaths).
  void set_heat_times(const std::vector<double>& times);

  int num_vertices() const { return mesh.num_vertices(); }
  int num_samples() const { return samples.num_sources(); }
  int sample_vertex(int row) const { return samples.sources[static_cast<std::size_t>(row)]; }
  // Row of `vertex` in the sample table, or -1 if it is not a sample.
  int sample_row(int vertex) const { return sample_row_[static_cast<std::size_t>(vertex)]; }

  // Geodesic distances g(anchor, .) from a vertex that is a sample or has been passed to ensure_rows().
  const double* row(int vertex) const;
  bool has_row(int vertex) const;
  double g(int anchor, int v) const { return row(anchor)[v]; }
  // Computes (in parallel) Dijkstra rows for the vertices that have none yet. Not thread-safe; call it
  // between parallel phases.
  void ensure_rows(std::span<const int> vertices);
  // Stores a row computed elsewhere (Dijkstra from `vertex`, e.g. a float copy widened back), unless
  // the vertex has one already.
  void add_row(int vertex, std::vector<double> row);
  // Frees the rows ensure_rows() and add_row() left, except those of `keep` (and the sample table): a
  // row is #V doubles, and a match leaves hundreds (every candidate's anchors and polished images).
  void retain_rows(std::span<const int> keep);
  // The vertices that have such a row, ascending.
  std::vector<int> extra_row_vertices() const;


  Mesh mesh;                  // unit-area copy; same vertex order as the input
  double scale = 1.0;         // input length = unit-area length * scale
  EdgeGraph graph;
  double mean_edge = 0;       // mean edge length (unit-area units)
  Eigen::VectorXd mass;       // lumped masses
  Eigen::MatrixXd normals;    // #V by 3 unit vertex normals from the face winding, smoothed over ~6 edges
  Spectrum spectrum;
  std::vector<double> heat_times;
  Eigen::VectorXd hks;        // f of Section 4.8: HKS averaged over the heat times, divided by its max
  GeodesicTable samples;      // FPS samples in order; the first M are the extremities (ExtremityRule)
  Eigen::VectorXd agd;        // average geodesic distance to the samples (Section 4.9)
  // Every local maximum (within extremity_radius) of the AGD the extremities are drawn from, largest
  // first; empty under ExtremityRule::Farthest. The extremity rigidity snaps images to them.
  std::vector<int> agd_maxima;
  std::unique_ptr<BarycentricGeodesic> barycentric;  // Eqs. (12)-(13)
  double max_geodesic = 0;    // largest sample-to-vertex geodesic (the diameter estimate behind zeta)
  double sampling_radius = 0; // mean distance from a sample to its nearest other sample
  int turned_faces = 0;       // faces whose winding orient_outward() reversed (0 for a consistent mesh)
  ShapeTimes times;

 private:
  std::vector<int> sample_row_;
  std::map<int, std::vector<double>> extra_rows_;  // ordered: deterministic
};

}  // namespace reodesic
