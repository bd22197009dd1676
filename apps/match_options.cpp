#include "match_options.h"

namespace reodesic::cli {

void add_match_options(CLI::App& app, MatchOptions& o, MatchFlags& f) {
  app.add_option("-N,--samples", o.shape.num_samples, "farthest-point samples per shape (paper: 50)")->capture_default_str()->check(CLI::Range(5, 2000));
  app.add_option("-M,--extremities", o.brute.num_extremities, "extremities in the brute-force map (paper: 5; 7 for many extremities)")->capture_default_str()->check(CLI::Range(3, 9));
  app.add_option("--spare-extremities", o.spare_count, "with --spare-when: extremities also matched into the first M + K samples of the other shape")->capture_default_str()->check(CLI::Range(0, 4));
  app.add_option("--spare-when", o.spare_extremities, "when to use the spare extremities: never (the paper), topology (the Euler characteristics differ), always")
      ->capture_default_str()
      ->transform(CLI::CheckedTransformer(std::map<std::string, SpareExtremities>{{"never", SpareExtremities::Never}, {"topology", SpareExtremities::WhenTopologyDiffers}, {"always", SpareExtremities::Always}}, CLI::ignore_case));
  app.add_option("--extremity-rule", o.extremities, "how the extremities are picked: farthest (the paper: the first M farthest-point samples), agd (local maxima of AGD), topology (agd when the Euler characteristics differ, else farthest), snapped (farthest, each moved to the nearest AGD maximum), auto (snapped where both shapes have at least --snap-per-sample vertices per sample, else topology)")
      ->capture_default_str()
      ->transform(CLI::CheckedTransformer(std::map<std::string, ExtremityChoice>{{"farthest", ExtremityChoice::Farthest}, {"agd", ExtremityChoice::AgdMaxima}, {"topology", ExtremityChoice::AgdWhenTopologyDiffers}, {"snapped", ExtremityChoice::Snapped}, {"auto", ExtremityChoice::Auto}}, CLI::ignore_case));
  app.add_option("--extremity-tip-radius", o.shape.extremity_tip_radius, "where the extremities are AGD maxima: pass over a maximum with a handle through its geodesic ball of this many sampling radii (the middle of a tunnel's tube, not a tip); 0: off")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--extremity-persistence", o.shape.extremity_persistence, "where the extremities are AGD maxima: the most persistent ones (how far AGD falls before a maximum's region meets a higher one), not the largest")->capture_default_str();
  app.add_option("--snap-per-sample", o.snap_vertices_per_sample, "with --extremity-rule auto: vertices per sample from which the extremities snap to AGD maxima (0 = never)")->capture_default_str()->check(CLI::Range(0, 100000000));
  app.add_option("--spare-noisy-side", o.spare_noisy_side_only, "with --spare-when topology: spares from the shape of lower Euler characteristic only")->capture_default_str();
  app.add_option("-U,--path-vertices", o.sparse.path_vertices, "vertices per augmented path (paper: 10)")->capture_default_str()->check(CLI::Range(2, 100));
  app.add_option("-E,--eigenpairs", o.shape.spectrum.num_eigenpairs, "Laplacian eigenpairs for heat kernels (paper: 15)")->capture_default_str()->check(CLI::Range(2, 500));
  app.add_option("-c,--initialisations", o.brute.keep, "brute-force maps tried as initialisations (paper: 12)")->capture_default_str()->check(CLI::Range(1, 5040));
  app.add_option("--heat-times", o.heat.times, "explicit heat times on the unit-area shapes (default: five log-spaced small times)");
  app.add_option("--heat-fraction", o.heat.fraction, "default heat times span this lower fraction of [4ln10/l_E, 4ln10/l_1] (log scale)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--rho", o.sparse.filter.rho, "reodesic-ratio filter threshold, Eq. (11) (paper: 0.95)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--dense-rho", o.dense.filter.rho, "reodesic-ratio threshold of the dense stage (the paper: 0.95, as --rho)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--ratio-slack", o.sparse.filter.ratio_slack_edges, "absolute slack of the ratio filter, in mean edge lengths")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--dense-ratio-slack", f.dense_ratio_slack, "absolute slack of the dense stage's ratio filter, in mean edge lengths (default: as --ratio-slack)")->check(CLI::Range(0.0, 1e6));
  app.add_option("--hks-tolerance", o.sparse.filter.hks_tolerance, "HKS filter: skip when descriptors differ by more (paper: 0.1)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--dense-hks-tolerance", o.dense.filter.hks_tolerance, "HKS filter of the dense stage (paper: 0.1, as --hks-tolerance)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--polish-sweeps", o.polish.max_sweeps, "most sweeps of the sample polishing (not in the paper)")->capture_default_str()->check(CLI::Range(0, 1000));
  app.add_option("--polish-weight", o.polish.weight_power, "polishing: weight (sigma / (d + sigma))^p towards near samples")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--hks-prior", o.hks_prior, "stage 5f: polish the winner's samples again with an HKS prior of this weight, in target sampling radii per 0.1 of HKS disagreement (0 = off; not in the paper)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--hks-prior-under-noise", o.hks_prior_under_noise, "with --hks-prior: also where the two shapes are not homeomorphic (tunnels, glued contacts change the HKS around them)")->capture_default_str();
  app.add_option("--dense-hks-prior", o.dense_hks_prior, "the same HKS prior in the dense map's local refinement, where stage 5f runs (0 = off; not in the paper)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--fine-anchors", o.fine_anchors, "stage 5g: continue the samples by farthest points up to this many, polish them all together, and refine the dense map against the nearest of them (0 = off; not in the paper)")->capture_default_str()->check(CLI::Range(0, 5000));
  app.add_option("--fine-sweeps", o.fine_sweeps, "with --fine-anchors: most sweeps of their polishing")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--fine-radius", o.fine_radius, "with --fine-anchors: their polishing's ball, in target sampling radii")->capture_default_str()->check(CLI::Range(0.1, 10.0));
  app.add_option("--fine-weight-radii", o.fine_weight_radii, "with --fine-anchors: sigma of their polishing's pair weights, in source sampling radii")->capture_default_str()->check(CLI::Range(0.01, 100.0));
  app.add_option("--fine-refine-anchors", o.fine_refine_anchors, "with --fine-anchors: the dense refinement's nearest fine anchors per vertex")->capture_default_str()->check(CLI::Range(3, 1000));
  app.add_option("--nonrigid", o.nonrigid.enabled, "stage 6: refine the dense map by deforming the source onto the target as rigidly as possible (ARAP, non-rigid ICP), each matched vertex then taking the target vertex nearest its deformed place (not in the paper)")->capture_default_str();
  app.add_option("--nonrigid-iterations", o.nonrigid.iterations, "with --nonrigid: iterations of the deformation (one ARAP step and one correspondence update each)")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--nonrigid-weight", o.nonrigid.data_weight, "with --nonrigid: each vertex's pull to its image, relative to its ARAP edge weights")->capture_default_str()->check(CLI::Range(1e-6, 1e6));
  app.add_option("--nonrigid-initial-weight", o.nonrigid.initial_data_weight, "with --nonrigid: the pull's weight at the start, falling geometrically to --nonrigid-weight over --nonrigid-levels parts of the iterations (0: constant)")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--nonrigid-levels", o.nonrigid.levels, "with --nonrigid-initial-weight: how many parts")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--nonrigid-start", o.nonrigid.start, "with --nonrigid: where the deformation starts: rigid (the source rigidly aligned to the map), map (the matched vertices at their images) or both (the lower final objective wins)")
      ->capture_default_str()
      ->transform(CLI::CheckedTransformer(std::map<std::string, NonrigidStart>{{"rigid", NonrigidStart::Rigid}, {"map", NonrigidStart::Map}, {"both", NonrigidStart::Both}}, CLI::ignore_case));
  app.add_option("--nonrigid-robust-under-noise", o.nonrigid_robust_strain_under_noise, "with --nonrigid, where the Euler characteristics differ: each source edge's weight falls with its strain as 1 / (1 + (strain / this)^2), so that a tunnel's tube may stretch (0 = off)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--nonrigid-robust", o.nonrigid.robust_strain, "with --nonrigid: the same on every pair (0 = only under noise, as above)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--cut-handles", o.cut_handles, "stage 0: where one shape has more handles (tunnels, glued contacts) than the other, cut the excess off it along short non-separating loops and cap the cuts before matching (not in the paper)")->capture_default_str();
  app.add_option("--handle-spectral-gain", o.handle_spectral_gain, "with --cut-handles: keep the cuts only if they bring the two shapes' first Laplacian eigenvalues at least this share nearer (0 = always keep them)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--handle-spectral-distance", o.handle_spectral_distance, "with --cut-handles: keep the cuts only if they also bring that spectral distance (the mean |log ratio| of the first 10 eigenvalues at unit area) to at most this")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--handle-max-cuts", o.handle_max_cuts, "with --cut-handles: with more handles than this to cut, the stage does not run")->capture_default_str()->check(CLI::Range(0, 100000));
  app.add_option("--handle-candidates", o.handle_cut.candidates, "with --cut-handles, where the shortest loops' cuts pass the spectral test: loops tried each round (the shortest and the next shortest elsewhere), each cut, and the cut whose spectrum is nearest the other shape's taken, if it passes the test too and ends no farther (1: the shortest loop alone)")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--handle-basepoints", o.handle_cut.basepoints, "with --cut-handles: farthest-point base points of the loop search")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--nonrigid-reverse", o.nonrigid.reverse_weight, "with --nonrigid: a two-sided data term: each target vertex also pulls its nearest deformed source vertex, with this weight against the source vertex's own image (0 = one-sided)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--nonrigid-reverse-reach", o.nonrigid.reverse_reach_edges, "with --nonrigid-reverse: farthest deformed source vertex a target vertex pulls, in target mean edge lengths")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--nonrigid-backward", o.nonrigid.backward_iterations, "with --nonrigid: stage 6 both ways: iterations of a second run deforming the target onto the source from the first run's inverse; each matched vertex then takes the target vertex nearest the mean of the two runs' places (0 = one way)")->capture_default_str()->check(CLI::Range(0, 100000));
  app.add_option("--nonrigid-backward-reach", o.nonrigid.backward_reach_edges, "with --nonrigid-backward: a source vertex farther than this from every deformed target vertex (source mean edge lengths) keeps the first run's place alone")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--nonrigid-rounds", o.nonrigid.backward_rounds, "with --nonrigid-backward: rounds of both ways, each after the first forward again from the last round's map and both ways on that (measured on six SCAPE pairs only; 1 = one round)")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--nonrigid-normal", o.nonrigid.normal_min, "with --nonrigid: least cosine between a deformed vertex's normal and its image's")->capture_default_str()->check(CLI::Range(-1.0, 1.0));
  app.add_option("--nonrigid-reach", o.nonrigid.max_distance_edges, "with --nonrigid: farthest image from a deformed vertex, in target mean edge lengths")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--fine-hks-prior", o.fine_hks_prior, "with --fine-anchors: the HKS prior of their polishing, where stage 5f runs (0 = none)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--fine-alternate", o.fine_alternate, "with --fine-anchors: their polishing moves the even and the odd points in turn")->capture_default_str();
  app.add_option("--fine-under-noise", o.fine_under_noise, "with --fine-anchors: also where the two shapes are not homeomorphic (tunnels, glued contacts, holes)")->capture_default_str();
  app.add_option("--hks-sweeps", o.hks_sweeps, "with --hks-prior: most sweeps of that polishing")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--polish-radius", o.polish.local_radius, "polishing: sweeps after the first search this many sampling radii around each image")->capture_default_str()->check(CLI::Range(0.0, 1e9));
  app.add_option("--dense-weight", o.dense.anchor_weight_power, "dense map: weight (sigma / (d + sigma))^p towards near anchors")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--refine-rounds", o.refine.rounds, "trim/recover/refine rounds")->capture_default_str()->check(CLI::Range(0, 100));
  app.add_option("--zeta", o.dense.zeta_fraction, "zeta as a fraction of the largest geodesic distance (paper: 0.1)")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_option("--select-refined", o.select_refined, "best sparse maps refined before the final choice by refined D_iso (1 = paper)")->capture_default_str()->check(CLI::Range(1, 10000));
  app.add_option("--sparse-ranking", o.sparse_ranking, "rank the sparse maps for the finalists' places by D_iso with reodesics (the paper's), plain geodesics, both (each its own places), or both where the Euler characteristics differ (topology; both is the default)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, MatchOptions::SparseRanking>{{"reodesics", MatchOptions::SparseRanking::Reodesic}, {"geodesics", MatchOptions::SparseRanking::Geodesic}, {"both", MatchOptions::SparseRanking::Both}, {"topology", MatchOptions::SparseRanking::BothWhenTopologyDiffers}}, CLI::ignore_case));
  app.add_option("--reodesic-places", o.reodesic_ranking_places, "with both rankings: finalists' places of the reodesic ranking, per brute-force scoring")->capture_default_str()->check(CLI::Range(1, 10000));
  app.add_option("--brute-score", o.brute_score, "brute force scored by D_iso with: reodesics (the paper), geodesics, both (the c best of each, each with its own finalists), topology (both where the Euler characteristics differ, else reodesics)")
      ->capture_default_str()
      ->transform(CLI::CheckedTransformer(std::map<std::string, MatchOptions::BruteScore>{{"reodesics", MatchOptions::BruteScore::Reodesic}, {"geodesics", MatchOptions::BruteScore::Geodesic}, {"both", MatchOptions::BruteScore::Both}, {"topology", MatchOptions::BruteScore::BothWhenTopologyDiffers}}, CLI::ignore_case));
  app.add_option("--order-refined", o.order_finalists_by_refined_distortion, "order the refined finalists by refined D_iso (false: keep the sparse ranking)")->capture_default_str();
  app.add_option("--diverse-finalists", o.diverse_finalists, "refined finalists from different initialisations (the best sparse map of each)")->capture_default_str();
  app.add_option("--finalist-orientation", o.finalist_min_orientation, "sparse maps with a lower orientation agreement (mirror images) become finalists only if too few others are left (0: no screen)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--min-sparse", o.min_sparse_matches, "matches a sparse map needs to compete in the D_iso selection")->capture_default_str();
  app.add_option("--orientation-tries", o.orientation_tries, "refined finalists taken to the flip check and the polished selection, per brute-force scoring and sparse ranking")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--select-polished", o.select_polished, "polish every finalist (and its reflected twin) and keep the lowest polished distortion that keeps the orientation")->capture_default_str();
  app.add_option("--select-sweeps", o.select_sweeps, "with --select-polished: polishing sweeps per candidate")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--rigidity-weight", o.rigidity_weight, "with --select-polished: rank the candidates by polished distortion plus this weight times the extremities' rigidity residual (0: off)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--rigidity-class-radii", o.rigidity_class_radii, "with --rigidity-weight: the rigidity ranks classes of candidates whose extremities' images lie within this many sampling radii of their class founder's, and the lowest distortion (with --class-orientation-weight) wins within a class (0: every candidate its own class)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--class-orientation-weight", o.class_orientation_weight, "within the winning class of the selection, the lowest polished distortion plus this weight x (1 - orientation agreement) wins, in mean edges (0: the lowest distortion)")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  app.add_option("--rigidity-class-radii-under-noise", o.rigidity_class_radii_under_noise, "--rigidity-class-radii where the Euler characteristics or the boundary loops differ")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--rival-gap", o.rival_gap, "with --nonrigid: where the selection's runner-up class has a key within this many mean edges of the winner's, finish it too and keep the lower final objective of stage 6 (0: off)")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  app.add_option("--rival-flip-radii", o.rival_flip_radii, "with --rival-gap: a runner-up that only swaps symmetric extremities of the winner (each within this many sampling radii of its partner's image) is left to the selection's key")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  app.add_option("--nonrigid-fill-start", o.nonrigid.fill_start, "with --nonrigid: both starts from a complete map, each unmatched vertex taking, for the start only, the image of its nearest matched vertex: the rigid alignment is fitted to it, the vertex starts shifted as far as that vertex and is first pulled to the target vertex nearest there (the map keeps it unmatched)")->capture_default_str();
  app.add_option("--nonrigid-fill-copied-edges", o.nonrigid.fill_copied_edges, "with --nonrigid-fill-start: a filled-in vertex within this many source mean edges of the matched vertex it took its image from is first pulled to that copied image, one farther out from its shifted place (0: all from their shifted places)")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--rival-max-unmatched", o.rival_max_unmatched, "with --rival-gap: stage 6 judges only between dense maps that each leave at most this share of the source unmatched (else the winner stays)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--rival-stop-margin", o.nonrigid.stop_margin, "with --rival-gap: the rival's stage 6 stops once its objective lies more than this share above the winner's at the same iteration (0: it always runs to the end)")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  app.add_option("--rival-stop-from", o.nonrigid.stop_from, "with --rival-stop-margin: the first iteration at which the rival may stop")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--rigidity-snap-radius", o.rigidity.snap_radius, "with --rigidity-weight: also place each extremity's tip at the target's AGD maximum nearest its image, when one lies within this many sampling radii (0: at the image alone)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--rigidity-snap-share", o.rigidity.snap_share, "with --rigidity-snap-radius: how much of the snap's gain in fit counts (1: the better of the two fits)")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--shortcuts-under-noise", o.shortcuts_under_noise, "where the Euler characteristics differ and one shape has more handles (tunnels, glued contacts): polish the winner's samples again counting only the side of each distance difference the noise cannot cause, and let each vertex of the dense map ignore the anchors the noise shortened from it (not in the paper)")->capture_default_str();
  app.add_option("--shortcut-sweeps", o.shortcut_sweeps, "with --shortcuts-under-noise: most sweeps of that polishing")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--shortcut-cap", o.shortcut_cap_radii, "with --shortcuts-under-noise: the cap, in target sampling radii, on a pair whose distance on the noisy shape is the shorter (0: such pairs cost nothing)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--sided-distortion-under-noise", o.sided_distortion_under_noise, "where the Euler characteristics differ, rank the candidates by the side of the polished distortion that shortcuts cannot reach (distances on the shape with more handles longer than on the other)")->capture_default_str();
  app.add_option("--reflected-twins", o.reflected_twins, "with --select-polished: also rebuild each finalist from its triplet on the trusted side (chirality)")->capture_default_str();
  app.add_option("--fold-guard", o.fold_guard, "polish the winner's samples again where two far-apart samples share an image and the HKS names the one that must leave")->capture_default_str();
  app.add_option("--mirror-folds", o.mirror_folds, "where two far-apart samples still share an image and the HKS cannot tell which is wrong, send each away in turn, polish again and keep the lower objective")->capture_default_str();
  app.add_option("--apart-radii", o.polish.apart_radii, "undoing a mirror fold: how far (target sampling radii) the leaving image must keep from the other")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--mirror-source-radii", o.polish.mirror_source_radii, "mirror folds: how far apart (source sampling radii) two samples on one image must be")->capture_default_str()->check(CLI::Range(0.01, 100.0));
  app.add_option("--mirror-fold-rounds", o.mirror_fold_rounds, "mirror folds undone at most, one after another")->capture_default_str()->check(CLI::Range(0, 50));
  app.add_option("--twin-chirality", o.twin_chirality_min, "chirality magnitude a seed of a reflected twin needs")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--trusted-twins", o.trusted_twins, "a finalist whose reflected twin still reverses the orientation also gets a twin rebuilt from three of its own robust matches: never, homeomorphic (pairs of the same topology; the default) or always")
      ->transform(CLI::CheckedTransformer(std::map<std::string, MatchOptions::TrustedTwins>{{"never", MatchOptions::TrustedTwins::Never}, {"homeomorphic", MatchOptions::TrustedTwins::WhenHomeomorphic}, {"always", MatchOptions::TrustedTwins::Always}}, CLI::ignore_case));
  app.add_option("--orientation-threshold", o.orientation_threshold, "flip check: share of sample triangles whose winding must agree")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--orientation-threshold-under-noise", o.orientation_threshold_under_noise, "the same where the Euler characteristics or the boundary loops differ")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_flag("--no-refine", f.no_refine, "ablation: no trim/recover/refine (Section 4.6.2)");
  app.add_flag("--no-flip", f.no_flip, "ablation: no symmetric-flip alleviation (Section 4.9) and no orientation check");
  app.add_flag("--no-reodesic-filter", f.no_reodesic_filter, "ablation: no reodesic-ratio filter (Eq. 11)");
  app.add_option("--pinhole-edges", o.pinhole_edges, "holes whose boundary is at most this many mean edges long count as closed when the topologies are compared (0: every hole counts)")->capture_default_str()->check(CLI::Range(0.0, 1e6));
  app.add_option("--ratio-filter-under-noise", o.ratio_filter_under_noise, "keep the ratio filter (Eq. 11) when the Euler characteristics or the boundary loops differ (the paper; off by default there, on elsewhere)")->capture_default_str();
  app.add_flag("--no-hks-filter", f.no_hks_filter, "ablation: no HKS descriptor filter (Section 4.8)");
  app.add_flag("--no-polish", f.no_polish, "no polishing of the samples before the dense map (the paper has none)");
  app.add_flag("--no-consistency", f.no_consistency, "ablation: no consistency filter in the dense map (Section 4.8)");
  app.add_flag("--plain-geodesics", f.plain_geodesics, "ablation: plain geodesics and geodesic vectors instead of reodesics and heat vectors");
  app.add_flag("--dense-heat", f.dense_heat, "dense map by heat vectors to the anchors (L_inf), the paper's Section 4.7");
  app.add_flag("--dense-geodesic-vectors", f.dense_geodesic, "dense map by unit geodesic vectors to the anchors (L_inf)");
  app.add_option("--unfiltered-back-match", o.dense.unfiltered_back_match, "consistency filter: a target vertex that the filters leave without source candidates goes back to its nearest source vertex in anchor-distance space (false: it fails the test)")->capture_default_str();
  app.add_option("--widen-rounds", o.dense.widen_rounds, "dense candidates: where the filters leave none of the nearest neighbours, ask for 4x as many, up to this many times")->capture_default_str()->check(CLI::Range(0, 8));
  app.add_option("--neighbours", o.dense.neighbours, "dense candidates: nearest neighbours in anchor-distance space")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--dense-refine-anchors", o.dense.refine_anchors, "dense map: nearest anchors of the local refinement (0 = off; not in the paper)")->capture_default_str()->check(CLI::Range(0, 100000));
  app.add_option("--dense-refine-radius", o.dense.refine_radius, "dense map: local refinement within this many target sampling radii (and at most 12 mean edge lengths)")->capture_default_str()->check(CLI::Range(0.0, 100.0));
  app.add_option("--trim-keep", o.dense.trim_keep, "share of anchors kept in the trimmed mean of the dense distances")->capture_default_str()->check(CLI::Range(0.01, 1.0));
  app.add_flag("--complete", f.complete, "match every source vertex (no -1 in the map)");
  app.add_option("--threads", f.threads, "worker threads (0 = all cores); the map does not depend on it")->capture_default_str()->check(CLI::Range(0, 1024));
}

void apply_flags(MatchOptions& o, const MatchFlags& f) {
  o.refine.enabled = !f.no_refine;
  o.symmetry.enabled = !f.no_flip;
  o.orientation_check = !f.no_flip;  // flip alleviation off: neither flipped initialisations nor the check
  o.sparse.filter.reodesic_filter = !f.no_reodesic_filter;
  o.sparse.filter.hks_filter = !f.no_hks_filter;
  // The same skips in the dense stage (Section 4.8), with its own ratio band.
  o.dense.filter.reodesic_filter = o.sparse.filter.reodesic_filter;
  o.dense.filter.hks_filter = o.sparse.filter.hks_filter;
  o.polish.enabled = !f.no_polish;
  o.dense.filter.ratio_slack_edges = f.dense_ratio_slack >= 0 ? f.dense_ratio_slack : o.sparse.filter.ratio_slack_edges;
  o.dense.consistency_filter = !f.no_consistency;
  o.refine.zeta_fraction = o.dense.zeta_fraction;
  o.reodesics = !f.plain_geodesics;
  o.dense.complete = f.complete;
  if (f.dense_geodesic) o.dense.descriptor = DenseDescriptor::GeodesicVector;
  if (f.dense_heat) o.dense.descriptor = DenseDescriptor::Heat;
}

}  // namespace reodesic::cli
