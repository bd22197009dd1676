// Synthetic topological noise: tunnels and glue raise the genus by one each, keep the mesh a closed,
// consistently oriented manifold and the input's vertices in place, and come with a correct truth.
#include "reodesic/noise/perturb.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>

#include <fmt/core.h>

#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;

// The bent figure: the left hand nearly touches the hip, the arms hang near the torso.
const Mesh& bent_figure() {
  static const Mesh mesh = articulated_figure({.resolution = 2, .pose = 1.0});
  return mesh;
}

// Every directed edge once and its reverse once: closed, manifold along edges, consistently oriented.
void expect_closed_oriented_manifold(const Mesh& mesh) {
  std::unordered_map<std::uint64_t, int> directed;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const auto a = static_cast<std::uint32_t>(mesh.F(f, c)), b = static_cast<std::uint32_t>(mesh.F(f, (c + 1) % 3));
      ++directed[(static_cast<std::uint64_t>(a) << 32) | b];
    }
  int bad = 0;
  for (const auto& [key, count] : directed) {
    const std::uint64_t reverse = (key << 32) | (key >> 32);
    const auto it = directed.find(reverse);
    if (count != 1 || it == directed.end() || it->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0);
  const MeshInfo info = mesh_info(mesh);
  EXPECT_EQ(info.boundary_edges, 0);
  EXPECT_EQ(info.non_manifold_edges, 0);
  EXPECT_EQ(info.non_manifold_vertices, 0);
  EXPECT_EQ(info.degenerate_faces, 0);
}

void expect_truth_and_originals(const Mesh& in, const PerturbResult& r) {
  ASSERT_GE(r.mesh.num_vertices(), in.num_vertices());
  EXPECT_TRUE(r.mesh.V.topRows(in.num_vertices()) == in.V);  // indices and positions kept exactly
  std::set<int> referenced;
  for (int f = 0; f < r.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) referenced.insert(r.mesh.F(f, c));
  int previous = -1;
  for (const auto& [i, j] : r.truth) {
    EXPECT_GT(i, previous);
    previous = i;
    ASSERT_LT(j, in.num_vertices());
    EXPECT_TRUE(referenced.count(i));
    EXPECT_TRUE(r.mesh.V.row(i) == in.V.row(j));
  }
  // Every original vertex still on the surface has its line; only the hole interiors are dropped.
  int originals_used = 0;
  for (int v : referenced) originals_used += v < in.num_vertices();
  EXPECT_EQ(static_cast<int>(r.truth.size()), originals_used);
  EXPECT_GT(static_cast<double>(r.truth.size()), 0.98 * in.num_vertices());
}

TEST(PerturbTunnels, GenusRisesByKAndTheMeshStaysClosedManifold) {
  const Mesh& in = bent_figure();
  ASSERT_EQ(mesh_info(in).genus, 0);
  for (int k : {1, 3}) {
    SCOPED_TRACE(k);
    const PerturbResult r = perturb(in, {.tunnels = k, .seed = 7});
    const MeshInfo info = mesh_info(r.mesh);
    EXPECT_EQ(info.genus, k);
    EXPECT_EQ(info.connected_components, 1);
    EXPECT_EQ(r.sites.size(), static_cast<std::size_t>(k));
    EXPECT_GT(r.mesh.num_vertices(), in.num_vertices());  // tube rings appended
    expect_closed_oriented_manifold(r.mesh);
    expect_truth_and_originals(in, r);
  }
}

TEST(PerturbTunnels, SitesAreCloseInSpaceAndFarAlongTheSurface) {
  const Mesh& in = bent_figure();
  const PerturbOptions options{.tunnels = 2, .seed = 3};
  const PerturbResult r = perturb(in, options);
  const double h = mesh_info(in).mean_edge_length;
  ASSERT_EQ(r.sites.size(), 2u);
  for (const auto& [a, b] : r.sites) {
    const double gap = (in.V.row(a) - in.V.row(b)).norm();
    EXPECT_LE(gap, options.max_gap * h);
  }
  const auto [a0, b0] = r.sites[0];
  const auto [a1, b1] = r.sites[1];
  for (int x : {a0, b0})
    for (int y : {a1, b1}) EXPECT_GE((in.V.row(x) - in.V.row(y)).norm(), options.min_separation * h);
}

TEST(PerturbTunnels, SameSeedSameOutputOtherSeedOtherOutput) {
  const Mesh& in = bent_figure();
  const PerturbResult a = perturb(in, {.tunnels = 1, .seed = 11});
  const PerturbResult b = perturb(in, {.tunnels = 1, .seed = 11});
  EXPECT_TRUE(a.mesh.V == b.mesh.V);
  EXPECT_TRUE(a.mesh.F == b.mesh.F);
  EXPECT_EQ(a.sites, b.sites);
  bool differs = false;
  for (unsigned seed = 12; seed < 16 && !differs; ++seed) {
    const PerturbResult c = perturb(in, {.tunnels = 1, .seed = seed});
    differs = c.sites != a.sites && (c.mesh.F.rows() != a.mesh.F.rows() || c.mesh.F != a.mesh.F);
  }
  EXPECT_TRUE(differs);
}

TEST(PerturbGlue, FusesWithoutNewVerticesAndRaisesTheGenus) {
  const Mesh& in = bent_figure();
  const PerturbResult r = perturb(in, {.glue = 1, .seed = 5});
  EXPECT_EQ(r.mesh.num_vertices(), in.num_vertices());
  EXPECT_EQ(mesh_info(r.mesh).genus, 1);
  expect_closed_oriented_manifold(r.mesh);
  expect_truth_and_originals(in, r);
  const auto [a, b] = r.sites.at(0);
  EXPECT_LE((in.V.row(a) - in.V.row(b)).norm(), PerturbOptions{}.glue_max_gap * mesh_info(in).mean_edge_length);

  const PerturbResult both = perturb(in, {.tunnels = 1, .glue = 1, .seed = 5});
  EXPECT_EQ(mesh_info(both.mesh).genus, 2);
  expect_closed_oriented_manifold(both.mesh);
}

TEST(PerturbErrors, SphereHasNoSiteAndBadCountsAreRejected) {
  try {
    perturb(icosphere(3), {.tunnels = 1});
    FAIL() << "expected InvalidInputError";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("no tunnel site"), std::string::npos) << e.what();
  }
  EXPECT_THROW(perturb(bent_figure(), {.tunnels = -1}), InvalidInputError);
  EXPECT_THROW(perturb(bent_figure(), {.tunnels = 500}), InvalidInputError);
  const PerturbResult none = perturb(icosphere(1), {});
  EXPECT_TRUE(none.mesh.F == icosphere(1).F);
  EXPECT_EQ(none.truth.size(), static_cast<std::size_t>(icosphere(1).num_vertices()));
}

TEST(PerturbSpec, ParsesItemsAndComposesTruth) {
  const PerturbOptions o = parse_perturb_spec("tunnels=3,seed=9,glue=1");
  EXPECT_EQ(o.tunnels, 3);
  EXPECT_EQ(o.glue, 1);
  EXPECT_EQ(o.seed, 9u);
  EXPECT_EQ(parse_perturb_spec("radius=2.5").disc_radius, 2.5);
  for (const char* bad : {"tunnels", "tunnels=x", "tunnels=2x", "foo=1", "seed=-1", "glue=-2"})
    EXPECT_THROW(parse_perturb_spec(bad), InvalidInputError) << bad;
  // OUT vertex o = IN vertex i, set line "i j" -> "o j"; IN vertex 1 left the surface.
  const std::vector<std::pair<int, int>> out_to_in{{0, 0}, {2, 2}, {5, 3}};
  const std::vector<std::pair<int, int>> truth{{3, 30}, {1, 10}, {0, 7}, {2, 20}, {0, 8}};
  const std::vector<std::pair<int, int>> expected{{5, 30}, {0, 7}, {2, 20}, {0, 8}};
  EXPECT_EQ(compose_truth(out_to_in, truth), expected);
}

// ---- The command line --------------------------------------------------------------------------

class TempDir {
 public:
  TempDir() {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("reodesic_perturb_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

int run_cli(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(REODESIC_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PerturbCommand, ExitCodesAndTruthFile) {
  const TempDir dir;
  const fs::path in = dir / "figure.off", out = dir / "noisy.off", truth = dir / "truth.txt", log = dir / "log.txt";
  write_mesh(in, bent_figure());
  ASSERT_EQ(run_cli(fmt::format("perturb {} {} --tunnels 2 --seed 4 --truth-out {}", in.string(), out.string(),
                                truth.string()),
                    log),
            0);
  const Mesh noisy = read_mesh(out);
  EXPECT_EQ(mesh_info(noisy).genus, 2);
  const Mesh original = read_mesh(in);
  const auto lines = read_truth(truth);
  ASSERT_FALSE(lines.empty());
  for (const auto& [i, j] : lines) {
    ASSERT_LT(i, noisy.num_vertices());
    EXPECT_TRUE(noisy.V.row(i) == original.V.row(j));
  }
  EXPECT_EQ(lines, perturb(original, {.tunnels = 2, .seed = 4}).truth);

  const fs::path sphere = dir / "sphere.off";
  write_mesh(sphere, icosphere(3));
  EXPECT_EQ(run_cli(fmt::format("perturb {} {} --tunnels 1", sphere.string(), (dir / "s.off").string()), log), 3);
  EXPECT_FALSE(fs::exists(dir / "s.off"));
  EXPECT_EQ(run_cli(fmt::format("perturb {} {} --tunnels 1", (dir / "missing.off").string(), out.string()), log), 2);
  EXPECT_EQ(run_cli(fmt::format("perturb {} {}", in.string(), (dir / "n.off").string()), log), 3);
}

}  // namespace
}  // namespace reodesic
