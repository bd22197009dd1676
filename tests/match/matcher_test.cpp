// The matcher on cases with a known answer, and one real pair end to end.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <filesystem>
#include <optional>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"
#include "reodesic/core/parallel.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/geometry/weld.h"
#include "reodesic/match/matcher.h"
#include "reodesic/match/nonrigid_icp.h"
#include "reodesic/noise/perturb.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

// Geodesic error of a map whose truth is the identity, in mean edge lengths (D_grd).
double identity_error(const Mesh& target, const std::vector<int>& map) {
  std::vector<std::pair<int, int>> truth;
  for (int v = 0; v < target.num_vertices(); ++v) truth.push_back({v, v});
  return evaluate_map(target, map, truth).d_grd;
}

TEST(Distortion, IdentityHasZeroDistortion) {
  const Mesh m = test::spiky_sphere(3);
  ShapeData S(m, {}), T(m, {});
  SparseMap identity;
  for (int r = 0; r < S.num_samples(); ++r) identity.push_back({S.sample_vertex(r), T.sample_vertex(r), 0});
  const SparseMap triplet(identity.begin(), identity.begin() + 3);
  for (DistanceKind kind : {DistanceKind::Reodesic, DistanceKind::Geodesic}) {
    const Distortion d = isometric_distortion(S, T, identity, triplet, kind);
    EXPECT_NEAR(d.total, 0.0, 1e-20);
  }
  // A wrong map is not isometric.
  SparseMap swapped = identity;
  std::swap(swapped[0].target, swapped[1].target);
  EXPECT_GT(isometric_distortion(S, T, swapped, triplet, DistanceKind::Reodesic).total, 1e-4);
}

TEST(Reodesic, OnTheFlyPicksTheMostConsistentThroughVertex) {
  const Mesh m = test::spiky_sphere(3);
  ShapeData S(m, {}), T(m, {});
  SparseMap robust;
  for (int r = 0; r < 3; ++r) robust.push_back({S.sample_vertex(r), T.sample_vertex(r), 0});
  // Same shape, same vertices: the two sums are equal for every through-vertex (Eq. 3 gap 0), and the
  // distance is at least the geodesic (it is a path through a_k).
  const int a = S.sample_vertex(7), b = S.sample_vertex(11);
  const DistancePair d = compared_distances(S, T, robust, a, b, a, b, DistanceKind::Reodesic);
  EXPECT_DOUBLE_EQ(d.source, d.target);
  EXPECT_GE(d.source + 1e-12, S.g(a, b));
}

TEST(BruteForce, FindsThePlantedPermutation) {
  // The target is the source with its vertices shuffled: the best brute-force map must send every
  // source extremity to (within a few edges of) the same body point on the target, whether D_iso
  // takes reodesics (the paper) or plain geodesics (MatchOptions::brute_score).
  const Mesh m = test::spiky_sphere(4);
  const std::vector<int> perm = test::random_permutation(m.num_vertices(), 7);
  const Mesh shuffled = test::permuted(m, perm);
  ShapeData S(m, {}), T(shuffled, {});
  for (const DistanceKind kind : {DistanceKind::Reodesic, DistanceKind::Geodesic}) {
    BruteForceOptions options;
    options.distance = kind;
    const std::vector<ScoredMap> maps = brute_force_maps(S, T, options);
    ASSERT_FALSE(maps.empty());
    for (const VertexMatch& x : maps.front().map) {
      const int true_target_vertex = perm[static_cast<std::size_t>(x.target)];  // in source numbering
      EXPECT_LT(S.g(x.source, true_target_vertex) / S.mean_edge, 1.5) << "extremity " << x.source;
    }
    for (std::size_t k = 1; k < maps.size(); ++k) EXPECT_LE(maps[k - 1].distortion, maps[k].distortion);
  }
}

TEST(Matcher, RigidlyMovedCopyComesBackNearlyExact) {
  const Mesh m = test::spiky_sphere(4);
  const Mesh moved = test::rigidly_moved(m, 2.5);
  const MatchResult r = match(m, moved, {});
  ASSERT_EQ(r.map.size(), static_cast<std::size_t>(m.num_vertices()));
  EXPECT_LT(static_cast<double>(r.dense.unmatched) / m.num_vertices(), 0.02);
  EXPECT_LT(identity_error(moved, r.map), 0.5);
  // The sparse map matches samples to their own copies.
  int exact = 0;
  for (const VertexMatch& x : r.sparse.map) exact += x.source == x.target;
  EXPECT_GE(exact, static_cast<int>(r.sparse.map.size()) - 2);
}

// Every number in a report is finite: JSON has no infinity, and a report read back must not hold NaN.
void expect_all_numbers_finite(const nlohmann::json& j, const std::string& where = "report") {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) expect_all_numbers_finite(it.value(), where + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) expect_all_numbers_finite(j[k], where + "[" + std::to_string(k) + "]");
  }
}

TEST(Matcher, ReportHoldsOnlyFiniteNumbersAndNullForAnEmptyCandidate) {
  const Mesh m = test::spiky_sphere(4);
  const MatchOptions options;
  MatchResult r = match(m, test::rigidly_moved(m, 2.5), options);
  expect_all_numbers_finite(match_report(r, options));
  // A candidate the filters left with no pairs has D_iso = +inf (so it never wins): null in the report.
  SparseResult empty;
  empty.distortion = empty.geodesic_distortion = std::numeric_limits<double>::infinity();
  r.sparse_candidates.push_back(empty);
  r.sparse_candidate_init.push_back(0);
  const nlohmann::json j = match_report(r, options);
  expect_all_numbers_finite(j);
  const nlohmann::json& last = j["sparse_candidates"].back();
  EXPECT_TRUE(last["D_iso"].is_null());
  EXPECT_TRUE(last["D_iso_geodesic"].is_null());
  EXPECT_TRUE(last["pairs"].empty());
  // Read back from text, the report is the same.
  EXPECT_EQ(nlohmann::json::parse(j.dump()), j);
}

// The report lists every candidate of the selection with what decided it: exactly one wins, it keeps
// the orientation, its class has the lowest key of the ranked ones, and every candidate ranked is
// polished, one image per sample.
TEST(Matcher, ReportListsTheSelectionsCandidatesAndItsWinner) {
  const Mesh m = test::spiky_sphere(4);
  const MatchOptions options;
  const MatchResult r = match(m, test::rigidly_moved(m, 2.5), options);
  ASSERT_FALSE(r.selection.empty());
  const nlohmann::json j = match_report(r, options);
  ASSERT_EQ(j["selection"].size(), r.selection.size());
  int winners = 0;
  double lowest_key = std::numeric_limits<double>::infinity();
  for (const SelectionCandidate& c : r.selection)
    if (c.passes) {
      EXPECT_GE(c.rigidity_class, 0);
      EXPECT_EQ(c.polished.size(), r.polished.map.size()) << c.what;
      lowest_key = std::min(lowest_key, c.class_key);
    } else {
      EXPECT_EQ(c.rigidity_class, -1);
    }
  for (const SelectionCandidate& c : r.selection)
    if (c.wins) {
      ++winners;
      EXPECT_TRUE(c.passes);
      EXPECT_EQ(c.class_key, lowest_key);
      EXPECT_NEAR(c.rigidity, r.extremity_rigidity, 1e-12);
    }
  EXPECT_EQ(winners, 1);
}

TEST(Matcher, TargetWoundTheOtherWayGivesTheSameMap) {
  // The flip check reads normals from the face winding; a target written with the opposite winding
  // convention is the same surface and must give the same map (before orient.h: the right map failed
  // the check and a mirror image won; SCAPE 000->001 10.0 instead of 1.74).
  const Mesh m = test::spiky_sphere(4);
  const Mesh moved = test::rigidly_moved(m, 2.5);
  Mesh inverted = moved;
  for (int f = 0; f < inverted.num_faces(); ++f) std::swap(inverted.F(f, 1), inverted.F(f, 2));
  const MatchResult a = match(m, moved, {});
  std::vector<std::string> lines;
  MatchOptions told;
  told.progress = [&](const std::string& line) { lines.push_back(line); };
  const MatchResult b = match(m, inverted, told);
  EXPECT_EQ(a.map, b.map);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find(fmt::format("faces turned outward: 0 and {}", inverted.num_faces())), std::string::npos) << lines[0];
  EXPECT_LT(identity_error(inverted, b.map), 0.5);
}

TEST(Matcher, ProgressIsOneLinePerStageAndTheCandidatesGoToDetail) {
  // Issue #3: one progress line per stage. The selection's candidates (every finalist and twin) and
  // its rigidity classes (selection.h) are the detail channel's (`match --verbose`).
  const Mesh m = test::spiky_sphere(4);
  std::vector<std::string> lines, details;
  MatchOptions o;
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  o.detail = [&](const std::string& line) { details.push_back(line); };
  match(m, test::rigidly_moved(m), o);
  const std::vector<std::string> stages = {"shapes:", "brute force:", "sparse maps:", "refine:", "selection:", "HKS polish:", "fine anchors:", "polish:", "dense map:", "non-rigid refinement:"};
  ASSERT_EQ(lines.size(), stages.size());
  for (std::size_t k = 0; k < stages.size(); ++k) EXPECT_EQ(lines[k].rfind(stages[k], 0), 0u) << lines[k];
  ASSERT_FALSE(details.empty());
  int classes = 0;
  for (const std::string& d : details) {
    const bool is_class = d.rfind("rigidity class ", 0) == 0;
    classes += is_class;
    EXPECT_TRUE(is_class || d.find(" of finalist ") != std::string::npos) << d;
  }
  EXPECT_GE(classes, 1);
  EXPECT_EQ(details.back().rfind("rigidity class ", 0), 0u) << "the classes close the selection's detail";
}

TEST(Matcher, SeamCopiesAreWeldedAndMapLikeTheirVertex) {
  // A texture seam (one position, two indices) is a cut for geodesics unless welded (weld.h).
  const Mesh m = test::spiky_sphere(4);
  const Mesh moved = test::rigidly_moved(m, 2.5);
  const MatchResult plain = match(m, moved, {});
  const Mesh seam_target = test::with_seam(moved), seam_source = test::with_seam(m);
  ASSERT_GT(seam_target.num_vertices(), moved.num_vertices());
  // The same target with a seam: the same map (its copies are never named, the lowest index is).
  const MatchResult t = match(m, seam_target, {});
  EXPECT_EQ(t.map, plain.map);
  EXPECT_EQ(t.welded_target, seam_target.num_vertices() - moved.num_vertices());
  EXPECT_EQ(t.target_vertices, seam_target.num_vertices());
  // A source with a seam: one entry per input vertex, a copy mapped like its original.
  const MatchResult s = match(seam_source, moved, {});
  ASSERT_EQ(s.map.size(), static_cast<std::size_t>(seam_source.num_vertices()));
  EXPECT_TRUE(std::equal(plain.map.begin(), plain.map.end(), s.map.begin()));
  const WeldedMesh w = weld_coincident(seam_source);
  for (int v = m.num_vertices(); v < seam_source.num_vertices(); ++v)
    EXPECT_EQ(s.map[static_cast<std::size_t>(v)], s.map[static_cast<std::size_t>(w.to_welded[static_cast<std::size_t>(v)])]);
  for (const VertexMatch& x : s.polished.map) EXPECT_LT(x.source, m.num_vertices());
}

TEST(Matcher, ReorderingTheTargetPermutesTheMap) {
  const Mesh m = test::spiky_sphere(4);
  const Mesh target = test::rigidly_moved(m);
  const std::vector<int> perm = test::random_permutation(m.num_vertices(), 11);
  const Mesh shuffled = test::permuted(target, perm);
  MatchOptions options;
  options.dense.complete = true;
  const MatchResult a = match(m, target, options);
  const MatchResult b = match(m, shuffled, options);
  int same = 0;
  for (int v = 0; v < m.num_vertices(); ++v) same += perm[static_cast<std::size_t>(b.map[static_cast<std::size_t>(v)])] == a.map[static_cast<std::size_t>(v)];
  // Only floating-point near-ties (eigenvectors of a permuted matrix) may differ.
  EXPECT_GE(same, static_cast<int>(0.99 * m.num_vertices()));
}

TEST(Matcher, SameMapForAnyThreadCount) {
  const Mesh m = test::spiky_sphere(3);
  const Mesh moved = test::rigidly_moved(m);
  std::vector<int> one, two;
  {
    ThreadLimit limit(1);
    one = match(m, moved, {}).map;
  }
  {
    ThreadLimit limit(2);
    two = match(m, moved, {}).map;
  }
  EXPECT_EQ(one, two);
}

TEST(Matcher, CompleteMatchesEveryVertex) {
  const Mesh m = test::spiky_sphere(3);
  MatchOptions options;
  options.dense.complete = true;
  const MatchResult r = match(m, test::rigidly_moved(m), options);
  for (int t : r.map) EXPECT_GE(t, 0);
}

TEST(Matcher, RejectsShapesTooSmallForTheSamples) {
  const Mesh tiny = icosphere(0);  // 12 vertices < N = 50
  EXPECT_THROW(match(tiny, tiny, {}), InvalidInputError);
  // The error names the shape that cannot be served.
  MatchOptions named;
  named.source_name = "big.off";
  named.target_name = "tiny.off";
  try {
    match(test::spiky_sphere(3), tiny, named);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("tiny.off: ", 0), 0u) << e.what();
    // ... and says why, in the method's terms (not a stage's internal name).
    EXPECT_NE(std::string(e.what()).find("12 vertices, fewer than the 50 samples (-N)"), std::string::npos) << e.what();
  }
  // Enough vertices for 5 samples but not for the 15 eigenpairs of the spectrum.
  MatchOptions few;
  few.shape.num_samples = 5;
  few.shape.num_extremities = 3;
  try {
    match(tiny, tiny, few);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("12 vertices, too few for 15 Laplacian eigenpairs (-E)"), std::string::npos) << e.what();
  }
}

// Shapes too far from isometric for any sparse map (a sphere against itself with a large fin on one
// edge: the fin's HKS and distances match nothing) are a clear error naming the pair, not a crash or
// a map from nothing.
// (A sphere with a long fin did this until the HKS spike was cut, AStrayFinDoesNotStopTheHksFilter;
// here an HKS tolerance no two shapes meet does.)
TEST(Matcher, NamesThePairWhenNoSparseMapSurvivesTheFilters) {
  const Mesh sphere = icosphere(3);
  Mesh bumpy = sphere;
  for (int i = 0; i < bumpy.num_vertices(); ++i) bumpy.V.row(i) *= 1.0 + 0.3 * bumpy.V(i, 0) + 0.2 * bumpy.V(i, 1) * bumpy.V(i, 1);
  MatchOptions named;
  named.source_name = "bumpy.off";
  named.target_name = "sphere.off";
  named.sparse.filter.hks_tolerance = 1e-12;
  try {
    match(bumpy, sphere, named);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bumpy.off -> sphere.off: no sparse map found", 0), 0u) << e.what();
  }
}

// A mesh whose vertices all coincide has no face left once they are joined: said so, named.
TEST(Matcher, RejectsAShapeThatCollapsesWhenWelded) {
  Mesh point;
  point.V = Eigen::MatrixXd::Zero(3, 3);
  point.F.resize(1, 3);
  point.F << 0, 1, 2;
  MatchOptions named;
  named.source_name = "point.off";
  try {
    match(point, test::spiky_sphere(3), named);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_STREQ(e.what(), "point.off: no faces left once its coincident vertices are joined (3 vertices became 1)");
  }
}

// One pair of a set in ../shared/data: the meshes and the truth file "<source>__<target>.txt"; empty
// when the set is not there.
struct RealPair {
  Mesh source, target;
  std::vector<std::pair<int, int>> truth;
};
std::optional<RealPair> real_pair(const std::string& set, const std::string& source, const std::string& target,
                                  const std::string& extension) {
  const std::filesystem::path dir = std::filesystem::path(REODESIC_DATA_DIR) / set;
  if (!std::filesystem::exists(dir / "pairs.tsv")) return std::nullopt;
  return RealPair{read_mesh(dir / "meshes" / (source + extension)), read_mesh(dir / "meshes" / (target + extension)),
                  read_truth(dir / "truth" / (source + "__" + target + ".txt"))};
}

// The finalists' places before session 16: 6 of the plain-geodesic ranking per brute-force scoring,
// and 2 of the reodesic ranking only where the Euler characteristics differ. Since then every pair
// gets 12 and 6, and several pairs that show what a later stage (the twins, the guards, the flip
// check) is for are right even without it: their tests show it with the narrower selection it was
// built against, and check the default's map as well.
MatchOptions session15_places(MatchOptions o = {}) {
  o.select_refined = 6;
  o.orientation_tries = 6;
  o.sparse_ranking = MatchOptions::SparseRanking::BothWhenTopologyDiffers;
  o.reodesic_ranking_places = 2;
  return o;
}

TEST(Matcher, RealScapePairWithinBound) {
  const auto p = real_pair("scape", "mesh000", "mesh001", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchResult r = match(p->source, p->target, {});
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.unmatched_share, 0.05);
  // 1.33 with the fine anchors (stage 5g), 1.94 without, 2.66 without polishing; the paper's SCAPE
  // mean is 1.13.
  EXPECT_LT(e.d_grd, 1.6);
}

// Stage 5g on SCAPE 000->001: the same winner through the same triplet, but the dense map refined
// against 300 polished fine anchors instead of 16 of the 50 samples: D_grd 1.94 -> 1.33.
TEST(Matcher, RealScapePairGainsByTheFineAnchors) {
  const auto p = real_pair("scape", "mesh000", "mesh001", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchOptions defaults;
  ASSERT_GT(defaults.fine_anchors, defaults.shape.num_samples);
  const MatchResult r = match(p->source, p->target, defaults);
  MatchOptions off;
  off.fine_anchors = 0;
  const MatchResult plain = match(p->source, p->target, off);
  ASSERT_EQ(static_cast<int>(r.fine.map.size()), defaults.fine_anchors);
  EXPECT_TRUE(plain.fine.map.empty());
  EXPECT_EQ(r.winner_candidate, plain.winner_candidate);
  EXPECT_EQ(r.refined_distortion, plain.refined_distortion);
  EXPECT_EQ(r.dense.unmatched, plain.dense.unmatched);  // the refinement moves images only
  // The fine anchors begin with the samples (farthest-point order).
  for (std::size_t i = 0; i < r.polished.map.size(); ++i) EXPECT_EQ(r.fine.map[i].source, r.polished.map[i].source);
  // Stage 4.7's maps (stage 6 refines both further).
  const EvalResult e = evaluate_map(p->target, r.dense.map, p->truth), ep = evaluate_map(p->target, plain.dense.map, p->truth);
  EXPECT_LT(e.d_grd, 1.5);
  EXPECT_GT(ep.d_grd, 1.8);
  const auto report = match_report(r, defaults);
  EXPECT_EQ(report.at("fine_anchors").at("pairs").size(), r.fine.map.size());
  EXPECT_EQ(report.at("parameters").at("fine_anchors"), defaults.fine_anchors);
}

// SCAPE 003->004 (NOTES.md section 51): the lowest polished distortion of the winning rigidity class
// (3.28 edges) mirrors the torso and head front to back, 13 of its 50 samples about 20 edges off, and
// its orientation agreement is 0.57; another member of the class (3.53 edges, 0.73) has the right
// torso. The orientation term picks it: the same class, D_grd 7.0 -> 4.1.
TEST(Matcher, RealScapePairKeepsTheTorsoFromFoldingFrontToBack) {
  const auto p = real_pair("scape", "mesh003", "mesh004", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchOptions defaults;
  ASSERT_GT(defaults.class_orientation_weight, 0);
  const MatchResult r = match(p->source, p->target, defaults);
  MatchOptions off;
  off.class_orientation_weight = 0;
  const MatchResult plain = match(p->source, p->target, off);
  auto winner = [](const MatchResult& m) {
    for (const SelectionCandidate& c : m.selection)
      if (c.wins) return c;
    return SelectionCandidate{};
  };
  const SelectionCandidate w = winner(r), wp = winner(plain);
  ASSERT_EQ(r.selection.size(), plain.selection.size());  // the same candidates; only the choice differs
  EXPECT_NE(w.what, wp.what);
  EXPECT_EQ(w.rigidity_class, wp.rigidity_class);
  EXPECT_GT(w.orientation, wp.orientation + 0.1);
  EXPECT_GT(w.distortion, wp.distortion);  // the distortion alone prefers the fold
  // Stage 4.7's maps (stage 6 refines both further).
  const EvalResult e = evaluate_map(p->target, r.dense.map, p->truth), ep = evaluate_map(p->target, plain.dense.map, p->truth);
  EXPECT_LT(e.d_grd, 5.0);
  EXPECT_GT(ep.d_grd, 6.0);
}

// FAUST tr_reg_010 -> 011: every finalist is either the front-back mirror image of the right map
// through the right triplet (orientation agreement 0.14-0.20) or the composition of left-right and
// front-back flips (0.75-0.83, which passes the flip check). Only the reflected twin of a mirrored
// finalist is right: D_grd 49.3 without twins, 1.7 with them (NOTES.md section 19), and 1.1 with the
// dense map's local refinement as well (NOTES.md section 22).
TEST(Matcher, RealFaustPairNeedsTheReflectedTwin) {
  const auto p = real_pair("faust", "tr_reg_010", "tr_reg_011", ".ply");
  if (!p) GTEST_SKIP() << "no ../shared/data/faust";
  // Since session 16's finalists, finalist 7's own dense map is right too (orientation 0.97, 0.02
  // edges above its twin), and with the orientation term within the class (NOTES.md section 51) it
  // wins: D_grd 0.94 against the twin's 0.92. The twin is tested at weight 0.
  const EvalResult by_default = evaluate_map(p->target, match(p->source, p->target, {}).map, p->truth);
  EXPECT_LT(by_default.d_grd, 2.0);
  MatchOptions o;
  o.class_orientation_weight = 0;
  const MatchResult r = match(p->source, p->target, o);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_TRUE(r.twin);
  EXPECT_GT(r.orientation, 0.9);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_LT(e.d_grd, 2.0);
  MatchOptions unrefined = o;
  unrefined.dense.refine_anchors = 0;
  const EvalResult before = evaluate_map(p->target, match(p->source, p->target, unrefined).map, p->truth);
  EXPECT_LT(e.d_grd, before.d_grd - 0.2);  // the same map, more precise
  EXPECT_EQ(e.unmatched_share, before.unmatched_share);
}

// SHREC'19 shape44 -> shape24: the right extremity map is the 3rd brute-force map, and its sparse maps
// are 7th-12th by plain-geodesic D_iso, so with 6 finalists' places none was refined and a flip won
// (50.0). With 12 its best map refines lowest of all and wins (5.0; NOTES.md section 42).
TEST(Matcher, RealShrecPairNeedsTwelveFinalists) {
  const auto p = real_pair("shrec19", "shape44", "shape24", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/shrec19";
  const MatchOptions defaults;
  ASSERT_EQ(defaults.select_refined, 12);
  const EvalResult e = evaluate_map(p->target, match(p->source, p->target, defaults).map, p->truth);
  EXPECT_LT(e.d_grd, 8.0);
  EXPECT_LT(e.unmatched_share, 0.2);
  EXPECT_GT(evaluate_map(p->target, match(p->source, p->target, session15_places()).map, p->truth).d_grd, 30.0);
}

// Stage 6 on SCAPE 003->004 (the poses are not isometric: the dense map's images slide by a few edges
// region by region): the source deformed as rigidly as possible onto the target brings D_grd from 4.15
// to 2.85 (1.73 both ways, two-sided, since session 39), and it touches nothing before it (the same
// dense map as with the stage off).
TEST(Matcher, RealScapePairGainsByTheNonrigidRefinement) {
  const auto p = real_pair("scape", "mesh003", "mesh004", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchOptions defaults;
  ASSERT_TRUE(defaults.nonrigid.enabled);
  const MatchResult r = match(p->source, p->target, defaults);
  MatchOptions off;
  off.nonrigid.enabled = false;
  const MatchResult plain = match(p->source, p->target, off);
  EXPECT_EQ(r.dense.map, plain.map);
  EXPECT_EQ(plain.map, plain.dense.map);
  EXPECT_GT(r.nonrigid_moved, p->source.num_vertices() / 2);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth), ep = evaluate_map(p->target, plain.map, p->truth);
  EXPECT_LT(e.d_grd, 3.3);
  EXPECT_GT(ep.d_grd, 3.8);
  EXPECT_EQ(e.unmatched_share, ep.unmatched_share);  // unmatched vertices stay unmatched
  EXPECT_EQ(match_report(r, defaults).at("dense").at("nonrigid_moved"), r.nonrigid_moved);
  // Both ways (NonrigidIcpOptions::backward_iterations, NOTES.md section 75): the matcher's map is the
  // mean of the forward and backward runs' places, on its unit-area copies; one way the pair is at
  // 2.26, both ways at 1.73.
  ASSERT_GT(defaults.nonrigid.backward_iterations, 0);
  EXPECT_EQ(r.nonrigid_backward_iterations, defaults.nonrigid.backward_iterations);
  const Mesh S = normalize_unit_area(p->source).mesh, T = normalize_unit_area(p->target).mesh;
  const NonrigidIcpResult forward = nonrigid_icp(S, T, plain.map, defaults.nonrigid);
  const NonrigidIcpResult both = nonrigid_both_ways(S, T, plain.map, forward, defaults.nonrigid);
  EXPECT_EQ(both.map, r.map);
  EXPECT_GT(evaluate_map(p->target, forward.map, p->truth).d_grd, 2.1);
  EXPECT_LT(e.d_grd, 2.0);
}

// SCAPE 004->005: the right extremity map's best sparse map is 5th by reodesic D_iso but 34th by
// plain-geodesic D_iso, so only the reodesic ranking's places, which every pair gets since session
// 16, make it a finalist (22.6 -> 7.3; 10.9 with 12 places of the plain-geodesic ranking alone).
TEST(Matcher, RealScapePairNeedsTheReodesicRankingToo) {
  const auto p = real_pair("scape", "mesh004", "mesh005", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchResult r = match(p->source, p->target, MatchOptions{});
  EXPECT_EQ(r.sparse_rankings, 2);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.d_grd, 5.0);  // 4.06 (7.3 before the HKS prior and the fine anchors)
  EXPECT_LT(e.unmatched_share, 0.05);
  MatchOptions geodesic;
  geodesic.sparse_ranking = MatchOptions::SparseRanking::Geodesic;
  // As measured (10.9): session 19's HKS prior brings that map to 9.0, and with the fine anchors 9.6.
  geodesic.hks_prior = 0;
  geodesic.fine_anchors = 0;
  EXPECT_GT(evaluate_map(p->target, match(p->source, p->target, geodesic).dense.map, p->truth).d_grd, 10.0);  // stage 4.7's map
}

// SHREC'19 shape1 -> shape44 (4,706 and 6,890 vertices, each its own connectivity): the finalists with
// the right triplet keep the orientation at only 0.29-0.60 (the truth 0.96), so at the flip check's
// old threshold, 0.7, a composition of flips won (44.2); at 0.5 the right map does (6.1).
TEST(Matcher, RealShrecPairNeedsTheFlipCheckAtChanceLevel) {
  const auto p = real_pair("shrec19", "shape1", "shape44", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/shrec19";
  const MatchResult r = match(p->source, p->target, {});
  EXPECT_EQ(r.orientation_threshold, 0.5);
  EXPECT_LT(evaluate_map(p->target, r.map, p->truth).d_grd, 8.0);
  // At 0.7, without the extremity rigidity (which since session 14 makes it right there too: 7.6),
  // and with session 15's finalists' places (with today's 12 the right map wins at 0.7 too: 4.8).
  MatchOptions strict = session15_places();
  strict.orientation_threshold = 0.7;
  strict.rigidity_weight = 0;
  EXPECT_GT(evaluate_map(p->target, match(p->source, p->target, strict).map, p->truth).d_grd, 30.0);
}

// TOSCA horse0 -> horse5 with M = 7 (the paper's choice for TOSCA's animals): its 50 best sparse maps
// by D_iso are mirror images (orientation agreement 0.09-0.22), and before the finalist screen all six
// finalists were; the twin of one of them won, 16.1. Screened, the finalists are right maps: 2.6.
TEST(Matcher, RealHorseWithSevenExtremitiesNeedsTheFinalistScreen) {
  const auto p = real_pair("tosca", "horse0", "horse5", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/tosca";
  MatchOptions o;
  o.brute.num_extremities = 7;
  const MatchResult r = match(p->source, p->target, o);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.d_grd, 4.0);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_GT(r.orientation, 0.85);
}

// TOSCA dog0 -> dog1: the winner's polished samples fold twice (a hind paw on the tail tip, a hind-leg
// sample on a tail sample; 127 and 81 edges off). The tail tips' HKS agree and the paw's does not, so
// the guard sends the paw away; re-polished, no fold is left and fewer vertices stay unmatched
// (26.6 -> 22.5 %, D_grd 6.02 -> 5.75). With session 16's finalists' places another right candidate
// wins whose samples do not fold (D_grd 6.08, 22.4 %), so the guard is shown with session 15's. The
// unmatched vertices were the dense ratio band's at 0.8, which session 19 widened to 0.5 (NOTES.md
// section 47), so the band is held at 0.8 here.
TEST(Matcher, RealDogFoldIsUndoneByTheFoldGuard) {
  const auto p = real_pair("tosca", "dog0", "dog1", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/tosca";
  MatchOptions on = session15_places();
  on.dense.filter.rho = 0.8;
  on.hks_prior = 0;  // and without session 19's HKS prior (NOTES.md section 48)
  MatchOptions off = on;
  off.fold_guard = false;
  const MatchResult a = match(p->source, p->target, off);
  const MatchResult b = match(p->source, p->target, on);
  EXPECT_GT(a.folds, 0);
  EXPECT_EQ(a.folds, b.folds);  // the same selection: the guard acts on the winner only
  const EvalResult ea = evaluate_map(p->target, a.map, p->truth), eb = evaluate_map(p->target, b.map, p->truth);
  EXPECT_LT(eb.unmatched_share, ea.unmatched_share - 0.03);
  EXPECT_LT(eb.d_grd, ea.d_grd);
  EXPECT_LT(eb.d_grd, 6.5);
  const EvalResult today = evaluate_map(p->target, match(p->source, p->target, MatchOptions{}).map, p->truth);
  EXPECT_LT(today.d_grd, 6.5);
  EXPECT_LT(today.unmatched_share, 0.16);  // 22.4 % at the band of 0.8, 9.4 % at 0.5, 14.1 % with the HKS prior
}

// TOPKIDS kid02 -> kid00: kid02's hand is glued to its hip, so its extremities are two feet, the
// head, the chin and an elbow; only three correspond. Scored with reodesics alone (the paper),
// none of the 12 kept brute-force maps holds those three (the feet go to the hands), and the map is
// wrong (D_grd 56.4); scored with plain geodesics as well (the default), two of them do, and their
// finalists polish to 1.97 edges against the wrong ones' 3.64 (NOTES.md section 33).
TEST(Matcher, RealGluedKidNeedsTheGeodesicBruteForce) {
  const auto p = real_pair("topkids", "kid02", "kid00", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/topkids";
  const MatchResult r = match(p->source, p->target, MatchOptions{});
  EXPECT_EQ(r.brute_geodesic.size(), r.brute.size());
  const nlohmann::json report = match_report(r, MatchOptions{});
  EXPECT_EQ(report.at("parameters").at("brute_score"), "reodesics and geodesics");
  EXPECT_EQ(report.at("brute_force_geodesic").size(), r.brute_geodesic.size());
  ASSERT_GE(r.winner_candidate, 0);
  EXPECT_EQ(r.candidate_labels[static_cast<std::size_t>(r.winner_candidate)].rfind("geodesic brute", 0), 0u)
      << r.candidate_labels[static_cast<std::size_t>(r.winner_candidate)];
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_LT(e.d_grd, 8.0);
}

// TOPKIDS kid01 -> kid00: all five AGD extremities correspond, but every kept brute-force map of both
// scorings swaps the head with a hand. The one sparse map whose triplet is right is 40th by
// plain-geodesic D_iso (the glue shortens the source's geodesics) and 2nd by reodesic D_iso, so only
// the reodesic ranking, which the pair gets because its Euler characteristics differ, makes it a
// finalist; it then polishes lowest (2.17 edges). Before: D_grd 57.3 (NOTES.md section 34).
TEST(Matcher, RealGluedKidNeedsTheReodesicRanking) {
  const auto p = real_pair("topkids", "kid01", "kid00", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/topkids";
  const MatchResult r = match(p->source, p->target, MatchOptions{});
  EXPECT_EQ(r.sparse_rankings, 2);
  EXPECT_EQ(r.winner_rankings, 2u) << "the winner's place should come from the reodesic ranking alone";
  const nlohmann::json report = match_report(r, MatchOptions{});
  EXPECT_EQ(report.at("parameters").at("sparse_ranking"), "reodesics and geodesics");
  EXPECT_EQ(report.at("winner_ranked_by"), nlohmann::json::array({"reodesics"}));
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_LT(e.d_grd, 8.0);
}

// FAUST tr_reg_007 -> tr_reg_019 (a tree pose against arms raised): the two finalists from the right
// brute-force map keep the torso's front and back reversed (orientation agreement 0.14 and 0.21), and
// their reflected twins do too (0.12, 0.13): the triplet they share holds the source's fifth
// extremity, which has no counterpart (29 edges off). Rebuilt from three of the finalist's own robust
// matches, the twin keeps the orientation (0.94) and wins: D_grd 49.0 -> 3.0 (NOTES.md section 39).
TEST(Matcher, RealFaustPairNeedsTheTrustedTwin) {
  const auto p = real_pair("faust", "tr_reg_007", "tr_reg_019", ".ply");
  if (!p) GTEST_SKIP() << "no ../shared/data/faust";
  const MatchResult r = match(p->source, p->target, MatchOptions{});
  EXPECT_TRUE(r.trusted_twins);
  EXPECT_TRUE(r.trusted_twin);
  EXPECT_EQ(match_report(r, MatchOptions{}).at("dense").at("trusted_twin"), true);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_LT(e.d_grd, 5.0);
  // Without the trusted twin, with session 15's places (with today's, a finalist from another
  // initialisation is right without it: 3.1).
  MatchOptions never = session15_places();
  never.trusted_twins = MatchOptions::TrustedTwins::Never;
  EXPECT_GT(evaluate_map(p->target, match(p->source, p->target, never).map, p->truth).d_grd, 30.0);
}

// SCAPE 008->009: the body turned 180 degrees about its long axis keeps the orientation and polishes
// lower than the right candidates (2.44 edges against 3.43), but it sends each hand and foot onto its
// mirror image, which no rotation fits (extremity rigidity 0.57 edges against 0.41; rigidity.h).
TEST(Matcher, RealScapeTurnLosesByExtremityRigidity) {
  const auto p = real_pair("scape", "mesh008", "mesh009", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchOptions defaults;
  ASSERT_GT(defaults.rigidity_weight, 0.0);
  const MatchResult r = match(p->source, p->target, defaults);
  EXPECT_GT(r.extremity_rigidity, 0.0);
  EXPECT_EQ(match_report(r, defaults).at("dense").at("extremity_rigidity"), r.extremity_rigidity);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_LT(e.d_grd, 10.0);
  MatchOptions off;
  off.rigidity_weight = 0;
  const MatchResult turned = match(p->source, p->target, off);
  EXPECT_EQ(turned.extremity_rigidity, 0.0);
  EXPECT_GT(evaluate_map(p->target, turned.map, p->truth).d_grd, 30.0);
}

// TOPKIDS kid09 (glued, holed) -> kid00: the extremity rigidity's ICP slides only a few edges, so a
// hand's region fitted at 0.08 edges with its tip within 6 edges of the true image and at 0.5-0.67
// from 8 on, and a candidate that swaps two extremities but put that tip 5 edges off won over the right
// ones, 7-15 edges off (D_grd 27.8). Placed also at the target's nearest AGD maximum, with a quarter of
// that gain counted, the right candidate wins (4.1), by a thin margin (keys 10.09 against 10.31; NOTES.md
// section 65). Stage 6 is off in both runs: the selection decides, and the test runs faster.
TEST(Matcher, RealTopkidsPairWinsWhenTheTipIsSnappedToTheTargetsMaximum) {
  const auto p = real_pair("topkids", "kid09", "kid00", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/topkids";
  MatchOptions snapped;
  ASSERT_GT(snapped.rigidity.snap_radius, 0.0);
  snapped.nonrigid.enabled = false;
  MatchOptions at_image = snapped;
  at_image.rigidity.snap_radius = 0;
  const MatchResult r = match(p->source, p->target, snapped), swapped = match(p->source, p->target, at_image);
  EXPECT_LT(evaluate_map(p->target, r.map, p->truth).d_grd, 8.0);
  EXPECT_GT(evaluate_map(p->target, swapped.map, p->truth).d_grd, 20.0);
}

// SCAPE 004->009: a right map whose samples the distances alone let slide (the poses are not isometric:
// the truth's sample distortion polishes to 3.53 edges, the map's to 3.03). Polished once more with the
// HKS prior (stage 5f) the winner is held to the local shape: D_grd 7.19 -> 4.49 (4.43 with the same
// prior in the dense refinement, which hks_prior = 0 switches off too). The prior touches the winner
// only, so the selection and its report are the same either way.
TEST(Matcher, RealScapePairGainsByTheHksPrior) {
  const auto p = real_pair("scape", "mesh004", "mesh009", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const MatchOptions defaults;
  ASSERT_GT(defaults.hks_prior, 0.0);
  const MatchResult r = match(p->source, p->target, defaults);
  MatchOptions off;
  off.hks_prior = 0;
  const MatchResult plain = match(p->source, p->target, off);
  EXPECT_TRUE(r.hks_prior_on);
  EXPECT_FALSE(plain.hks_prior_on);
  EXPECT_EQ(r.winner_candidate, plain.winner_candidate);
  EXPECT_EQ(r.refined_distortion, plain.refined_distortion);  // the same winner, through the same triplet
  // Stage 4.7's maps (stage 6 refines both further).
  const EvalResult e = evaluate_map(p->target, r.dense.map, p->truth), ep = evaluate_map(p->target, plain.dense.map, p->truth);
  EXPECT_LT(e.d_grd, 5.5);
  EXPECT_GT(ep.d_grd, 6.5);
  EXPECT_LT(e.unmatched_share, 0.02);
  EXPECT_EQ(match_report(r, defaults).at("parameters").at("hks_prior"), defaults.hks_prior);
}

// TOSCA centaur0 -> centaur1: a hand sample's image lies on the other hand's (90 edges off), and both
// hands' HKS agree, so the fold guard leaves it. Undoing the mirror fold each way, the lower objective
// sends the wrong one to the free hand: 5.7 % of the vertices unmatched before, 0.6 % after (with
// session 15's finalists' places). With session 16's another right candidate wins, 2.6 % unmatched.
TEST(Matcher, RealCentaurMirrorFoldIsUndone) {
  const auto p = real_pair("tosca", "centaur0", "centaur1", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/tosca";
  const MatchResult r = match(p->source, p->target, session15_places());
  EXPECT_GE(r.mirror_folds, 1);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.unmatched_share, 0.02);
  EXPECT_LT(e.d_grd, 5.5);
  const EvalResult today = evaluate_map(p->target, match(p->source, p->target, MatchOptions{}).map, p->truth);
  EXPECT_LT(today.unmatched_share, 0.04);
  EXPECT_LT(today.d_grd, 5.5);
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

TEST(Orientation, IdentityAgreesAndMirrorDisagrees) {
  const Mesh m = test::spiky_sphere(3);
  Mesh mirror = m;
  mirror.V.col(0) *= -1;                    // a reflection ...
  mirror.F.col(1).swap(mirror.F.col(2));    // ... with the faces re-wound to keep normals outward
  ShapeData S(m, {}), T(m, {}), R(mirror, {});
  SparseMap identity;
  for (int r = 0; r < S.num_samples(); ++r) identity.push_back({S.sample_vertex(r), S.sample_vertex(r), 0});
  EXPECT_GT(orientation_agreement(S, T, identity), 0.99);
  EXPECT_LT(orientation_agreement(S, R, identity), 0.01);
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

TEST(Matcher, SecondComponentStaysUnmatchedAndTheFirstIsExact) {
  // The source is the shape plus a shifted copy of it (two components); only the first has a
  // counterpart. Unit area is taken over the matched component, so the first still matches exactly.
  const Mesh m = test::spiky_sphere(3);
  Mesh two;
  two.V.resize(2 * m.V.rows(), 3);
  two.V << m.V, (m.V.rowwise() + Eigen::RowVector3d(10, 0, 0));
  two.F.resize(2 * m.F.rows(), 3);
  two.F << m.F, (m.F.array() + m.num_vertices()).matrix();
  const MatchResult r = match(two, test::rigidly_moved(m), {});
  int first_exact = 0, second_unmatched = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    first_exact += r.map[static_cast<std::size_t>(v)] == v;
    second_unmatched += r.map[static_cast<std::size_t>(v + m.num_vertices())] < 0;
  }
  EXPECT_GE(first_exact, static_cast<int>(0.95 * m.num_vertices()));
  EXPECT_EQ(second_unmatched, m.num_vertices());
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

TEST(BruteForce, SpareExtremitiesAddEveryInjectionAndKeepTheAnswer) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(m, {});
  BruteForceOptions all;
  all.keep = 100000;
  const std::size_t plain = brute_force_maps(S, T, all).size();
  EXPECT_EQ(plain, 120u);  // 5!
  all.spare_extremities = 2;
  const std::vector<ScoredMap> maps = brute_force_maps(S, T, all);
  // 7!/2! injections of the 5 source extremities into 7 target samples, and as many the other way,
  // less the 5! bijections counted twice.
  EXPECT_EQ(maps.size(), 2u * 2520u - 120u);
  for (const ScoredMap& x : maps)
    for (std::size_t k = 1; k < x.map.size(); ++k)
      EXPECT_LT(S.sample_row(x.map[k - 1].source), S.sample_row(x.map[k].source));  // in source sample order
  // The identity is still the best map (its D_iso is 0).
  for (const VertexMatch& x : maps.front().map) EXPECT_EQ(x.source, x.target);
  EXPECT_NEAR(maps.front().distortion, 0.0, 1e-20);
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

// The demo's figure in its bent pose, and the same with a hand-to-hip tunnel, with the identity on the
// shared vertices as truth.
struct TunnelPair {
  Mesh bent, tunnel;
  std::vector<std::pair<int, int>> truth;
};
TunnelPair tunnel_figure_pair() {
  TunnelPair p;
  FigureOptions options;
  options.pose = 1.0;
  p.bent = articulated_figure(options);
  options.tunnel = true;
  p.tunnel = articulated_figure(options);
  for (int v : referenced_vertices(p.tunnel))
    if (v < p.bent.num_vertices()) p.truth.emplace_back(v, v);
  return p;
}

// The demo's clean pair, rest pose against bent pose, and its truth (the identity).
struct FigurePair {
  Mesh rest, bent;
  std::vector<std::pair<int, int>> truth;
};
FigurePair figure_pair() {
  FigurePair p;
  FigureOptions options;
  p.rest = articulated_figure(options);
  options.pose = 1.0;
  p.bent = articulated_figure(options);
  for (int v = 0; v < p.rest.num_vertices(); ++v) p.truth.emplace_back(v, v);
  return p;
}

// The demo's clean pair (rest pose against bent pose, the README's first command). Its limbs are
// near rigid tubes, so every candidate's extremity rigidity is about 0; among the right placements two
// polished badly (rigidity 0.065), and with a class's mean rigidity those two let a flip win (D_grd
// 44.0; NOTES.md section 41). With the median the right map wins.
TEST(Matcher, DemoFigurePairIsRight) {
  const FigurePair p = figure_pair();
  const EvalResult e = evaluate_map(p.bent, match(p.rest, p.bent, {}).map, p.truth);
  EXPECT_LT(e.d_grd, 2.0);
  EXPECT_LT(e.unmatched_share, 0.02);
}

TEST(Matcher, TunnelFigureIsRightWithSpareExtremities) {
  // The hand-to-hip tunnel makes the left hand less extreme: on the tunnel shape it drops out of the
  // first five farthest-point samples and no permutation of the five has three right matches. With two
  // spare extremities on each side the brute force finds the right map again.
  const TunnelPair p = tunnel_figure_pair();
  const Mesh &bent = p.bent, &tunnel = p.tunnel;
  const auto& truth = p.truth;
  MatchOptions o;
  o.extremities = ExtremityChoice::Farthest;  // the paper's extremities and ratio filter (see
  o.ratio_filter_under_noise = true;          // TunnelFigureWithAgdExtremitiesAndNoRatioFilter)
  o.spare_extremities = SpareExtremities::Always;
  o.order_finalists_by_refined_distortion = false;
  o.dense.filter.rho = 0.8;  // measured so; at session 19's band of 0.5 another candidate wins (3.03)
  const MatchResult r = match(tunnel, bent, o);
  EXPECT_EQ(r.spare_extremities, 2);
  const EvalResult e = evaluate_map(bent, r.map, truth);
  // 1.40 with 6.4 % unmatched since the reflected twins (3.6 and 1.0 % before; 32.7 with the paper's
  // brute force; NOTES.md sections 16 and 19).
  EXPECT_LT(e.d_grd, 2.5);
  EXPECT_LT(e.unmatched_share, 0.08);
}

TEST(Matcher, TunnelFigureIsRightByDefaultThroughAReflectedTwin) {
  // Without spares every finalist of the tunnel pair is wrong (D_grd 32.7 before the twins); the
  // reflected twin of one of them is right (3.6, NOTES.md section 19; 2.95 with the dense refinement).
  // All of this with the paper's brute force: with the plain-geodesic scoring as well (the default), a
  // finalist is right without its twin (2.95; NOTES.md section 33).
  const TunnelPair p = tunnel_figure_pair();
  const Mesh &bent = p.bent, &tunnel = p.tunnel;
  const auto& truth = p.truth;
  MatchOptions o;
  o.extremities = ExtremityChoice::Farthest;  // the paper's extremities and ratio filter (see
  o.ratio_filter_under_noise = true;          // TunnelFigureWithAgdExtremitiesAndNoRatioFilter)
  o.brute_score = MatchOptions::BruteScore::Reodesic;
  o.dense.filter.rho = 0.8;  // the dense ratio band before session 19 (NOTES.md section 47), as measured
  o.cut_handles = false;     // the tunnel itself matched (stage 0 would cut it off: right without twins)
  const MatchResult r = match(tunnel, bent, o);
  EXPECT_EQ(r.extremity_rule, ExtremityRule::Farthest);
  const EvalResult e = evaluate_map(bent, r.map, truth);
  EXPECT_TRUE(r.twin);
  EXPECT_LT(e.d_grd, 4.0);
  EXPECT_LT(e.unmatched_share, 0.05);
  // Without the twins every finalist is wrong; with the consistency test's back matches unfiltered
  // (DenseOptions::unfiltered_back_match), one finalist's dense map at the samples matches more
  // samples, passes the flip check and is right (3.7; NOTES.md section 26).
  // (Measured as before session 14: without the extremity rigidity and with the flip check at 0.7 on
  // pairs of different topology; with today's 0.5 and the rigidity it is right without twins: 2.95.)
  MatchOptions no_twins = o;
  no_twins.reflected_twins = false;
  no_twins.rigidity_weight = 0;
  no_twins.orientation_threshold_under_noise = 0.7;
  EXPECT_GT(evaluate_map(bent, match(tunnel, bent, no_twins).map, truth).d_grd, 15.0);
  no_twins.dense.unfiltered_back_match = true;
  EXPECT_LT(evaluate_map(bent, match(tunnel, bent, no_twins).map, truth).d_grd, 4.5);
}

TEST(Matcher, TunnelFigureWithAgdExtremitiesAndNoRatioFilter) {
  // The default when the Euler characteristics differ: extremities by AGD maxima and no ratio filter
  // (Eq. 11). The AGD maxima keep four of five extremities (the tunnelled left hand's tip is no longer
  // a maximum; its elbow is); with the ratio filter on, the right permutation (elbow onto hand) is not
  // among the 12 best brute-force maps and the winner's polished samples fold three times: D_grd 6.9
  // with 47 % unmatched, 3.57 with 1.1 % once the fold guard undoes them; without the filter 3.6 with
  // 0.3 % and no fold (NOTES.md sections 23, 25 and 30).
  const TunnelPair p = tunnel_figure_pair();
  MatchOptions uncut;  // the tunnel itself matched: stage 0 would cut it off (TunnelFigureIsCutOff...)
  uncut.cut_handles = false;
  const MatchResult r = match(p.tunnel, p.bent, uncut);
  EXPECT_EQ(r.extremity_rule, ExtremityRule::AgdMaxima);
  EXPECT_FALSE(r.ratio_filter);
  EXPECT_FALSE(r.hks_prior_on);  // not homeomorphic: no HKS prior either (MatchOptions::hks_prior_under_noise)
  const EvalResult e = evaluate_map(p.bent, r.map, p.truth);
  EXPECT_LT(e.d_grd, 4.5);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_EQ(r.folds, 0);
  // The paper's filter and brute force, and the finalists ranked by plain geodesics alone: the
  // plain-geodesic scoring finds the right permutation (1.1 % unmatched, no fold), and so does the
  // reodesic ranking (no fold, 8.1 % unmatched; NOTES.md section 34).
  MatchOptions paper_filter = session15_places();
  paper_filter.ratio_filter_under_noise = true;
  paper_filter.brute_score = MatchOptions::BruteScore::Reodesic;
  paper_filter.sparse_ranking = MatchOptions::SparseRanking::Geodesic;
  paper_filter.fold_guard = false;
  paper_filter.mirror_folds = false;
  // As before session 14 (no extremity rigidity, the flip check at 0.7 under noise); with today's
  // defaults a candidate without folds wins here (0.3 % unmatched, D_grd 4.8).
  paper_filter.rigidity_weight = 0;
  paper_filter.orientation_threshold_under_noise = 0.7;
  paper_filter.shortcuts_under_noise = false;  // as before session 18 (NOTES.md section 46)
  paper_filter.dense.filter.rho = 0.8;         // as before session 19 (NOTES.md section 47)
  paper_filter.cut_handles = false;            // as before session 29 (NOTES.md section 63)
  const MatchResult f = match(p.tunnel, p.bent, paper_filter);
  EXPECT_TRUE(f.ratio_filter);
  EXPECT_GT(f.folds, 0);
  EXPECT_GT(evaluate_map(p.bent, f.map, p.truth).unmatched_share, 0.2);
  paper_filter.fold_guard = true;
  const EvalResult g = evaluate_map(p.bent, match(p.tunnel, p.bent, paper_filter).map, p.truth);
  EXPECT_LT(g.d_grd, 4.5);
  EXPECT_LT(g.unmatched_share, 0.05);
  // Equal Euler characteristics: the paper's extremities and its filter.
  const MatchResult clean = match(p.bent, p.bent, {});
  EXPECT_EQ(clean.extremity_rule, ExtremityRule::Farthest);
  EXPECT_TRUE(clean.ratio_filter);
}

// Stage 0 on the demo's tunnel pair: the figure's one handle is cut round its tube, the spectrum comes
// back to the bent figure's (0.111 -> 0.011), and the pair is matched as a clean one: the paper's
// extremities and ratio filter, the HKS prior, and the map exact on 96.8 % of the figure (the tube's
// mouths unmatched). With the cut refused (a spectral bar no cut can meet), the noise-mode pipeline
// runs on the tunnel as before.
TEST(Matcher, TunnelFigureIsCutOffAndMatchedAsAClean) {
  const TunnelPair p = tunnel_figure_pair();
  const MatchResult r = match(p.tunnel, p.bent, {});
  EXPECT_EQ(r.handles_side, 1);
  ASSERT_EQ(r.handle_loops.size(), 1u);
  EXPECT_LT(r.handle_spectral.at(1), 0.3 * r.handle_spectral.at(0));
  EXPECT_EQ(r.extremity_rule, ExtremityRule::Farthest);
  EXPECT_TRUE(r.ratio_filter);
  EXPECT_TRUE(r.hks_prior_on);
  const EvalResult e = evaluate_map(p.bent, r.map, p.truth);
  EXPECT_LT(e.d_grd, 0.5);
  EXPECT_LT(e.unmatched_share, 0.06);
  // The same pair with the target as the noisy shape: its vertices come back as the input's.
  const MatchResult back = match(p.bent, p.tunnel, {});
  EXPECT_EQ(back.handles_side, -1);
  for (int t : back.map) ASSERT_LT(t, p.tunnel.num_vertices());
  MatchOptions strict;
  strict.handle_spectral_distance = 1e-9;
  const MatchResult refused = match(p.tunnel, p.bent, strict);
  EXPECT_EQ(refused.handles_side, 0);
  EXPECT_EQ(refused.handle_spectral.size(), 2u);
  EXPECT_EQ(refused.extremity_rule, ExtremityRule::AgdMaxima);
  MatchOptions off;
  off.cut_handles = false;
  EXPECT_EQ(match(p.tunnel, p.bent, off).map, refused.map);
}

// Two holes cut into the bent figure (the faces round two vertices removed) keep the tunnel figure's
// Euler characteristic (0) with two boundary loops against none: not the same surface, so no ratio
// filter (Eq. 11) and the flip check's threshold under noise, but the paper's extremities, which
// follow the Euler characteristic. TOPKIDS kid10
// is such a pair (two boundary loops against kid00's three): 58.7 with the filter, 5.6 without.
// `mesh` without the faces that touch `centres` or a neighbour of one: a hole round each, its boundary
// the centre's second ring (about 12 edges long, no pinhole: MatchOptions::pinhole_edges).
Mesh without_two_rings(const Mesh& mesh, const std::vector<int>& centres) {
  std::vector<char> cut(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (int c : centres) {
    cut[static_cast<std::size_t>(c)] = 1;
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      if ((mesh.F.row(f).array() == c).any())
        for (int k = 0; k < 3; ++k) cut[static_cast<std::size_t>(mesh.F(f, k))] = 1;
  }
  std::vector<Eigen::Vector3i> kept;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    if (!cut[static_cast<std::size_t>(mesh.F(f, 0))] && !cut[static_cast<std::size_t>(mesh.F(f, 1))] &&
        !cut[static_cast<std::size_t>(mesh.F(f, 2))])
      kept.push_back(mesh.F.row(f));
  Mesh out = mesh;
  out.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t f = 0; f < kept.size(); ++f) out.F.row(static_cast<Eigen::Index>(f)) = kept[f];
  return out;
}

TEST(Matcher, ADifferentNumberOfHolesCountsAsNoiseForTheFiltersOnly) {
  const TunnelPair p = tunnel_figure_pair();
  const Mesh holed = without_two_rings(p.bent, {0, p.bent.num_vertices() / 2});
  ASSERT_EQ(mesh_info(holed).euler_characteristic, mesh_info(p.tunnel).euler_characteristic);
  ASSERT_EQ(mesh_info(holed).boundary_loops, 2);
  ASSERT_EQ(pinholes(mesh_info(holed), MatchOptions{}.pinhole_edges), 0);
  // Both thresholds are 0.5 by default; distinct values show which one a pair gets.
  MatchOptions o;
  o.orientation_threshold = 0.45;
  o.orientation_threshold_under_noise = 0.55;
  o.cut_handles = false;  // the tunnel kept (stage 0 would cut it off the tunnel figure)
  const MatchResult r = match(p.tunnel, holed, o);
  EXPECT_FALSE(r.ratio_filter);
  EXPECT_EQ(r.extremity_rule, ExtremityRule::Farthest);
  EXPECT_EQ(r.orientation_threshold, 0.55);
  EXPECT_EQ(r.rigidity_class_radii, o.rigidity_class_radii_under_noise);
  EXPECT_EQ(match_report(r, o).at("parameters").at("rigidity_class_radii"), o.rigidity_class_radii_under_noise);
  const MatchResult clean = match(holed, holed, o);
  EXPECT_TRUE(clean.ratio_filter);
  EXPECT_EQ(clean.orientation_threshold, 0.45);
  EXPECT_EQ(clean.rigidity_class_radii, o.rigidity_class_radii);
  EXPECT_NE(o.rigidity_class_radii, o.rigidity_class_radii_under_noise);
}

// `mesh` without face `f`, and with a stray triangle hung on an edge of face `g` (its third corner a
// new vertex a third of the face's height off the edge's midpoint): a non-manifold edge and a boundary
// walk that does not close.
Mesh with_pinhole_and_spur(const Mesh& mesh, Eigen::Index f, Eigen::Index g) {
  const Eigen::RowVector3d mid = test::edge_midpoint(mesh, g);
  Mesh out = test::with_fin(mesh, g, mid + (mid - mesh.V.row(mesh.F(g, 2))) / 3.0);
  Eigen::Index k = 0;
  for (Eigen::Index h = 0; h < out.F.rows(); ++h)
    if (h != f) out.F.row(k++) = out.F.row(h);
  out.F.conservativeResize(k, 3);
  return out;
}

// A missing triangle and a stray one are no topological noise: the pair is matched as the clean one
// (the ratio filter on, the farthest-point extremities), and as precisely. Counted as holes, they
// would switch both off (MatchOptions::pinhole_edges = 0).
TEST(Matcher, APinholeAndAStrayTriangleCountAsNoNoise) {
  const FigurePair p = figure_pair();
  const Mesh &rest = p.rest, &bent = p.bent;
  const auto& truth = p.truth;
  const Mesh defective = with_pinhole_and_spur(rest, rest.num_faces() / 3, 2 * rest.num_faces() / 3);
  const MeshInfo info = mesh_info(defective);
  ASSERT_EQ(info.boundary_loops, 2);
  ASSERT_EQ(info.non_manifold_edges, 1);
  ASSERT_EQ(info.euler_characteristic, mesh_info(rest).euler_characteristic - 1);
  const MatchResult clean = match(rest, bent, {});
  const MatchResult r = match(defective, bent, {});
  EXPECT_EQ(r.pinholes, (std::array<int, 2>{1, 0}));
  EXPECT_EQ(r.spurs, (std::array<int, 2>{1, 0}));
  EXPECT_TRUE(r.ratio_filter);
  EXPECT_EQ(r.extremity_rule, clean.extremity_rule);
  EXPECT_EQ(r.orientation_threshold, clean.orientation_threshold);
  const double d_clean = evaluate_map(bent, clean.map, truth).d_grd, d = evaluate_map(bent, r.map, truth).d_grd;
  EXPECT_LT(d, d_clean + 0.3);
  MatchOptions counted;
  counted.pinhole_edges = 0;
  const MatchResult noisy = match(defective, bent, counted);
  EXPECT_EQ(noisy.pinholes, (std::array<int, 2>{0, 0}));
  EXPECT_FALSE(noisy.ratio_filter);
  EXPECT_EQ(noisy.extremity_rule, ExtremityRule::AgdMaxima);
}

// A fin, one triangle on an edge of a bumpy sphere (radius 0.7-1.3) reaching out to radius 2, takes
// an eigenfunction that peaks at its tip. With f divided by that spike (the paper's Section 4.8) f's
// median was 0.017, the HKS filter refused every pair, and the match failed with "no sparse map
// found"; with the spike cut to the 99th percentile (heat_kernel_signature) the shape is matched to
// itself at D_grd 0.83, nothing unmatched (0 without the fin).
TEST(Matcher, AStrayFinDoesNotStopTheHksFilter) {
  Mesh shape = icosphere(3);
  for (int i = 0; i < shape.num_vertices(); ++i) {
    const double x = shape.V(i, 0), y = shape.V(i, 1), z = shape.V(i, 2);
    shape.V.row(i) *= 1.0 + 0.3 * x + 0.2 * y * y + 0.15 * x * y * z + 0.1 * z * z * z;
  }
  const Mesh fin = test::with_fin(shape, 0, 2.0 * test::edge_midpoint(shape, 0).normalized());
  MatchResult r;
  ASSERT_NO_THROW(r = match(fin, shape, {}));
  std::vector<std::pair<int, int>> truth;
  for (int v = 0; v < shape.num_vertices(); ++v) truth.emplace_back(v, v);
  const EvalResult e = evaluate_map(shape, r.map, truth);
  EXPECT_LT(e.unmatched_share, 0.05);
  EXPECT_LT(e.d_grd, 3.0);
}

// SCAPE 000->001 with 297 source vertices moved onto the middle of an opposite edge (every 83rd face,
// none sharing a vertex): 291 slivers of zero area but for rounding. Their cotangents of +-1e5 had
// tied each such vertex to its edge and bent the spectrum: D_grd 1.25 against the clean pair's 0.19.
// Left out of the Laplacian as zero-area faces are: 0.76 (NOTES.md section 66).
TEST(Matcher, RealScapePairWithSliversOfZeroAreaButForRounding) {
  const auto p = real_pair("scape", "mesh000", "mesh001", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  Mesh slivers = p->source;
  std::vector<char> moved(static_cast<std::size_t>(slivers.num_vertices()), 0);
  int count = 0;
  for (Eigen::Index f = 0; f < slivers.F.rows(); f += 83) {
    const int a = slivers.F(f, 0), b = slivers.F(f, 1), c = slivers.F(f, 2);
    if (moved[static_cast<std::size_t>(a)] || moved[static_cast<std::size_t>(b)] || moved[static_cast<std::size_t>(c)]) continue;
    slivers.V.row(a) = 0.5 * (slivers.V.row(b) + slivers.V.row(c));
    moved[static_cast<std::size_t>(a)] = 1;
    ++count;
  }
  ASSERT_GT(count, 250);
  ASSERT_GT(mesh_info(slivers).degenerate_faces, 250);
  const EvalResult e = evaluate_map(p->target, match(slivers, p->target, {}).map, p->truth);
  EXPECT_LT(e.d_grd, 1.0);
}

// SCAPE 000->001 with one triangle missing and a stray one: 0.19 as the clean pair (RealScapePairWithinBound),
// where either alone made it a pair under noise: 1.19 with the hole, 0.98 with the stray triangle.
TEST(Matcher, RealScapePairWithAPinholeAndAStrayTriangleIsMatchedAsClean) {
  const auto p = real_pair("scape", "mesh000", "mesh001", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const Mesh defective = with_pinhole_and_spur(p->source, 0, p->source.num_faces() / 2);
  const MatchResult r = match(defective, p->target, {});
  EXPECT_EQ(r.pinholes, (std::array<int, 2>{1, 0}));
  EXPECT_EQ(r.spurs, (std::array<int, 2>{1, 0}));
  EXPECT_TRUE(r.ratio_filter);
  EXPECT_EQ(r.extremity_rule, ExtremityRule::Farthest);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.d_grd, 0.5);
  EXPECT_LT(e.unmatched_share, 0.01);
}

// SCAPE mesh001 with three tunnels (the bench's `--perturb tunnels=3,seed=1,gap=40,ratio=2.5`)
// against mesh002. The right candidate wins, but its samples, polished against every other's
// distances, follow the tunnels' shortcuts: all 50 end about 9 edges off (D_grd 10.9), and polished
// from the truth they drift as far, to a configuration the plain objective scores lower than the
// truth (2.54 against 3.38 edges). With the pairs that are longer on the clean shape costing nothing
// (a shortcut only shortens), the samples settle 2.4 edges off, and the dense map ignores the anchors
// the tunnels shortened: 3.64, as on the clean pair (3.75; NOTES.md section 46).
// (Stage 0 cuts these tunnels off; the shortcut stages serve the noise it leaves, so they are tested
// with it off.)
TEST(Matcher, RealTunnelledScapePairNeedsTheShortcutStages) {
  auto p = real_pair("scape", "mesh001", "mesh002", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=1,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  MatchOptions uncut;
  uncut.cut_handles = false;
  const MatchResult r = match(noisy.mesh, p->target, uncut);
  EXPECT_EQ(r.shortcut_side, 1);
  EXPECT_GT(r.dense.shortcut_pairs, 0);
  const EvalResult e = evaluate_map(p->target, r.map, truth);
  EXPECT_LT(e.d_grd, 5.0);
  EXPECT_LT(e.unmatched_share, 0.05);
  MatchOptions off = uncut;
  off.shortcuts_under_noise = false;
  const MatchResult f = match(noisy.mesh, p->target, off);
  EXPECT_EQ(f.shortcut_side, 0);
  EXPECT_GT(evaluate_map(p->target, f.dense.map, truth).d_grd, 8.0);  // stage 4.7's map
}

// SCAPE mesh004 with three tunnels (the bench's `--perturb tunnels=3,seed=3,gap=40,ratio=2.5`)
// against mesh005. Two of the tunnels are long tubes, and the middle of each is a local maximum of
// AGD: plainly two of the noisy shape's five extremities lie on tubes (vertices appended by the
// perturbation), every brute-force map is wrong and so is the map (75.7). With maxima that have a
// handle through their ball of 0.75 sampling radii passed over (the default), the extremities are
// on the body and the map is right (7.1; NOTES.md section 55).
TEST(Matcher, RealTunnelledScapeSourceNeedsTheTubesPassedOver) {
  auto p = real_pair("scape", "mesh004", "mesh005", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=3,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  const int original = p->source.num_vertices();
  auto on_tubes = [&](const MatchResult& r) {
    int n = 0;
    for (const VertexMatch& m : r.brute.front().map) n += m.source >= original;
    return n;
  };
  MatchOptions uncut;  // (stage 0 would cut the tubes off)
  uncut.cut_handles = false;
  const MatchResult r = match(noisy.mesh, p->target, uncut);
  EXPECT_EQ(r.extremity_rule, ExtremityRule::AgdMaxima);
  EXPECT_EQ(on_tubes(r), 0);
  EXPECT_LT(evaluate_map(p->target, r.map, truth).d_grd, 10.0);
  MatchOptions plain = uncut;
  plain.shape.extremity_tip_radius = 0;
  const MatchResult f = match(noisy.mesh, p->target, plain);
  EXPECT_EQ(on_tubes(f), 2);
  EXPECT_GT(evaluate_map(p->target, f.map, truth).d_grd, 40.0);
}

// SCAPE mesh003 with three tunnels (seed 3) against mesh004 (NOTES.md section 68). After stage 0's
// cuts along the shortest loops the selection's winner swaps the head and the raised hand (D_grd
// 23.2); the runner-up class, 0.91 edges higher in key, is right. Both are finished through stage 6,
// whose final objective (1.05e-5 against 1.26e-5 per vertex) names the runner-up (2.98). (With the
// default's candidate loops, session 38, the cuts differ, the winner is right at once and its rival
// stops: 2.32. The shortest loops keep the case the last word is tested on.)
TEST(Matcher, RealTunnelledScapePairStageSixHasTheLastWord) {
  auto p = real_pair("scape", "mesh003", "mesh004", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=3,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  MatchOptions shortest;
  shortest.handle_cut.candidates = 1;
  const MatchResult r = match(noisy.mesh, p->target, shortest);
  ASSERT_FALSE(r.rival_what.empty());
  EXPECT_GT(r.rival_key_gap, 0.0);
  EXPECT_LT(r.rival_key_gap, MatchOptions{}.rival_gap);
  EXPECT_TRUE(r.rival_won);
  EXPECT_LT(r.rival_energy, r.leader_energy);
  EXPECT_EQ(r.nonrigid_energy, r.rival_energy);
  EXPECT_GT(r.times.rival, 0.0);
  // The selection's record names the rival as the one that won, and its class key is not the lowest.
  int wins = 0;
  double lowest_key = std::numeric_limits<double>::infinity(), winner_key = 0;
  for (const SelectionCandidate& c : r.selection) {
    if (c.rigidity_class >= 0) lowest_key = std::min(lowest_key, c.class_key);
    if (!c.wins) continue;
    ++wins;
    EXPECT_EQ(c.what, r.rival_what);
    winner_key = c.class_key;
  }
  EXPECT_EQ(wins, 1);
  EXPECT_NEAR(winner_key - lowest_key, r.rival_key_gap, 1e-9);
  EXPECT_LT(evaluate_map(p->target, r.map, truth).d_grd, 5.0);
  const auto report = match_report(r, {});
  EXPECT_EQ(report.at("rival").at("won"), true);
}

// SCAPE mesh004 with three tunnels (seed 1) against mesh005. Along the shortest loops stage 0 cut the
// right forearm instead of the tube that joins the hand to the left upper arm, and the hand was
// matched onto that arm (D_grd 5.58, 432 vertices 65 edges off). The default's candidate loops cut the
// tubes (the spectral distance 0.102 -> 0.034, against mesh005's; NOTES.md section 73): 2.59.
TEST(Matcher, RealTunnelledScapePairIsCutRoundItsTubesNotItsForearm) {
  auto p = real_pair("scape", "mesh004", "mesh005", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=1,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  const MatchResult r = match(noisy.mesh, p->target, {});
  EXPECT_EQ(r.handles_side, 1);
  ASSERT_EQ(r.handle_spectral.size(), 2u);
  EXPECT_GT(r.handle_shortest_spectral, 0.08);  // the shortest loops' cuts, replaced
  EXPECT_LT(r.handle_spectral[1], 0.05);
  EXPECT_LT(evaluate_map(p->target, r.map, truth).d_grd, 3.5);
}

// SCAPE mesh002 with three tunnels (seed 3) against mesh007, the pair whose clean shapes lie farthest
// apart spectrally (0.084). Cut along the shortest loops, round the tubes, the noisy shape comes from
// 0.124 to 0.088, only 29 % nearer, and at session 38's gain of 0.3 stage 0 refused the cuts and the
// pair was matched with its tunnels (5.85). At 0.25 they are kept and the candidates' cuts taken
// (0.085; MatchOptions::handle_spectral_gain, NOTES.md section 74): 4.39.
TEST(Matcher, RealTunnelledScapePairFarApartCleanKeepsItsCuts) {
  auto p = real_pair("scape", "mesh002", "mesh007", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=3,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  const MatchResult r = match(noisy.mesh, p->target, {});
  EXPECT_EQ(r.handles_side, 1);
  ASSERT_EQ(r.handle_spectral.size(), 2u);
  EXPECT_EQ(r.handle_loops.size(), 3u);  // kept
  const double shortest = r.handle_shortest_spectral > 0 ? r.handle_shortest_spectral : r.handle_spectral[1];
  EXPECT_LT(1 - shortest / r.handle_spectral[0], 0.3);  // the shortest loops' gain: below session 38's bar
  EXPECT_LT(r.handle_spectral[1], 0.09);
  EXPECT_LT(evaluate_map(p->target, r.map, truth).d_grd, 5.0);
}

// FAUST tr_reg_003 -> tr_reg_014: the selection's runner-up is finished too and loses, its stage 6
// lying a third above the winner's at iteration 40 (NOTES.md section 69). It stops there
// (NonrigidIcpOptions::stop_margin), and the map is the one the rival's whole run gives, byte for byte.
TEST(Matcher, RealFaustPairsRivalStopsOnceItCannotWin) {
  const auto p = real_pair("faust", "tr_reg_003", "tr_reg_014", ".ply");
  if (!p) GTEST_SKIP() << "no ../shared/data/faust";
  const MatchOptions defaults;
  const MatchResult r = match(p->source, p->target, defaults);
  ASSERT_FALSE(r.rival_what.empty());
  EXPECT_TRUE(r.rival_stopped);
  EXPECT_FALSE(r.rival_won);
  EXPECT_EQ(r.rival_iterations, defaults.nonrigid.stop_from);
  // Where it stopped, it lay more than the margin above the winner's trace.
  const std::size_t at = static_cast<std::size_t>(r.rival_iterations / defaults.nonrigid.checkpoint_every) - 1;
  ASSERT_LT(at, r.nonrigid_trace.size());
  EXPECT_GT(r.rival_energy, (1 + defaults.nonrigid.stop_margin) * r.nonrigid_trace[at]);
  EXPECT_EQ(r.nonrigid_iterations, defaults.nonrigid.iterations);
  EXPECT_DOUBLE_EQ(r.nonrigid_trace.back(), r.nonrigid_energy);
  const auto report = match_report(r, {});
  EXPECT_EQ(report.at("rival").at("stopped_early"), true);
  EXPECT_EQ(report.at("rival").at("nonrigid_iterations"), defaults.nonrigid.stop_from);

  MatchOptions whole = defaults;
  whole.nonrigid.stop_margin = 0;
  const MatchResult w = match(p->source, p->target, whole);
  EXPECT_FALSE(w.rival_stopped);
  EXPECT_FALSE(w.rival_won);
  EXPECT_EQ(w.rival_iterations, whole.nonrigid.iterations);
  EXPECT_GT(w.rival_energy, w.nonrigid_energy);
  EXPECT_EQ(r.map, w.map);
  EXPECT_LT(evaluate_map(p->target, r.map, p->truth).d_grd, 3.0);
}

// The last word needs two sound starts (MatchOptions::rival_max_unmatched). FAUST tr_reg_003 ->
// tr_reg_014 leaves a few vertices unmatched in the winner's dense map: with no share allowed, the
// rival is not finished (no time, no dense map of its own), the report says it was not judged, and
// the map is the winner's, which it is at the default too (the rival loses there).
TEST(Matcher, RealFaustPairsRivalIsNotFinishedWhereTheWinnersDenseMapIsTooUnmatched) {
  const auto p = real_pair("faust", "tr_reg_003", "tr_reg_014", ".ply");
  if (!p) GTEST_SKIP() << "no ../shared/data/faust";
  const MatchResult r = match(p->source, p->target, {});
  ASSERT_FALSE(r.rival_what.empty());
  ASSERT_FALSE(r.rival_won);
  ASSERT_GT(r.leader_unmatched, 0);
  EXPECT_FALSE(r.rival_skipped);
  EXPECT_GE(r.rival_unmatched, 0);
  MatchOptions strict;
  strict.rival_max_unmatched = 0;
  const MatchResult s = match(p->source, p->target, strict);
  EXPECT_EQ(s.rival_what, r.rival_what);
  EXPECT_TRUE(s.rival_skipped);
  EXPECT_FALSE(s.rival_won);
  EXPECT_EQ(s.leader_unmatched, r.leader_unmatched);
  EXPECT_EQ(s.rival_unmatched, -1);
  EXPECT_EQ(s.times.rival, 0.0);
  EXPECT_EQ(s.map, r.map);
  const auto report = match_report(s, {});
  EXPECT_EQ(report.at("rival").at("judged"), false);
  EXPECT_EQ(report.at("rival").at("leader_unmatched"), r.leader_unmatched);
}

// ... and where the rival's own dense map is the one too unmatched (TOSCA-remeshed dog0 -> dog1: the
// winner's leaves none, the rival's 7 %), its stage 6 is not run and it cannot win.
TEST(Matcher, RealToscaRemeshedDogsRivalIsNotJudgedFromItsTooUnmatchedDenseMap) {
  const auto p = real_pair("tosca-remeshed", "dog0", "dog1", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/tosca-remeshed";
  MatchOptions strict;
  strict.rival_max_unmatched = 0.01;
  const MatchResult s = match(p->source, p->target, strict);
  ASSERT_FALSE(s.rival_what.empty());
  ASSERT_LE(s.leader_unmatched, 0.01 * p->source.num_vertices());
  EXPECT_GT(s.rival_unmatched, 0.01 * p->source.num_vertices());
  EXPECT_TRUE(s.rival_skipped);
  EXPECT_FALSE(s.rival_won);
  EXPECT_EQ(s.rival_iterations, 0);
  EXPECT_LT(evaluate_map(p->target, s.map, p->truth).d_grd, 3.0);
}

// Stage 0 on SCAPE mesh005 with three tunnels (seed 1) against mesh006: every handle of the noisy
// shape is cut round its tube, the tubes go, and the pair is matched as a clean one (the Euler
// characteristics agree again): D_grd 1.80 against 2.09 on the clean pair. Uncut, the brute force has
// no right extremity map among its candidates and the map is the body turned round (49.6; NOTES.md
// section 63). The map stays in the input's indices: the tube's vertices and those that went with
// its mouths are unmatched.
TEST(Matcher, RealTunnelledScapePairIsMatchedOnceItsHandlesAreCut) {
  auto p = real_pair("scape", "mesh005", "mesh006", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=1,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  const MatchResult r = match(noisy.mesh, p->target, {});
  EXPECT_EQ(r.handles_side, 1);
  ASSERT_EQ(r.handle_loops.size(), 3u);
  ASSERT_EQ(r.handle_spectral.size(), 2u);
  EXPECT_LT(r.handle_spectral[1], 0.5 * r.handle_spectral[0]);
  EXPECT_EQ(r.shortcut_side, 0);  // homeomorphic now: no shortcut stages
  ASSERT_EQ(r.map.size(), static_cast<std::size_t>(noisy.mesh.num_vertices()));
  for (int t : r.map) ASSERT_LT(t, p->target.num_vertices());
  for (const VertexMatch& m : r.polished.map) ASSERT_LT(m.source, noisy.mesh.num_vertices());
  const EvalResult e = evaluate_map(p->target, r.map, truth);
  EXPECT_LT(e.d_grd, 3.0);
  EXPECT_LT(e.unmatched_share, 0.2);
  const auto report = match_report(r, {});
  EXPECT_EQ(report.at("handles").at("cut_side"), "source");
  MatchOptions uncut;
  uncut.cut_handles = false;
  EXPECT_GT(evaluate_map(p->target, match(noisy.mesh, p->target, uncut).map, truth).d_grd, 30.0);
  // --complete: the vertices that went with the mouths take their nearest matched vertex's image.
  MatchOptions complete;
  complete.dense.complete = true;
  const MatchResult c = match(noisy.mesh, p->target, complete);
  EXPECT_LT(evaluate_map(p->target, c.map, truth).unmatched_share, 0.001);
}

// The same pair at N = 100 (the ablation's row). The last word's check for a rival that only swaps
// symmetric extremities reads distances from the leader's polished extremity images, which need not
// be samples: before session 37 it threw "internal: no geodesic row for anchor vertex 5431" here
// (NOTES.md section 71). Now the pair is matched, and right (1.75 when written).
TEST(Matcher, RealTunnelledScapePairAtHundredSamplesHasTheRowsItsLastWordReads) {
  auto p = real_pair("scape", "mesh005", "mesh006", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/scape";
  const PerturbResult noisy = perturb(p->source, parse_perturb_spec("tunnels=3,seed=1,gap=40,ratio=2.5"));
  const auto truth = compose_truth(noisy.truth, p->truth);
  MatchOptions o;
  o.shape.num_samples = 100;
  const MatchResult r = match(noisy.mesh, p->target, o);
  ASSERT_EQ(r.map.size(), static_cast<std::size_t>(noisy.mesh.num_vertices()));
  EXPECT_LT(evaluate_map(p->target, r.map, truth).d_grd, 3.0);
}

// The shortcut set's human with a tunnel between the legs against SHREC'19 shape44 (another body,
// another mesh). By farthest point two of the noisy shape's five extremities land on the legs'
// shortcut and the map is wrong (D_grd 11.9 with the ratio filter, 51.8 without); with AGD maxima (the
// default, since the Euler characteristics differ) it is right: 3.65 with 24 % unmatched, 3.76 with
// 9.8 % without the filter (the default; NOTES.md sections 23 and 25); 6.0 with 11 % since the
// extremity rigidity chose another right candidate (NOTES.md section 40). Its extremities lie within
// 1.2 sampling radii of the better one's: ranked by rigidity classes (selection.h), as on pairs of one
// topology, the better one wins (3.54 with 10 %), but under noise the classes are off by default
// (NOTES.md section 41).
TEST(Matcher, RealShortcutPairNeedsAgdExtremities) {
  const auto p = real_pair("shortcut", "human_with_shortcut", "shape44", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/shortcut";
  const MatchResult r = match(p->source, p->target, {});
  EXPECT_EQ(r.extremity_rule, ExtremityRule::AgdMaxima);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.d_grd, 7.0);
  EXPECT_LT(e.unmatched_share, 0.15);
  MatchOptions classes;
  classes.rigidity_class_radii_under_noise = 2;
  EXPECT_LT(evaluate_map(p->target, match(p->source, p->target, classes).map, p->truth).d_grd, 4.5);
  MatchOptions paper;  // the paper's extremities and brute force (with the plain-geodesic scoring
  paper.extremities = ExtremityChoice::Farthest;  // as well, the default, farthest points give 5.15)
  paper.brute_score = MatchOptions::BruteScore::Reodesic;
  EXPECT_GT(evaluate_map(p->target, match(p->source, p->target, paper).map, p->truth).d_grd, 8.0);
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

TEST(DenseMap, OnlySomeVerticesGivesTheFullMapsTargetsThere) {
  const Mesh m = test::spiky_sphere(4);
  const std::vector<int> perm = test::random_permutation(m.num_vertices(), 3);
  ShapeData S(m, {}), T(test::permuted(m, perm), {});
  const std::vector<double> times = default_heat_times(S.spectrum, 5, 0.5);  // for the HKS filter
  S.set_heat_times(times);
  T.set_heat_times(times);
  // Anchors: each source sample with its own image on the shuffled target (perm maps target to source).
  std::vector<int> image(static_cast<std::size_t>(m.num_vertices()));
  for (int t = 0; t < m.num_vertices(); ++t) image[static_cast<std::size_t>(perm[static_cast<std::size_t>(t)])] = t;
  SparseMap anchors;
  for (int r = 0; r < S.num_samples(); ++r) anchors.push_back({S.sample_vertex(r), image[static_cast<std::size_t>(S.sample_vertex(r))], 0});
  std::vector<int> targets;
  for (const VertexMatch& a : anchors) targets.push_back(a.target);
  T.ensure_rows(targets);
  const SparseMap triplet(anchors.begin(), anchors.begin() + 3);
  DenseOptions unrefined;  // `only` maps without the local refinement, which needs the full map
  unrefined.refine_anchors = 0;
  const DenseResult full = dense_map(S, T, anchors, triplet, unrefined);
  ASSERT_LT(full.unmatched, S.num_vertices() / 10);  // a real map, so the comparison means something
  const std::vector<int> some{5, 17, 400, 1234, 2000};
  const DenseResult part = dense_map(S, T, anchors, triplet, {}, some);
  for (int v = 0; v < S.num_vertices(); ++v) {
    const bool asked = std::find(some.begin(), some.end(), v) != some.end();
    EXPECT_EQ(part.map[static_cast<std::size_t>(v)], asked ? full.map[static_cast<std::size_t>(v)] : -1) << v;
  }
  EXPECT_EQ(part.unmatched, S.num_vertices() - static_cast<int>(some.size()));
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

// FarthestSnapped: each of the first M farthest-point samples moves to the nearest AGD maximum within
// snap_radius sampling radii (or stays), and the farthest-point rule continues from them; with a snap
// radius of 0 nothing moves.
TEST(ShapeData, SnappedExtremitiesAreNearbyAgdMaxima) {
  FigureOptions figure;
  figure.pose = 1.0;
  const Mesh m = articulated_figure(figure);
  ShapeOptions farthest, snapped, still;
  snapped.extremity_rule = still.extremity_rule = ExtremityRule::FarthestSnapped;
  still.snap_radius = 0;
  const ShapeData F(m, farthest), S(m, snapped), Z(m, still);
  EXPECT_EQ(Z.samples.sources, F.samples.sources);
  const std::vector<int> maxima = agd_extremities(F.graph, F.agd, 64, farthest.extremity_radius * F.sampling_radius);
  int moved = 0;
  for (int r = 0; r < snapped.num_extremities; ++r) {
    const int f = F.sample_vertex(r), s = S.sample_vertex(r);
    if (s == f) continue;
    ++moved;
    EXPECT_NE(std::find(maxima.begin(), maxima.end(), s), maxima.end()) << r;
    EXPECT_LE(F.g(f, s), snapped.snap_radius * F.sampling_radius * 1.05) << r;  // F's radius, the table's
  }
  EXPECT_GT(moved, 0);
  EXPECT_EQ(S.num_samples(), F.num_samples());
}

// The default rule (Auto) snaps the extremities where both shapes have many vertices per sample, and
// otherwise keeps the paper's rule on a clean pair.
TEST(Matcher, AutoExtremitiesSnapAtHighResolutionOnly) {
  FigureOptions rest, bent;
  bent.pose = 1.0;
  const Mesh a = articulated_figure(rest), b = articulated_figure(bent);
  MatchOptions coarse, fine;
  fine.snap_vertices_per_sample = std::min(a.num_vertices(), b.num_vertices()) / coarse.shape.num_samples;
  coarse.snap_vertices_per_sample = fine.snap_vertices_per_sample + 1;
  const MatchResult rc = match(a, b, coarse), rf = match(a, b, fine);
  EXPECT_EQ(rc.extremity_rule, ExtremityRule::Farthest);
  EXPECT_EQ(rf.extremity_rule, ExtremityRule::FarthestSnapped);
  // Not asserted: on this exactly symmetric figure, snapped extremities make the left-right flip as
  // exact as the right map, and the flip wins (43.9 against 1.25 edges): why snapping is not the rule
  // at ordinary resolutions.
}

// KIDS kid0001, null pose against an isometric one, 60K vertices: the farthest-point extremities of the
// hands fall on different fingertips of the two shapes (29 edges apart), the right permutation ranks
// third by D_iso, its sparse maps never become finalists, and the map is a left-right flip (129.9);
// snapped to AGD maxima (the default at this resolution) it is right (4.9; NOTES.md section 27).
TEST(Matcher, RealHighResolutionPairNeedsSnappedExtremities) {
  const auto p = real_pair("kids", "kid0001-null-0", "kid0001-isometry-1", ".off");
  if (!p) GTEST_SKIP() << "no ../shared/data/kids";
  const MatchResult r = match(p->source, p->target, {});
  EXPECT_EQ(r.extremity_rule, ExtremityRule::FarthestSnapped);
  const EvalResult e = evaluate_map(p->target, r.map, p->truth);
  EXPECT_LT(e.d_grd, 8.0);
  EXPECT_LT(e.unmatched_share, 0.05);
}

}  // namespace
}  // namespace reodesic
