#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "commands.h"
#include "match_options.h"
#include "reodesic/core/errors.h"
#include "reodesic/core/parallel.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/eval/reflection.h"
#include "reodesic/io/atomic_file.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/match/truth_isometry.h"
#include "reodesic/noise/perturb.h"
#include "reodesic/viz/curve_plot.h"

namespace reodesic::cli {
namespace {

struct Pair {
  std::string source, target, truth;
};

// The match options of one pair: those after `--`, then those of every --pair-options rule whose
// pattern the pair's source path matches (e.g. the paper's M = 7 for TOSCA's animals).
using PairOptions = std::function<MatchOptions(const Pair&)>;

// pairs.tsv: header "source target truth", one pair a row, paths relative to the set's folder.
std::vector<Pair> read_pairs(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw IOError(file.string() + ": cannot open the pair list");
  std::vector<Pair> pairs;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    Pair p;
    if (!(words >> p.source >> p.target >> p.truth))
      throw InvalidInputError(fmt::format("{}:{}: expected three columns: source target truth", file.string(), number));
    if (number == 1 && p.source == "source") continue;
    pairs.push_back(p);
  }
  if (pairs.empty()) throw InvalidInputError(file.string() + ": no pairs listed");
  return pairs;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// D_grd of a sparse map (vertex pairs) over the truth lines of its source vertices.
double sparse_d_grd(const Mesh& target, int source_vertices, const SparseMap& map,
                    const std::vector<std::pair<int, int>>& truth) {
  std::vector<int> m(static_cast<std::size_t>(source_vertices), -1);
  for (const VertexMatch& x : map) m[static_cast<std::size_t>(x.source)] = x.target;
  std::vector<std::pair<int, int>> lines;
  for (const auto& t : truth)
    if (t.first >= 0 && t.first < source_vertices && m[static_cast<std::size_t>(t.first)] >= 0) lines.push_back(t);
  if (lines.empty()) return -1;
  return evaluate_map(target, m, lines).d_grd;
}

struct SetSummary {
  double mean_d_grd = 0, median_d_grd = 0, mean_unmatched = 0, mean_seconds = 0;
  // Share of pairs whose dense map reverses the orientation at the samples (agreement < 0.5): the
  // symmetric flips of the paper's Table 2 "% flips", measured without symmetry files (the sets here
  // have none); it also counts front-back reversals, which are no symmetry of the truth.
  double reversed_share = 0;
  // With a symmetry of the targets (--symmetry): the share of pairs closer to the mirrored truth than
  // to the truth (the paper's "% flips"), the mean of each pair's lower D_grd of the two (flips accepted)
  // and the mean over the pairs that are not flipped. -1 without a symmetry.
  double flipped_share = -1, mean_flips_accepted = -1, mean_not_flipped = -1;
  std::vector<double> thresholds, curve;  // the set's error-fraction curve: the mean over its pairs
  std::string csv;
  // The pairs that could not be served ("SOURCE -> TARGET: why"): left out of every figure above, so
  // a row's mean is over `pairs_run` pairs only and says so.
  int pairs_run = 0;
  std::vector<std::string> failures;
};

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// The targets' mirror symmetries for --symmetry: one file for every target (vertex ids shared, as in
// SCAPE, FAUST and TOPKIDS), or "each": every target's own reflective symmetry (reflection.h), found
// once per target file (SHREC'19's targets have their own connectivity).
class TargetSymmetry {
 public:
  explicit TargetSymmetry(const std::string& option) {
    if (option == "each") each_ = true;
    else if (!option.empty()) shared_ = read_map(option);
  }
  bool enabled() const { return each_ || shared_.has_value(); }
  const std::vector<int>& of(const std::filesystem::path& path, const Mesh& target) {
    const std::vector<int>& sym = each_ ? own(path, target) : *shared_;
    if (static_cast<int>(sym.size()) != target.num_vertices())
      throw InvalidInputError(fmt::format("--symmetry has {} vertices, the target {} has {}", sym.size(), path.string(),
                                          target.num_vertices()));
    return sym;
  }

 private:
  const std::vector<int>& own(const std::filesystem::path& path, const Mesh& target) {
    auto it = cache_.find(path.string());
    if (it == cache_.end()) it = cache_.emplace(path.string(), reflective_symmetry(target).map).first;
    return it->second;
  }
  bool each_ = false;
  std::optional<std::vector<int>> shared_;
  std::map<std::string, std::vector<int>> cache_;
};

constexpr double kFarOff = 0.15;  // mean error / sqrt(target area) beyond which a map counts as far off

// Matches and evaluates every pair; prints a row per pair when `rows` is set.
SetSummary run_set(const std::filesystem::path& dir, const std::vector<Pair>& pairs, const PairOptions& options_for,
                   const std::optional<PerturbOptions>& noise, bool rows, bool isometry = false,
                   TargetSymmetry* symmetry = nullptr) {
  if (symmetry && !symmetry->enabled()) symmetry = nullptr;
  if (rows)
    fmt::print("{:<44} {:>7} {:>7} {:>8} {:>9} {:>8} {:>8} {:>8}{}{}\n", "pair", "V_src", "V_tgt", "D_grd", "unmatched",
               "sparse", "refined", "seconds", symmetry ? "   mirror" : "", isometry ? "  truth    map" : "");
  std::vector<double> d_grd, unmatched, seconds, sparse_d, refined_d, reversed, flipped, accepted, not_flipped;
  std::vector<std::vector<double>> curves;
  std::vector<double> thresholds;
  std::ostringstream csv;
  csv << "pair,source_vertices,target_vertices,d_grd,unmatched_share,sparse_d_grd,refined_d_grd,sparse_matches,seconds,"
         "t_laplacian,t_eigen,t_sampling,t_brute,t_sparse,t_refine,t_selection,t_fine,t_dense,t_nonrigid,t_handles,t_rival,rival,leader_unmatched_share,rival_unmatched_share,orientation,"
         "truth_seeded,truth_polished,map_seeded,map_polished,d_grd_mirrored,flipped\n";
  int far_off = 0, far_off_data = 0;
  std::vector<std::string> failures;
  for (const Pair& p : pairs) {
    const std::string name = std::filesystem::path(p.source).stem().string() + " -> " +
                             std::filesystem::path(p.target).stem().string();
    try {
      Mesh source = read_mesh(dir / p.source);
      const Mesh target = read_mesh(dir / p.target);
      auto truth = read_truth(dir / p.truth);
      if (noise) {  // the set's truth is for the clean source: compose it with the perturbation's
        PerturbResult noisy = perturb(source, *noise);
        truth = compose_truth(noisy.truth, truth);
        source = std::move(noisy.mesh);
      }
      const auto start = std::chrono::steady_clock::now();
      MatchOptions named = options_for(p);
      named.source_name = (dir / p.source).string();
      named.target_name = (dir / p.target).string();
      const MatchResult r = match(source, target, named);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const EvalResult e = evaluate_map(target, r.map, truth);
      const double ds = sparse_d_grd(target, source.num_vertices(), r.sparse.map, truth);
      const double dr = sparse_d_grd(target, source.num_vertices(), r.refined.map, truth);
      // Against the truth mirrored on the target: a flipped map is nearer to it than to the truth.
      std::string mirror_text, mirror_csv = ",";
      if (symmetry) {
        const EvalResult m = evaluate_map(target, r.map, mirrored_truth(truth, symmetry->of(dir / p.target, target)));
        const bool flip = m.d_grd < e.d_grd;
        flipped.push_back(flip ? 1.0 : 0.0);
        accepted.push_back(std::min(m.d_grd, e.d_grd));
        if (!flip) not_flipped.push_back(e.d_grd);
        mirror_text = fmt::format(" {:>8.3f}{}", m.d_grd, flip ? "F" : " ");
        mirror_csv = fmt::format("{:.5f},{}", m.d_grd, flip ? 1 : 0);
      }
      // Optional diagnosis (truth_isometry.h): the polished distortion of the truth against the map's.
      std::string iso_text, iso_csv = ",,,";
      if (isometry) {
        TruthIsometryOptions io;
        io.shape = named.shape;
        io.polish = named.polish;
        try {
          const TruthIsometry ti = truth_isometry(source, target, r.map, truth, io);
          // Far off: a mean error beyond 0.15 sqrt(area), well past where a right but imprecise map lies.
          if (e.d_area > kFarOff) {
            ++far_off;
            far_off_data += ti.map_polished < ti.truth_polished;
          }
          iso_text = fmt::format(" {:>6.2f} {:>6.2f}", ti.truth_polished, ti.map_polished);
          iso_csv = fmt::format("{:.4f},{:.4f},{:.4f},{:.4f}", ti.truth_seeded, ti.truth_polished, ti.map_seeded,
                                ti.map_polished);
        } catch (const InvalidInputError&) {  // too few samples with a true image: the pair still counts
          iso_text = "    n/a    n/a";
        }
      }
      if (rows) {
        fmt::print("{:<44} {:>7} {:>7} {:>8.3f} {:>8.1f}% {:>8.2f} {:>8.2f} {:>8.2f}{}\n", name, source.num_vertices(),
                   target.num_vertices(), e.d_grd, 100 * e.unmatched_share, ds, dr, secs, mirror_text + iso_text);
        std::fflush(stdout);
      }
      d_grd.push_back(e.d_grd);
      unmatched.push_back(e.unmatched_share);
      seconds.push_back(secs);
      sparse_d.push_back(ds);
      refined_d.push_back(dr);
      reversed.push_back(r.orientation < 0.5 ? 1.0 : 0.0);
      curves.push_back(e.fractions);
      thresholds = e.thresholds;
      const StageTimes& t = r.times;
      // Both candidates' unmatched shares before stage 6, where a rival was finished.
      const double nv = static_cast<double>(source.num_vertices());
      const std::string rival_shares =
          r.rival_what.empty()      ? ","
          : r.rival_unmatched < 0 ? fmt::format("{:.5f},", r.leader_unmatched / nv)
                                  : fmt::format("{:.5f},{:.5f}", r.leader_unmatched / nv, r.rival_unmatched / nv);
      csv << fmt::format("{},{},{},{:.5f},{:.5f},{:.5f},{:.5f},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{},{},{:.3f},{},{}\n",
                         name, source.num_vertices(), target.num_vertices(), e.d_grd, e.unmatched_share, ds, dr,
                         r.sparse.map.size(), secs, t.laplacian, t.eigen, t.sampling, t.brute, t.sparse, t.refine, t.selection, t.fine, t.dense,
                         t.nonrigid, t.handles, t.rival, r.rival_what.empty() ? "" : r.rival_won ? "won" : r.rival_skipped ? "skipped" : r.rival_stopped ? "stopped" : "lost",
                         rival_shares, r.orientation,
                         iso_csv, mirror_csv);
    } catch (const Error& e) {
      // One pair that cannot be served (e.g. no tunnel site for --perturb) is reported, not fatal.
      failures.push_back(name + ": " + e.what());
      if (rows) fmt::print("{:<44} failed: {}\n", name, e.what());
    }
  }
  if (!failures.empty() && rows)
    fmt::print("{} of {} pairs failed and are left out of the summary\n", failures.size(), pairs.size());
  if (rows) {
    fmt::print("{:<44} {:>7} {:>7} {:>8.3f} {:>8.1f}% {:>8.2f} {:>8.2f} {:>8.2f}\n", "mean", "", "", mean_of(d_grd),
               100 * mean_of(unmatched), mean_of(sparse_d), mean_of(refined_d), mean_of(seconds));
    fmt::print("{:<44} {:>7} {:>7} {:>8.3f} {:>8.1f}% {:>8.2f} {:>8.2f} {:>8.2f}\n", "median", "", "", median(d_grd),
               100 * median(unmatched), median(sparse_d), median(refined_d), median(seconds));
    if (symmetry && !flipped.empty())
      fmt::print("flipped (nearer the mirrored truth, F): {:.0f} of {} pairs ({:.1f} %); mean D_grd with flips accepted "
                 "(each pair's lower of the two) {:.3f}; mean over the {} pairs not flipped {:.3f}\n",
                 mean_of(flipped) * static_cast<double>(flipped.size()), flipped.size(), 100 * mean_of(flipped),
                 mean_of(accepted), not_flipped.size(), mean_of(not_flipped));
    if (isometry)
      fmt::print("{} pairs far off (mean error > {} sqrt(area)); on {} of them the map is more isometric than the truth "
                 "(polished distortion), so an isometry score cannot prefer the truth\n",
                 far_off, kFarOff, far_off_data);
  }
  SetSummary out{mean_of(d_grd), median(d_grd), mean_of(unmatched), mean_of(seconds), mean_of(reversed), -1, -1, -1,
                 thresholds, mean_curve(curves), csv.str(), static_cast<int>(d_grd.size()), failures};
  if (symmetry && !flipped.empty()) {
    out.flipped_share = mean_of(flipped);
    out.mean_flips_accepted = mean_of(accepted);
    out.mean_not_flipped = not_flipped.empty() ? -1 : mean_of(not_flipped);
  }
  return out;
}

// Parses match options (as after `--`) on top of defaults.
void parse_match_words(const std::vector<std::string>& extra, MatchOptions& options, MatchFlags& flags) {
  CLI::App parser{"match options"};
  add_match_options(parser, options, flags);
  std::vector<std::string> words(extra.rbegin(), extra.rend());  // CLI11 takes them reversed
  try {
    parser.parse(words);
  } catch (const CLI::ParseError& e) {
    throw InvalidInputError(std::string("bench: bad match option after --: ") + e.what());
  }
}

// One --pair-options rule: "PATTERN=OPTIONS", the pattern an ECMAScript regular expression searched
// in the source's path as pairs.tsv lists it, the options words as after `--`.
struct PairRule {
  std::regex pattern;
  std::vector<std::string> words;
};

PairRule parse_pair_rule(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InvalidInputError("bench: --pair-options '" + text + "': expected PATTERN=OPTIONS");
  PairRule rule;
  try {
    rule.pattern = std::regex(text.substr(0, eq));
  } catch (const std::regex_error& e) {
    throw InvalidInputError("bench: --pair-options '" + text + "': bad pattern (" + e.what() + ")");
  }
  std::istringstream words(text.substr(eq + 1));
  for (std::string w; words >> w;) rule.words.push_back(w);
  MatchOptions check;
  MatchFlags check_flags;
  try {
    parse_match_words(rule.words, check, check_flags);
  } catch (const InvalidInputError& e) {
    std::string why = e.what();
    if (const auto at = why.find("after --: "); at != std::string::npos) why = why.substr(at + 10);
    throw InvalidInputError("bench: --pair-options '" + text + "': bad match option: " + why);
  }
  return rule;
}

// The options of a pair: `base` words, the words of each rule the source matches, then `last`.
PairOptions pair_options(const std::vector<std::string>& base, const std::vector<PairRule>& rules,
                         const std::vector<std::string>& last, bool complete) {
  return [=](const Pair& p) {
    std::vector<std::string> words = base;
    for (const PairRule& rule : rules)
      if (std::regex_search(p.source, rule.pattern)) words.insert(words.end(), rule.words.begin(), rule.words.end());
    words.insert(words.end(), last.begin(), last.end());
    MatchOptions o;
    MatchFlags f;
    parse_match_words(words, o, f);
    f.complete = f.complete || complete;
    apply_flags(o, f);
    return o;
  };
}

// The paper's Table 2 (and this project's own departures from the paper), one configuration a row.
const std::vector<std::pair<std::string, std::vector<std::string>>>& ablation_configurations() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> configs{
      {"default", {}},
      {"refinement off", {"--no-refine"}},
      {"flip alleviation off", {"--no-flip"}},
      {"reodesic filter off", {"--no-reodesic-filter"}},
      {"HKS filter off", {"--no-hks-filter"}},
      {"consistency filter off", {"--no-consistency"}},
      {"M = 7", {"-M", "7"}},
      {"N = 100", {"-N", "100"}},
      {"plain geodesics", {"--plain-geodesics"}},
      {"paper's selection", {"--sparse-ranking", "reodesics", "--select-refined", "1", "--orientation-tries", "1", "--reflected-twins", "false"}},
      {"paper's dense map", {"--dense-heat", "--dense-rho", "0.95", "--dense-refine-anchors", "0"}},
      {"paper's extremities", {"--extremity-rule", "farthest"}},
      {"paper's brute force", {"--brute-score", "reodesics"}},
      {"ratio filter under noise", {"--ratio-filter-under-noise", "true"}},
      {"shortcut stages off", {"--shortcuts-under-noise", "false"}},
      {"HKS prior off", {"--hks-prior", "0"}},
      {"fine anchors off", {"--fine-anchors", "0"}},
      {"non-rigid refinement off", {"--nonrigid", "false"}},
      {"non-rigid one-sided", {"--nonrigid-reverse", "0"}},
      {"non-rigid one way", {"--nonrigid-backward", "0"}},
      {"handle cuts off", {"--cut-handles", "false"}},
  };
  return configs;
}

// PREFIX.csv (threshold and one column per series) and PREFIX.svg, each written atomically.
void write_curves(const std::string& prefix, const std::string& title, const std::vector<double>& thresholds,
                  const std::vector<CurveSeries>& series) {
  if (thresholds.empty()) return;  // every pair failed: nothing to draw
  write_file_atomically(prefix + ".csv", [&](std::ostream& out) {
    out << "threshold";
    for (const CurveSeries& s : series) out << "," << s.name;
    out << "\n";
    for (std::size_t i = 0; i < thresholds.size(); ++i) {
      out << fmt::format("{:.4f}", thresholds[i]);
      for (const CurveSeries& s : series) out << fmt::format(",{:.5f}", s.fractions[i]);
      out << "\n";
    }
  });
  const std::string svg = error_fraction_svg(title, thresholds, series);
  write_file_atomically(prefix + ".svg", [&](std::ostream& out) { out << svg; });
}

}  // namespace

void register_bench(CLI::App& app) {
  struct Args {
    std::string set, out, perturb, curves, symmetry;
    std::vector<std::string> extra, pair_options, ablation_rows;
    int limit = 0;
    bool complete = false, ablation = false, isometry = false;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand("bench", "Match and evaluate every pair of a data set laid out as in ../shared/data");
  sub->add_option("SET_DIR", args->set, "folder with pairs.tsv, meshes/ and truth/")->required()->check(CLI::ExistingDirectory);
  sub->add_option("extra", args->extra, "after --: match options for every pair (see `reodesic match --help`)");
  sub->add_option("--out", args->out, "CSV with one row per pair (with --ablation: one row per configuration)");
  sub->add_option("--limit", args->limit, "only the first K pairs")->check(CLI::NonNegativeNumber);
  sub->add_flag("--complete", args->complete, "match every vertex");
  sub->add_option("--perturb", args->perturb, "add noise to every source: tunnels=K,glue=K,seed=S (see `reodesic perturb`)");
  sub->add_option("--curves", args->curves, "write the set's mean error-fraction curve (one per configuration with --ablation) to PREFIX.csv and PREFIX.svg");
  sub->add_flag("--ablation", args->ablation, "the paper's Table 2: every configuration over the set, one summary row each");
  std::string row_names;
  for (const auto& [name, words] : ablation_configurations()) row_names += (row_names.empty() ? "" : ", ") + name;
  sub->add_option("--ablation-rows", args->ablation_rows,
                  "with --ablation, only these configurations, comma-separated, in the table's order (" + row_names + ")")
      ->delimiter(',')
      ->needs("--ablation");
  sub->add_flag("--truth-isometry", args->isometry,
                "also polish the samples from their true images and from the map's, and print both distortions (in "
                "mean edge lengths): where the map's is lower, the pair favours the wrong map over the truth");
  sub->add_option("--symmetry", args->symmetry,
                  "the targets' mirror symmetry (from `reodesic symmetry`, on vertex ids all targets share), or "
                  "'each' for every target's own (found by `reodesic symmetry`'s method per target): also D_grd "
                  "against the mirrored truth, the flipped pairs and the mean with flips accepted");
  sub->add_option("--pair-options", args->pair_options,
                  "PATTERN=OPTIONS: match options for the pairs whose source path (as in pairs.tsv) matches the "
                  "regular expression, after those of --; repeatable. The paper's TOSCA protocol (M = 7 for its "
                  "animal classes): --pair-options 'cat|centaur|dog|horse|wolf=-M 7'");
  sub->footer("Example: reodesic bench ../shared/data/scape --out scape.csv -- -N 50 --no-flip");
  sub->callback([args] {
    // The words after `--` are checked once here, before any pair runs (and give --threads); each
    // pair's options are built from them by pair_options().
    MatchOptions checked;
    MatchFlags flags;
    parse_match_words(args->extra, checked, flags);
    ThreadLimit limit(flags.threads);
    // The curves go to PREFIX.csv: an --out of that name would be overwritten by them.
    if (!args->out.empty() && !args->curves.empty() &&
        std::filesystem::path(args->out).lexically_normal() == std::filesystem::path(args->curves + ".csv").lexically_normal())
      throw InvalidInputError("bench: --out " + args->out + " is also the --curves CSV (PREFIX.csv); give --curves another prefix");
    std::vector<PairRule> rules;
    for (const std::string& text : args->pair_options) rules.push_back(parse_pair_rule(text));
    const std::optional<PerturbOptions> noise =
        args->perturb.empty() ? std::nullopt : std::optional(parse_perturb_spec(args->perturb));

    const std::filesystem::path dir(args->set);
    const std::string set_name = (dir.filename().empty() ? dir.parent_path() : dir).filename().string();
    std::vector<Pair> pairs = read_pairs(dir / "pairs.tsv");
    if (args->limit > 0 && static_cast<int>(pairs.size()) > args->limit) pairs.resize(static_cast<std::size_t>(args->limit));

    // --ablation-rows: each name must be a configuration's (checked before any pair runs).
    for (const std::string& wanted : args->ablation_rows) {
      const auto& configs = ablation_configurations();
      if (std::none_of(configs.begin(), configs.end(), [&](const auto& c) { return c.first == wanted; }))
        throw InvalidInputError("bench: --ablation-rows: no configuration is called '" + wanted + "' (see --help)");
    }
    auto chosen = [&](const std::string& name) {
      return args->ablation_rows.empty() ||
             std::find(args->ablation_rows.begin(), args->ablation_rows.end(), name) != args->ablation_rows.end();
    };
    TargetSymmetry symmetry(args->symmetry);
    TargetSymmetry* sym = symmetry.enabled() ? &symmetry : nullptr;
    if (!args->ablation) {
      const SetSummary summary =
          run_set(dir, pairs, pair_options(args->extra, rules, {}, args->complete), noise, true, args->isometry, sym);
      if (!args->out.empty()) write_file_atomically(args->out, [&](std::ostream& out) { out << summary.csv; });
      if (!args->curves.empty())
        write_curves(args->curves, set_name + (noise ? " (" + args->perturb + ")" : ""), summary.thresholds,
                     {{"default", summary.curve}});
      return;
    }
    fmt::print("{:<26} {:>10} {:>10} {:>10} {:>9} {:>9} {:>7}{}\n", "configuration", "mean D_grd", "median", "unmatched",
               "reversed", "seconds", "pairs", sym ? "    flips  accepted" : "");
    std::ostringstream csv;
    csv << "configuration,mean_d_grd,median_d_grd,unmatched_share,reversed_share,mean_seconds,flipped_share,"
           "mean_d_grd_flips_accepted,pairs_run,pairs_failed,failed_pairs\n";
    int rows_short = 0;
    std::vector<CurveSeries> series;
    std::vector<double> thresholds;
    for (const auto& [name, words] : ablation_configurations()) {
      if (!chosen(name)) continue;
      const SetSummary summary =
          run_set(dir, pairs, pair_options(args->extra, rules, words, args->complete), noise, false, false, sym);
      const std::string flips = summary.flipped_share < 0 ? std::string()
                                                          : fmt::format(" {:>7.0f}% {:>9.3f}", 100 * summary.flipped_share,
                                                                        summary.mean_flips_accepted);
      // A row short of pairs says so: its count of pairs ("10/12") and, under it, each failed pair and why.
      const std::string count = fmt::format("{}/{}", summary.pairs_run, summary.pairs_run + summary.failures.size());
      fmt::print("{:<26} {:>10.3f} {:>10.3f} {:>9.1f}% {:>8.0f}% {:>9.2f} {:>7}{}\n", name, summary.mean_d_grd,
                 summary.median_d_grd, 100 * summary.mean_unmatched, 100 * summary.reversed_share, summary.mean_seconds,
                 count, flips);
      for (const std::string& why : summary.failures) fmt::print("    failed, left out of the row: {}\n", why);
      std::fflush(stdout);
      rows_short += !summary.failures.empty();
      std::string failed_names;  // "SOURCE -> TARGET" of each failed pair, ';'-separated (names have no commas)
      for (const std::string& why : summary.failures)
        failed_names += (failed_names.empty() ? "" : ";") + why.substr(0, why.find(": "));
      csv << fmt::format("{},{:.5f},{:.5f},{:.5f},{:.5f},{:.3f},{},{},{},{},{}\n", name, summary.mean_d_grd, summary.median_d_grd,
                         summary.mean_unmatched, summary.reversed_share, summary.mean_seconds,
                         summary.flipped_share < 0 ? "" : fmt::format("{:.5f}", summary.flipped_share),
                         summary.flipped_share < 0 ? "" : fmt::format("{:.5f}", summary.mean_flips_accepted),
                         summary.pairs_run, summary.failures.size(), failed_names);
      if (!summary.thresholds.empty()) {
        thresholds = summary.thresholds;
        series.push_back({name, summary.curve});
      }
    }
    if (rows_short > 0)
      fmt::print("{} configuration{} short of pairs: {} figures are over the pairs that ran only\n", rows_short,
                 rows_short == 1 ? " is" : "s are", rows_short == 1 ? "its" : "their");
    if (!args->out.empty()) write_file_atomically(args->out, [&](std::ostream& out) { out << csv.str(); });
    if (!args->curves.empty())
      write_curves(args->curves, set_name + (noise ? " (" + args->perturb + ")" : "") + ": ablation",
                   thresholds, series);
  });
}

}  // namespace reodesic::cli
