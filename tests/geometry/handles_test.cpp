// Stage 0: a handle is cut along its shortest non-separating loop and capped; the shape is then
// closed and of genus 0 again, the input's vertices keep their indices and places, and a tunnel's
// shortcut is gone from the geodesics.
#include "reodesic/geometry/handles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <set>

#include "reodesic/check/mesh_info.h"
#include "reodesic/core/parallel.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/noise/perturb.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

// A torus of radii R (the big circle) and r (the tube), nu by nv vertices.
Mesh torus(double R, double r, int nu, int nv) {
  Mesh m;
  m.V.resize(nu * nv, 3);
  m.F.resize(2 * nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
      m.V.row(i * nv + j) << (R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v);
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      m.F.row(2 * a) << a, b, c;
      m.F.row(2 * a + 1) << a, c, d;
    }
  return m;
}

void expect_input_kept(const Mesh& in, const HandleCut& cut) {
  ASSERT_GE(cut.mesh.num_vertices(), in.num_vertices());
  EXPECT_TRUE(cut.mesh.V.topRows(in.num_vertices()) == in.V);
  ASSERT_EQ(cut.original.size(), static_cast<std::size_t>(cut.mesh.num_vertices()));
  for (int v = 0; v < cut.mesh.num_vertices(); ++v) {
    ASSERT_GE(cut.original[static_cast<std::size_t>(v)], 0);
    ASSERT_LT(cut.original[static_cast<std::size_t>(v)], in.num_vertices());
    if (v < in.num_vertices()) {
      EXPECT_EQ(cut.original[static_cast<std::size_t>(v)], v);
    }
  }
}

// How many of the tube vertices a perturbation appended (after the clean shape's) a cut shape still uses.
int tube_vertices_used(const HandleCut& cut, const Mesh& clean, const PerturbResult& noisy) {
  std::set<int> used;
  for (int f = 0; f < cut.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) used.insert(cut.mesh.F(f, c));
  int count = 0;
  for (int v = clean.num_vertices(); v < noisy.mesh.num_vertices(); ++v) count += used.count(v) > 0;
  return count;
}

// The bent figure with two tunnels (seed 4), whose shortest second loop runs round a limb: the noisy
// shape, the score against the clean figure's spectrum, and options with one and three candidates.
struct LimbCutFigure {
  static HandleCutOptions with_candidates(int k) {
    HandleCutOptions o;
    o.candidates = k;
    return o;
  }
  Mesh in = articulated_figure({.resolution = 2, .pose = 1.0});
  PerturbResult noisy = perturb(in, {.tunnels = 2, .seed = 4});
  std::vector<double> clean = unit_area_eigenvalues(in);
  std::function<double(const Mesh&)> score = [this](const Mesh& m) { return spectral_distance(unit_area_eigenvalues(m), clean); };
  HandleCutOptions one = with_candidates(1), three = with_candidates(3);
};

TEST(HandleCut, TorusIsCutRoundItsTubeAndClosedToASphere) {
  const double R = 3, r = 1;
  const Mesh in = torus(R, r, 96, 32);
  ASSERT_EQ(mesh_info(in).genus, 1);
  const HandleCut cut = cut_handles(in, 1);
  ASSERT_EQ(cut.loop_lengths.size(), 1u);
  const MeshInfo info = mesh_info(cut.mesh);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.boundary_edges, 0);
  EXPECT_EQ(info.non_manifold_edges, 0);
  EXPECT_EQ(info.non_manifold_vertices, 0);
  expect_input_kept(in, cut);
  // The shortest non-separating loop is a meridian, 2 pi r (a 32-gon of it: 6.27), not a circle of
  // the big radius (2 pi (R - r) = 12.6 at the shortest).
  const double length = cut.loop_lengths[0] * build_edge_graph(in).mean_edge_length();
  EXPECT_NEAR(length, 2 * std::numbers::pi * r, 0.05 * 2 * std::numbers::pi * r);
  // A torus cut open is a tube without a mouth: nothing is taken for a stump.
  EXPECT_EQ(info.unreferenced_vertices, 0);
}

TEST(HandleCut, WithoutCapsTheCutLeavesTwoBoundaryLoops) {
  const Mesh in = torus(3, 1, 48, 16);
  HandleCutOptions options;
  options.cap = false;
  const HandleCut cut = cut_handles(in, 1, options);
  const MeshInfo info = mesh_info(cut.mesh);
  EXPECT_EQ(info.euler_characteristic, 0);  // a cut keeps chi: an annulus
  EXPECT_EQ(info.boundary_loops, 2);
  EXPECT_EQ(info.genus, 0);
  EXPECT_EQ(cut.mesh.num_vertices(), in.num_vertices() + 16);  // one copy of each loop vertex
  expect_input_kept(in, cut);
}

TEST(HandleCut, TunnelsAreCutTheirTubesRemovedAndTheShortcutsGone) {
  const Mesh in = articulated_figure({.resolution = 2, .pose = 1.0});
  const PerturbResult noisy = perturb(in, {.tunnels = 2, .seed = 7});
  ASSERT_EQ(mesh_info(noisy.mesh).genus, 2);
  const HandleCut cut = cut_handles(noisy.mesh, 2);
  ASSERT_EQ(cut.loop_lengths.size(), 2u);
  // With both tubes gone the figure is the clean one but for the caps, and so is its spectrum.
  const std::vector<double> clean_spectrum = unit_area_eigenvalues(in);
  EXPECT_GT(spectral_distance(unit_area_eigenvalues(noisy.mesh), clean_spectrum), 0.1);
  EXPECT_LT(spectral_distance(unit_area_eigenvalues(cut.mesh), clean_spectrum), 0.02);
  const MeshInfo info = mesh_info(cut.mesh);
  EXPECT_EQ(info.genus, 0);
  EXPECT_EQ(info.boundary_edges, 0);
  EXPECT_EQ(info.non_manifold_edges, 0);
  expect_input_kept(noisy.mesh, cut);
  // Each loop runs round a tube (radius 2 mean edges, about 12.6 round), not round a limb.
  for (double l : cut.loop_lengths) EXPECT_LT(l, 20.0);
  // The tubes go with their stumps: most of their vertices are no longer used.
  std::set<int> used;
  for (int f = 0; f < cut.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) used.insert(cut.mesh.F(f, c));
  int tube = 0, tube_used = 0;
  for (int v = in.num_vertices(); v < noisy.mesh.num_vertices(); ++v) {
    ++tube;
    tube_used += used.count(v) > 0;
  }
  EXPECT_LT(tube_used, tube / 4);
  // Across each site, the tunnel made the geodesic short; after the cut it is the clean figure's again.
  const EdgeGraph clean = build_edge_graph(in), shortcut = build_edge_graph(noisy.mesh), repaired = build_edge_graph(cut.mesh);
  std::set<int> used_noisy;
  for (int f = 0; f < noisy.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) used_noisy.insert(noisy.mesh.F(f, c));
  // The site's vertex lies inside the hole the tube was sewn into: the nearest figure vertex used by
  // both the noisy and the cut shape stands for it.
  auto near_site = [&](int site) {
    int best = -1;
    double d = 0;
    for (int v = 0; v < in.num_vertices(); ++v)
      if (used.count(v) && used_noisy.count(v) && (best < 0 || (in.V.row(v) - in.V.row(site)).norm() < d)) {
        best = v;
        d = (in.V.row(v) - in.V.row(site)).norm();
      }
    return best;
  };
  for (const auto& [site_a, site_b] : noisy.sites) {
    const int a = near_site(site_a), b = near_site(site_b);
    const double g_clean = dijkstra(clean, a)[static_cast<std::size_t>(b)];
    EXPECT_LT(dijkstra(shortcut, a)[static_cast<std::size_t>(b)], 0.5 * g_clean);
    EXPECT_NEAR(dijkstra(repaired, a)[static_cast<std::size_t>(b)], g_clean, 0.1 * g_clean);
  }
}

// On the coarse figure the forearm is about as thin, in edges, as a tube: with seed 3 the second
// shortest loop runs round a limb, and the tube it should have cut still shortens the geodesics. The
// spectrum tells: one right cut brings it nearer the clean figure's, the limb's cut takes it away again
// (the matcher then keeps neither, MatchOptions::handle_spectral_distance).
TEST(HandleCut, ALoopRoundALimbLeavesTheSpectrumFarFromTheCleanShapes) {
  const Mesh in = articulated_figure({.resolution = 2, .pose = 1.0});
  const PerturbResult noisy = perturb(in, {.tunnels = 2, .seed = 3});
  const HandleCut one = cut_handles(noisy.mesh, 1), two = cut_handles(noisy.mesh, 2);
  ASSERT_EQ(two.loop_lengths.size(), 2u);
  EXPECT_EQ(one.loop_lengths[0], two.loop_lengths[0]);
  const std::vector<double> clean = unit_area_eigenvalues(in);
  const double before = spectral_distance(unit_area_eigenvalues(noisy.mesh), clean);
  const double after_one = spectral_distance(unit_area_eigenvalues(one.mesh), clean);
  const double after_two = spectral_distance(unit_area_eigenvalues(two.mesh), clean);
  EXPECT_LT(after_one, 0.7 * before);
  EXPECT_GT(after_two, after_one);
  EXPECT_GT(after_two, 0.1);
}

// Several candidate loops a round, the one whose cut brings the spectrum nearest the clean figure's
// taken (HandleCutOptions::candidates): with seed 4 the shortest second loop runs round a limb and
// leaves a tube in place (16 of its 240 vertices still used, spectral distance 0.142); of three
// candidates the spectrum takes the tube's (0.025, the tubes gone) and the shortcuts go with it.
TEST(HandleCut, OfSeveralCandidateLoopsTheSpectrumTakesTheTubesNotALimbs) {
  const LimbCutFigure f;
  const Mesh& in = f.in;
  const PerturbResult& noisy = f.noisy;
  const auto& score = f.score;
  const HandleCutOptions &one = f.one, &three = f.three;
  const HandleCut shortest = cut_handles(noisy.mesh, 2, one, {}, score), chosen = cut_handles(noisy.mesh, 2, three, {}, score);
  ASSERT_EQ(shortest.loop_lengths.size(), 2u);
  ASSERT_EQ(chosen.loop_lengths.size(), 2u);
  EXPECT_GT(score(shortest.mesh), 0.1);
  EXPECT_GT(tube_vertices_used(shortest, in, noisy), 0);
  EXPECT_LT(score(chosen.mesh), 0.05);
  EXPECT_EQ(tube_vertices_used(chosen, in, noisy), 0);
  const MeshInfo info = mesh_info(chosen.mesh);
  EXPECT_EQ(info.genus, 0);
  EXPECT_EQ(info.boundary_edges, 0);
  EXPECT_EQ(info.non_manifold_edges, 0);
  expect_input_kept(noisy.mesh, chosen);
  // Without a score the candidates are not tried: the shortest loop, as with one.
  const HandleCut unscored = cut_handles(noisy.mesh, 2, three);
  EXPECT_EQ(unscored.loop_lengths, shortest.loop_lengths);
  EXPECT_TRUE(unscored.mesh.F == shortest.mesh.F);
}

// The matcher cuts the shortest loops, then the candidates, on the same shape (match_cut). With a
// HandleCutCache the second call takes the first's search of every shape it also cuts: the first
// round's always, the rest while both took the same loops. The cuts are those of calls without it.
TEST(HandleCut, ACacheGivesTheSameCutsAndSearchesEachShapeOnce) {
  const LimbCutFigure f;
  const PerturbResult& noisy = f.noisy;
  const auto& score = f.score;
  const HandleCutOptions &one = f.one, &three = f.three;
  HandleCutCache cache;
  const HandleCut shortest = cut_handles(noisy.mesh, 2, one, {}, {}, &cache);
  ASSERT_EQ(cache.rounds.size(), 2u);  // the noisy shape, and the shape after the first cut
  const HandleCut chosen = cut_handles(noisy.mesh, 2, three, {}, score, &cache);
  EXPECT_LE(cache.rounds.size(), 3u);  // the noisy shape searched once
  const std::size_t searched = cache.rounds.size();
  const HandleCut again = cut_handles(noisy.mesh, 2, three, {}, score, &cache);
  EXPECT_EQ(cache.rounds.size(), searched);  // every shape of the same call already searched
  for (const auto& [with, without] : {std::pair{&shortest, cut_handles(noisy.mesh, 2, one)},
                                      std::pair{&chosen, cut_handles(noisy.mesh, 2, three, {}, score)},
                                      std::pair{&again, cut_handles(noisy.mesh, 2, three, {}, score)}}) {
    EXPECT_TRUE(with->mesh.V == without.mesh.V);
    EXPECT_TRUE(with->mesh.F == without.mesh.F);
    EXPECT_EQ(with->original, without.original);
    EXPECT_EQ(with->loop_lengths, without.loop_lengths);
  }
  EXPECT_FALSE(chosen.mesh.F.rows() == shortest.mesh.F.rows() && chosen.mesh.F == shortest.mesh.F);  // the two differ
}

// The same on real data: SCAPE mesh004 with the tunnels' seed 1 (the bench's --perturb), whose second
// tunnel joins the right hand to the left upper arm. In the second round the shortest loop runs round
// the right forearm (10.3 edges), and cut there the hand hangs from the other arm by the tube (136 of
// the 542 tube vertices still used, spectral distance 0.102; SCAPE 004->005 5.58, 004->009 6.35). Of
// three candidates a round the spectrum, against mesh005's, takes loops round the tubes and their
// mouths (14.3, 14.5, 15.2 edges; 3 tube vertices used, 0.034; NOTES.md section 73).
TEST(HandleCut, RealTunnelledScapeShapeIsCutRoundItsTubesNotItsForearm) {
  const std::filesystem::path file = std::filesystem::path(REODESIC_DATA_DIR) / "scape" / "meshes";
  if (!std::filesystem::exists(file / "mesh004.off") || !std::filesystem::exists(file / "mesh005.off"))
    GTEST_SKIP() << "no ../shared/data/scape";
  const Mesh in = read_mesh(file / "mesh004.off");
  const PerturbResult noisy = perturb(in, parse_perturb_spec("tunnels=3,seed=1,gap=40,ratio=2.5"));
  const std::vector<double> clean = unit_area_eigenvalues(read_mesh(file / "mesh005.off"));
  auto score = [&](const Mesh& m) { return spectral_distance(unit_area_eigenvalues(m), clean); };
  HandleCutOptions one, three;
  one.candidates = 1;
  three.candidates = 3;
  const HandleCut shortest = cut_handles(noisy.mesh, 3, one, {}, score), chosen = cut_handles(noisy.mesh, 3, three, {}, score);
  ASSERT_EQ(chosen.loop_lengths.size(), 3u);
  EXPECT_GT(tube_vertices_used(shortest, in, noisy), 100);
  EXPECT_GT(score(shortest.mesh), 0.08);
  EXPECT_LT(tube_vertices_used(chosen, in, noisy), 20);
  EXPECT_LT(score(chosen.mesh), 0.05);
  EXPECT_EQ(mesh_info(chosen.mesh).genus, mesh_info(in).genus);  // SCAPE's own 0.5 (chi 1: one non-manifold vertex)
}

TEST(HandleCut, SameCutForAnyThreadCount) {
  const Mesh in = articulated_figure({.resolution = 2, .pose = 1.0});
  const PerturbResult noisy = perturb(in, {.tunnels = 2, .seed = 7});
  HandleCut one, two;
  {
    ThreadLimit limit(1);
    one = cut_handles(noisy.mesh, 2);
  }
  {
    ThreadLimit limit(2);
    two = cut_handles(noisy.mesh, 2);
  }
  EXPECT_TRUE(one.mesh.V == two.mesh.V);
  EXPECT_TRUE(one.mesh.F == two.mesh.F);
  EXPECT_EQ(one.original, two.original);
  EXPECT_EQ(one.loop_lengths, two.loop_lengths);
}

TEST(HandleCut, NothingToCutOnASphereAndNothingTakenWhenRefused) {
  const Mesh sphere = icosphere(3);
  const HandleCut none = cut_handles(sphere, 1);
  EXPECT_TRUE(none.loop_lengths.empty());
  EXPECT_TRUE(none.mesh.V == sphere.V);
  EXPECT_TRUE(none.mesh.F == sphere.F);
  const Mesh in = torus(3, 1, 48, 16);
  int asked = 0;
  const HandleCut refused = cut_handles(in, 1, {}, [&](const Mesh& candidate) {
    ++asked;
    EXPECT_EQ(mesh_info(candidate).genus, 0);
    return false;
  });
  EXPECT_EQ(asked, 1);
  EXPECT_TRUE(refused.loop_lengths.empty());
  EXPECT_TRUE(refused.mesh.F == in.F);
  EXPECT_EQ(mesh_info(refused.mesh).genus, 1);
}

}  // namespace
}  // namespace reodesic
