// Map evaluation: D_grd (Eq. 14), the error-fraction curve, file parsing and the eval command.
#include "reodesic/eval/evaluate.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/core/parallel.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/shapes/procedural.h"
#include "../match/test_shapes.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;
using Truth = std::vector<std::pair<int, int>>;

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("reodesic_eval_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path file(const std::string& name, const std::string& content) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

// 3 by 3 vertices at (c, r, 0), vertex r * 3 + c; each unit cell split along its diagonal from (c, r)
// to (c + 1, r + 1). Edges: 12 of length 1, 4 diagonals of length sqrt(2); area 4.
Mesh grid3() {
  Mesh m;
  m.V.resize(9, 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.V.row(r * 3 + c) << c, r, 0;
  m.F.resize(8, 3);
  int f = 0;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) {
      const int a = r * 3 + c, b = a + 1, d = a + 3, e = a + 4;
      m.F.row(f++) << a, b, e;
      m.F.row(f++) << a, e, d;
    }
  return m;
}

Truth identity_truth(int n) {
  Truth t(n);
  for (int i = 0; i < n; ++i) t[i] = {i, i};
  return t;
}

std::string expect_invalid(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InvalidInputError";
  return {};
}

TEST(EvaluateMap, TruthAgainstItselfIsZero) {
  const Mesh target = articulated_figure({1, 1.0, false});
  std::vector<int> map(target.num_vertices());
  std::iota(map.begin(), map.end(), 0);
  const EvalResult r = evaluate_map(target, map, identity_truth(target.num_vertices()));
  EXPECT_EQ(r.d_grd, 0.0);
  EXPECT_EQ(r.d_area, 0.0);
  EXPECT_EQ(r.unmatched_share, 0.0);
  EXPECT_EQ(r.measured_lines, target.num_vertices());
  ASSERT_EQ(r.thresholds.size(), 26u);
  EXPECT_DOUBLE_EQ(r.thresholds.back(), 0.25);
  for (double f : r.fractions) EXPECT_EQ(f, 1.0);
}

TEST(EvaluateMap, HandComputedGrid) {
  const Mesh target = grid3();
  // Lines: (0,0) predicted 8: path 0-4-8 along two diagonals, 2 sqrt(2). (1,1) predicted 3: no
  // diagonal joins 3 and 1, so 2. (2,2) exact: 0. (8,8) unmatched. (0,4) predicted 8: sqrt(2).
  const std::vector<int> map{8, 3, 2, 3, 4, 5, 6, 7, -1};
  const Truth truth{{0, 0}, {1, 1}, {2, 2}, {8, 8}, {0, 4}};
  EvalOptions options;
  options.curve_steps = 5;  // thresholds 0, 0.25, 0.5, 0.75, 1 (of sqrt(area) = 2)
  options.curve_max = 1.0;
  const EvalResult r = evaluate_map(target, map, truth, options);
  const double s2 = std::sqrt(2.0);
  const double rho = (12 + 4 * s2) / 16;
  const double mean = (2 * s2 + 2 + 0 + s2) / 4;
  EXPECT_EQ(r.truth_lines, 5);
  EXPECT_EQ(r.matched_lines, 4);
  EXPECT_EQ(r.measured_lines, 4);
  EXPECT_DOUBLE_EQ(r.target_mean_edge_length, rho);
  EXPECT_DOUBLE_EQ(r.target_area, 4.0);
  EXPECT_DOUBLE_EQ(r.mean_error, mean);
  EXPECT_DOUBLE_EQ(r.d_grd, mean / rho);
  EXPECT_DOUBLE_EQ(r.d_area, mean / 2);
  EXPECT_DOUBLE_EQ(r.unmatched_share, 0.2);
  ASSERT_EQ(r.errors.size(), 5u);
  EXPECT_DOUBLE_EQ(r.errors[0], 2 * s2);
  EXPECT_DOUBLE_EQ(r.errors[1], 2.0);
  EXPECT_EQ(r.errors[2], 0.0);
  EXPECT_EQ(r.errors[3], -1.0);
  EXPECT_DOUBLE_EQ(r.errors[4], s2);
  // Normalised errors sqrt(2), 1, 0, sqrt(2)/2; the unmatched line fails everywhere.
  const std::vector<double> expected{0.2, 0.2, 0.2, 0.4, 0.6};
  ASSERT_EQ(r.fractions.size(), expected.size());
  for (std::size_t s = 0; s < expected.size(); ++s) {
    EXPECT_DOUBLE_EQ(r.thresholds[s], 0.25 * static_cast<double>(s));
    EXPECT_DOUBLE_EQ(r.fractions[s], expected[s]) << "threshold " << r.thresholds[s];
  }
}

TEST(EvaluateMap, RandomMapGivesTheMeanGeodesicDistance) {
  const Mesh target = articulated_figure({1, 0.0, false});
  const int n = target.num_vertices();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> map(n);
  for (int& v : map) v = pick(rng);
  const EvalResult r = evaluate_map(target, map, identity_truth(n));
  // Each line's error is exactly the full Dijkstra distance (early stopping settles it for good).
  const EdgeGraph graph = build_edge_graph(target);
  for (int k = 0; k < n; k += 97) EXPECT_EQ(r.errors[k], dijkstra(graph, map[k])[k]) << "line " << k;
  // The mean over random pairs is about the mean geodesic distance (average of a few full runs).
  double mean_distance = 0;
  const int runs = 16;
  for (int s = 0; s < runs; ++s) {
    const auto d = dijkstra(graph, pick(rng));
    mean_distance += std::accumulate(d.begin(), d.end(), 0.0) / n / runs;
  }
  EXPECT_NEAR(r.mean_error / mean_distance, 1.0, 0.08);
  EXPECT_NEAR(r.d_grd, r.mean_error / graph.mean_edge_length(), 1e-9);
  EXPECT_LT(r.fractions.back(), 0.5);  // a random map is mostly wrong
}

TEST(EvaluateMap, SeamCopiesAreOnePoint) {
  // The same surface with a texture-like seam (copies of the seam's vertices at the end): a map onto
  // the copies or the originals has the errors it has on the closed surface.
  const Mesh closed = icosphere(3);
  const Mesh cut = test::with_seam(closed);
  const int n = closed.num_vertices();
  ASSERT_GT(cut.num_vertices(), n);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> map(static_cast<std::size_t>(n));
  for (int& v : map) v = pick(rng);
  const EvalResult a = evaluate_map(closed, map, identity_truth(n));
  const EvalResult b = evaluate_map(cut, map, identity_truth(n));
  EXPECT_NEAR(b.d_grd, a.d_grd, 1e-12);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(b.errors[k], a.errors[k], 1e-12);
  // Predicting a seam copy of the true vertex is no error.
  std::vector<std::pair<int, int>> truth;
  std::vector<int> onto_copies(static_cast<std::size_t>(n), -1);
  for (int v = n; v < cut.num_vertices(); ++v)
    for (int o = 0; o < n; ++o)
      if (cut.V.row(o) == cut.V.row(v)) {
        truth.push_back({o, o});
        onto_copies[static_cast<std::size_t>(o)] = v;
      }
  ASSERT_FALSE(truth.empty());
  EXPECT_EQ(evaluate_map(cut, onto_copies, truth).d_grd, 0.0);
}

TEST(EvaluateMap, IndependentOfThreadCount) {
  const Mesh target = articulated_figure({1, 1.0, false});
  const int n = target.num_vertices();
  std::mt19937 rng(3);
  std::vector<int> map(n);
  for (int& v : map) v = static_cast<int>(rng() % n);
  Truth truth = identity_truth(n);
  truth.push_back({5, 17});  // many-to-many
  EvalResult one, all;
  {
    const ThreadLimit limit(1);
    one = evaluate_map(target, map, truth);
  }
  all = evaluate_map(target, map, truth);
  EXPECT_EQ(one.errors, all.errors);
  EXPECT_EQ(one.d_grd, all.d_grd);
  EXPECT_EQ(one.fractions, all.fractions);
}

TEST(EvaluateMap, PredictionOnAnotherComponentIsUnreachableNotNaN) {
  // Two separate triangles: 0-1-2 and 3-4-5.
  Mesh target;
  target.V.resize(6, 3);
  target.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0;
  target.F.resize(2, 3);
  target.F << 0, 1, 2, 3, 4, 5;
  const std::vector<int> map{1, 4, -1};
  const Truth truth{{0, 0}, {1, 0}, {2, 2}};  // line 2 predicted on component B, truth on A
  const EvalResult r = evaluate_map(target, map, truth);
  EXPECT_EQ(r.matched_lines, 2);
  EXPECT_EQ(r.unreachable_lines, 1);
  EXPECT_EQ(r.measured_lines, 1);
  EXPECT_DOUBLE_EQ(r.mean_error, 1.0);
  EXPECT_DOUBLE_EQ(r.unmatched_share, 1.0 / 3);
  EXPECT_DOUBLE_EQ(r.unreachable_share, 1.0 / 3);
  EXPECT_TRUE(std::isinf(r.errors[1]));
  const std::string json = to_json(r).dump();
  EXPECT_EQ(json.find("nan"), std::string::npos);
  EXPECT_EQ(json.find("null"), std::string::npos);
  // The unreachable line fails at every threshold: at most 1 of 3 lines is ever within.
  EXPECT_LE(r.fractions.back(), 1.0 / 3 + 1e-12);
}

TEST(EvaluateMap, NothingMatchedGivesNullMeansNotNaN) {
  const Mesh target = grid3();
  const std::vector<int> map(9, -1);
  const EvalResult r = evaluate_map(target, map, identity_truth(9));
  EXPECT_EQ(r.measured_lines, 0);
  EXPECT_EQ(r.unmatched_share, 1.0);
  EXPECT_EQ(r.d_grd, 0.0);
  for (double f : r.fractions) EXPECT_EQ(f, 0.0);
  const nlohmann::json j = to_json(r);
  EXPECT_TRUE(j["d_grd"].is_null());
  EXPECT_EQ(j.dump().find("nan"), std::string::npos);
}

TEST(EvaluateMap, RangeErrorsNameTheFileAndLine) {
  const Mesh target = grid3();
  EvalOptions options;
  options.map_name = "m.txt";
  options.truth_name = "t.txt";
  std::string msg = expect_invalid([&] { evaluate_map(target, {0, 1, 9}, {{0, 0}}, options); });
  EXPECT_NE(msg.find("m.txt:3"), std::string::npos) << msg;  // map entry beyond the target
  msg = expect_invalid([&] { evaluate_map(target, {0, 1, 2}, {{0, 0}, {1, 1}, {2, 9}}, options); });
  EXPECT_NE(msg.find("t.txt:3"), std::string::npos) << msg;  // truth target beyond the target
  // The map is shorter than the source implied by the truth's largest source index.
  msg = expect_invalid([&] { evaluate_map(target, {0, 1, 2}, {{0, 0}, {3, 3}}, options); });
  EXPECT_NE(msg.find("t.txt:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("m.txt"), std::string::npos) << msg;
  expect_invalid([&] { evaluate_map(target, {0}, {}, options); });  // empty truth
  Mesh flat = target;
  flat.V.col(1).setZero();  // zero area
  expect_invalid([&] { evaluate_map(flat, {0}, {{0, 0}}, options); });
}

TEST(ReadMapAndTruth, ParseAndRoundTrip) {
  const TempDir dir;
  EXPECT_EQ(read_map(dir.file("a.txt", "3\n-1\r\n 0 \n\n\n")), (std::vector<int>{3, -1, 0}));
  EXPECT_EQ(read_truth(dir.file("t.txt", "0 5\n1\t2\r\n1 3\n")), (Truth{{0, 5}, {1, 2}, {1, 3}}));
  const std::vector<int> map{4, -1, 0, 12499};
  write_map(dir / "out.txt", map);
  EXPECT_EQ(read_map(dir / "out.txt"), map);
}

TEST(ReadMapAndTruth, MalformedFilesAreClearErrors) {
  const TempDir dir;
  struct Case {
    std::string content, where;
  };
  for (const Case& c : std::vector<Case>{{"1\nabc\n", ":2:"},
                                         {"1\n2 3\n", ":2:"},
                                         {"0\n-2\n", ":2:"},
                                         {"1.5\n", ":1:"},
                                         {"1\n\n2\n", ":2:"},
                                         {"", ": the file has no lines"},
                                         {"99999999999\n", ":1:"}}) {
    const fs::path p = dir.file("map.txt", c.content);
    const std::string msg = expect_invalid([&] { read_map(p); });
    EXPECT_NE(msg.find("map.txt" + c.where), std::string::npos) << msg;
  }
  for (const Case& c : std::vector<Case>{{"0 0\n1\n", ":2:"},
                                         {"0 0 0\n", ":1:"},
                                         {"-1 0\n", ":1:"},
                                         {"0 -3\n", ":1:"},
                                         {"a b\n", ":1:"},
                                         {"0 0\n1 x\n", ":2:"},
                                         {"\n\n", ": the file has no lines"}}) {
    const fs::path p = dir.file("truth.txt", c.content);
    const std::string msg = expect_invalid([&] { read_truth(p); });
    EXPECT_NE(msg.find("truth.txt" + c.where), std::string::npos) << msg;
  }
  EXPECT_THROW(read_map(dir / "missing.txt"), IOError);
  EXPECT_THROW(read_truth(dir / "missing.txt"), IOError);
}

TEST(ReadMapAndTruth, CurveCsv) {
  const TempDir dir;
  const EvalResult r = evaluate_map(grid3(), {8, 1, 2}, {{0, 0}, {1, 1}, {2, 2}});
  write_curve_csv(dir / "curve.csv", r);
  std::ifstream in(dir / "curve.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 27u);
  EXPECT_EQ(lines[0], "threshold,fraction");
  EXPECT_EQ(lines[1].substr(0, 2), "0,");
  EXPECT_EQ(lines[26].substr(0, 5), "0.25,");
  for (const auto& l : lines) EXPECT_EQ(l.find("nan"), std::string::npos);
}

// ---- The command line --------------------------------------------------------------------------

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun run_cli(const std::string& args, const fs::path& out_file) {
  const std::string cmd = std::string(REODESIC_CLI) + " " + args + " > " + out_file.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out_file);
  std::stringstream s;
  s << in.rdbuf();
  r.out = s.str();
  return r;
}

TEST(EvalCommand, ExitCodesAndOutputs) {
  const TempDir dir;
  const fs::path target = dir / "grid.off";
  write_mesh(target, grid3());
  const fs::path map = dir.file("map.txt", "8\n3\n2\n3\n4\n5\n6\n7\n-1\n");
  const fs::path truth = dir.file("truth.txt", "0 0\n1 1\n2 2\n8 8\n0 4\n");
  const fs::path out = dir / "out.txt";
  const std::string base = target.string() + " " + map.string() + " " + truth.string();

  CliRun r = run_cli("eval " + base + " --json --curve " + (dir / "c.csv").string(), out);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double s2 = std::sqrt(2.0);
  EXPECT_NEAR(j["d_grd"].get<double>(), (3 * s2 + 2) / 4 / ((12 + 4 * s2) / 16), 1e-12);
  EXPECT_DOUBLE_EQ(j["unmatched_share"].get<double>(), 0.2);
  EXPECT_EQ(j["curve"].size(), 26u);
  EXPECT_TRUE(fs::exists(dir / "c.csv"));

  r = run_cli("eval " + base, out);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("D_grd"), std::string::npos) << r.out;

  r = run_cli("eval " + (dir / "nope.off").string() + " " + map.string() + " " + truth.string(), out);
  EXPECT_EQ(r.code, 2) << r.out;  // IOError
  r = run_cli("eval " + target.string() + " " + dir.file("bad.txt", "8\nx\n").string() + " " + truth.string(), out);
  EXPECT_EQ(r.code, 3) << r.out;  // InvalidInputError, one line naming file and line
  EXPECT_NE(r.out.find("bad.txt:2:"), std::string::npos) << r.out;
  r = run_cli("eval " + target.string() + " " + dir.file("short.txt", "8\n").string() + " " + truth.string(), out);
  EXPECT_EQ(r.code, 3) << r.out;  // the map is shorter than the truth implies
  r = run_cli("eval " + target.string(), out);
  EXPECT_NE(r.code, 0);  // missing arguments
  EXPECT_NE(r.code, 2);
  EXPECT_NE(r.code, 3);
}

TEST(EvalCommand, SymmetryFileAndFlippedMaps) {
  // The 3 x 3 grid's vertices are mirror-symmetric through its middle column, its middle row and its
  // diagonals (its own plane fixes every vertex and does not count).
  const TempDir dir;
  const fs::path target = dir / "grid.off";
  write_mesh(target, grid3());
  const fs::path out = dir / "out.txt", sym = dir / "grid.sym";
  CliRun r = run_cli("symmetry " + target.string() + " -o " + sym.string(), out);
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(sym);
  std::vector<int> mirror;
  for (int v; in >> v;) mirror.push_back(v);
  ASSERT_EQ(mirror.size(), 9u);
  // Whichever plane it is: an involution that is not the identity and keeps every distance.
  const Mesh g = grid3();
  int moved = 0;
  for (int v = 0; v < 9; ++v) {
    ASSERT_GE(mirror[v], 0);
    EXPECT_EQ(mirror[mirror[v]], v);
    moved += mirror[v] != v;
    for (int w = 0; w < 9; ++w)
      EXPECT_NEAR((g.V.row(mirror[v]) - g.V.row(mirror[w])).norm(), (g.V.row(v) - g.V.row(w)).norm(), 1e-9);
  }
  EXPECT_GE(moved, 6);
  // A map equal to the mirrored truth is flipped, with D_grd 0 against the mirrored truth.
  std::string identity_truth, mirrored_map;
  for (int v = 0; v < 9; ++v) {
    identity_truth += std::to_string(v) + " " + std::to_string(v) + "\n";
    mirrored_map += std::to_string(mirror[v]) + "\n";
  }
  const fs::path truth = dir.file("truth.txt", identity_truth), map = dir.file("map.txt", mirrored_map);
  r = run_cli("eval " + target.string() + " " + map.string() + " " + truth.string() + " --json --symmetry " + sym.string(), out);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["d_grd"].get<double>(), 0.5);
  EXPECT_EQ(j["mirrored"]["d_grd"].get<double>(), 0.0);
  EXPECT_TRUE(j["flipped"].get<bool>());
  // The truth itself is not flipped.
  r = run_cli("eval " + target.string() + " " + dir.file("id.txt", "0\n1\n2\n3\n4\n5\n6\n7\n8\n").string() + " " +
                  truth.string() + " --symmetry " + sym.string(), out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("not flipped"), std::string::npos) << r.out;
  // A symmetry of another mesh: one line naming the file, exit code 3, no output.
  const fs::path short_sym = dir.file("short.sym", "0\n1\n");
  r = run_cli("eval " + target.string() + " " + map.string() + " " + truth.string() + " --symmetry " + short_sym.string(), out);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("short.sym"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

// ---- Real data ---------------------------------------------------------------------------------

TEST(EvaluateMap, ScapeTruthAgainstItselfAndRandomLines) {
  const fs::path set = fs::path(REODESIC_DATA_DIR) / "scape";
  const fs::path target_path = set / "meshes" / "mesh001.off", truth_path = set / "truth" / "mesh000__mesh001.txt";
  if (!fs::exists(target_path) || !fs::exists(truth_path)) GTEST_SKIP() << "no SCAPE data at " << set;
  const Mesh target = read_mesh(target_path);
  const Truth truth = read_truth(truth_path);
  std::vector<int> map(truth.size(), -1);
  for (const auto& [i, j] : truth) map[i] = j;
  const EvalResult exact = evaluate_map(target, map, truth);
  EXPECT_EQ(exact.d_grd, 0.0);
  EXPECT_EQ(exact.fractions.front(), 1.0);
  // A random map on a subset of lines: errors equal full Dijkstra distances.
  std::mt19937 rng(11);
  for (int& v : map) v = static_cast<int>(rng() % target.num_vertices());
  Truth some;
  for (std::size_t k = 0; k < truth.size(); k += 250) some.push_back(truth[k]);
  const EvalResult r = evaluate_map(target, map, some);
  const EdgeGraph graph = build_edge_graph(target);
  for (std::size_t k = 0; k < some.size(); k += 5)
    EXPECT_EQ(r.errors[k], dijkstra(graph, map[some[k].first])[some[k].second]);
  EXPECT_GT(r.d_grd, 20.0);  // random matches are far off (tens of edge lengths)
}

}  // namespace
}  // namespace reodesic
