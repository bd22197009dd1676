// `reodesic bench` on the demo's figure set (written by `reodesic demo --write`): per-pair options.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(REODESIC_CLI) + " " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// CSV rows by pair name (the first column); with `header`, the column names too.
std::map<std::string, std::vector<std::string>> read_rows(const fs::path& csv, std::vector<std::string>* header = nullptr) {
  std::map<std::string, std::vector<std::string>> rows;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  if (header) {
    std::istringstream s(line);
    for (std::string c; std::getline(s, c, ',');) header->push_back(c);
  }
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream s(line);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    if (!cells.empty()) rows[cells[0]] = cells;
  }
  return rows;
}

TEST(BenchCommand, PairOptionsApplyToTheMatchingSourcesOnly) {
  const fs::path dir = fs::temp_directory_path() / ("reodesic_bench_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path set = dir / "set", log = dir / "log.txt";
  ASSERT_EQ(run("demo --resolution 1 --write '" + set.string() + "'", log), 0);
  ASSERT_EQ(run("bench '" + set.string() + "' --out '" + (dir / "plain.csv").string() + "'", log), 0);
  ASSERT_EQ(run("bench '" + set.string() + "' --out '" + (dir / "rule.csv").string() + "' --pair-options 'tunnel=-N 20'",
                log),
            0);
  const auto plain = read_rows(dir / "plain.csv"), rule = read_rows(dir / "rule.csv");
  const std::string clean = "figure_pose0 -> figure_pose1", tunnel = "figure_tunnel -> figure_pose1";
  ASSERT_TRUE(plain.count(clean) && plain.count(tunnel) && rule.count(clean) && rule.count(tunnel));
  constexpr std::size_t kD = 3, kSparse = 7;  // d_grd, sparse_matches
  // The clean pair's source does not match: the same map, the same figures.
  EXPECT_EQ(rule.at(clean)[kD], plain.at(clean)[kD]);
  EXPECT_EQ(rule.at(clean)[kSparse], plain.at(clean)[kSparse]);
  // The tunnel pair ran with 20 samples: no more than 20 sparse matches (31 with 50).
  EXPECT_LE(std::stoi(rule.at(tunnel)[kSparse]), 20);
  EXPECT_GT(std::stoi(plain.at(tunnel)[kSparse]), 20);
  // A bad rule is a usage error before any pair runs, and writes no CSV.
  for (const std::string bad : {"tunnel", "tunnel(=-N 20", "tunnel=-N 1", "tunnel=--no-such-option"}) {
    EXPECT_EQ(run("bench '" + set.string() + "' --out '" + (dir / "bad.csv").string() + "' --pair-options '" + bad + "'", log),
              3)
        << bad;
    EXPECT_FALSE(fs::exists(dir / "bad.csv")) << bad;
    std::ifstream in(log);
    std::string first;
    std::getline(in, first);
    EXPECT_NE(first.find("--pair-options"), std::string::npos) << first;
  }
  // --out naming the curves' CSV (PREFIX.csv) would be overwritten by them: refused up front.
  EXPECT_EQ(run("bench '" + set.string() + "' --out '" + (dir / "same.csv").string() + "' --curves '" + (dir / "same").string() + "'", log), 3);
  EXPECT_FALSE(fs::exists(dir / "same.csv"));
  {
    std::ifstream in(log);
    std::string first;
    std::getline(in, first);
    EXPECT_NE(first.find("--curves"), std::string::npos) << first;
  }
  fs::remove_all(dir);
}

// --symmetry each: every target's own mirror symmetry. The demo's figure is left-right symmetric, so
// its right map is far from the mirrored truth and is not counted as flipped.
TEST(BenchCommand, EachTargetsOwnSymmetry) {
  const fs::path dir = fs::temp_directory_path() / ("reodesic_bench_sym_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path set = dir / "set", log = dir / "log.txt", csv = dir / "sym.csv";
  ASSERT_EQ(run("demo --resolution 1 --write '" + set.string() + "'", log), 0);
  ASSERT_EQ(run("bench '" + set.string() + "' --limit 1 --symmetry each --out '" + csv.string() + "'", log), 0);
  std::vector<std::string> header;
  const auto rows = read_rows(csv, &header);
  const auto& row = rows.at("figure_pose0 -> figure_pose1");
  auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t kD = column("d_grd"), kMirror = column("d_grd_mirrored"), kFlipped = column("flipped");
  ASSERT_EQ(header.size(), row.size());
  ASSERT_LT(kFlipped, row.size());
  ASSERT_LT(kMirror, row.size());
  EXPECT_LT(std::stod(row[kD]), 2.0);
  EXPECT_GT(std::stod(row[kMirror]), 10 * std::stod(row[kD]));
  EXPECT_EQ(row[kFlipped], "0");
  // Every stage's time is a column, stage 6's too (it runs on the clean figure pair).
  const std::size_t kNonrigid = column("t_nonrigid");
  ASSERT_LT(kNonrigid, row.size());
  EXPECT_GT(std::stod(row[kNonrigid]), 0.0);
  ASSERT_LT(column("t_handles"), row.size());
  // The last word of stage 6 (MatchOptions::rival_gap): its time, and "won", "lost", "stopped" or empty.
  ASSERT_LT(column("t_rival"), row.size());
  ASSERT_LT(column("rival"), row.size());
  const std::string rival = row[column("rival")];
  EXPECT_TRUE(rival.empty() || rival == "won" || rival == "lost" || rival == "stopped" || rival == "skipped") << rival;
  // A rival not finished (the winner's dense map too unmatched for stage 6 to judge) takes no time.
  if (rival != "skipped") {
    EXPECT_EQ(rival.empty(), std::stod(row[column("t_rival")]) == 0.0);
  }
  // Both candidates' unmatched shares before stage 6, where a rival was there.
  ASSERT_LT(column("rival_unmatched_share"), row.size());
  EXPECT_EQ(rival.empty(), row[column("leader_unmatched_share")].empty());
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("flipped (nearer the mirrored truth, F): 0 of 1 pairs"), std::string::npos) << text;
  fs::remove_all(dir);
}

// --ablation-rows: only the named configurations run, in the table's order, and the rows' figures are
// those of the same options given after `--`; an unknown name is an error before any pair runs.
TEST(BenchCommand, AblationRowsRunOnlyTheNamedConfigurations) {
  const fs::path dir = fs::temp_directory_path() / ("reodesic_bench_rows_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path set = dir / "set", log = dir / "log.txt", csv = dir / "rows.csv", off = dir / "off.csv";
  ASSERT_EQ(run("demo --resolution 1 --write '" + set.string() + "'", log), 0);
  ASSERT_EQ(run("bench '" + set.string() + "' --limit 1 --ablation --ablation-rows 'non-rigid refinement off,default' --out '" +
                    csv.string() + "'",
                log),
            0);
  std::vector<std::string> names;
  {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) names.push_back(line.substr(0, line.find(',')));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"default", "non-rigid refinement off"}));
  // The row is the set run with the row's options.
  ASSERT_EQ(run("bench '" + set.string() + "' --limit 1 --out '" + off.string() + "' -- --nonrigid false", log), 0);
  std::vector<std::string> header;
  const auto rows = read_rows(csv), plain = read_rows(off, &header);
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_GE(plain.begin()->second.size(), 5u);
  ASSERT_GE(rows.at("non-rigid refinement off").size(), 2u);
  const auto d = static_cast<std::size_t>(std::find(header.begin(), header.end(), "d_grd") - header.begin());
  ASSERT_LT(d, plain.begin()->second.size());
  EXPECT_NEAR(std::stod(rows.at("non-rigid refinement off")[1]), std::stod(plain.begin()->second[d]), 1e-4);
  fs::remove(csv);
  EXPECT_NE(run("bench '" + set.string() + "' --ablation --ablation-rows 'default,no such row' --out '" + csv.string() + "'", log), 0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("no configuration is called 'no such row'"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(csv));
  fs::remove_all(dir);
}

// A pair that cannot be served is left out of an ablation row, and the row says so: its count of
// pairs, the failed pair and why under it on stdout, and the count and names in the CSV. (Before,
// the tunnels' N = 100 row silently covered 10 of 12 pairs; NOTES.md section 72.)
TEST(BenchCommand, AblationRowsSayWhichPairsFailed) {
  const fs::path dir = fs::temp_directory_path() / ("reodesic_bench_failed_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path set = dir / "set", log = dir / "log.txt", csv = dir / "rows.csv";
  ASSERT_EQ(run("demo --resolution 1 --write '" + set.string() + "'", log), 0);
  {
    std::ifstream in(set / "pairs.tsv");
    std::string header, first;
    std::getline(in, header);
    std::getline(in, first);
    in.close();
    std::ofstream out(set / "pairs.tsv");
    out << header << "\n" << first << "\nmeshes/broken.off\tmeshes/figure_pose1.off\ttruth/figure_pose0__figure_pose1.txt\n";
    std::ofstream(set / "meshes" / "broken.off") << "OFF garbage\n";
  }
  ASSERT_EQ(run("bench '" + set.string() + "' --ablation --ablation-rows default --out '" + csv.string() + "'", log), 0);
  std::vector<std::string> header;
  const auto rows = read_rows(csv, &header);
  ASSERT_EQ(rows.size(), 1u);
  const auto& row = rows.at("default");
  ASSERT_EQ(row.size(), header.size());
  auto cell = [&](const std::string& name) {
    const auto at = std::find(header.begin(), header.end(), name);
    EXPECT_NE(at, header.end()) << name;
    return at == header.end() ? std::string() : row[static_cast<std::size_t>(at - header.begin())];
  };
  EXPECT_EQ(cell("pairs_run"), "1");
  EXPECT_EQ(cell("pairs_failed"), "1");
  EXPECT_EQ(cell("failed_pairs"), "broken -> figure_pose1");
  // The row's figures are the served pair's alone: finite, as the plain run gives.
  EXPECT_LT(std::stod(cell("mean_d_grd")), 2.0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("1/2"), std::string::npos) << text;
  EXPECT_NE(text.find("failed, left out of the row: broken -> figure_pose1: "), std::string::npos) << text;
  EXPECT_NE(text.find("broken.off"), std::string::npos) << text;
  EXPECT_NE(text.find("1 configuration is short of pairs"), std::string::npos) << text;
  fs::remove_all(dir);
}

}  // namespace
