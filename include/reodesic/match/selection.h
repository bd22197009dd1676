#pragma once
// The selection's ranking of the candidates that keep the orientation (matcher stage 5; not in the
// paper; NOTES.md section 41).
//
// Each candidate has a polished distortion and an extremity rigidity (rigidity.h). The rigidity tells
// which extremity goes where (the body turned 180 degrees sends each hand onto its mirror image, 0.1-0.15
// edges worse each), but not where exactly: between candidates that send every extremity to the same
// place it varies by 0.1 edges (FAUST 004->005: 0.18-0.28 over ten right candidates within 2 sampling
// radii of each other), which at weight 20 outweighs distortion differences of a whole edge (there and
// on the shortcut pair against shape44 the rigidity picked the worse of two right candidates). So the
// candidates are grouped by where their extremities go, and the rigidity ranks the groups only:
// - classes are formed in the order of distortion: each candidate joins the first class whose
//   founder (its lowest distortion) sends every extremity within `class_radii` sampling radii of
//   the candidate's image, else it founds a class;
// - a class's key is its founder's distortion plus `weight` times the median rigidity of its
//   members: an estimate of how well that assignment of the extremities fits, less tied to where
//   exactly each member put the tips (the lowest rigidity instead paired one member's distortion with
//   another's fit: SCAPE 003->004 turned, 6.5 -> 24.6; the mean let two badly polished members sink
//   the right class of the embedded demo, 1.2 -> 44.0);
// - of the class with the lowest key, the member with the lowest distortion plus `orientation_weight`
//   times (1 - its orientation agreement) wins (weight 0: the founder). Members of one class send the
//   extremities to the same places, but some fold a part between them: on SCAPE 003->004 the winner
//   mirrored the torso and head front to back (13 of 50 samples 20 edges off, orientation agreement
//   0.57, distortion 3.28 edges), a member with the right torso had 3.53 edges and 0.73 (NOTES.md
//   section 51).
// With class_radii 0 every candidate is its own class (distortion + weight x rigidity each); with
// weight 0 the lowest distortion wins. The matcher uses class_radii 0 under topological noise, where
// the local rigidity judges placements of one class better than the distortion does
// (MatchOptions::rigidity_class_radii_under_noise).
#include <cstddef>
#include <functional>
#include <vector>

namespace reodesic {

struct RankedCandidate {
  double distortion = 0;  // polished distortion, target mean edges
  double rigidity = 0;    // extremity rigidity, target mean edges
  double orientation = 1; // orientation agreement of its dense map (correspondence.h), 0-1
};

struct CandidateRanking {
  std::size_t winner = 0;
  std::vector<int> class_of;       // per candidate: its class (classes numbered by founding)
  std::vector<std::size_t> founder;  // per class: its founder
  std::vector<double> key;           // per class (the winner comes from the class with the lowest)
  // The member the class with the next lowest key would elect, and how much higher that key is
  // (target mean edges); npos and 0 with a single class. The matcher finishes it too where the gap is
  // small (MatchOptions::rival_gap).
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  std::size_t runner_up = npos;
  double runner_up_gap = 0;
};

// `apart(i, j)`: the farthest extremity's distance between candidates i's and j's images, in sampling
// radii (asked only for i != j). Ties go to the candidate that comes first. Needs one candidate at least.
CandidateRanking rank_candidates(const std::vector<RankedCandidate>& candidates,
                        const std::function<double(std::size_t, std::size_t)>& apart, double weight,
                        double class_radii, double orientation_weight = 0);

}  // namespace reodesic
