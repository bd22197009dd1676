#include "reodesic/match/matcher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <tuple>

#include <fmt/core.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/geometry/weld.h"
#include "reodesic/match/chirality.h"
#include "reodesic/match/selection.h"
#include "reodesic/match/symmetry.h"

namespace reodesic {
namespace {

const char* extremity_rule_name(ExtremityRule rule) {
  switch (rule) {
    case ExtremityRule::AgdMaxima: return "agd maxima";
    case ExtremityRule::FarthestSnapped: return "farthest point, snapped to agd maxima";
    case ExtremityRule::Farthest: break;
  }
  return "farthest point";
}

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Shared heat times: the geometric mean of each shape's own defaults (both are unit area, so they are
// close; one set for both keeps the heat vectors comparable).
std::vector<double> shared_heat_times(const ShapeData& S, const ShapeData& T, const HeatTimeOptions& o) {
  if (!o.times.empty()) return o.times;
  const std::vector<double> a = default_heat_times(S.spectrum, o.count, o.fraction);
  const std::vector<double> b = default_heat_times(T.spectrum, o.count, o.fraction);
  std::vector<double> t(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) t[i] = std::sqrt(a[i] * b[i]);
  return t;
}

// Every triplet of matches of a brute-force map, in lexicographic order: the C(M,3) phi_brute3.
std::vector<SparseMap> triplets_of(const SparseMap& map) {
  std::vector<SparseMap> out;
  const std::size_t n = map.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) out.push_back({map[i], map[j], map[k]});
  return out;
}

void append_all(SparseMap& into, const SparseMap& from) { into.insert(into.end(), from.begin(), from.end()); }

// Three matches of `map` to rebuild a twin from (chirality.h): among the better half by per-match
// distortion (Eq. 8, plain geodesics), the two farthest apart on the source and the one farthest from
// both. A brute-force triplet can hold an extremity that has no counterpart (FAUST 007->019: 29 edges
// off), and a twin through it is no better. Empty when `map` has fewer than 3 matches.
SparseMap trusted_triplet(const ShapeData& S, ShapeData& T, const SparseMap& map) {
  if (map.size() < 3) return {};
  std::vector<int> targets;
  for (const VertexMatch& m : map) targets.push_back(m.target);
  T.ensure_rows(targets);
  const Distortion d = isometric_distortion(S, T, map, map, DistanceKind::Geodesic);
  std::vector<std::size_t> order(map.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d.per_match[a] < d.per_match[b]; });
  order.resize(std::max<std::size_t>(3, order.size() / 2));
  auto gs = [&](std::size_t a, std::size_t b) { return S.g(map[a].source, map[b].source); };
  std::size_t a = order[0], b = order[1];
  for (std::size_t i = 0; i < order.size(); ++i)
    for (std::size_t j = i + 1; j < order.size(); ++j)
      if (gs(order[i], order[j]) > gs(a, b)) {
        a = order[i];
        b = order[j];
      }
  std::size_t c = order[0];
  double far = -1;
  for (std::size_t k : order)
    if (k != a && k != b && std::min(gs(k, a), gs(k, b)) > far) {
      far = std::min(gs(k, a), gs(k, b));
      c = k;
    }
  return {map[a], map[b], map[c]};
}

}  // namespace

namespace {
// The whole pipeline on meshes without coincident vertices (match() welds them first).
// `info_s`, `info_t`: the meshes' checks when the caller has them (else computed here).
MatchResult match_welded(const Mesh& source, const Mesh& target, const MatchOptions& options_in,
                         const MeshInfo* info_s_in = nullptr, const MeshInfo* info_t_in = nullptr) {
  MatchOptions o = options_in;
  const DistanceKind kind = o.reodesics ? DistanceKind::Reodesic : DistanceKind::Geodesic;
  o.brute.distance = kind;
  o.sparse.distance = kind;
  if (!o.reodesics) {
    o.sparse.heat_vectors = false;
    if (o.dense.descriptor == DenseDescriptor::Heat) o.dense.descriptor = DenseDescriptor::GeodesicVector;
  }
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  auto detail = [&](const std::string& line) {
    if (o.detail) o.detail(line);
  };
  const auto start = Clock::now();
  MatchResult r;
  r.source_vertices = source.num_vertices();
  r.target_vertices = target.num_vertices();

  // Stage 1: Laplacian, spectrum and farthest-point samples on both shapes (in parallel).
  const MeshInfo info_s = info_s_in ? *info_s_in : mesh_info(source), info_t = info_t_in ? *info_t_in : mesh_info(target);
  // Pinholes count as closed (MatchOptions::pinhole_edges): a cap adds a face to chi and takes a
  // boundary loop away, so twice the genus below does not change.
  // (At pinhole_edges 0 none counts: every hole and walk is longer.)
  r.pinholes = {pinholes(info_s, o.pinhole_edges), pinholes(info_t, o.pinhole_edges)};
  r.spurs = {spurs(info_s, o.pinhole_edges), spurs(info_t, o.pinhole_edges)};
  const int chi_s = info_s.euler_characteristic + r.pinholes[0], chi_t = info_t.euler_characteristic + r.pinholes[1];
  const int loops_s = info_s.boundary_loops - r.pinholes[0] - r.spurs[0],
            loops_t = info_t.boundary_loops - r.pinholes[1] - r.spurs[1];
  // A handle (tunnel, glue) changes the Euler characteristic: the extremities' rule and the spares
  // follow it. A hole more or less (TOPKIDS kid10: two boundary loops against kid00's three, the same
  // Euler characteristic) breaks the premise of Eq. (11) as well: geodesics detour round it.
  const bool topology_differs = chi_s != chi_t;
  const bool homeomorphic = !topology_differs && loops_s == loops_t;
  // Twice the genus, 2C - chi - B: a tunnel or a glued contact adds a handle (2), a hole does not
  // (TOSCA horse5's hole: chi 1 against 2, one boundary loop against none, the same count). The
  // shortcut stages (5e and the dense map's masks) run where the Euler characteristics differ and one
  // shape has the larger count: it is the noisy one, whose distances the noise shortened. A difference
  // of 1 counts too: kid00 of TOPKIDS has a non-manifold edge (2C - chi - B = -1), and kid07, kid08
  // and kid11 (0 each) gain from the stages (5.25 -> 3.63, 5.67 -> 4.85, 7.09 -> 6.51).
  const int handles2_s = twice_genus(info_s), handles2_t = twice_genus(info_t);
  const int shortcut_sign = !topology_differs ? 0 : handles2_s > handles2_t ? 1 : handles2_t > handles2_s ? -1 : 0;
  o.shape.num_extremities = o.brute.num_extremities + (o.spare_extremities == SpareExtremities::Never ? 0 : o.spare_count);
  const long per_sample = std::min(source.num_vertices(), target.num_vertices()) / std::max(1, o.shape.num_samples);
  const bool fine = o.snap_vertices_per_sample > 0 && per_sample >= o.snap_vertices_per_sample;
  const ExtremityChoice choice = o.extremities != ExtremityChoice::Auto ? o.extremities
                                 : fine                                ? ExtremityChoice::Snapped
                                                                       : ExtremityChoice::AgdWhenTopologyDiffers;
  o.shape.extremity_rule = choice == ExtremityChoice::AgdMaxima ||
                                   (choice == ExtremityChoice::AgdWhenTopologyDiffers && topology_differs)
                               ? ExtremityRule::AgdMaxima
                           : choice == ExtremityChoice::Snapped ? ExtremityRule::FarthestSnapped
                                                                : ExtremityRule::Farthest;
  r.extremity_rule = o.shape.extremity_rule;
  if (!homeomorphic && !o.ratio_filter_under_noise) {
    o.sparse.filter.reodesic_filter = false;
    o.dense.filter.reodesic_filter = false;
  }
  if (!homeomorphic) {
    o.orientation_threshold = o.orientation_threshold_under_noise;
    o.rigidity_class_radii = o.rigidity_class_radii_under_noise;
  }
  r.rigidity_class_radii = o.rigidity_class_radii;
  const bool trusted_twins = o.trusted_twins == MatchOptions::TrustedTwins::Always ||
                             (o.trusted_twins == MatchOptions::TrustedTwins::WhenHomeomorphic && homeomorphic);
  r.trusted_twins = trusted_twins;
  r.orientation_threshold = o.orientation_threshold;
  r.ratio_filter = o.sparse.filter.reodesic_filter;
  std::unique_ptr<ShapeData> S, T;
  // A shape the method cannot serve (fewer vertices than samples, no area) is named in the error.
  auto prepare = [&](const Mesh& mesh, const std::string& name) {
    try {
      return std::make_unique<ShapeData>(mesh, o.shape);
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(name + ": " + e.what());
    } catch (const SolverError& e) {
      throw SolverError(name + ": " + e.what());
    }
  };
  tbb::parallel_invoke([&] { S = prepare(source, o.source_name); }, [&] { T = prepare(target, o.target_name); });
  r.heat_times = shared_heat_times(*S, *T, o.heat);
  S->set_heat_times(r.heat_times);
  T->set_heat_times(r.heat_times);
  r.times.laplacian = S->times.laplacian + T->times.laplacian;
  r.times.eigen = S->times.eigen + T->times.eigen;
  r.times.sampling = S->times.sampling + T->times.sampling;
  say(fmt::format("shapes: {} and {} vertices, lambda_1 {:.3g}/{:.3g}, {} samples ({:.2f} s){}{}", S->num_vertices(),
                  T->num_vertices(), S->spectrum.values[0], T->spectrum.values[0], S->num_samples(), since(start),
                  S->turned_faces + T->turned_faces > 0
                      ? fmt::format(", faces turned outward: {} and {}", S->turned_faces, T->turned_faces)
                      : std::string(),
                  r.pinholes[0] + r.pinholes[1] + r.spurs[0] + r.spurs[1] > 0
                      ? fmt::format(", pinholes counted as closed: {} and {}, stray-triangle spurs as none: {} and {} (at most {:g} mean edges long)",
                                    r.pinholes[0], r.pinholes[1], r.spurs[0], r.spurs[1], o.pinhole_edges)
                      : std::string()));

  // Stage 2: brute force over the M! permutations of the extremities (Section 4.5), c best kept.
  auto t0 = Clock::now();
  if (o.spare_extremities == SpareExtremities::WhenTopologyDiffers && topology_differs && o.spare_noisy_side_only) {
    // A tunnel or glue lowers the Euler characteristic: the spares come from the noisier shape only.
    o.brute.widen_source = chi_s < chi_t;
    o.brute.widen_target = chi_t < chi_s;
  }
  const bool spare = o.spare_extremities == SpareExtremities::Always ||
                     (o.spare_extremities == SpareExtremities::WhenTopologyDiffers && topology_differs);
  o.brute.spare_extremities = spare ? o.spare_count : 0;
  r.spare_extremities = o.brute.spare_extremities;
  // Each initialisation belongs to one or both scorings of the brute force (bit 0: as configured,
  // bit 1: plain geodesics, with BruteScore::Both); stage 4 takes finalists from each.
  const bool both_scores = o.reodesics && (o.brute_score == MatchOptions::BruteScore::Both ||
                                           (o.brute_score == MatchOptions::BruteScore::BothWhenTopologyDiffers && topology_differs));
  if (o.brute_score == MatchOptions::BruteScore::Geodesic) o.brute.distance = DistanceKind::Geodesic;
  r.brute = brute_force_maps(*S, *T, o.brute);
  if (both_scores) {
    BruteForceOptions geodesic = o.brute;
    geodesic.distance = DistanceKind::Geodesic;
    r.brute_geodesic = brute_force_maps(*S, *T, geodesic);
  }
  std::vector<SparseMap> initial;
  std::vector<unsigned> init_scorings;
  auto add_initial = [&](const SparseMap& map, unsigned scoring, std::string label) {
    for (std::size_t c = 0; c < initial.size(); ++c)
      if (initial[c] == map) {
        init_scorings[c] |= scoring;
        return;
      }
    initial.push_back(map);
    init_scorings.push_back(scoring);
    r.candidate_labels.push_back(std::move(label));
  };
  // Symmetric flips of the best brute-force map (Section 4.9): they compete at the sparse resolution.
  const std::vector<std::array<int, 2>> symmetric =
      o.symmetry.enabled ? symmetric_pairs(*T, o.brute.num_extremities, o.symmetry) : std::vector<std::array<int, 2>>{};
  auto add_scoring = [&](const std::vector<ScoredMap>& brute, unsigned scoring, const std::string& name) {
    for (std::size_t c = 0; c < brute.size(); ++c) add_initial(brute[c].map, scoring, fmt::format("{} {}", name, c));
    if (o.symmetry.enabled) {
      const auto flips = flipped_maps(brute.front().map, symmetric);
      for (std::size_t f = 0; f < flips.size(); ++f)
        add_initial(flips[f], scoring, f == 0 ? fmt::format("bilateral flip of {} 0", name) : fmt::format("one-way flip {} of {} 0", f, name));
    }
  };
  add_scoring(r.brute, 1u, "brute");
  if (both_scores) add_scoring(r.brute_geodesic, 2u, "geodesic brute");
  r.times.brute = since(t0);
  say(fmt::format("brute force: {} maps kept{}, best D_iso {:.3g}, {} initialisations, {} spare extremities, extremities by {}{} ({:.3f} s)",
                  r.brute.size(), both_scores ? fmt::format(" by reodesics and {} by plain geodesics", r.brute_geodesic.size()) : "",
                  r.brute.front().distortion, initial.size(), r.spare_extremities,
                  extremity_rule_name(r.extremity_rule),
                  r.ratio_filter ? ""
                  : topology_differs ? ", no ratio filter (the Euler characteristics differ)"
                                     : ", no ratio filter (the numbers of boundary loops differ)", r.times.brute));

  // Stage 3: sparse maps from every triplet of every initialisation (Section 4.6), ranked by D_iso.
  t0 = Clock::now();
  const SamplePaths PS(*S, o.sparse.path_vertices), PT(*T, o.sparse.path_vertices);
  struct Job {
    int candidate;
    SparseMap triplet;
  };
  std::vector<Job> jobs;
  for (std::size_t c = 0; c < initial.size(); ++c)
    for (SparseMap& t : triplets_of(initial[c])) jobs.push_back({static_cast<int>(c), std::move(t)});
  std::vector<SparseResult> results(jobs.size());
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t j) {
    results[j] = sparse_map_from_triplet(*S, *T, PS, PT, jobs[j].triplet, o.sparse);
  });
  // Rank by D_iso (Section 4.6.1); maps too small to mean anything go last.
  const std::size_t min_size = static_cast<std::size_t>(std::min(o.min_sparse_matches, S->num_samples()));
  std::vector<std::size_t> usable;
  for (std::size_t j = 0; j < results.size(); ++j)
    if (results[j].map.size() >= 3) usable.push_back(j);
  if (usable.empty()) {
    const std::string pair = o.source_name.empty() || o.target_name.empty() ? std::string("the shapes")
                                                                            : o.source_name + " -> " + o.target_name;
    throw InvalidInputError(fmt::format("{}: no sparse map found: no triplet of the {} brute-force maps keeps three samples "
                                        "through the HKS and ratio filters (Section 4.8); the shapes are too far from isometric",
                                        pair, initial.size()));
  }
  auto ranked = [&](bool geodesic) {
    std::vector<std::size_t> order = usable;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const bool la = results[a].map.size() >= min_size, lb = results[b].map.size() >= min_size;
      if (la != lb) return la;
      if (geodesic) return results[a].geodesic_distortion < results[b].geodesic_distortion;
      return results[a].distortion < results[b].distortion;
    });
    return order;
  };
  // One ranking or both (MatchOptions::sparse_ranking); the first is the one reported as "best".
  using Ranking = MatchOptions::SparseRanking;
  const bool both_rankings = o.sparse_ranking == Ranking::Both ||
                             (o.sparse_ranking == Ranking::BothWhenTopologyDiffers && topology_differs);
  // Each ranking with its bit in MatchResult::winner_rankings: 1 plain geodesics, 2 reodesics.
  std::vector<std::vector<std::size_t>> orders{ranked(o.sparse_ranking != Ranking::Reodesic)};
  std::vector<unsigned> ranking_bits{o.sparse_ranking != Ranking::Reodesic ? 1u : 2u};
  if (both_rankings) {
    orders.push_back(ranked(false));
    ranking_bits.push_back(2u);
  }
  r.sparse_rankings = static_cast<int>(orders.size());
  for (const Job& job : jobs) r.sparse_candidate_init.push_back(job.candidate);
  r.times.sparse = since(t0);
  say(fmt::format("sparse maps: {} triplets, best D_iso {:.3g} with {} matches{} ({:.2f} s)", jobs.size(),
                  results[orders.front().front()].distortion, results[orders.front().front()].map.size(),
                  both_rankings ? ", ranked by plain-geodesic and by reodesic D_iso" : "", r.times.sparse));

  // Stage 4: trim, recover, refine (Section 4.6.2). At the sparse resolution D_iso is dominated by the
  // sampling offset between the two shapes' samples (up to half a sampling radius per match), which
  // hides the difference between a right and a wrong triplet; after refinement the right map's
  // targets sit within a few edges of their images and its distortion drops, a wrong map's does not.
  // So the `select_refined` best maps are each refined and the lowest refined D_iso wins (the paper
  // refines only its D_iso winner; select_refined = 1 is that).
  t0 = Clock::now();
  std::vector<std::size_t> finalists;
  std::vector<char> init_taken(initial.size(), 0);
  // Mirror images are screened out first (finalist_min_orientation) and fill the places left after.
  const bool screen_mirrors = o.orientation_check && o.finalist_min_orientation > 0;
  std::vector<char> mirror(results.size(), 0);
  if (screen_mirrors)
    for (std::size_t j : usable) mirror[j] = orientation_agreement(*S, *T, results[j].map) < o.finalist_min_orientation;
  std::vector<std::vector<std::size_t>> screened_orders;
  for (const std::vector<std::size_t>& order : orders) {
    std::vector<std::size_t> screened, mirrored;
    for (std::size_t j : order) (mirror[j] ? mirrored : screened).push_back(j);
    screened.insert(screened.end(), mirrored.begin(), mirrored.end());
    screened_orders.push_back(std::move(screened));
  }
  const unsigned scorings = both_scores ? 2u : 1u;
  auto same = [&](std::size_t f, std::size_t j) {  // the same map from the same triplet
    return results[f].map == results[j].map && results[f].triplet == results[j].triplet;
  };
  auto holds = [&](const std::vector<std::size_t>& list, std::size_t j) {
    return std::any_of(list.begin(), list.end(), [&](std::size_t f) { return same(f, j); });
  };
  // Each scoring of the brute force (stage 2) and each ranking of the sparse maps has its own places
  // (`select_refined`; `reodesic_ranking_places` for the second ranking), filled from that scoring's
  // initialisations in that ranking's order; a map that several would take is refined once.
  std::vector<unsigned> finalist_rankings;  // which rankings gave each finalist a place
  auto fill_places = [&](const std::vector<std::size_t>& screened_order, unsigned scoring, unsigned ranking_bit) {
    const int places = std::max(1, both_rankings && ranking_bit == 2u ? o.reodesic_ranking_places : o.select_refined);
    std::vector<std::size_t> taken;
    std::fill(init_taken.begin(), init_taken.end(), 0);
    for (std::size_t j : screened_order) {
      if (static_cast<int>(taken.size()) >= places) break;
      const auto init = static_cast<std::size_t>(jobs[j].candidate);
      if (!(init_scorings[init] & (1u << scoring))) continue;
      bool repeat = holds(taken, j);  // identical maps from different initialisations are refined once
      // Diverse finalists: the best map of each initialisation only, so that one wrong initialisation's
      // triplets cannot fill every place.
      if (o.diverse_finalists) {
        if (init_taken[init] || results[j].map.size() < min_size) continue;
        for (std::size_t f : taken) repeat |= results[f].map == results[j].map;
        if (!repeat) init_taken[init] = 1;
      }
      if (repeat) continue;
      taken.push_back(j);
      const auto held = std::find_if(finalists.begin(), finalists.end(), [&](std::size_t f) { return same(f, j); });
      if (held != finalists.end()) {
        finalist_rankings[static_cast<std::size_t>(held - finalists.begin())] |= ranking_bit;
      } else {
        finalists.push_back(j);
        finalist_rankings.push_back(ranking_bit);
      }
    }
  };
  for (std::size_t k = 0; k < screened_orders.size(); ++k)
    for (unsigned scoring = 0; scoring < scorings; ++scoring) fill_places(screened_orders[k], scoring, ranking_bits[k]);
  struct Finalist {
    std::size_t job;
    RefineResult refined;
    double score;
    unsigned rankings;
  };
  std::vector<Finalist> refined_finalists;
  for (std::size_t k = 0; k < finalists.size(); ++k) {
    const std::size_t f = finalists[k];
    RefineResult refined_f = trim_recover_refine(*S, *T, results[f], o.refine);
    const double score = isometric_distortion(*S, *T, refined_f.map, results[f].triplet, kind).total;
    results[f].refined_distortion = score;
    refined_finalists.push_back({f, std::move(refined_f), score, finalist_rankings[k]});
  }
  if (o.order_finalists_by_refined_distortion)
    std::stable_sort(refined_finalists.begin(), refined_finalists.end(),
                     [](const Finalist& a, const Finalist& b) { return a.score < b.score; });
  r.times.refine = since(t0);
  say(fmt::format("refine: {} finalists refined, best refined D_iso {:.3g} ({:.2f} s)", refined_finalists.size(),
                  refined_finalists.front().score, r.times.refine));

  // Stage 5: the dense map (Section 4.7) guided by the supplemented robust map phi'_robust: the final
  // robust map, (i) the 10 farthest sparse matches, (ii) the sparse matches with d_iso below D_iso,
  // (iii) the winner triplet; repeats kept, which weighs them more.
  t0 = Clock::now();
  struct DenseRun {
    SparseMap anchors, triplet;
    DenseResult dense;
    double orientation = 0;
    bool twin = false;
    bool trusted = false;  // a trusted twin (MatchOptions::trusted_twins)
  };
  // Orientation agreement of a dense map at the source samples (the flip check).
  auto orientation_at_samples = [&](const DenseResult& dense) {
    SparseMap at_samples;
    for (int v : S->samples.sources)
      if (const int t = dense.map[static_cast<std::size_t>(v)]; t >= 0) at_samples.push_back({v, t, 0});
    return orientation_agreement(*S, *T, at_samples);
  };
  // The dense map at the samples (the flip check and the selection) does not widen its candidate
  // search: a sample the filters leave unmatched does not vote in the orientation agreement, whose
  // threshold was measured so. With --widen-rounds 2 there too, SCAPE 007->008's right candidate fell
  // to 0.706 and a flip won (NOTES.md section 26); only the full dense map widens.
  DenseOptions at_samples = o.dense;
  at_samples.widen_rounds = 0;
  auto dense_for = [&](const SparseResult& sparse, const RefineResult& refined_map) {
    DenseRun run;
    const Distortion d = isometric_distortion(*S, *T, refined_map.map, sparse.triplet, kind);
    run.anchors = refined_map.robust;
    append_all(run.anchors, farthest_matches(*S, refined_map.map, o.refine.farthest_matches));
    for (std::size_t k = 0; k < refined_map.map.size(); ++k)
      if (d.per_match[k] < d.total) run.anchors.push_back(refined_map.map[k]);
    append_all(run.anchors, sparse.triplet);
    std::vector<int> anchor_targets;
    for (const VertexMatch& m : run.anchors) anchor_targets.push_back(m.target);
    T->ensure_rows(anchor_targets);
    // The winner triplet's targets are samples, up to half a sampling radius from the true images of
    // its source samples, while the ratio band of the dense filter (Eq. 11) is far thinner: the
    // unrefined triplet would filter out the right candidates of every vertex it is off for. So the
    // triplet is refined like every other match first (against the final robust map). Not in the paper.
    run.triplet = sparse.triplet;
    if (o.refine.enabled && o.refine_dense_triplet) {
      for (VertexMatch& m : run.triplet) {
        SparseMap others;
        for (const VertexMatch& x : refined_map.robust)
          if (x.source != m.source) others.push_back(x);
        m = refine_match(*S, *T, others, m, o.refine.patch_radius * T->sampling_radius);
      }
      std::vector<int> triplet_targets;
      for (const VertexMatch& m : run.triplet) triplet_targets.push_back(m.target);
      T->ensure_rows(triplet_targets);
    }
    // The flip check needs the dense map at the samples only; with polishing the full dense map is
    // drawn afterwards from the polished samples, so only the samples are matched here.
    run.dense = o.polish.enabled ? dense_map(*S, *T, run.anchors, run.triplet, at_samples, S->samples.sources)
                                 : dense_map(*S, *T, run.anchors, run.triplet, o.dense);
    run.orientation = orientation_at_samples(run.dense);
    return run;
  };
  // A run's anchors become polished samples, and its triplet takes their targets.
  auto adopt_polished = [&](DenseRun& run, const SparseMap& polished, const SparseMap& triplet) {
    run.anchors = polished;
    run.triplet = triplet;
    for (VertexMatch& m : run.triplet)
      for (const VertexMatch& p : run.anchors)
        if (p.source == m.source) m.target = p.target;
    std::vector<int> triplet_targets;
    for (const VertexMatch& m : run.triplet) triplet_targets.push_back(m.target);
    T->ensure_rows(triplet_targets);
  };
  // The dense map at the samples of a run whose anchors are polished samples, and its orientation.
  auto at_polished = [&](DenseRun& run, const PolishResult& polished, const SparseMap& triplet) {
    adopt_polished(run, polished.map, triplet);
    run.dense = dense_map(*S, *T, run.anchors, run.triplet, at_samples, S->samples.sources);
    run.orientation = orientation_at_samples(run.dense);
  };
  // Symmetric-flip check (not in the paper): a left-right flip is an isometry of a symmetric body, so
  // D_iso cannot reject it, but it reverses the surface orientation.
  std::size_t chosen = 0;
  DenseRun best_run;
  PolishResult best_polished;
  bool have_polished = false;
  const std::size_t tries = o.orientation_check ? std::min<std::size_t>(refined_finalists.size(), scorings * orders.size() * static_cast<std::size_t>(std::max(1, o.orientation_tries))) : 1;
  PolishRowCache rows(*T);  // shared by every polishing run of this match
  // The target vertices whose distance rows a candidate's run and polished samples read.
  auto rows_of = [](std::vector<int>& out, const DenseRun& run, const PolishResult* polished) {
    for (const VertexMatch& m : run.anchors) out.push_back(m.target);
    for (const VertexMatch& m : run.triplet) out.push_back(m.target);
    if (polished)
      for (const VertexMatch& m : polished->map) out.push_back(m.target);
  };
  struct Rival {  // the selection's runner-up, finished too where its key is close (MatchOptions::rival_gap)
    DenseRun run;
    PolishResult polished;
    std::size_t finalist = 0;
    std::string what;
    double gap = 0, rigidity = 0;
    std::size_t selection_index = 0;
  };
  std::optional<Rival> rival;
  // The twins and the orientation test are both flip alleviation: off with it (Table 2's ablation).
  if (o.polish.enabled && o.select_polished && o.orientation_check) {
    // Every finalist is polished, and so is its reflected twin (chirality.h): rebuilt from its triplet
    // alone, on the side of the triplet that the source sample lies on. A finalist that is the
    // front-back mirror image of the right map through the right triplet (FAUST: 6 of 10 pairs)
    // becomes the right map; the twin of a left-right flip is the composition of both flips. Among
    // the candidates that keep the orientation, the lowest polished distortion wins; if none keeps
    // it, the one that keeps it best.
    // The selection's key: the polished distortion, plus the extremities' rigidity (rigidity.h) where
    // rigidity_weight > 0, both in target mean edges; the rigidity ranks classes of candidates that send
    // the extremities to the same places (selection.h).
    double rigidity_seconds = 0;
    std::unique_ptr<ExtremityRigidity> rigidity;
    if (o.rigidity_weight > 0) rigidity = std::make_unique<ExtremityRigidity>(*S, *T, o.brute.num_extremities, o.rigidity);
    const int extremities = o.brute.num_extremities;
    struct Keeping {  // a candidate that keeps the orientation
      DenseRun run;
      PolishResult polished;
      double rigidity = 0;
      std::size_t finalist = 0;
      std::string what;
      std::vector<double> apart;  // per earlier candidate: the farthest extremity between the two, in sampling radii
    };
    std::vector<Keeping> keeping;
    std::vector<RankedCandidate> ranked_candidates;
    CandidateRanking ranking;  // of `keeping` so far; its winner leads
    // A candidate that fails the flip check can only win when none passes, and then by orientation:
    // it needs no polishing here (`polished` empty); the winner is polished below either way.
    DenseRun fallback_run;
    std::optional<PolishResult> fallback_polished;
    std::size_t fallback_finalist = 0;
    std::string fallback_what;
    bool have_fallback = false;
    int checked = 0, polished_runs = 0;  // for the stage's progress line
    std::vector<std::size_t> selection_of_keeping;  // r.selection's index of each candidate in `keeping`
    // The candidates that keep the orientation, ranked (selection.h); without the rigidity (and so
    // without the distances between extremities) by distortion alone.
    auto rank_keeping = [&] {
      return rank_candidates(ranked_candidates, [&](std::size_t i, std::size_t j) {
        return i > j ? keeping[i].apart[j] : keeping[j].apart[i];
      }, rigidity ? o.rigidity_weight : 0.0, rigidity ? o.rigidity_class_radii : 0.0, o.class_orientation_weight);
    };
    auto consider = [&](DenseRun run, std::optional<PolishResult> polished, std::size_t k, const char* what) {
      const bool passes = run.orientation >= o.orientation_threshold && polished.has_value();
      ++checked;
      polished_runs += polished.has_value();
      double rigid = 0.0;
      if (passes && rigidity) {
        const auto t_rigid = Clock::now();
        rigid = rigidity->score(polished->map);
        rigidity_seconds += since(t_rigid);
      }
      if (o.detail) {  // formatted only for a listener (`match --verbose`)
        const std::size_t job = refined_finalists[k].job;
        const std::string from = fmt::format(" (sparse candidate {}, {})", job, r.candidate_labels[static_cast<std::size_t>(r.sparse_candidate_init[job])]);
        detail(polished ? fmt::format("{} {} of finalist {}{}: orientation agreement {:.2f}, polished distortion {:.2f} edges{}",
                                      passes ? "candidate " + std::to_string(keeping.size()) + ":" : "fails the flip check:", what,
                                      k, from, run.orientation, polished->distortion / T->mean_edge,
                                      passes && rigidity ? fmt::format(", extremity rigidity {:.3f} edges", rigid) : std::string())
                        : fmt::format("fails the flip check: {} of finalist {}{}: orientation agreement {:.2f}", what, k, from, run.orientation));
      }
      const std::string label = fmt::format("{} of finalist {}", what, k);
      {
        SelectionCandidate sc;
        sc.what = label;
        sc.finalist = k;
        sc.sparse_candidate = static_cast<int>(refined_finalists[k].job);
        sc.orientation = run.orientation;
        sc.passes = passes;
        if (polished) {
          sc.distortion = polished->distortion / T->mean_edge;
          sc.polished = polished->map;
        }
        sc.rigidity = rigid;
        r.selection.push_back(std::move(sc));
        if (passes) selection_of_keeping.push_back(r.selection.size() - 1);
      }
      if (!passes) {
        if (!keeping.empty() || (have_fallback && run.orientation <= fallback_run.orientation)) return;
        fallback_run = std::move(run);
        fallback_polished = std::move(polished);
        fallback_finalist = k;
        fallback_what = label;
        have_fallback = true;
        return;
      }
      Keeping c{std::move(run), std::move(*polished), rigid, k, label, {}};
      if (rigidity) {
        // The candidate's images have distance rows on T now (polish_samples leaves them).
        for (const Keeping& earlier : keeping) {
          double apart = 0;
          for (int e = 0; e < extremities && e < static_cast<int>(c.polished.map.size()); ++e) {
            const auto ue = static_cast<std::size_t>(e);
            apart = std::max(apart, T->g(c.polished.map[ue].target, earlier.polished.map[ue].target));
          }
          c.apart.push_back(apart / T->sampling_radius);
        }
      }
      const double distortion = o.sided_distortion_under_noise && topology_differs
                                    ? sided_distortion(*S, *T, c.polished.map, chi_s < chi_t ? 1 : -1)
                                    : c.polished.distortion;
      ranked_candidates.push_back({distortion / T->mean_edge, c.rigidity, c.run.orientation});
      keeping.push_back(std::move(c));
      ranking = rank_keeping();
    };
    // select_sweeps below max_sweeps screens the candidates with fewer sweeps and finishes only the
    // winner; it is faster but less sure (3 sweeps: FAUST mean D_grd 8.6 -> 12.9, NOTES.md 19).
    // Each polished candidate leaves a distance row on T for every image (#V doubles each: 24 MB a
    // candidate at 60K vertices). After each candidate only the rows from before the selection and
    // those of the winner so far are kept; a candidate that wins later gets its rows back below.
    const std::vector<int> rows_before = T->extra_row_vertices();
    auto drop_losers = [&] {
      std::vector<int> keep = rows_before;
      if (!keeping.empty()) rows_of(keep, keeping[ranking.winner].run, &keeping[ranking.winner].polished);
      else if (have_fallback) rows_of(keep, fallback_run, fallback_polished ? &*fallback_polished : nullptr);
      T->retain_rows(keep);
    };
    PolishOptions screen = o.polish;
    screen.max_sweeps = std::min(o.polish.max_sweeps, o.select_sweeps);
    std::vector<SparseMap> twin_triplets;  // finalists that share a triplet share their twin
    for (std::size_t k = 0; k < tries; ++k) {
      const SparseResult& sparse = results[refined_finalists[k].job];
      DenseRun run = dense_for(sparse, refined_finalists[k].refined);
      std::optional<PolishResult> polished;
      if (run.orientation >= o.orientation_threshold) polished = polish_samples(*S, *T, run.anchors, screen, &rows);
      consider(std::move(run), std::move(polished), k, "dense map");
      drop_losers();
      // A twin through `triplet` (once per triplet): its orientation agreement, or none if it was built before.
      auto twin_through = [&](const SparseMap& triplet, bool trusted) -> std::optional<double> {
        if (std::find(twin_triplets.begin(), twin_triplets.end(), triplet) != twin_triplets.end()) return std::nullopt;
        twin_triplets.push_back(triplet);
        PolishResult twin = polish_samples(*S, *T, chirality_seeds(*S, *T, triplet, o.twin_chirality_min), screen, &rows);
        DenseRun twin_run;
        twin_run.twin = true;
        twin_run.trusted = trusted;
        at_polished(twin_run, twin, triplet);
        const double orientation = twin_run.orientation;
        consider(std::move(twin_run), std::move(twin), k, trusted ? "trusted twin" : "reflected twin");
        drop_losers();
        return orientation;
      };
      if (o.reflected_twins) {
        const std::optional<double> twin = twin_through(sparse.triplet, false);
        // Rebuilt on the trusted side of its triplet, a twin keeps the orientation unless the triplet
        // itself is wrong: then it is rebuilt from three of the finalist's own robust matches.
        if (trusted_twins && twin && *twin < o.orientation_threshold) {
          const SparseMap trusted = trusted_triplet(*S, *T, refined_finalists[k].refined.robust);
          if (trusted.size() == 3) twin_through(trusted, true);
        }
      }
    }
    std::string winner_what;
    double winner_rigidity = 0;
    if (!keeping.empty()) {
      if (rigidity && o.detail)
        for (std::size_t c = 0; c < ranking.founder.size(); ++c) {
          std::vector<std::size_t> members;
          for (std::size_t i = 0; i < keeping.size(); ++i)
            if (ranking.class_of[i] == static_cast<int>(c)) members.push_back(i);
          detail(fmt::format("rigidity class {}: candidates {}, key {:.3f} edges{}", c, fmt::join(members, " "), ranking.key[c],
                             ranking.class_of[ranking.winner] == static_cast<int>(c) ? fmt::format(" (wins: candidate {})", ranking.winner) : std::string()));
        }
      for (std::size_t i = 0; i < keeping.size(); ++i) {
        SelectionCandidate& sc = r.selection[selection_of_keeping[i]];
        sc.rigidity_class = ranking.class_of[i];
        sc.class_key = ranking.key[static_cast<std::size_t>(ranking.class_of[i])];
        sc.wins = i == ranking.winner;
      }
      // A rival that only swaps symmetric extremities of the winner (the left and right hands and feet:
      // the body turned round) is left to the key: a turned body deforms nearly rigidly onto the target
      // too, and its objective can be the lower (SHREC'19 shape44 -> shape29: 30 % lower, D_grd 52.8
      // against 3.3). The rigidity in the key is the judge of that (rigidity.h).
      auto swaps_symmetric_extremities = [&](const SparseMap& leader, const SparseMap& other) {
        const std::size_t m = std::min<std::size_t>({static_cast<std::size_t>(extremities), leader.size(), other.size()});
        const double radius = o.rival_flip_radii * T->sampling_radius;
        // The leader's extremity images need distance rows: polished images need not be samples, and
        // the screen's rows may have been dropped (at N = 100 two tunnelled SCAPE pairs failed here
        // with "no geodesic row", NOTES.md section 71).
        std::vector<int> images(m);
        for (std::size_t e = 0; e < m; ++e) images[e] = leader[e].target;
        T->ensure_rows(images);
        std::vector<int> partner(m, -1);
        for (const auto& pair : symmetric_pairs(*S, static_cast<int>(m), o.symmetry))
          for (std::size_t a = 0; a < m; ++a)
            for (std::size_t b = 0; b < m; ++b)
              if (leader[a].source == pair[0] && leader[b].source == pair[1]) partner[a] = static_cast<int>(b), partner[b] = static_cast<int>(a);
        bool swapped = false;
        for (std::size_t e = 0; e < m; ++e) {
          if (leader[e].source != other[e].source) return false;
          if (T->g(leader[e].target, other[e].target) <= radius) continue;
          const int p = partner[e];
          if (p < 0 || T->g(leader[static_cast<std::size_t>(p)].target, other[e].target) > radius) return false;
          swapped = true;
        }
        return swapped;
      };
      // Nor where stage 6 weighs the edges down by their strain (under noise): a wrong map's strained
      // parts then cost little, and the objective does not see how much of the dense map the
      // consistency filter left unmatched (stage 6 gives every vertex an image): TOPKIDS, every
      // candidate its own class there, kid14 29.5 -> 32.3, kid15 19.8 % -> 46.5 % unmatched (NOTES.md
      // section 68).
      const bool robust_stage6 = o.nonrigid.robust_strain > 0 || (topology_differs && o.nonrigid_robust_strain_under_noise > 0);
      if (ranking.runner_up != CandidateRanking::npos && o.rival_gap > 0 && o.nonrigid.enabled && !robust_stage6 &&
          ranking.runner_up_gap < o.rival_gap &&
          !swaps_symmetric_extremities(keeping[ranking.winner].polished.map, keeping[ranking.runner_up].polished.map)) {
        Keeping& ru = keeping[ranking.runner_up];
        rival = Rival{std::move(ru.run), std::move(ru.polished), ru.finalist, ru.what, ranking.runner_up_gap,
                      ru.rigidity, selection_of_keeping[ranking.runner_up]};
      }
      Keeping& w = keeping[ranking.winner];
      best_run = std::move(w.run);
      best_polished = std::move(w.polished);
      have_polished = true;
      chosen = w.finalist;
      winner_what = w.what;
      winner_rigidity = w.rigidity;
    } else {
      for (SelectionCandidate& sc : r.selection) sc.wins = sc.what == fallback_what;
      best_run = std::move(fallback_run);
      have_polished = fallback_polished.has_value();
      if (have_polished) best_polished = std::move(*fallback_polished);
      chosen = fallback_finalist;
      winner_what = fallback_what;
    }
    const bool best_passes = !keeping.empty();
    say(fmt::format("selection: {} candidates ({} polished, {} keep the orientation), {} wins: orientation agreement "
                    "{:.2f}{}{}{}",
                    checked, polished_runs, keeping.size(), winner_what, best_run.orientation,
                    best_passes ? fmt::format(", polished distortion {:.2f} edges", best_polished.distortion / T->mean_edge)
                                : std::string(", none keeps the orientation"),
                    rigidity && best_passes ? fmt::format(", extremity rigidity {:.3f} edges", winner_rigidity) : std::string(),
                    fmt::format(" ({:.2f} s{})", since(t0), rigidity ? fmt::format(", of which the rigidity {:.2f} s", rigidity_seconds) : std::string())));
    r.extremity_rigidity = best_passes ? winner_rigidity : 0.0;
  } else {
    // If the dense map of the best finalist reverses the winding of most sample triangles, the next
    // finalists are tried and the first one that keeps it (or else the one that keeps it best) wins.
    for (std::size_t k = 0; k < tries; ++k) {
      DenseRun run = dense_for(results[refined_finalists[k].job], refined_finalists[k].refined);
      detail(fmt::format("dense map of finalist {}: orientation agreement {:.2f}", k, run.orientation));
      if (k == 0 || run.orientation > best_run.orientation) {
        best_run = std::move(run);
        chosen = k;
      }
      if (best_run.orientation >= o.orientation_threshold) break;
    }
    say(o.orientation_check ? fmt::format("flip check: finalist {} (of up to {}), orientation agreement {:.2f}", chosen, tries,
                                          best_run.orientation)
                            : fmt::format("no flip check: finalist 0, orientation agreement {:.2f}", best_run.orientation));
  }
  r.times.selection = since(t0);
  // Stages 5b-6 for one candidate of the selection, into `out` (the selection's fields already set).
  // `bar`: the other candidate's stage-6 trace where this one is a rival (its stage 6 stops early once
  // it cannot win), else empty.
  // Whether stage 6 can judge a dense map that leaves `unmatched` source vertices unmatched
  // (MatchOptions::rival_max_unmatched).
  auto judgeable = [&](int unmatched) { return unmatched <= o.rival_max_unmatched * S->num_vertices(); };
  // `judged`: false for a rival whose dense map is not judgeable: its stage 6 is not run, and it
  // cannot win.
  auto finish = [&](MatchResult& out, DenseRun fin_run, PolishResult fin_polished, bool fin_have_polished,
                    std::size_t fin_chosen, const std::vector<double>& bar, bool* judged = nullptr) {
    {  // its rows on T, if it lost them while another candidate led (or another was finished first)
      std::vector<int> need;
      rows_of(need, fin_run, fin_have_polished ? &fin_polished : nullptr);
      T->ensure_rows(need);
    }
    t0 = Clock::now();
    // Stage 5b (not in the paper, polish.h): the winner's samples are polished against each other,
    // starting from its supplemented robust map, and the dense map is drawn again from the polished
    // samples, with the winner triplet's targets taken from them.
    if (o.polish.enabled) {
      out.orientation_before_polish = fin_run.orientation;
      if (fin_have_polished) {
        if (o.select_sweeps >= o.polish.max_sweeps) {
          out.polished = std::move(fin_polished);  // already polished to the end
        } else {
          out.polished = polish_samples(*S, *T, fin_polished.map, o.polish, &rows);
          if (fin_polished.distortion < out.polished.distortion) out.polished = std::move(fin_polished);
        }
      } else {
        out.polished = polish_samples(*S, *T, fin_run.anchors, o.polish, &rows);
      }
      // Stage 5c (not in the paper, polish.h): an isometry is injective. Where two samples far apart share
      // an image and the HKS names the one that does not belong there, it is sent away and the samples
      // are polished again (the TOSCA dog's hind paw on the tail tip).
      out.folds = fold_count(*S, *T, out.polished.map, o.polish);
      if (o.fold_guard && out.polished.sweeps > 0 && out.folds > 0) {
        PolishOptions guarded = o.polish;
        guarded.fold_guard = true;
        out.polished = polish_samples(*S, *T, out.polished.map, guarded, &rows);
        say(fmt::format("fold guard: {} fold pairs, {} after polishing again", out.folds, fold_count(*S, *T, out.polished.map, o.polish)));
      }
      // Stage 5d (not in the paper, polish.h): a fold the HKS cannot decide (mirror partners, the TOSCA
      // cat's two hind paws on the right one) is undone each way, and the lower objective wins.
      if (o.mirror_folds && out.polished.sweeps > 0) {
        PolishOptions p = o.polish;
        p.fold_guard = o.fold_guard;
        const double before = out.polished.objective;
        out.mirror_folds = undo_mirror_folds(*S, *T, out.polished, p, o.mirror_fold_rounds, &rows);
        if (out.mirror_folds > 0)
          say(fmt::format("mirror folds: {} undone, objective {:.5f} -> {:.5f}", out.mirror_folds, before, out.polished.objective));
      }
      // Stage 5e (not in the paper, polish.h): where one shape has more handles, its shortcuts pull the
      // polished images; the winner is polished again, from its polished samples, with only the side of
      // each pair's difference that the noise cannot cause counted. The mirror folds' apart rules are
      // not carried over (fold_count is reported before this stage).
      out.shortcut_side = o.shortcuts_under_noise ? shortcut_sign : 0;  // for 5e, 5f and the dense map's masks
      // The winner's later polishings (5e, 5f): with the fold guard, and one-sided where 5e runs.
      auto winner_polishing = [&](int sweeps) {
        PolishOptions p = o.polish;
        p.fold_guard = o.fold_guard;
        p.shortcut_sign = out.shortcut_side;
        p.shortcut_cap_radii = o.shortcut_cap_radii;
        p.max_sweeps = sweeps;
        return p;
      };
      if (out.shortcut_side != 0 && out.polished.sweeps > 0) {
        const PolishOptions p = winner_polishing(o.shortcut_sweeps);
        const double before = out.polished.distortion;
        out.polished = polish_samples(*S, *T, out.polished.map, p, &rows);
        say(fmt::format("shortcut polish: distortion {:.2f} -> {:.2f} edges (both sides; it weighs one), {} sweeps", before / T->mean_edge,
                        out.polished.distortion / T->mean_edge, out.polished.sweeps));
      }
      // Stage 5f (not in the paper, polish.h): the winner's samples polished again with the HKS prior,
      // which ties each image to the local shape where the distances alone let the images slide together.
      if (o.hks_prior > 0 && (homeomorphic || o.hks_prior_under_noise) && out.polished.sweeps > 0) {
        PolishOptions p = winner_polishing(o.hks_sweeps);
        p.hks_weight = o.hks_prior;
        const double before = out.polished.distortion;
        out.polished = polish_samples(*S, *T, out.polished.map, p, &rows);
        out.hks_prior_on = true;
        say(fmt::format("HKS polish: distortion {:.2f} -> {:.2f} edges, {} sweeps", before / T->mean_edge,
                        out.polished.distortion / T->mean_edge, out.polished.sweeps));
      }
      // Stage 5g (not in the paper, polish.h): fine anchors. The samples are continued by farthest points
      // up to `fine_anchors`, each placed against the polished samples and all polished together; the
      // dense map's local refinement then re-places each image against its nearest fine anchors.
      if (o.fine_anchors > S->num_samples() && o.dense.refine_anchors > 0 && out.polished.sweeps > 0 &&
          (homeomorphic || o.fine_under_noise)) {
        const auto t_fine = Clock::now();
        const std::vector<int> points = farthest_points_beyond_samples(*S, o.fine_anchors);
        PolishOptions p = winner_polishing(o.fine_sweeps);
        p.hks_weight = out.hks_prior_on ? o.fine_hks_prior : 0.0;
        p.local_radius = o.fine_radius;
        p.weight_sigma_radii = o.fine_weight_radii;
        p.alternate_halves = o.fine_alternate;
        out.fine = polish_points(*S, *T, points, out.polished.map, p, &rows);
        out.times.fine = since(t_fine);
        say(fmt::format("fine anchors: {} points polished, distortion {:.2f} edges, {} sweeps ({:.2f} s)", out.fine.map.size(),
                        out.fine.distortion / T->mean_edge, out.fine.sweeps, out.times.fine));
      }
      adopt_polished(fin_run, out.polished.map, SparseMap(fin_run.triplet));
      // The polishing is over: its row cache and every row but the winner's are freed before the full
      // dense map, which allocates its own tables.
      rows.release();
      std::vector<int> keep;
      rows_of(keep, fin_run, nullptr);
      for (const VertexMatch& m : out.fine.map) keep.push_back(m.target);
      T->retain_rows(keep);
      DenseOptions dense = o.dense;
      dense.shortcut_sign = out.shortcut_side;
      dense.refine_hks_weight = out.hks_prior_on ? o.dense_hks_prior : 0.0;
      if (!out.fine.map.empty()) dense.refine_anchors = o.fine_refine_anchors;  // (stage 5g runs only with the refinement on)
      fin_run.dense = dense_map(*S, *T, fin_run.anchors, fin_run.triplet, dense, {}, out.fine.map);
      if (dense.shortcut_sign != 0)
        say(fmt::format("shortcuts: {} anchor pairs shortened by the noise, {} source vertices ignore some anchors",
                        fin_run.dense.shortcut_pairs, fin_run.dense.shortcut_vertices));
      fin_run.orientation = orientation_agreement(*S, *T, fin_run.anchors);
      say(fmt::format("polish: {} samples, distortion {:.2f} edges, {} sweeps{}", out.polished.map.size(),
                      out.polished.distortion / T->mean_edge, out.polished.sweeps,
                      fin_run.trusted ? " (trusted twin)" : fin_run.twin ? " (reflected twin)" : ""));
    }
    const Finalist& winner = refined_finalists[fin_chosen];
    out.refined = winner.refined;
    out.refined_distortion = winner.score;
    out.sparse = results[winner.job];
    out.winner_candidate = jobs[winner.job].candidate;
    out.winner_rankings = winner.rankings;
    out.anchors = std::move(fin_run.anchors);
    out.dense_triplet = std::move(fin_run.triplet);
    out.dense = std::move(fin_run.dense);
    out.orientation = fin_run.orientation;
    out.twin = fin_run.twin;
    out.trusted_twin = fin_run.trusted;
    out.polish_rows = rows.computed_rows();
    out.map = out.dense.map;
    out.times.dense = since(t0) - out.times.fine;
    say(fmt::format("dense map: {} anchors, {:.0f} candidates per vertex, {} unmatched ({:.2f} s)", out.anchors.size(),
                    out.dense.mean_candidates, out.dense.unmatched, out.times.dense));
    if (judged) {
      *judged = judgeable(out.dense.unmatched);
      if (!*judged) return;
    }
    // Stage 6 (not in the paper, nonrigid_icp.h): the source deformed onto the target as rigidly as
    // possible from the dense map; each matched vertex takes the target vertex nearest its deformed place.
    if (o.nonrigid.enabled) {
      t0 = Clock::now();
      NonrigidIcpOptions nonrigid = o.nonrigid;
      if (topology_differs && o.nonrigid_robust_strain_under_noise > 0) nonrigid.robust_strain = o.nonrigid_robust_strain_under_noise;
      NonrigidIcpResult deformed = nonrigid_icp(S->mesh, T->mesh, out.map, nonrigid, bar);
      // Both ways (NonrigidIcpOptions::backward_iterations): not for a run that the bar stopped, which
      // has lost the last word already. The last word compares the forward objectives.
      if (!deformed.stopped) deformed = nonrigid_both_ways(S->mesh, T->mesh, out.map, deformed, nonrigid);
      out.nonrigid_backward_iterations = deformed.backward_iterations;
      out.nonrigid_backward_energy = deformed.backward_energy;
      out.nonrigid_backward_moved = deformed.backward_moved;
      out.map = deformed.map;
      out.nonrigid_moved = deformed.moved;
      if (deformed.iterations > 0) {
        out.nonrigid_start = deformed.started_at_map ? "map" : "rigid";
        out.nonrigid_energy = deformed.energy;
        out.nonrigid_other_energy = deformed.other_energy;
        out.nonrigid_iterations = deformed.iterations;
        out.nonrigid_other_iterations = deformed.other_iterations;
        out.nonrigid_stopped = deformed.stopped;
        out.nonrigid_trace = std::move(deformed.trace);
      }
      out.times.nonrigid = since(t0);
      say(fmt::format("non-rigid refinement: {} iterations{}, {} of {} matched images moved ({:.2f} s)", deformed.iterations,
                      deformed.backward_iterations > 0
                          ? fmt::format(" and {} back (the mean of both places moved {} images)", deformed.backward_iterations,
                                        deformed.backward_moved)
                          : std::string(),
                      deformed.moved, S->num_vertices() - out.dense.unmatched, out.times.nonrigid));
    }
  };
  if (!rival) {
    finish(r, std::move(best_run), std::move(best_polished), have_polished, chosen, {});
  } else {
    // Stage 6 as the selection's last word (MatchOptions::rival_gap): the runner-up class is finished
    // too, and the lower final objective of stage 6 wins, where both dense maps are sound starts for it
    // (MatchOptions::rival_max_unmatched).
    MatchResult alt = r;
    const auto t_leader = Clock::now();
    finish(r, std::move(best_run), std::move(best_polished), have_polished, chosen, {});
    const double leader_seconds = since(t_leader);
    const double leader_energy = r.nonrigid_energy;
    const int leader_unmatched = r.dense.unmatched;
    if (!judgeable(leader_unmatched)) {
      say(fmt::format("rival: {} (the runner-up class, its key {:.2f} edges higher) not finished: the winner's dense map leaves "
                      "{:.1f} % unmatched, more than stage 6 can judge from ({:.0f} %)",
                      rival->what, rival->gap, 100.0 * leader_unmatched / S->num_vertices(), 100 * o.rival_max_unmatched));
      r.rival_skipped = true;
    } else {
      const auto t_rival = Clock::now();
      say(fmt::format("rival: {} (the runner-up class, its key {:.2f} edges higher) finished too", rival->what, rival->gap));
      alt.extremity_rigidity = rival->rigidity;
      bool judged = true;
      finish(alt, std::move(rival->run), std::move(rival->polished), true, rival->finalist, r.nonrigid_trace, &judged);
      const double rival_seconds = since(t_rival);
      const bool rival_wins = judged && !alt.nonrigid_stopped && alt.nonrigid_energy > 0 && r.nonrigid_energy > 0 &&
                              alt.nonrigid_energy < r.nonrigid_energy;
      if (!judged) {
        say(fmt::format("stage 6 does not decide: the rival's dense map leaves {:.1f} % unmatched, more than it can judge from "
                        "({:.0f} %): the winner stays",
                        100.0 * alt.dense.unmatched / S->num_vertices(), 100 * o.rival_max_unmatched));
      } else if (alt.nonrigid_stopped) {
        const std::size_t at = static_cast<std::size_t>(alt.nonrigid_iterations / std::max(1, o.nonrigid.checkpoint_every)) - 1;
        say(fmt::format("stage 6 decides: the rival stopped at iteration {}, objective {:.4g} against the selection's winner's {:.4g} "
                        "there: the winner stays",
                        alt.nonrigid_iterations, alt.nonrigid_energy, at < r.nonrigid_trace.size() ? r.nonrigid_trace[at] : r.nonrigid_energy));
      } else {
        say(fmt::format("stage 6 decides: objective {:.4g} (the selection's winner) against {:.4g} (the rival): {}",
                        r.nonrigid_energy, alt.nonrigid_energy, rival_wins ? "the rival wins" : "the winner stays"));
      }
      // The rival's own figures, taken before it may become the result.
      const double rival_energy = alt.nonrigid_energy;
      const int rival_iterations = alt.nonrigid_iterations, rival_unmatched = alt.dense.unmatched;
      const bool rival_stopped = alt.nonrigid_stopped;
      // The time of the one that lost is the rival's time; the stage times are the winner's.
      const double loser_seconds = rival_wins ? leader_seconds : rival_seconds;
      if (rival_wins) {
        for (SelectionCandidate& sc : alt.selection) sc.wins = false;
        alt.selection[rival->selection_index].wins = true;
        r = std::move(alt);
      }
      r.rival_energy = rival_energy;
      r.rival_won = rival_wins;
      r.rival_iterations = rival_iterations;
      r.rival_stopped = rival_stopped;
      r.rival_unmatched = rival_unmatched;
      r.rival_skipped = !judged;
      r.times.rival = loser_seconds;
    }
    r.rival_what = rival->what;
    r.rival_key_gap = rival->gap;
    r.leader_energy = leader_energy;
    r.leader_unmatched = leader_unmatched;
  }
  r.sparse_candidates = std::move(results);
  r.times.total = since(start);
  return r;
}

// Sample pairs from welded indices back to the input's (each welded vertex: its lowest input vertex).
// Every vertex index of the result's sample-level maps through `source` and `target` (per inner
// vertex: the outer vertex it stands for; empty: the same index).
void to_outer_indices(MatchResult& r, const std::vector<int>& source, const std::vector<int>& target) {
  auto remap = [&](SparseMap& map) {
    for (VertexMatch& m : map) {
      if (!source.empty()) m.source = source[static_cast<std::size_t>(m.source)];
      if (!target.empty()) m.target = target[static_cast<std::size_t>(m.target)];
    }
  };
  for (ScoredMap& b : r.brute) remap(b.map);
  for (ScoredMap& b : r.brute_geodesic) remap(b.map);
  remap(r.sparse.map);
  remap(r.sparse.triplet);
  for (SparseResult& x : r.sparse_candidates) {
    remap(x.map);
    remap(x.triplet);
  }
  remap(r.refined.map);
  remap(r.refined.robust);
  remap(r.dense_triplet);
  remap(r.anchors);
  remap(r.polished.map);
  remap(r.fine.map);
  for (SelectionCandidate& c : r.selection) remap(c.polished);
}

// Stage 0 (handles.h): where one shape has more handles than the other, the excess is cut off it and
// capped; the pipeline runs on the cut shape, and the result is reported in the input's indices (the
// cut shape keeps the input's vertices first; its copies and cap centres are dropped from the map
// where they are sources, and stand for their input vertex where they are targets).
MatchResult match_cut(const Mesh& source, const Mesh& target, const MatchOptions& options) {
  if (!options.cut_handles) return match_welded(source, target, options);
  const MeshInfo info_s = mesh_info(source), info_t = mesh_info(target);
  const int handles2_s = twice_genus(info_s), handles2_t = twice_genus(info_t);
  const int excess = std::abs(handles2_s - handles2_t) / 2;
  if (excess < 1) return match_welded(source, target, options, &info_s, &info_t);
  const bool source_side = handles2_s > handles2_t;
  if (excess > options.handle_max_cuts) {
    if (options.progress)
      options.progress(fmt::format("handles: {} more on {}, more than {}: not cut (glue, not a few tunnels)", excess,
                                   source_side ? options.source_name : options.target_name, options.handle_max_cuts));
    return match_welded(source, target, options, &info_s, &info_t);
  }
  const Mesh& noisy = source_side ? source : target;
  const auto t0 = Clock::now();
  // The cuts are kept when they bring the noisy shape's spectrum, which an isometry keeps, near the
  // other shape's (unit_area_eigenvalues, handles.h): then the handles were what set the two apart.
  // The test is made on the shortest loops' cuts.
  HandleCutOptions shortest = options.handle_cut;
  shortest.candidates = 1;
  HandleCutCache searched;  // the candidates' call reuses the rounds where it cuts the same shapes
  HandleCut cut = cut_handles(noisy, excess, shortest, {}, {}, &searched);
  std::vector<double> clean;  // the other shape's spectrum, once there is a cut to test
  auto distance = [&](const Mesh& m) {
    return spectral_distance(unit_area_eigenvalues(m, options.handle_spectral_eigenvalues), clean);
  };
  std::vector<double> spectral;  // the distance before and after the cuts (none without a cut)
  if (!cut.loop_lengths.empty()) {
    clean = unit_area_eigenvalues(source_side ? target : source, options.handle_spectral_eigenvalues);
    spectral = {distance(noisy), distance(cut.mesh)};
  }
  auto passes = [&](double after) {
    return options.handle_spectral_gain <= 0 ||
           (after <= options.handle_spectral_distance && after <= (1 - options.handle_spectral_gain) * spectral[0]);
  };
  const bool kept = !spectral.empty() && passes(spectral[1]);
  // Where they are kept, several candidate loops a round (HandleCutOptions::candidates), the cut whose
  // spectrum is nearest the other shape's taken each round: the shortest loop of a handle can be a
  // limb's rather than its tube's (NOTES.md section 73). The candidates' cuts replace the shortest
  // loops' when they pass the same test and end no farther. Made on the candidates alone, the test
  // passed cuts of TOPKIDS's glue that it refuses now (kid01 4.90 -> 63.1 with three candidates).
  double shortest_spectral = -1;
  if (kept && options.handle_cut.candidates > 1) {
    HandleCut chosen = cut_handles(noisy, excess, options.handle_cut, {}, distance, &searched);
    const double after = chosen.loop_lengths.size() == cut.loop_lengths.size() ? distance(chosen.mesh)
                                                                                 : std::numeric_limits<double>::infinity();
    const bool same = chosen.mesh.F.rows() == cut.mesh.F.rows() && chosen.mesh.V.rows() == cut.mesh.V.rows() &&
                      chosen.mesh.F == cut.mesh.F && chosen.mesh.V == cut.mesh.V;
    if (passes(after) && after <= spectral[1] && !same) {
      shortest_spectral = spectral[1];
      spectral[1] = after;
      cut = std::move(chosen);
    }
  }
  const double seconds = since(t0);
  if (options.progress)
    options.progress(spectral.empty()
                         ? fmt::format("handles: {} more on {}, no loop to cut ({:.2f} s)", excess,
                                       source_side ? options.source_name : options.target_name, seconds)
                         : fmt::format("handles: {} of {} cut off {} (loops of {:.1f} mean edges){}, spectral distance {:.3f} -> {:.3f}{} ({:.2f} s)",
                                       cut.loop_lengths.size(), excess, source_side ? options.source_name : options.target_name,
                                       fmt::join(cut.loop_lengths, ", "), options.handle_cut.cap ? ", capped" : "", spectral[0],
                                       spectral[1],
                                       !kept                    ? ": not kept, the shapes stay as they are"
                                       : shortest_spectral >= 0 ? fmt::format(" (the shortest loops' {:.3f})", shortest_spectral)
                                                                : std::string(),
                                       seconds));
  if (!kept) {
    MatchResult r = match_welded(source, target, options, &info_s, &info_t);
    r.handle_spectral = spectral;
    r.times.handles = seconds;
    r.times.total += seconds;
    return r;
  }
  MatchResult r = source_side ? match_welded(cut.mesh, target, options, nullptr, &info_t)
                              : match_welded(source, cut.mesh, options, &info_s, nullptr);
  if (source_side) {
    to_outer_indices(r, cut.original, {});
    r.map.resize(static_cast<std::size_t>(source.num_vertices()));
    r.dense.map.resize(static_cast<std::size_t>(source.num_vertices()));
    if (options.dense.complete) {
      // The vertices that went with a tube's mouth take the image of their nearest matched vertex.
      std::vector<int> matched, nearest;
      for (std::size_t v = 0; v < r.map.size(); ++v)
        if (r.map[v] >= 0) matched.push_back(static_cast<int>(v));
      dijkstra_from_set(build_edge_graph(source), matched, &nearest);
      for (std::size_t v = 0; v < r.map.size(); ++v)
        if (r.map[v] < 0 && nearest[v] >= 0) r.map[v] = r.map[static_cast<std::size_t>(nearest[v])];
    }
  } else {
    to_outer_indices(r, {}, cut.original);
    for (std::vector<int>* map : {&r.map, &r.dense.map})
      for (int& t : *map)
        if (t >= 0) t = cut.original[static_cast<std::size_t>(t)];
  }
  r.dense.unmatched = static_cast<int>(std::count(r.map.begin(), r.map.end(), -1));
  r.source_vertices = source.num_vertices();
  r.target_vertices = target.num_vertices();
  r.handles_side = source_side ? 1 : -1;
  r.handle_loops = cut.loop_lengths;
  r.handle_spectral = spectral;
  r.handle_shortest_spectral = shortest_spectral;
  r.times.handles = seconds;
  r.times.total += seconds;
  return r;
}
}  // namespace

MatchResult match(const Mesh& source, const Mesh& target, const MatchOptions& options) {
  // Seams (one position, several vertex indices) would be cuts for every geodesic: matched welded,
  // reported in the input's indices. Without coincident vertices the meshes are used as they are.
  const WeldedMesh ws = weld_coincident(source), wt = weld_coincident(target);
  if (ws.merged == 0 && wt.merged == 0) return match_cut(source, target, options);
  for (const auto& [in, welded, name] : {std::tie(source, ws, options.source_name), std::tie(target, wt, options.target_name)})
    if (in.num_faces() > 0 && welded.mesh.num_faces() == 0)
      throw InvalidInputError(fmt::format("{}: no faces left once its coincident vertices are joined ({} vertices became {})",
                                          name, in.num_vertices(), welded.mesh.num_vertices()));
  if (options.progress)
    options.progress(fmt::format("welded coincident vertices: {} of {} in {}, {} of {} in {}", ws.merged,
                                 source.num_vertices(), options.source_name, wt.merged, target.num_vertices(),
                                 options.target_name));
  MatchResult r = match_cut(ws.mesh, wt.mesh, options);
  to_outer_indices(r, ws.representative, wt.representative);
  // Every input vertex takes its welded vertex's image (a seam's copies map alike).
  auto to_input = [&](const std::vector<int>& welded) {
    std::vector<int> map(static_cast<std::size_t>(source.num_vertices()), -1);
    for (std::size_t v = 0; v < map.size(); ++v) {
      const int t = welded[static_cast<std::size_t>(ws.to_welded[v])];
      map[v] = t < 0 ? -1 : wt.representative[static_cast<std::size_t>(t)];
    }
    return map;
  };
  r.map = to_input(r.map);
  r.dense.map = to_input(r.dense.map);
  // no_candidate and inconsistent stay counts of welded vertices
  r.dense.unmatched = static_cast<int>(std::count(r.map.begin(), r.map.end(), -1));
  r.source_vertices = source.num_vertices();
  r.target_vertices = target.num_vertices();
  r.welded_source = ws.merged;
  r.welded_target = wt.merged;
  return r;
}

namespace {
nlohmann::json pairs_json(const SparseMap& map) {
  nlohmann::json a = nlohmann::json::array();
  for (const VertexMatch& m : map) a.push_back({m.source, m.target});
  return a;
}
// JSON has no infinity or NaN: a distortion that is not finite (D_iso of a candidate the filters left
// with no pairs is +inf, so that it never wins) is written as an explicit null.
nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json match_report(const MatchResult& r, const MatchOptions& o) {
  nlohmann::json j;
  j["parameters"] = {
      {"N", o.shape.num_samples},
      {"E", o.shape.spectrum.num_eigenpairs},
      {"M", o.brute.num_extremities},
      {"c", o.brute.keep},
      {"spare_extremities", r.spare_extremities},
      {"brute_score", !r.brute_geodesic.empty() ? "reodesics and geodesics"
                      : !o.reodesics || o.brute_score == MatchOptions::BruteScore::Geodesic ? "geodesics"
                                                                                            : "reodesics"},
      {"sparse_ranking", r.sparse_rankings > 1 ? "reodesics and geodesics"
                         : o.sparse_ranking == MatchOptions::SparseRanking::Reodesic ? "reodesics"
                                                                                    : "geodesics"},
      {"extremity_rule", extremity_rule_name(r.extremity_rule)},
      {"extremity_persistence", o.shape.extremity_persistence},
      {"extremity_tip_radius", o.shape.extremity_tip_radius},
      {"U", o.sparse.path_vertices},
      {"heat_times", r.heat_times},
      {"rho", o.sparse.filter.rho},
      {"ratio_slack_edges", o.sparse.filter.ratio_slack_edges},
      {"hks_tolerance", o.sparse.filter.hks_tolerance},
      {"reodesic_filter", r.ratio_filter},
      {"pinhole_edges", o.pinhole_edges},
      {"pinholes", r.pinholes},
      {"spurs", r.spurs},
      {"hks_filter", o.sparse.filter.hks_filter},
      {"reodesics", o.reodesics},
      {"refinement", o.refine.enabled},
      {"refine_rounds", o.refine.rounds},
      {"flip_alleviation", o.symmetry.enabled},
      {"orientation_threshold", r.orientation_threshold},
      {"fold_guard", o.fold_guard},
      {"trusted_twins", r.trusted_twins},
      {"rigidity_weight", o.rigidity_weight},
      {"rigidity_class_radii", r.rigidity_class_radii},
      {"rigidity_snap_radius", o.rigidity.snap_radius},
      {"rigidity_snap_share", o.rigidity.snap_share},
      {"class_orientation_weight", o.class_orientation_weight},
      {"rival_gap", o.rival_gap},
      {"rival_flip_radii", o.rival_flip_radii},
      {"rival_max_unmatched", o.rival_max_unmatched},
      {"rival_stop_margin", o.nonrigid.stop_margin},
      {"rival_stop_from", o.nonrigid.stop_from},
      {"mirror_folds", o.mirror_folds},
      {"mirror_fold_rounds", o.mirror_fold_rounds},
      {"apart_radii", o.polish.apart_radii},
      {"nonrigid", o.nonrigid.enabled},
      {"nonrigid_iterations", o.nonrigid.iterations},
      {"nonrigid_weight", o.nonrigid.data_weight},
      {"nonrigid_start", o.nonrigid.start == NonrigidStart::Both ? "both" : o.nonrigid.start == NonrigidStart::Map ? "map" : "rigid"},
      {"nonrigid_robust", o.nonrigid.robust_strain},
      {"nonrigid_reverse", o.nonrigid.reverse_weight},
      {"nonrigid_reverse_reach", o.nonrigid.reverse_reach_edges},
      {"nonrigid_backward", o.nonrigid.backward_iterations},
      {"nonrigid_backward_reach", o.nonrigid.backward_reach_edges},
      {"nonrigid_rounds", o.nonrigid.backward_rounds},
      {"nonrigid_robust_under_noise", o.nonrigid_robust_strain_under_noise},
      {"hks_prior", o.hks_prior},
      {"hks_prior_under_noise", o.hks_prior_under_noise},
      {"hks_prior_on", r.hks_prior_on},
      {"hks_sweeps", o.hks_sweeps},
      {"fine_anchors", o.fine_anchors},
      {"fine_sweeps", o.fine_sweeps},
      {"fine_radius", o.fine_radius},
      {"fine_weight_radii", o.fine_weight_radii},
      {"fine_under_noise", o.fine_under_noise},
      {"fine_alternate", o.fine_alternate},
      {"fine_refine_anchors", o.fine_refine_anchors},
      {"fine_hks_prior", o.fine_hks_prior},
      {"dense_hks_prior", o.dense_hks_prior},
      {"shortcuts_under_noise", o.shortcuts_under_noise},
      {"shortcut_cap_radii", o.shortcut_cap_radii},
      {"shortcut_sweeps", o.shortcut_sweeps},
      {"shortcuts_on", r.shortcut_side > 0 ? "source" : r.shortcut_side < 0 ? "target" : "none"},
      {"consistency_filter", o.dense.consistency_filter},
      {"zeta_fraction", o.dense.zeta_fraction},
      {"complete", o.dense.complete},
  };
  nlohmann::json brute = nlohmann::json::array();
  for (const ScoredMap& b : r.brute) brute.push_back({{"pairs", pairs_json(b.map)}, {"D_iso", number_or_null(b.distortion)}});
  j["brute_force"] = brute;
  if (!r.brute_geodesic.empty()) {
    nlohmann::json geodesic = nlohmann::json::array();
    for (const ScoredMap& b : r.brute_geodesic)
      geodesic.push_back({{"pairs", pairs_json(b.map)}, {"D_iso", number_or_null(b.distortion)}});
    j["brute_force_geodesic"] = geodesic;
  }
  j["initialisations"] = r.candidate_labels;
  j["winner_initialisation"] = r.winner_candidate;
  {
    std::vector<std::string> ranked_by;
    if (r.winner_rankings & 1u) ranked_by.emplace_back("geodesics");
    if (r.winner_rankings & 2u) ranked_by.emplace_back("reodesics");
    j["winner_ranked_by"] = ranked_by;
  }
  nlohmann::json votes = nlohmann::json::array();
  for (const VertexMatch& m : r.sparse.map) votes.push_back(m.vote);
  j["sparse"] = {{"pairs", pairs_json(r.sparse.map)},
                 {"votes", votes},
                 {"D_iso", number_or_null(r.sparse.distortion)},
                 {"triplet", pairs_json(r.sparse.triplet)}};
  nlohmann::json candidates = nlohmann::json::array();
  for (std::size_t k = 0; k < r.sparse_candidates.size(); ++k)
    candidates.push_back({{"initialisation", r.sparse_candidate_init[k]},
                          {"triplet", pairs_json(r.sparse_candidates[k].triplet)},
                          {"pairs", pairs_json(r.sparse_candidates[k].map)},
                          {"D_iso", number_or_null(r.sparse_candidates[k].distortion)},
                          {"D_iso_refined", number_or_null(r.sparse_candidates[k].refined_distortion)},
                          {"D_iso_geodesic", number_or_null(r.sparse_candidates[k].geodesic_distortion)}});
  j["sparse_candidates"] = candidates;
  nlohmann::json selection = nlohmann::json::array();
  for (const SelectionCandidate& c : r.selection)
    selection.push_back({{"candidate", c.what},
                         {"finalist", c.finalist},
                         {"sparse_candidate", c.sparse_candidate},
                         {"orientation_agreement", number_or_null(c.orientation)},
                         {"keeps_orientation", c.passes},
                         {"polished_distortion_edges", number_or_null(c.distortion)},
                         {"extremity_rigidity_edges", number_or_null(c.rigidity)},
                         {"rigidity_class", c.rigidity_class},
                         {"class_key_edges", number_or_null(c.class_key)},
                         {"wins", c.wins},
                         {"polished", pairs_json(c.polished)}});
  j["selection"] = selection;
  j["refined"] = {{"pairs", pairs_json(r.refined.map)},
                  {"D_iso", number_or_null(r.refined_distortion)},
                  {"trimmed", r.refined.trimmed},
                  {"recovered", r.refined.recovered},
                  {"confident", r.refined.confident}};
  j["robust"] = {{"pairs", pairs_json(r.refined.robust)}};
  j["polished"] = {{"pairs", pairs_json(r.polished.map)},
                   {"distortion", number_or_null(r.polished.distortion)},
                   {"residual", r.polished.residual},
                   {"sweeps", r.polished.sweeps},
                   {"moved_last_sweep", r.polished.moved_last},
                   {"folds_before_guard", r.folds},
                   {"mirror_folds_undone", r.mirror_folds},
                   {"geodesic_rows", r.polish_rows}};
  j["fine_anchors"] = {{"pairs", pairs_json(r.fine.map)},
                       {"distortion", number_or_null(r.fine.distortion)},
                       {"sweeps", r.fine.sweeps},
                       {"moved_last_sweep", r.fine.moved_last}};
  j["dense_triplet"] = pairs_json(r.dense_triplet);
  j["anchors"] = {{"count", r.anchors.size()}};
  j["dense"] = {{"source_vertices", r.source_vertices},
                {"target_vertices", r.target_vertices},
                {"welded_source_vertices", r.welded_source},
                {"welded_target_vertices", r.welded_target},
                {"unmatched", r.dense.unmatched},
                {"no_candidate", r.dense.no_candidate},
                {"inconsistent", r.dense.inconsistent},
                {"mean_candidates", r.dense.mean_candidates},
                {"shortcut_anchor_pairs", r.dense.shortcut_pairs},
                {"shortcut_vertices", r.dense.shortcut_vertices},
                {"orientation_agreement", r.orientation},
                {"orientation_agreement_before_polish", r.orientation_before_polish},
                {"reflected_twin", r.twin},
                {"trusted_twin", r.trusted_twin},
                {"extremity_rigidity", r.extremity_rigidity},
                {"nonrigid_moved", r.nonrigid_moved},
                {"nonrigid_start", r.nonrigid_start},
                {"nonrigid_energy", r.nonrigid_energy},
                {"nonrigid_other_energy", r.nonrigid_other_energy},
                {"nonrigid_iterations", r.nonrigid_iterations},
                {"nonrigid_other_iterations", r.nonrigid_other_iterations},
                {"nonrigid_backward_iterations", r.nonrigid_backward_iterations},
                {"nonrigid_backward_energy", r.nonrigid_backward_energy},
                {"nonrigid_backward_moved", r.nonrigid_backward_moved}};
  j["rival"] = r.rival_what.empty() ? nlohmann::json(nullptr)
                                    : nlohmann::json{{"what", r.rival_what},
                                                     {"key_gap_edges", r.rival_key_gap},
                                                     {"nonrigid_energy", r.rival_energy},
                                                     {"leader_nonrigid_energy", r.leader_energy},
                                                     {"nonrigid_iterations", r.rival_iterations},
                                                     {"stopped_early", r.rival_stopped},
                                                     {"unmatched", r.rival_unmatched},
                                                     {"leader_unmatched", r.leader_unmatched},
                                                     {"judged", !r.rival_skipped},
                                                     {"won", r.rival_won}};
  j["handles"] = {{"cut_side", r.handles_side > 0 ? "source" : r.handles_side < 0 ? "target" : "none"},
                  {"loop_lengths_edges", r.handle_loops},
                  {"spectral_distance", r.handle_spectral},
                  {"spectral_distance_shortest_loops", r.handle_shortest_spectral}};
  j["times"] = {{"handles", r.times.handles}, {"laplacian", r.times.laplacian}, {"eigen", r.times.eigen},   {"sampling", r.times.sampling},
                {"brute_force", r.times.brute},   {"sparse", r.times.sparse}, {"refine", r.times.refine},
                {"selection", r.times.selection}, {"fine_anchors", r.times.fine}, {"dense", r.times.dense}, {"nonrigid", r.times.nonrigid},
                {"rival", r.times.rival}, {"total", r.times.total}};
  return j;
}

}  // namespace reodesic
