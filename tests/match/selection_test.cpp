#include "reodesic/match/selection.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace reodesic {
namespace {

// Candidates on a line: each one's extremities lie at `place` (sampling radii), so two candidates are
// |place_i - place_j| radii apart.
struct Line {
  std::vector<RankedCandidate> candidates;
  std::vector<double> place;
  CandidateRanking rank(double weight, double class_radii, double orientation_weight = 0) const {
    return rank_candidates(candidates, [&](std::size_t i, std::size_t j) { return std::abs(place[i] - place[j]); },
                           weight, class_radii, orientation_weight);
  }
};

// SCAPE 003->004 with tunnels (NOTES.md section 41): two placements of one class (0.3 radii apart)
// differ in rigidity by 0.07 edges; two candidates of another class (6 radii away) fit about as well.
// Candidate by candidate (class_radii 0) the first class's second member wins on its rigidity; by
// classes its first member does, on its distortion, with its class's median rigidity.
TEST(Selection, WithinAClassTheLowestDistortionWins) {
  const Line line{{{3.57, 0.772}, {3.96, 0.704}, {5.01, 0.662}, {5.10, 0.789}}, {0.0, 0.3, 6.0, 6.5}};
  const CandidateRanking each = line.rank(20, 0);
  EXPECT_EQ(each.winner, 1u);
  EXPECT_EQ(each.founder.size(), 4u);
  const CandidateRanking classes = line.rank(20, 2);
  EXPECT_EQ(classes.winner, 0u);
  ASSERT_EQ(classes.founder.size(), 2u);
  EXPECT_EQ(classes.class_of, (std::vector<int>{0, 0, 1, 1}));
  EXPECT_NEAR(classes.key[0], 3.57 + 20 * (0.772 + 0.704) / 2, 1e-12);
  EXPECT_NEAR(classes.key[1], 5.01 + 20 * (0.662 + 0.789) / 2, 1e-12);
}

// The embedded demo's figure (NOTES.md section 41): a class of eight right placements, two of them
// badly polished (rigidity 0.065 where the others fit at 0.000), against a flip whose two members fit
// as well as the good ones. By the mean the two bad members sank the right class (key 1.086 against
// 0.800, D_grd 44.0 instead of 1.2); by the median they do not.
TEST(Selection, AClassIsNotSunkByAFewBadlyPlacedMembers) {
  const Line line{{{0.76, 0.000}, {0.80, 0.000}, {0.80, 0.001}, {0.79, 0.001}, {0.95, 0.065}, {0.82, 0.000},
                   {0.95, 0.065}, {0.82, 0.000}, {0.80, 0.000}},
                  {0.0, 0.2, 5.0, 5.2, 0.5, 0.1, 0.6, 0.3, 0.1}};
  const CandidateRanking k = line.rank(20, 2);
  ASSERT_EQ(k.founder.size(), 2u);
  EXPECT_EQ(k.winner, 0u);
  EXPECT_NEAR(k.key[0], 0.76, 1e-12);
  EXPECT_NEAR(k.key[1], 0.79 + 20 * 0.001, 1e-12);
}

// SCAPE 008->009: the turned body polishes lower (2.44 edges against 3.43) but sends the hands and
// feet onto their mirror images, far from the right map's (8 radii): the rigidity still decides.
TEST(Selection, AcrossClassesTheRigidityDecides) {
  const Line line{{{2.44, 0.57}, {3.43, 0.41}}, {0.0, 8.0}};
  EXPECT_EQ(line.rank(20, 2).winner, 1u);
  EXPECT_EQ(line.rank(0, 2).winner, 0u) << "without the rigidity the lower distortion wins";
  // Within two radii they would be one class, and the lower distortion would win.
  const Line near{{{2.44, 0.57}, {3.43, 0.41}}, {0.0, 1.5}};
  EXPECT_EQ(near.rank(20, 2).winner, 0u);
}

// SCAPE 003->004 (NOTES.md section 51): two members of the right class, one with the torso mirrored
// front to back (distortion 3.28 edges, orientation agreement 0.57) and one without (3.53, 0.73),
// against the turned body 8 radii away. The class wins either way; within it the orientation term
// decides, and it does not change the class keys.
TEST(Selection, WithinTheWinningClassTheOrientationTermDecides) {
  const Line line{{{3.28, 0.520, 0.57}, {3.53, 0.518, 0.73}, {3.10, 0.650, 0.80}}, {0.0, 0.4, 8.0}};
  const CandidateRanking plain = line.rank(20, 2), oriented = line.rank(20, 2, 5);
  EXPECT_EQ(plain.winner, 0u);
  EXPECT_EQ(oriented.winner, 1u);
  EXPECT_EQ(oriented.class_of, plain.class_of);
  EXPECT_EQ(oriented.key, plain.key);
  EXPECT_EQ(line.rank(20, 2, 1).winner, 0u) << "0.16 of orientation is worth 0.8 edges at weight 5, 0.16 at 1";
  // Candidate by candidate (class_radii 0) each is its own class, and the term only breaks no tie.
  EXPECT_EQ(line.rank(20, 0, 5).winner, line.rank(20, 0).winner);
}

// On random candidates: every class member lies within class_radii of its founder and has no lower
// distortion; founders are farther than class_radii from every earlier founder; the winner is the
// founder with the lowest key, the key is the founder's distortion plus the weight times the class's
// median rigidity; and shuffling the candidates changes nothing but the indices.
TEST(Selection, ClassesAndKeysHoldTheirDefinitionAndIgnoreTheOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(2, 6), r(0.2, 0.8), x(0, 12), o(0.3, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Line line;
    const int n = 3 + trial % 20;
    for (int i = 0; i < n; ++i) {
      line.candidates.push_back({d(rng), r(rng), o(rng)});
      line.place.push_back(x(rng));
    }
    const double weight = 20, radii = 2;
    const CandidateRanking k = line.rank(weight, radii);
    ASSERT_EQ(k.class_of.size(), static_cast<std::size_t>(n));
    std::vector<std::vector<double>> members(k.founder.size());
    for (int i = 0; i < n; ++i) {
      const auto c = static_cast<std::size_t>(k.class_of[static_cast<std::size_t>(i)]);
      ASSERT_LT(c, k.founder.size());
      const std::size_t f = k.founder[c];
      EXPECT_LE(std::abs(line.place[static_cast<std::size_t>(i)] - line.place[f]), radii);
      EXPECT_GE(line.candidates[static_cast<std::size_t>(i)].distortion, line.candidates[f].distortion);
      members[c].push_back(line.candidates[static_cast<std::size_t>(i)].rigidity);
    }
    for (std::size_t c = 0; c < k.founder.size(); ++c) {
      std::vector<double> m = members[c];
      std::sort(m.begin(), m.end());
      const double median = m.size() % 2 ? m[m.size() / 2] : 0.5 * (m[m.size() / 2 - 1] + m[m.size() / 2]);
      EXPECT_NEAR(k.key[c], line.candidates[k.founder[c]].distortion + weight * median, 1e-12);
      for (std::size_t e = 0; e < c; ++e) EXPECT_GT(std::abs(line.place[k.founder[c]] - line.place[k.founder[e]]), radii);
    }
    EXPECT_EQ(k.key[static_cast<std::size_t>(k.class_of[k.winner])], *std::min_element(k.key.begin(), k.key.end()));
    EXPECT_EQ(k.founder[static_cast<std::size_t>(k.class_of[k.winner])], k.winner);
    // With the orientation term: the same classes and keys, and the winner is the member of the
    // winning class with the lowest distortion + weight x (1 - orientation).
    const double ow = 5;
    const CandidateRanking ko = line.rank(weight, radii, ow);
    EXPECT_EQ(ko.class_of, k.class_of);
    EXPECT_EQ(ko.key, k.key);
    ASSERT_EQ(ko.class_of[ko.winner], k.class_of[k.winner]);
    auto score = [&](std::size_t i) { return line.candidates[i].distortion + ow * (1 - line.candidates[i].orientation); };
    for (int i = 0; i < n; ++i)
      if (k.class_of[static_cast<std::size_t>(i)] == k.class_of[k.winner]) {
        EXPECT_LE(score(ko.winner), score(static_cast<std::size_t>(i)));
      }
    // The runner-up: the member that the same rule elects from the class with the next lowest key.
    if (k.founder.size() < 2) {
      EXPECT_EQ(ko.runner_up, CandidateRanking::npos);
    } else {
      ASSERT_LT(ko.runner_up, static_cast<std::size_t>(n));
      const int rc = ko.class_of[ko.runner_up];
      EXPECT_NE(rc, ko.class_of[ko.winner]);
      std::vector<double> keys = k.key;
      std::sort(keys.begin(), keys.end());
      EXPECT_EQ(k.key[static_cast<std::size_t>(rc)], keys[1]);
      EXPECT_NEAR(ko.runner_up_gap, keys[1] - keys[0], 1e-12);
      for (int i = 0; i < n; ++i)
        if (k.class_of[static_cast<std::size_t>(i)] == rc) {
          EXPECT_LE(score(ko.runner_up), score(static_cast<std::size_t>(i)));
        }
    }

    std::vector<std::size_t> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    std::shuffle(perm.begin(), perm.end(), rng);
    Line shuffled;
    for (const std::size_t p : perm) {
      shuffled.candidates.push_back(line.candidates[p]);
      shuffled.place.push_back(line.place[p]);
    }
    EXPECT_EQ(perm[shuffled.rank(weight, radii).winner], k.winner);
    EXPECT_EQ(perm[shuffled.rank(weight, radii, ow).winner], ko.winner);
  }
}

// SCAPE 003->004 with three tunnels (seed 3, NOTES.md section 68): the winning class swaps the head
// and a hand, and the right class's key is a little higher (0.91 edges there). The runner-up is that class's member
// the within-class rule elects (here the one that keeps the orientation better), with the keys' gap;
// the matcher finishes it too and lets stage 6 decide. With a single class there is none.
TEST(Selection, TheRunnerUpIsTheNextClassesElect) {
  const Line line{{{3.00, 0.56, 0.84}, {3.80, 0.55, 0.60}, {3.90, 0.55, 0.90}, {3.20, 0.60, 0.80}}, {0.0, 6.0, 6.5, 0.5}};
  const CandidateRanking k = line.rank(20, 2, 5);
  ASSERT_EQ(k.founder.size(), 2u);
  EXPECT_EQ(k.winner, 0u);
  EXPECT_EQ(k.runner_up, 2u) << "3.90 + 5 x 0.10 = 4.40 against 3.80 + 5 x 0.40 = 5.80";
  EXPECT_NEAR(k.runner_up_gap, (3.80 + 20 * 0.55) - (3.00 + 20 * (0.56 + 0.60) / 2), 1e-12);
  EXPECT_GT(k.runner_up_gap, 0);
  const Line one{{{3.00, 0.56}, {3.20, 0.60}}, {0.0, 0.5}};
  EXPECT_EQ(one.rank(20, 2).runner_up, CandidateRanking::npos);
  EXPECT_EQ(one.rank(20, 2).runner_up_gap, 0);
  EXPECT_EQ(one.rank(20, 0).runner_up, 1u) << "candidate by candidate, the other candidate is the next class";
}

TEST(Selection, NeedsACandidate) {
  EXPECT_THROW(rank_candidates({}, [](std::size_t, std::size_t) { return 0.0; }, 20, 2), std::exception);
}

}  // namespace
}  // namespace reodesic
