// Stage 6, the non-rigid refinement (nonrigid_icp.h): started from a map with errors, the source
// deformed as rigidly as possible onto the target brings the map back to the truth: exactly for a
// rigidly moved copy (whatever the target's vertex order), nearer for the figure's bent pose; it keeps
// unmatched vertices unmatched, changes nothing without three matches, refuses a malformed map, and
// is the same for any thread count.
#include <algorithm>
#include <numeric>

#include <gtest/gtest.h>

#include <random>

#include "reodesic/core/errors.h"
#include "reodesic/core/parallel.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/match/nonrigid_icp.h"
#include "reodesic/shapes/procedural.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

// Mean distance, in the target's mean edge lengths, from each matched vertex's image to its true one.
double mean_error(const Mesh& target, const std::vector<int>& map, const std::vector<int>& truth) {
  const double edge = build_edge_graph(target).mean_edge_length();
  double sum = 0;
  int count = 0;
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] >= 0) {
      sum += (target.V.row(map[v]) - target.V.row(truth[v])).norm();
      ++count;
    }
  return sum / count / edge;
}

// Each vertex's true image replaced, with probability `share`, by a random neighbour of it.
std::vector<int> jittered(const Mesh& target, const std::vector<int>& truth, double share, unsigned seed) {
  const EdgeGraph graph = build_edge_graph(target);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coin(0, 1);
  std::vector<int> map = truth;
  for (int& t : map)
    if (coin(rng) < share) {
      const int degree = graph.offsets[t + 1] - graph.offsets[t];
      t = graph.neighbors[graph.offsets[t] + static_cast<int>(rng() % static_cast<unsigned>(degree))];
    }
  return map;
}

// The figure with its arms stretched by 15 % along their length beyond the shoulders (|x| > 0.25), as
// SCAPE's poses stretch the skin; the truth is the identity.
struct StretchedArms {
  Mesh source = articulated_figure({.resolution = 1});
  Mesh target;
  std::vector<int> truth;
  StretchedArms() : target(source), truth(static_cast<std::size_t>(source.num_vertices())) {
    const double shoulder = 0.25;
    for (int v = 0; v < target.num_vertices(); ++v) {
      const double x = target.V(v, 0);
      if (std::abs(x) > shoulder) target.V(v, 0) = std::copysign(shoulder + 1.15 * (std::abs(x) - shoulder), x);
    }
    std::iota(truth.begin(), truth.end(), 0);
  }
  // The mean error of `map` over the source vertices farther out along x than `share` of the reach.
  double error_beyond(const std::vector<int>& map, double share) const {
    const double reach = source.V.col(0).cwiseAbs().maxCoeff();
    std::vector<int> outer(map.size(), -1);
    for (std::size_t v = 0; v < map.size(); ++v)
      if (std::abs(source.V(static_cast<Eigen::Index>(v), 0)) > share * reach) outer[v] = map[v];
    return mean_error(target, outer, truth);
  }
};

TEST(NonrigidIcp, ARigidlyMovedCopyComesBackExactFromAJitteredStart) {
  const Mesh source = articulated_figure({.resolution = 1});
  const std::vector<int> perm = test::random_permutation(source.num_vertices(), 7);
  const Mesh target = test::permuted(test::rigidly_moved(source), perm);  // target vertex i is source vertex perm[i]
  std::vector<int> truth(perm.size());
  for (std::size_t i = 0; i < perm.size(); ++i) truth[static_cast<std::size_t>(perm[i])] = static_cast<int>(i);
  const std::vector<int> start = jittered(target, truth, 0.5, 1);
  ASSERT_GT(mean_error(target, start, truth), 0.3);
  const NonrigidIcpResult r = nonrigid_icp(source, target, start, {});
  EXPECT_EQ(r.map, truth);
  EXPECT_GT(r.moved, source.num_vertices() / 4);
  EXPECT_LT((r.deformed - test::rigidly_moved(source).V).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(NonrigidIcp, OnTheBentPoseAStretchedStartComesBackAndTheTruthStays) {
  // The figure's two poses (the truth is the identity). The start slides the images along the arms
  // (the rest pose holds them along x) by a share of their distance from the body's axis, as an
  // isometric objective slides them on a pose that is not isometric: each vertex takes the true image
  // of the source vertex nearest its place stretched by 15 % along x.
  const Mesh source = articulated_figure({.resolution = 1});
  const Mesh target = articulated_figure({.resolution = 1, .pose = 1.0});
  const int n = source.num_vertices();
  std::vector<int> truth(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) truth[static_cast<std::size_t>(v)] = v;
  std::vector<int> start(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    Eigen::RowVector3d p = source.V.row(v);
    p(0) *= 1.15;
    Eigen::Index nearest = 0;
    (source.V.rowwise() - p).rowwise().squaredNorm().minCoeff(&nearest);
    start[static_cast<std::size_t>(v)] = static_cast<int>(nearest);
  }
  const double before = mean_error(target, start, truth);
  ASSERT_GT(before, 0.5);
  const double after = mean_error(target, nonrigid_icp(source, target, start, {}).map, truth);
  EXPECT_LT(after, 0.3 * before) << "before " << before << ", after " << after;
  // Started from the truth, it stays there (the bend stretches the skin over the joints a little).
  EXPECT_LT(mean_error(target, nonrigid_icp(source, target, truth, {}).map, truth), 0.25);
}

TEST(NonrigidIcp, UnderNoiseRobustWeightsLetATunnelsTubeStretch) {
  // The figure in its bent pose with the hand-to-hip tunnel, against the rest pose, where the hand is
  // far from the hip; started at the truth (the identity on the original vertices). At full weight
  // the tube holds the hand at the hip; weighed down by its strain it lets go.
  const Mesh source = articulated_figure({.resolution = 2, .pose = 1.0, .tunnel = true});
  const Mesh target = articulated_figure({.resolution = 2});
  const int n = target.num_vertices();
  std::vector<int> start(static_cast<std::size_t>(source.num_vertices()), -1), truth(start.size(), 0);
  for (const int v : referenced_vertices(source))
    if (v < n) start[static_cast<std::size_t>(v)] = truth[static_cast<std::size_t>(v)] = v;
  const double rigid = mean_error(target, nonrigid_icp(source, target, start, {}).map, truth);
  const double robust = mean_error(target, nonrigid_icp(source, target, start, {.robust_strain = 0.5}).map, truth);
  EXPECT_GT(rigid, 3.0);
  EXPECT_LT(robust, 0.5 * rigid) << "at full weight " << rigid << ", robust " << robust;
}

TEST(NonrigidIcp, TwoSidedTheTargetsEndsHoldAStretchedPartInPlace) {
  // The target is the figure with its arms stretched by 15 % along their length beyond the shoulders,
  // as SCAPE's poses stretch the skin; started at the truth (the identity). As rigid as possible, the
  // source's arms keep their length, and one-sided the nearest points let them slide inwards along
  // the target's arms (every vertex still lies near the surface). The target's side pulls the hands
  // back out over the target's hands: the hands' images come nearer the truth (1.58 -> 1.12 edges
  // when written, at a reach of 4 edges). Half the stretch must stay somewhere: the arm is as rigid as before.
  const StretchedArms arms;
  const Mesh& source = arms.source;
  const Mesh& target = arms.target;
  const std::vector<int>& truth = arms.truth;
  // The hands: the vertices farthest out along x.
  auto hands_error = [&](const std::vector<int>& map) { return arms.error_beyond(map, 0.85); };
  const NonrigidIcpResult one_sided = nonrigid_icp(source, target, truth, {.reverse_weight = 0});
  const NonrigidIcpResult two_sided = nonrigid_icp(source, target, truth, {.reverse_weight = 1.0});
  const double one = hands_error(one_sided.map), two = hands_error(two_sided.map);
  EXPECT_GT(one, 1.0);
  EXPECT_LT(two, 0.8 * one) << "one-sided " << one << ", two-sided " << two;
  EXPECT_LT(mean_error(target, two_sided.map, truth), mean_error(target, one_sided.map, truth));
  EXPECT_TRUE(two_sided.deformed.allFinite());
}

TEST(NonrigidIcp, BothWaysOnAStretchedPartIsNoWorseAndTheSameForAnyThreadCount) {
  // The arms stretched by 15 % beyond the shoulders, as above, started at the truth. Both runs keep
  // their own arms' length and centre them in the other's, so here they err the same way, and the
  // mean of their places gains little (0.79 -> 0.74 edges on the arms when written): what both ways
  // gains on SCAPE (2.33 -> 2.01 on six pairs, NOTES.md section 75) is two runs' different errors
  // averaging out, which a symmetric stretch does not show. It must not lose, though, and it must
  // run (NonrigidIcpOptions::backward_iterations).
  const StretchedArms arms;
  const Mesh& source = arms.source;
  const Mesh& target = arms.target;
  const std::vector<int>& truth = arms.truth;
  auto arms_error = [&](const std::vector<int>& map) { return arms.error_beyond(map, 0.5); };
  const NonrigidIcpOptions options;
  ASSERT_GT(options.backward_iterations, 0);
  const NonrigidIcpResult forward = nonrigid_icp(source, target, truth, options);
  const NonrigidIcpResult both = nonrigid_both_ways(source, target, truth, forward, options);
  EXPECT_EQ(both.backward_iterations, options.backward_iterations);
  EXPECT_GT(both.backward_moved, 0);
  const double one = arms_error(forward.map), two = arms_error(both.map);
  EXPECT_GT(one, 0.5);
  EXPECT_LT(two, one) << "one way " << one << ", both ways " << two;
  EXPECT_LT(mean_error(target, both.map, truth), mean_error(target, forward.map, truth));
  EXPECT_TRUE(both.deformed.allFinite());
  // Off, the forward run unchanged; and the same for any thread count.
  NonrigidIcpOptions off = options;
  off.backward_iterations = 0;
  EXPECT_EQ(nonrigid_both_ways(source, target, truth, forward, off).map, forward.map);
  std::vector<int> single;
  {
    ThreadLimit limit(1);
    single = nonrigid_both_ways(source, target, truth, nonrigid_icp(source, target, truth, options), options).map;
  }
  EXPECT_EQ(single, both.map);
}

TEST(NonrigidIcp, BothWaysARigidlyMovedCopyStaysExact) {
  const Mesh source = articulated_figure({.resolution = 1});
  const std::vector<int> perm = test::random_permutation(source.num_vertices(), 3);
  const Mesh target = test::permuted(test::rigidly_moved(source), perm);
  std::vector<int> truth(perm.size());
  for (std::size_t i = 0; i < perm.size(); ++i) truth[static_cast<std::size_t>(perm[i])] = static_cast<int>(i);
  const std::vector<int> start = jittered(target, truth, 0.5, 2);
  const NonrigidIcpResult forward = nonrigid_icp(source, target, start, {});
  EXPECT_EQ(nonrigid_both_ways(source, target, start, forward, {}).map, truth);
  // Two rounds (NonrigidIcpOptions::backward_rounds): the second runs both ways again, and stays exact.
  NonrigidIcpOptions two;
  two.backward_rounds = 2;
  const NonrigidIcpResult again = nonrigid_both_ways(source, target, start, forward, two);
  EXPECT_EQ(again.map, truth);
  EXPECT_EQ(again.backward_iterations, 2 * two.backward_iterations);
  EXPECT_EQ(again.energy, forward.energy);  // the first round's objective stays, for the last word
}

TEST(NonrigidIcp, KeepsUnmatchedVerticesAndIsTheSameForAnyThreadCount) {
  const Mesh source = articulated_figure({.resolution = 1});
  const Mesh target = articulated_figure({.resolution = 1, .pose = 1.0});
  std::vector<int> truth(static_cast<std::size_t>(source.num_vertices()));
  for (std::size_t v = 0; v < truth.size(); ++v) truth[v] = static_cast<int>(v);
  std::vector<int> start = jittered(target, truth, 0.5, 3);
  for (std::size_t v = 0; v < start.size(); v += 7) start[v] = -1;
  NonrigidIcpResult one, two;
  {
    const ThreadLimit limit(1);
    one = nonrigid_icp(source, target, start, {.iterations = 40});
  }
  {
    const ThreadLimit limit(2);
    two = nonrigid_icp(source, target, start, {.iterations = 40});
  }
  EXPECT_EQ(one.map, two.map);
  for (std::size_t v = 0; v < start.size(); ++v) {
    EXPECT_EQ(one.map[v] < 0, start[v] < 0) << "vertex " << v;
    EXPECT_LT(one.map[v], target.num_vertices());
  }
  EXPECT_TRUE(one.deformed.allFinite());
}

// The unmatched part's deformed places from their true ones (the identity), in target mean edges.
double unmatched_part_error(const Mesh& target, const std::vector<int>& map, const NonrigidIcpResult& r, double edge) {
  double sum = 0;
  int count = 0;
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] < 0) {
      sum += (r.deformed.row(static_cast<Eigen::Index>(v)) - target.V.row(static_cast<Eigen::Index>(v))).norm();
      ++count;
    }
  return count > 0 ? sum / count / edge : 0.0;
}

// The start from a complete map (NonrigidIcpOptions::fill_start): the figure's rest pose onto its
// bent pose, the truth (the identity) on all but one arm's end, which is unmatched (14 % of the
// vertices). Filled in from the rest of its arm, the end deforms near its true place (0.61 edges off
// since session 37's first pulls from the shifted places, 0.09 with session 36's pulls to the copied
// images; NOTES.md section 71); left at the rigid alignment, it ends 3.9 edges off, and the objective
// is 40 % higher. Either way it stays unmatched in the map, and the matched vertices keep their true images.
TEST(NonrigidIcp, AnUnmatchedArmsEndFilledInFromItsArmLandsInPlace) {
  const Mesh source = articulated_figure({.resolution = 1});
  const Mesh target = articulated_figure({.resolution = 1, .pose = 1.0});
  const int n = source.num_vertices();
  std::vector<int> map(static_cast<std::size_t>(n), -1);
  int unmatched = 0;
  for (int v = 0; v < n; ++v) {
    if (source.V(v, 0) < 0.3) map[static_cast<std::size_t>(v)] = v;
    else ++unmatched;
  }
  ASSERT_GT(unmatched, n / 10);
  const double edge = build_edge_graph(target).mean_edge_length();
  auto end_error = [&](const NonrigidIcpResult& r) { return unmatched_part_error(target, map, r, edge); };
  const NonrigidIcpResult filled = nonrigid_icp(source, target, map, {});
  const NonrigidIcpResult bare = nonrigid_icp(source, target, map, {.fill_start = false});
  EXPECT_LT(end_error(filled), 1.0);
  EXPECT_GT(end_error(bare), 3.0);
  EXPECT_LT(filled.energy, 0.8 * bare.energy);
  // The copied images kept as the first pulls within 8 edges of the rim (fill_copied_edges, measured
  // on the data and not the default; NOTES.md section 72): the end comes back to 0.09 edges.
  const NonrigidIcpResult near_copied = nonrigid_icp(source, target, map, {.fill_copied_edges = 8});
  EXPECT_LT(end_error(near_copied), 0.3);
  EXPECT_LT(end_error(near_copied), 0.5 * end_error(filled));
  std::vector<int> truth(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) truth[static_cast<std::size_t>(v)] = v;
  for (const NonrigidIcpResult* r : {&filled, &bare, &near_copied}) {
    for (int v = 0; v < n; ++v) EXPECT_EQ(r->map[static_cast<std::size_t>(v)] < 0, map[static_cast<std::size_t>(v)] < 0) << "vertex " << v;
    EXPECT_LT(mean_error(target, r->map, truth), 0.05);  // the matched vertices stay (nearly all exactly) at the truth
  }
}

// The same with half or two thirds of the figure unmatched in one piece (every vertex beyond a plane
// across it). The filled-in part's first pulls go to the target vertices nearest its shifted places,
// not to the images it copied from its rim: pulled there, the whole part was crushed onto the rim in
// the first step (51 % / 66 % unmatched: 3.4 / 3.3 edges off when written), about as far as with no
// fill at all (3.7 / 2.9). With the pulls from its places it lands 0.43 / 0.10 edges off (NOTES.md
// section 71).
TEST(NonrigidIcp, HalfTheFigureUnmatchedInOnePieceFilledInLandsInPlace) {
  const Mesh source = articulated_figure({.resolution = 1});
  const Mesh target = articulated_figure({.resolution = 1, .pose = 1.0});
  const int n = source.num_vertices();
  const double edge = build_edge_graph(target).mean_edge_length();
  std::vector<double> xs(source.V.col(0).data(), source.V.col(0).data() + n);
  std::sort(xs.begin(), xs.end());
  for (const double share : {0.5, 2.0 / 3}) {
    const double cut = xs[static_cast<std::size_t>((1 - share) * n)];
    std::vector<int> map(static_cast<std::size_t>(n), -1);
    int unmatched = 0;
    for (int v = 0; v < n; ++v) {
      if (source.V(v, 0) < cut) map[static_cast<std::size_t>(v)] = v;
      else ++unmatched;
    }
    ASSERT_NEAR(static_cast<double>(unmatched) / n, share, 0.05);
    auto part_error = [&](const NonrigidIcpResult& r) { return unmatched_part_error(target, map, r, edge); };
    const NonrigidIcpResult filled = nonrigid_icp(source, target, map, {});
    const NonrigidIcpResult bare = nonrigid_icp(source, target, map, {.fill_start = false});
    EXPECT_LT(part_error(filled), 0.75) << "share " << share;
    EXPECT_GT(part_error(bare), 2.0) << "share " << share;
    EXPECT_LT(filled.energy, 0.5 * bare.energy) << "share " << share;
    for (int v = 0; v < n; ++v)
      EXPECT_EQ(filled.map[static_cast<std::size_t>(v)] < 0, map[static_cast<std::size_t>(v)] < 0) << "vertex " << v;
  }
}

// The trace: one entry per checkpoint, the lower start's objective there, the last one the end's.
// Against a bar (another candidate's trace) the call goes the whole way and gives the same result as
// without one while it stays within the margin; a bar far below stops both starts at stop_from, and
// the call says it was stopped (it cannot win).
TEST(NonrigidIcp, TheTraceEndsAtTheObjectiveAndABarFarBelowStopsTheRun) {
  const Mesh source = articulated_figure({.resolution = 1});
  const Mesh target = articulated_figure({.resolution = 1, .pose = 1.0});
  std::vector<int> truth(static_cast<std::size_t>(source.num_vertices()));
  for (std::size_t v = 0; v < truth.size(); ++v) truth[v] = static_cast<int>(v);
  const std::vector<int> start = jittered(target, truth, 0.5, 5);
  const NonrigidIcpOptions options{.iterations = 60, .checkpoint_every = 10, .stop_from = 20, .stop_margin = 0.2};
  const NonrigidIcpResult free = nonrigid_icp(source, target, start, options);
  ASSERT_EQ(free.trace.size(), 6u);
  EXPECT_DOUBLE_EQ(free.trace.back(), free.energy);
  EXPECT_LE(free.energy, free.other_energy);
  EXPECT_EQ(free.iterations, 60);
  EXPECT_EQ(free.other_iterations, 60);
  EXPECT_FALSE(free.stopped);
  for (const double e : free.trace) EXPECT_GT(e, 0.0);

  // Its own trace as the bar: never above it by 20 %, so the same run to the end.
  const NonrigidIcpResult level = nonrigid_icp(source, target, start, options, free.trace);
  EXPECT_FALSE(level.stopped);
  EXPECT_EQ(level.map, free.map);
  EXPECT_EQ(level.energy, free.energy);
  EXPECT_EQ(level.iterations, 60);

  // A bar at half the trace: both starts lie twice as high at iteration 20 and stop there.
  std::vector<double> low = free.trace;
  for (double& e : low) e *= 0.5;
  const NonrigidIcpResult stopped = nonrigid_icp(source, target, start, options, low);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_EQ(stopped.iterations, 20);
  EXPECT_EQ(stopped.other_iterations, 20);
  EXPECT_GT(stopped.energy, low[1] * 1.2);
  ASSERT_EQ(stopped.trace.size(), 2u);
  EXPECT_DOUBLE_EQ(stopped.trace.back(), stopped.energy);
  for (std::size_t v = 0; v < start.size(); ++v) ASSERT_LT(stopped.map[v], target.num_vertices());

  // No margin: the bar is ignored.
  NonrigidIcpOptions never = options;
  never.stop_margin = 0;
  EXPECT_EQ(nonrigid_icp(source, target, start, never, low).map, free.map);
}

TEST(NonrigidIcp, WithoutThreeMatchesOrWhenOffNothingChanges) {
  const Mesh source = articulated_figure({.resolution = 1});
  const Mesh target = articulated_figure({.resolution = 1, .pose = 1.0});
  std::vector<int> start(static_cast<std::size_t>(source.num_vertices()), -1);
  start[0] = 5;
  start[1] = 9;
  EXPECT_EQ(nonrigid_icp(source, target, start, {}).map, start);
  std::vector<int> all(static_cast<std::size_t>(source.num_vertices()));
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>((v * 13) % all.size());
  EXPECT_EQ(nonrigid_icp(source, target, all, {.enabled = false}).map, all);
  // A map of the wrong length or with a target vertex out of range is an error, not a crash.
  EXPECT_THROW(nonrigid_icp(source, target, std::vector<int>(3, 0), {}), InvalidInputError);
  all[4] = target.num_vertices();
  EXPECT_THROW(nonrigid_icp(source, target, all, {}), InvalidInputError);
}

}  // namespace
}  // namespace reodesic
