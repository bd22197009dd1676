// Operator timings on a real 12.5K-vertex SCAPE mesh (issue #2: 15 eigenpairs plus 50 Dijkstra runs
// well under a second). Run: build/bench/reodesic_bench --benchmark_filter=Operators
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "reodesic/core/parallel.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/sampling/farthest_point.h"
#include "reodesic/spectral/laplacian.h"
#include "reodesic/spectral/spectrum.h"

namespace {

using namespace reodesic;

// A minimal ASCII OFF reader (triangles only, no comments), so that this benchmark measures the
// operators alone and does not depend on the io module.
Mesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string magic;
  int nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  if (magic != "OFF") throw std::runtime_error("not an OFF file: " + path);
  Mesh m;
  m.V.resize(nv, 3);
  m.F.resize(nf, 3);
  for (int i = 0; i < nv; ++i) in >> m.V(i, 0) >> m.V(i, 1) >> m.V(i, 2);
  for (int f = 0; f < nf; ++f) {
    int k = 0;
    in >> k >> m.F(f, 0) >> m.F(f, 1) >> m.F(f, 2);
    if (k != 3) throw std::runtime_error("non-triangle face in " + path);
  }
  if (!in) throw std::runtime_error("truncated OFF file: " + path);
  return m;
}

// The benchmark's shape, loaded and normalised once (as the matcher does before anything else).
struct Fixture {
  Mesh mesh;
  EdgeGraph graph;
  Eigen::SparseMatrix<double> L;
  Eigen::VectorXd mass;
  GeodesicTable samples;

  static const Fixture& get() {
    static const Fixture f;
    return f;
  }

 private:
  Fixture() {
    mesh = normalize_unit_area(read_off(REODESIC_DATA_DIR "/scape/meshes/mesh000.off")).mesh;
    graph = build_edge_graph(mesh);
    L = cotan_laplacian(mesh);
    mass = lumped_mass(mesh);
    samples = farthest_point_sampling(graph);
  }
};

void label(benchmark::State& state) {
  state.SetLabel(std::to_string(Fixture::get().mesh.num_vertices()) + " vertices");
}

void BM_Operators_EdgeGraph(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(build_edge_graph(f.mesh));
  label(state);
}

void BM_Operators_LaplacianAndMass(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) {
    benchmark::DoNotOptimize(cotan_laplacian(f.mesh));
    benchmark::DoNotOptimize(lumped_mass(f.mesh));
  }
  label(state);
}

void BM_Operators_Eigensolve15(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(laplacian_spectrum(f.L, f.mass));
  label(state);
}

void BM_Operators_FarthestPointSampling50(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(farthest_point_sampling(f.graph));
  label(state);
}

// The same 50 Dijkstra runs as a batch; state.range(0) threads (0 = all).
void BM_Operators_GeodesicTable50(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const ThreadLimit limit(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(geodesic_table(f.graph, f.samples.sources));
  label(state);
}

void BM_Operators_SingleDijkstra(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(dijkstra(f.graph, f.samples.sources[0]));
  label(state);
}

void BM_Operators_BarycentricGeodesic(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) benchmark::DoNotOptimize(BarycentricGeodesic(f.samples));
  label(state);
}

// Everything a shape needs from this module, from the mesh: normalise, L and A, 15 eigenpairs, edge
// graph and 50 farthest-point samples with their Dijkstra table.
void BM_Operators_AllFromMesh(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  for (auto _ : state) {
    const Mesh m = normalize_unit_area(f.mesh).mesh;
    const Spectrum s = laplacian_spectrum(cotan_laplacian(m), lumped_mass(m));
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(farthest_point_sampling(build_edge_graph(m)));
  }
  label(state);
}

BENCHMARK(BM_Operators_EdgeGraph)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_LaplacianAndMass)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_Eigensolve15)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_FarthestPointSampling50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_GeodesicTable50)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_SingleDijkstra)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_BarycentricGeodesic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Operators_AllFromMesh)->Unit(benchmark::kMillisecond);

}  // namespace
