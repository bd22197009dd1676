#include "reodesic/viz/html_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <fmt/core.h>

#include "reodesic/core/errors.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;

Mesh figure_at(int resolution) {
  FigureOptions options;
  options.resolution = resolution;
  return articulated_figure(options);
}

std::vector<int> identity(int n) {
  std::vector<int> map(n);
  for (int i = 0; i < n; ++i) map[i] = i;
  return map;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh_dir(const std::string& name) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / fmt::format("reodesic-{}-{:x}{:x}", name, rd(), rd());
  fs::create_directories(dir);
  return dir;
}

TEST(PositionColours, SpanTheUnitCubeAndFollowPosition) {
  const Mesh sphere = icosphere(2);
  const Eigen::MatrixXd c = position_colours(sphere);
  EXPECT_NEAR(c.minCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(c.maxCoeff(), 1.0, 1e-12);
  // Each channel is an increasing affine function of its coordinate.
  for (int v = 0; v < sphere.num_vertices(); ++v)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(c(v, a), 0.5 + 0.5 * sphere.V(v, a), 1e-9);
}

TEST(TransferColours, IdentityMapCopiesTheSourceColours) {
  const Mesh figure = figure_at(1);
  const Eigen::MatrixXd c = position_colours(figure);
  EXPECT_TRUE(transfer_colours(figure, identity(figure.num_vertices()), c).isApprox(c));
}

TEST(TransferColours, TakesOneSourceColourAndFillsUnmappedVerticesFromNeighbours) {
  const Mesh sphere = icosphere(2);
  const int n = sphere.num_vertices();
  const Eigen::MatrixXd c = position_colours(sphere);
  std::vector<int> map = identity(n);
  map[1] = 0;  // vertices 0 and 1 both map to target 0: it takes source 0's colour, not a mean
  map[5] = -1;
  const Eigen::MatrixXd t = transfer_colours(sphere, map, c);
  EXPECT_TRUE(t.row(0).isApprox(c.row(0)));
  // Targets 1 and 5 receive nothing: each is the mean of its neighbours, a nearby colour.
  for (int v : {1, 5}) {
    EXPECT_LT((t.row(v) - c.row(v)).norm(), 0.3);
    EXPECT_GT((t.row(v) - Eigen::RowVector3d::Constant(0.5)).norm(), 1e-6);
  }
}

TEST(TransferColours, UnreachableTargetVerticesStayGrey) {
  const Mesh sphere = icosphere(1);
  const std::vector<int> nothing(sphere.num_vertices(), -1);
  const Eigen::MatrixXd t = transfer_colours(sphere, nothing, position_colours(sphere));
  EXPECT_TRUE(t.isApprox(Eigen::MatrixXd::Constant(sphere.num_vertices(), 3, 0.5)));
}

TEST(TransferColours, RejectsOutOfRangeMaps) {
  const Mesh sphere = icosphere(1);
  std::vector<int> map = identity(sphere.num_vertices());
  map[3] = sphere.num_vertices();
  EXPECT_THROW(transfer_colours(sphere, map, position_colours(sphere)), InvalidInputError);
}

TEST(SourceColours, UnmatchedVerticesAreBlack) {
  const Mesh sphere = icosphere(1);
  std::vector<int> map = identity(sphere.num_vertices());
  map[2] = -1;
  const Eigen::MatrixXd c = source_colours_with_unmatched(sphere, map);
  EXPECT_EQ(c.row(2).norm(), 0.0);
  EXPECT_GT(c.row(3).norm(), 0.0);
}

TEST(TargetVertexErrors, PutEachLineAtItsTrueVertexScaledBySqrtArea) {
  const Mesh figure = figure_at(0);
  const int n = figure.num_vertices();
  std::vector<std::pair<int, int>> truth;
  for (int v = 0; v < n; ++v) truth.emplace_back(v, v);
  std::vector<int> map = identity(n);
  map[0] = 1;   // an error at target vertex 0
  map[2] = -1;  // a failure at target vertex 2
  const EvalResult r = evaluate_map(figure, map, truth);
  const std::vector<double> e = target_vertex_errors(n, truth, r);
  ASSERT_EQ(static_cast<int>(e.size()), n);
  EXPECT_NEAR(e[0], (figure.V.row(0) - figure.V.row(1)).norm() / std::sqrt(r.target_area), 1e-9);
  EXPECT_TRUE(std::isinf(e[2]));
  EXPECT_EQ(e[3], 0.0);
  truth.pop_back();  // the last vertex named by no line
  const EvalResult partial = evaluate_map(figure, map, truth);
  EXPECT_TRUE(std::isnan(target_vertex_errors(n, truth, partial)[n - 1]));
}

TEST(HtmlReport, IsOneSelfContainedFileOrAClearError) {
  const Mesh source = icosphere(2);
  const Mesh target = icosphere(2);
  const std::vector<int> map = identity(source.num_vertices());
  HtmlReportInput input{&source, &target, &map, {{0, 0}, {5, 5}}, nullptr, {}, {}, "sphere </script> test"};
  const fs::path dir = fresh_dir("html");
  const fs::path path = dir / "report.html";
  if (!html_viewer_available()) {
    EXPECT_THROW(write_html_report(path, input), Error);
    EXPECT_FALSE(fs::exists(path));
    GTEST_SKIP() << "the viewer was not built (no node/npm at build time)";
  }
  write_html_report(path, input);
  const std::string html = slurp(path);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("id=\"reodesic-data\""), std::string::npos);
  // Self-contained: no external scripts, styles or fetches.
  for (const char* bad : {"<script src", "<link", "fetch(", "XMLHttpRequest"})
    EXPECT_EQ(html.find(bad), std::string::npos) << bad;
  // The title cannot close the data block early.
  EXPECT_EQ(html.find("sphere </script>"), std::string::npos);
  fs::remove_all(dir);
}

TEST(HtmlReport, RejectsInconsistentInput) {
  const Mesh source = icosphere(1);
  const Mesh target = icosphere(1);
  std::vector<int> map = identity(source.num_vertices());
  const fs::path dir = fresh_dir("html-bad");
  if (!html_viewer_available()) GTEST_SKIP() << "the viewer was not built";
  HtmlReportInput input{&source, &target, &map, {{0, target.num_vertices()}}, nullptr, {}, {}, ""};
  EXPECT_THROW(write_html_report(dir / "a.html", input), InvalidInputError);
  const std::vector<double> short_error(3, 0.0);
  input.robust.clear();
  input.target_error = &short_error;
  EXPECT_THROW(write_html_report(dir / "b.html", input), InvalidInputError);
  EXPECT_FALSE(fs::exists(dir / "a.html"));
  fs::remove_all(dir);
}

TEST(ColouredMeshes, WritesSourceAndTargetPlyWithColours) {
  const Mesh figure = figure_at(0);
  const fs::path dir = fresh_dir("ply") / "out";
  write_coloured_meshes(dir, figure, figure, identity(figure.num_vertices()));
  for (const char* name : {"source.ply", "target.ply"}) {
    const std::string ply = slurp(dir / name);
    EXPECT_NE(ply.find("property uchar red"), std::string::npos) << name;
    EXPECT_NE(ply.find(fmt::format("element vertex {}", figure.num_vertices())), std::string::npos) << name;
  }
  fs::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace reodesic
