#include "reodesic/io/mesh_io.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "reodesic/core/errors.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / fmt::format("reodesic-io-test-{:x}{:x}", rd(), rd());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Mesh read_text(const TempDir& dir, const std::string& name, const std::string& text) {
  write_bytes(dir / name, text);
  return read_mesh(dir / name);
}

Eigen::MatrixXi faces(std::initializer_list<std::array<int, 3>> rows) {
  Eigen::MatrixXi F(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::Index i = 0;
  for (const auto& r : rows) F.row(i++) << r[0], r[1], r[2];
  return F;
}

// STL bytes of a mesh: binary (header, count, 50 bytes a triangle, little-endian float32) or ASCII.
std::string binary_stl(const Mesh& m, const std::string& header = "solid but binary") {
  std::string s = header;
  s.resize(80, ' ');
  auto put32 = [&](std::uint32_t x) {
    for (int k = 0; k < 4; ++k) s += static_cast<char>((x >> (8 * k)) & 0xff);
  };
  put32(static_cast<std::uint32_t>(m.num_faces()));
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) put32(0);  // the normal (ignored)
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) put32(std::bit_cast<std::uint32_t>(static_cast<float>(m.V(m.F(f, k), d))));
    s += std::string(2, '\0');
  }
  return s;
}

double as_float(double x) { return static_cast<double>(static_cast<float>(x)); }

std::string ascii_stl(const Mesh& m) {
  std::string s = "solid test\n";
  for (int f = 0; f < m.num_faces(); ++f) {
    s += "  facet normal 0 0 1\n    outer loop\n";
    for (int k = 0; k < 3; ++k)
      s += fmt::format("      vertex {} {} {}\n", as_float(m.V(m.F(f, k), 0)), as_float(m.V(m.F(f, k), 1)),
                       as_float(m.V(m.F(f, k), 2)));  // the float values, written exactly
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid test\n";
}

const std::string kStlFacet = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";

std::string nan_binary_stl() {
  Mesh m = icosphere(0);
  m.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  return binary_stl(m);
}

// The tetrahedron-ish corner set that most small files below use.
Eigen::MatrixXd unit_corners() {
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return V;
}

// ------------------------------------------------------------------------------------------------
// OFF

TEST(MeshIoOff, ReadsPlainFileKeepingOrder) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.off", "OFF\n4 2 0\n0.5 0 0\n1 0 0\n0 1 0\n0 0 -1.25e-3\n3 0 1 2\n3 3 1 0\n");
  Eigen::MatrixXd V(4, 3);
  V << 0.5, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, -1.25e-3;
  EXPECT_EQ(m.V, V);
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {3, 1, 0}}));
}

TEST(MeshIoOff, SkipsCommentsAndBlankLines) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.off",
                           "# leading comment\nOFF # trailing\n\n# between\n4 2 0\n0 0 0 # c\n1 0 0\n\n"
                           "0 1 0\n  0 0 1\n# face next\n3 0 1 2\n3 0 1 3 # end\n");
  EXPECT_EQ(m.V, unit_corners());
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 1, 3}}));
}

TEST(MeshIoOff, ReadsCoffColoursAndIgnoresThem) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.off",
                           "COFF\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n"
                           "0 0 1 0.5 0.5 0.5 1\n3 0 1 2\n3 0 1 3\n");
  EXPECT_EQ(m.V, unit_corners());
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 1, 3}}));
}

TEST(MeshIoOff, IgnoresExtraNumbersPerVertexLineAndFaceColours) {
  TempDir dir;
  // Plain "OFF" header but colours on the vertex lines (common in the wild), and a face colour.
  const Mesh m = read_text(dir, "a.off",
                           "OFF\n4 2 0\n0 0 0 1 2 3\n1 0 0 4 5 6\n0 1 0 7 8 9\n0 0 1 1 1 1\n"
                           "3 0 1 2 255 0 0\n3 0 1 3\n");
  EXPECT_EQ(m.V, unit_corners());
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 1, 3}}));
}

TEST(MeshIoOff, ReadsCountsOnTheHeaderLineAndCrLf) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.OFF", "OFF 4 2 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n3 0 1 2\r\n3 0 1 3\r\n");
  EXPECT_EQ(m.V, unit_corners());
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 1, 3}}));
}

TEST(MeshIoOff, FanTriangulatesPolygonsInFileOrder) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.off", "OFF\n5 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n-1 0.5 0\n5 0 1 2 3 4\n");
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}}));
}

TEST(MeshIoOff, ReadsHomogeneousCoordinates) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.off", "4OFF\n3 1 0\n2 4 6 2\n1 0 0 1\n0 3 0 0.5\n3 0 1 2\n");
  Eigen::MatrixXd V(3, 3);
  V << 1, 2, 3, 1, 0, 0, 0, 6, 0;
  EXPECT_EQ(m.V, V);
}

TEST(MeshIoOff, KeepsDegenerateDuplicateAndNonManifoldFaces) {
  TempDir dir;
  // A repeated corner, a duplicate face, a zero-area face and an unreferenced vertex all survive.
  const Mesh m = read_text(dir, "a.off",
                           "OFF\n5 4 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n9 9 9\n3 0 0 1\n3 0 1 3\n3 0 1 3\n3 0 1 2\n");
  EXPECT_EQ(m.num_vertices(), 5);
  EXPECT_EQ(m.F, faces({{0, 0, 1}, {0, 1, 3}, {0, 1, 3}, {0, 1, 2}}));
}

TEST(MeshIoOff, ReadsMinimalFileWithoutEdgeCountOrFinalNewline) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.off", "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2");
  EXPECT_EQ(m.num_vertices(), 3);
  EXPECT_EQ(m.F, faces({{0, 1, 2}}));
}

// ------------------------------------------------------------------------------------------------
// OBJ

TEST(MeshIoObj, ReadsVerticesAndFacesOneBased) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.obj", "# obj\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n");
  EXPECT_EQ(m.V, unit_corners());
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 1, 3}}));
}

TEST(MeshIoObj, IgnoresTextureAndNormalIndicesAndFanTriangulates) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.obj",
                           "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\n"
                           "f 1/1/1 2/2/1 3/1/1 4/2/1\nf 1//1 2//1 4//1\nf 2/1 3/2 4/1\n");
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}}));
}

TEST(MeshIoObj, ResolvesNegativeRelativeIndices) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -1 -2\n");
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 3, 2}}));
}

TEST(MeshIoObj, IgnoresOtherStatementsAndReadsVertexColours) {
  TempDir dir;
  const Mesh m = read_text(dir, "a.Obj",
                           "mtllib a.mtl\no thing\ng group\nusemtl m\ns off\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\n"
                           "v 0 1 0 0 0 1\nvp 0.5\nl 1 2\np 1\nf 1 2 3\r\n");
  Eigen::MatrixXd V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  EXPECT_EQ(m.V, V);
  EXPECT_EQ(m.F, faces({{0, 1, 2}}));
}

// ------------------------------------------------------------------------------------------------
// PLY, built byte by byte in every variant the reader must take.

struct PlyVariant {
  std::string format;       // ascii, binary_little_endian, binary_big_endian
  std::string coord;        // float or double
  std::string count_type;   // uchar or int
  std::string index_type;   // int or uint
  std::string list_name;    // vertex_indices or vertex_index
};

class PlyWriter {
 public:
  explicit PlyWriter(const std::string& format) : ascii_(format == "ascii"), big_(format == "binary_big_endian") {}
  template <class T>
  void put(T v) {
    if (ascii_) {
      if constexpr (sizeof(T) == 1) body_ += fmt::format("{} ", static_cast<int>(v));
      else body_ += fmt::format("{} ", v);
      return;
    }
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_ != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    body_.append(b, sizeof(T));
  }
  void put_typed(const std::string& type, double v) {
    if (type == "float") put(static_cast<float>(v));
    else if (type == "double") put(v);
    else if (type == "uchar") put(static_cast<std::uint8_t>(v));
    else if (type == "int") put(static_cast<std::int32_t>(v));
    else if (type == "uint") put(static_cast<std::uint32_t>(v));
    else if (type == "short") put(static_cast<std::int16_t>(v));
  }
  void end_line() {
    if (ascii_) body_ += "\n";
  }
  std::string body_;

 private:
  bool ascii_, big_;
};

// Values chosen exactly representable in float, so float and double variants read the same.
Eigen::MatrixXd ply_corners() {
  Eigen::MatrixXd V(4, 3);
  V << 0.5, -1.25, 2, 1, 0, 0.125, 0, 1, 0, -3, 0.25, 1;
  return V;
}

std::string make_ply(const PlyVariant& v) {
  const Eigen::MatrixXd V = ply_corners();
  const std::vector<std::vector<int>> polys = {{0, 1, 2}, {0, 1, 3}, {3, 2, 1, 0}};
  std::string h = fmt::format("ply\nformat {} 1.0\ncomment made by the test\nobj_info nothing\n", v.format);
  // An element before the vertices, extra vertex properties on both sides of x y z, a list property
  // on the vertices, extra face properties around the index list, and an element after the faces.
  h += "element camera 1\nproperty float view\nproperty list uchar int stuff\n";
  h += fmt::format("element vertex 4\nproperty uchar flags\nproperty {0} x\nproperty {0} y\nproperty {0} z\n"
                   "property float nx\nproperty uchar red\nproperty list uchar float uv\nproperty double quality\n",
                   v.coord);
  h += fmt::format("element face 3\nproperty short tag\nproperty list {} {} {}\nproperty float weight\n",
                   v.count_type, v.index_type, v.list_name);
  h += "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  PlyWriter w(v.format);
  w.put(2.5f);
  w.put(std::uint8_t{2});
  w.put(std::int32_t{7});
  w.put(std::int32_t{8});
  w.end_line();
  for (int i = 0; i < 4; ++i) {
    w.put(std::uint8_t{9});
    for (int k = 0; k < 3; ++k) w.put_typed(v.coord, V(i, k));
    w.put(0.5f);
    w.put(std::uint8_t{200});
    w.put(std::uint8_t{2});
    w.put(0.25f);
    w.put(0.75f);
    w.put(1.5);
    w.end_line();
  }
  for (const auto& p : polys) {
    w.put(std::int16_t{-4});
    w.put_typed(v.count_type, static_cast<double>(p.size()));
    for (int i : p) w.put_typed(v.index_type, i);
    w.put(3.5f);
    w.end_line();
  }
  w.put(std::int32_t{0});
  w.put(std::int32_t{1});
  w.end_line();
  return h + w.body_;
}

void PrintTo(const PlyVariant& v, std::ostream* os) {
  *os << v.format << " " << v.coord << " " << v.count_type << " " << v.index_type << " " << v.list_name;
}

class MeshIoPly : public ::testing::TestWithParam<PlyVariant> {};

TEST_P(MeshIoPly, ReadsPositionsAndFacesSkippingEverythingElse) {
  TempDir dir;
  write_bytes(dir / "a.ply", make_ply(GetParam()));
  const Mesh m = read_mesh(dir / "a.ply");
  EXPECT_EQ(m.V, ply_corners());
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 1, 3}, {3, 2, 1}, {3, 1, 0}}));
}

std::vector<PlyVariant> ply_variants() {
  std::vector<PlyVariant> out;
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"})
    for (const char* coord : {"float", "double"})
      for (const char* count : {"uchar", "int"})
        out.push_back({format, coord, count, std::string(count) == "int" ? "uint" : "int",
                       std::string(coord) == "float" ? "vertex_indices" : "vertex_index"});
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllVariants, MeshIoPly, ::testing::ValuesIn(ply_variants()),
                         [](const ::testing::TestParamInfo<PlyVariant>& param_info) {
                           return param_info.param.format + "_" + param_info.param.coord + "_" + param_info.param.count_type +
                                  "_" + param_info.param.list_name;
                         });

TEST(MeshIoPlyBasic, ReadsMinimalFaustStyleBinary) {
  TempDir dir;
  std::string h = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  PlyWriter w("binary_little_endian");
  for (float f : {1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f, 8.f, 9.f}) w.put(f);
  w.put(std::uint8_t{3});
  for (int i : {2, 0, 1}) w.put(std::int32_t(i));
  write_bytes(dir / "a.PLY", h + w.body_);
  const Mesh m = read_mesh(dir / "a.PLY");
  Eigen::MatrixXd V(3, 3);
  V << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  EXPECT_EQ(m.V, V);
  EXPECT_EQ(m.F, faces({{2, 0, 1}}));
}

TEST(MeshIoPlyBasic, SkipsEmptyElementsOfAnyCountAndUncheckedExtraValues) {
  TempDir dir;
  // An element without properties holds no data however large its count; an extra uchar written as
  // "0.5" is not ours to judge.
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh m = read_text(dir, "a.ply",
                           "ply\nformat ascii 1.0\nelement nothing 9000000000000\nelement vertex 3\n"
                           "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                           "element face 1\nproperty list uchar int vertex_index\nend_header\n"
                           "0 0 0 0.5\n1 0 0 1\n0 1 0 2\n3 0 1 2\n");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  EXPECT_EQ(m.F, faces({{0, 1, 2}}));
  EXPECT_EQ(m.V(1, 0), 1.0);
}

// ------------------------------------------------------------------------------------------------
// Writing

Mesh random_mesh(int nv, int nf, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> coord(0, 10);
  std::uniform_int_distribution<int> idx(0, nv - 1);
  Mesh m;
  m.V.resize(nv, 3);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) m.V(i, k) = coord(rng);
  m.V(0, 0) = 1e-300;  // extremes must survive too
  m.V(1, 1) = -1.7976931348623157e308;
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) m.F(f, k) = idx(rng);
  return m;
}

TEST(MeshIoStl, BinaryAndAsciiShareCornersAndKeepTheSurface) {
  TempDir dir;
  const Mesh m = icosphere(2);
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"b.stl", binary_stl(m)}, {"a.stl", ascii_stl(m)}}) {
    write_bytes(dir / name, bytes);
    const Mesh r = read_mesh(dir / name);
    // One vertex per distinct corner: the sphere is connected and closed again, not a triangle soup.
    ASSERT_EQ(r.num_vertices(), m.num_vertices()) << name;
    ASSERT_EQ(r.num_faces(), m.num_faces()) << name;
    // Vertices in order of first appearance; each face's corners are the file's, as float32.
    for (int f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d)
          EXPECT_EQ(r.V(r.F(f, k), d), static_cast<double>(static_cast<float>(m.V(m.F(f, k), d)))) << name;
    EXPECT_EQ(r.F(0, 0), 0);
    EXPECT_EQ(r.F(0, 1), 1);
    EXPECT_EQ(r.F(0, 2), 2);
  }
  // A binary file whose header starts with "solid" is still binary (its size says so).
  EXPECT_EQ(binary_stl(m).substr(0, 5), "solid");
}

TEST(MeshIoWrite, RoundTripsExactlyInEveryFormat) {
  TempDir dir;
  const Mesh m = random_mesh(500, 900, 1);
  for (const auto& [name, ascii] : std::vector<std::pair<std::string, bool>>{
           {"a.off", false}, {"b.ply", false}, {"c.ply", true}}) {
    write_mesh(dir / name, m, std::nullopt, ascii);
    const Mesh back = read_mesh(dir / name);
    EXPECT_EQ(back.V, m.V) << name;
    EXPECT_EQ(back.F, m.F) << name;
  }
  EXPECT_EQ(read_bytes(dir / "c.ply").find('\0'), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 3);  // no temp files
}

TEST(MeshIoWrite, PlyIsBinaryLittleEndianByDefault) {
  TempDir dir;
  Mesh m;
  m.V = unit_corners();
  m.V(1, 0) = 1.5;
  m.F = faces({{0, 1, 2}});
  write_mesh(dir / "a.ply", m);
  const std::string bytes = read_bytes(dir / "a.ply");
  ASSERT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
  const std::size_t body = bytes.find("end_header\n") + 11;
  // Vertex 1's x is the 4th double; 1.5 = 0x3FF8000000000000, so its last byte (LE) is 0x3F.
  ASSERT_GE(bytes.size(), body + 4 * 3 * 8 + 13);
  EXPECT_EQ(static_cast<unsigned char>(bytes[body + 3 * 8 + 7]), 0x3F);
  EXPECT_EQ(static_cast<unsigned char>(bytes[body + 3 * 8 + 6]), 0xF8);
  EXPECT_EQ(bytes.size(), body + 4 * 3 * 8 + 1 + 3 * 4);
}

TEST(MeshIoWrite, WritesPerVertexUcharColours) {
  TempDir dir;
  Mesh m;
  m.V = unit_corners();
  m.F = faces({{0, 1, 2}, {0, 1, 3}});
  Eigen::MatrixXd C(4, 3);
  C << 1, 0, 0.5, 0, 1, 2, -1, 0.2, 1, 0.003, 0.998, 0;
  write_mesh(dir / "a.ply", m, C, true);
  const std::string text = read_bytes(dir / "a.ply");
  EXPECT_NE(text.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"), std::string::npos);
  EXPECT_NE(text.find("end_header\n0 0 0 255 0 128\n"), std::string::npos);  // 0.5 -> 128 (rounded)
  EXPECT_NE(text.find("\n1 0 0 0 255 255\n"), std::string::npos);            // clamped above
  EXPECT_NE(text.find("\n0 1 0 0 51 255\n"), std::string::npos);             // clamped below
  EXPECT_NE(text.find("\n0 0 1 1 254 0\n"), std::string::npos);
  // Binary with colours and COFF read back to the same mesh.
  write_mesh(dir / "b.ply", m, C);
  write_mesh(dir / "c.off", m, C);
  EXPECT_NE(read_bytes(dir / "c.off").find("COFF\n4 2 0\n0 0 0 255 0 128 255\n"), std::string::npos);
  for (const char* name : {"b.ply", "c.off"}) {
    const Mesh back = read_mesh(dir / name);
    EXPECT_EQ(back.V, m.V) << name;
    EXPECT_EQ(back.F, m.F) << name;
  }
}

TEST(MeshIoWrite, RejectsBadInputWithoutTouchingTheTarget) {
  TempDir dir;
  Mesh m;
  m.V = unit_corners();
  m.F = faces({{0, 1, 4}});
  write_bytes(dir / "a.off", "old");
  EXPECT_THROW(write_mesh(dir / "a.off", m), InvalidInputError);
  m.F = faces({{0, 1, 2}});
  EXPECT_THROW(write_mesh(dir / "a.off", m, Eigen::MatrixXd::Zero(3, 3)), InvalidInputError);
  EXPECT_THROW(write_mesh(dir / "a.stl", m), InvalidInputError);
  m.V(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(write_mesh(dir / "a.off", m), InvalidInputError);
  EXPECT_EQ(read_bytes(dir / "a.off"), "old");
  EXPECT_THROW(write_mesh(dir / "no" / "such" / "folder.off", random_mesh(3, 1, 2)), IOError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1);
}

// ------------------------------------------------------------------------------------------------
// Real data

std::vector<fs::path> data_meshes() {
  std::vector<fs::path> out;
  const fs::path root = REODESIC_DATA_DIR;
  if (!fs::is_directory(root)) return out;
  for (const auto& set : fs::directory_iterator(root)) {
    if (!fs::is_directory(set.path() / "meshes")) continue;
    for (const auto& f : fs::directory_iterator(set.path() / "meshes")) out.push_back(f.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The vertex and face counts an OFF or PLY header declares, read independently of the reader.
std::pair<long, long> declared_counts(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string word;
  long nv = -1, nf = -1;
  if (p.extension() == ".off") {
    in >> word >> nv >> nf;
  } else {
    std::string line;
    while (std::getline(in, line) && line != "end_header") {
      std::istringstream s(line);
      std::string kw, name;
      long n = 0;
      s >> kw >> name >> n;
      if (kw == "element" && name == "vertex") nv = n;
      if (kw == "element" && name == "face") nf = n;
    }
  }
  return {nv, nf};
}

TEST(MeshIoData, EveryDataMeshLoads) {
  const auto meshes = data_meshes();
  if (meshes.empty()) GTEST_SKIP() << "no data in " << REODESIC_DATA_DIR;
  for (const fs::path& p : meshes) {
    SCOPED_TRACE(p.string());
    Mesh m;
    ASSERT_NO_THROW(m = read_mesh(p));
    const auto [nv, nf] = declared_counts(p);
    EXPECT_EQ(m.num_vertices(), nv);
    EXPECT_EQ(m.num_faces(), nf);  // all data sets are triangle meshes
    EXPECT_TRUE(m.V.allFinite());
    EXPECT_GE(m.F.minCoeff(), 0);
    EXPECT_LT(m.F.maxCoeff(), m.num_vertices());
  }
}

TEST(MeshIoData, FaustBinaryPlyMatchesRawBytesAndAnAsciiCopy) {
  std::vector<fs::path> plys;
  for (const auto& p : data_meshes())
    if (p.extension() == ".ply") plys.push_back(p);
  if (plys.empty()) GTEST_SKIP() << "no PLY data in " << REODESIC_DATA_DIR;
  TempDir dir;
  for (const fs::path& p : plys) {
    SCOPED_TRACE(p.string());
    const Mesh m = read_mesh(p);
    // Independently of the reader: FAUST is float x y z, then uchar-count int-index triangles.
    const std::string bytes = read_bytes(p);
    const std::size_t body = bytes.find("end_header\n") + 11;
    ASSERT_NE(bytes.find("property float x\nproperty float y\nproperty float z\nelement face"), std::string::npos);
    ASSERT_EQ(bytes.size(), body + static_cast<std::size_t>(m.V.rows() * 12 + m.F.rows() * 13));
    for (Eigen::Index i : {Eigen::Index{0}, m.V.rows() / 2, m.V.rows() - 1})
      for (int k = 0; k < 3; ++k) {
        float x;
        std::memcpy(&x, bytes.data() + body + i * 12 + k * 4, 4);
        EXPECT_EQ(m.V(i, k), static_cast<double>(x));
      }
    const std::size_t faces_at = body + static_cast<std::size_t>(m.V.rows()) * 12;
    for (Eigen::Index f : {Eigen::Index{0}, m.F.rows() - 1}) {
      EXPECT_EQ(bytes[faces_at + f * 13], 3);
      for (int k = 0; k < 3; ++k) {
        std::int32_t idx;
        std::memcpy(&idx, bytes.data() + faces_at + f * 13 + 1 + k * 4, 4);
        EXPECT_EQ(m.F(f, k), idx);
      }
    }
    // An ASCII copy reads back the same (coordinates were floats, so exact in double text).
    const fs::path copy = dir / p.filename();
    write_mesh(copy, m, std::nullopt, /*ascii=*/true);
    ASSERT_NE(read_bytes(copy).find("format ascii 1.0"), std::string::npos);
    const Mesh back = read_mesh(copy);
    EXPECT_EQ(back.V, m.V);
    EXPECT_EQ(back.F, m.F);
  }
}

// ------------------------------------------------------------------------------------------------
// Speed

TEST(MeshIoSpeed, ReadsA60kVertexOffWellUnderASecond) {
  // A 245 x 245 grid: 60,025 vertices, 119,048 triangles, written as the data sets are (5 decimals).
  TempDir dir;
  const int n = 245;
  std::string text = fmt::format("OFF\n{} {} 0\n", n * n, 2 * (n - 1) * (n - 1));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) text += fmt::format("{:.5f} {:.5f} {:.5f}\n", i * 0.37, j * -0.41, (i * j % 97) * 0.013);
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j;
      text += fmt::format("3 {} {} {}\n3 {} {} {}\n", a, a + n, a + 1, a + 1, a + n, a + n + 1);
    }
  write_bytes(dir / "grid.off", text);
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh m = read_mesh(dir / "grid.off");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(m.num_vertices(), n * n);
  EXPECT_EQ(m.num_faces(), 2 * (n - 1) * (n - 1));
  EXPECT_DOUBLE_EQ(m.V(n + 1, 0), 0.37);
  EXPECT_LT(seconds, 0.5);
  RecordProperty("read_seconds", fmt::format("{:.4f}", seconds));
}

TEST(MeshIoSpeed, ReadsTheLargestDataMeshQuickly) {
  const auto meshes = data_meshes();
  if (meshes.empty()) GTEST_SKIP() << "no data in " << REODESIC_DATA_DIR;
  const fs::path largest = *std::max_element(meshes.begin(), meshes.end(), [](const fs::path& a, const fs::path& b) {
    return fs::file_size(a) < fs::file_size(b);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh m = read_mesh(largest);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ timing   ] read " << largest.string() << " (" << m.num_vertices() << " vertices) in "
            << fmt::format("{:.3f}", seconds) << " s\n";
  EXPECT_LT(seconds, 1.0);
}

// ------------------------------------------------------------------------------------------------
// Bad input: each case must fail with one line that names the file and says what is wrong, both
// from the library and from the command line.

struct BadCase {
  std::string label;                // test name
  std::string file;                 // file name in the temp folder
  std::optional<std::string> bytes; // nullopt: the file is not created
  std::string problem;              // must appear in the message
  bool io_error = false;            // IOError rather than InvalidInputError
};

std::string bad_binary_ply(std::int32_t first_face_count, std::int32_t first_index, int drop_bytes = 0) {
  std::string h = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 2\nproperty list int int vertex_indices\nend_header\n";
  PlyWriter w("binary_little_endian");
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) w.put(f);
  w.put(first_face_count);
  for (std::int32_t i : {first_index, 1, 2}) w.put(i);
  w.put(std::int32_t{3});
  for (std::int32_t i : {2, 1, 0}) w.put(i);
  std::string s = h + w.body_;
  return s.substr(0, s.size() - static_cast<std::size_t>(drop_bytes));
}

std::string nan_binary_ply() {
  std::string s = bad_binary_ply(3, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(s.data() + s.find("end_header\n") + 11 + 16, &nan, 4);  // vertex 1's y
  return s;
}

std::string random_bytes(unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(4096, '\0');
  for (char& c : s) c = static_cast<char>(rng() & 0xff);
  return s;
}

const std::string kOff4 = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const std::string kAsciiPlyHead =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::vector<BadCase> bad_cases() {
  return {
      {"Missing", "missing.off", std::nullopt, "no such file", true},
      {"Folder", "folder.off", std::nullopt, "folder", true},
      {"EmptyOff", "empty.off", "", "empty"},
      {"EmptyPly", "empty.ply", "", "empty"},
      {"EmptyObj", "empty.obj", "", "empty"},
      {"OnlyCommentsOff", "comments.off", "# nothing\n\n", "no OFF header"},
      {"WrongHeaderOff", "header.off", "OFX\n4 2 0\n0 0 0\n", "not an OFF file"},
      {"BinaryOff", "binary.off", "OFF BINARY\n", "binary OFF"},
      {"BadCountsOff", "counts.off", "OFF\n4 two 0\n", "counts"},
      {"HugeCountsOff", "huge.off", "OFF\n999999999999 2 0\n0 0 0\n", "truncated"},
      {"NegativeCountOff", "negative.off", "OFF\n-4 2 0\n0 0 0\n", "negative"},
      {"NoFacesOff", "nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no faces"},
      {"TruncatedVerticesOff", "trunc_v.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n", "truncated"},
      {"TruncatedFacesOff", "trunc_f.off", kOff4 + "3 0 1 2\n", "truncated"},
      {"TruncatedFaceLineOff", "trunc_fl.off", kOff4 + "3 0 1 2\n3 0 1\n", "declares 3 vertices but lists 2"},
      {"MissingCoordinateOff", "coord.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "fewer than 3 coordinates"},
      {"TextCoordinateOff", "text.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "'zero' is not a number"},
      {"IndexOutOfRangeOff", "oob.off", kOff4 + "3 0 1 2\n3 0 1 4\n", "refers to vertex 4"},
      {"NegativeIndexOff", "negidx.off", kOff4 + "3 0 1 2\n3 0 -1 3\n", "refers to vertex -1"},
      {"FractionalIndexOff", "frac.off", kOff4 + "3 0 1 2\n3 0 1.5 3\n", "'1.5' is not a vertex index"},
      {"NanOff", "nan.off", "OFF\n4 2 0\n0 0 0\n1 nan 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n", "non-finite"},
      {"InfOff", "inf.off", "OFF\n4 2 0\n0 0 0\n1 0 -inf\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n", "non-finite"},
      {"OverflowOff", "overflow.off", "OFF\n4 2 0\n0 0 0\n1 1e999 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n", "non-finite"},
      {"TwoCornerFaceOff", "two.off", kOff4 + "3 0 1 2\n2 0 1\n", "at least 3"},
      {"RandomBytesOff", "random.off", random_bytes(1), "not a text OFF file"},
      {"TwoCornerFaceObj", "two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least 3"},
      {"IndexOutOfRangeObj", "oob.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "refers to vertex 4"},
      {"ZeroIndexObj", "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0"},
      {"RelativeTooFarObj", "rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "before the first vertex"},
      {"BadIndexObj", "badidx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "'x' is not a vertex index"},
      {"NanObj", "nan.obj", "v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n", "non-finite"},
      {"TruncatedVertexObj", "trunc.obj", "v 0 0 0\nv 1 0 0\nv 0 1", "fewer than 3 coordinates"},
      {"NoFacesObj", "nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"},
      {"RandomBytesObj", "random.obj", random_bytes(2), "not a text OBJ file"},
      {"WrongHeaderPly", "header.ply", "plyx\nformat ascii 1.0\n", "not a PLY file"},
      {"UnknownFormatPly", "format.ply", "ply\nformat foo 1.0\nend_header\n", "unknown PLY format"},
      {"TruncatedHeaderPly", "trunc_h.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "end_header"},
      {"NoZPly", "noz.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nelement face 1\n"
       "property list uchar int vertex_indices\nend_header\n0 0\n1 0\n0 1\n3 0 1 2\n",
       "no 'z' property"},
      {"NoFaceListPly", "nolist.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int corners\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
       "vertex_indices"},
      {"TruncatedAsciiPly", "trunc_a.ply", kAsciiPlyHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "truncated"},
      {"IndexOutOfRangeAsciiPly", "oob_a.ply", kAsciiPlyHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "refers to vertex 3"},
      {"NanAsciiPly", "nan_a.ply", kAsciiPlyHead + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "non-finite"},
      {"TwoCornerAsciiPly", "two_a.ply", kAsciiPlyHead + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "at least 3"},
      {"TextAsciiPly", "text_a.ply", kAsciiPlyHead + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", "'x' is not a number"},
      {"TruncatedBinaryPly", "trunc_b.ply", bad_binary_ply(3, 0, 5), "truncated"},
      {"TruncatedBinaryBodyPly", "trunc_bb.ply", bad_binary_ply(3, 0, 40), "truncated"},
      {"IndexOutOfRangeBinaryPly", "oob_b.ply", bad_binary_ply(3, 1000000), "refers to vertex 1000000"},
      {"NegativeIndexBinaryPly", "neg_b.ply", bad_binary_ply(3, -1), "refers to vertex -1"},
      {"HugeListCountBinaryPly", "hugelist_b.ply", bad_binary_ply(2000000000, 0), "truncated"},
      {"NegativeListCountBinaryPly", "neglist_b.ply", bad_binary_ply(-5, 0), "at least 3"},
      {"TwoCornerBinaryPly", "two_b.ply", bad_binary_ply(2, 0), "at least 3"},
      {"NanBinaryPly", "nan_b.ply", nan_binary_ply(), "non-finite"},
      {"HugeElementCountPly", "huge_b.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\1\2\3\4",
       "truncated"},
      {"RandomBytesPly", "random.ply", random_bytes(3), "not a PLY file"},
      {"RandomBodyPly", "randbody.ply",
       "ply\nformat binary_big_endian 1.0\nelement vertex 100\nproperty double x\nproperty double y\n"
       "property double z\nelement face 100\nproperty list int int vertex_indices\nend_header\n" +
           random_bytes(4),
       ""},
      {"UnknownExtension", "mesh.3ds", "solid x\nendsolid x\n", "unsupported mesh file extension"},
      {"NoFacetsStl", "none.stl", "solid x\nendsolid x\n", "no faces"},
      {"TwoCornerFacetStl", "two.stl", kStlFacet + "endloop\nendfacet\nendsolid t\n", "facet with 2 vertices"},
      {"FourCornerFacetStl", "four.stl", kStlFacet + "vertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\n", "more than 3"},
      {"OpenFacetStl", "open.stl", kStlFacet + "vertex 0 1 0\n", "no 'endfacet'"},
      {"NanStl", "nan.stl", kStlFacet + "vertex 0 nan 0\nendloop\nendfacet\n", "non-finite"},
      {"TextCoordinateStl", "text.stl", kStlFacet + "vertex 0 y 0\nendloop\nendfacet\n", "'y' is not a number"},
      {"VertexOutsideFacetStl", "outside.stl", "solid t\nvertex 0 0 0\n", "outside a facet"},
      {"TruncatedBinaryStl", "trunc_b.stl", binary_stl(icosphere(1)).substr(0, 300), "header declares 80 triangles"},
      {"ShortBinaryStl", "short.stl", std::string(40, 'x'), "too short"},
      {"EmptyBinaryStl", "zero.stl", binary_stl(Mesh{}), "no triangles"},
      {"NanBinaryStl", "nan_b.stl", nan_binary_stl(), "non-finite"},
      {"RandomBytesStl", "random.stl", random_bytes(5), "binary STL header declares"},
      {"NoExtension", "mesh", "OFF\n", "no file extension"},
  };
}

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.label << " (" << c.file << ")"; }

class MeshIoBadInput : public ::testing::TestWithParam<BadCase> {
 protected:
  fs::path make_file(const TempDir& dir) const {
    const BadCase& c = GetParam();
    const fs::path p = dir / c.file;
    if (c.bytes) write_bytes(p, *c.bytes);
    else if (c.label == "Folder") fs::create_directories(p);
    return p;
  }
};

TEST_P(MeshIoBadInput, LibraryThrowsOneLineNamingFileAndProblem) {
  TempDir dir;
  const fs::path p = make_file(dir);
  const BadCase& c = GetParam();
  try {
    read_mesh(p);
    FAIL() << "no exception for " << c.label;
  } catch (const Error& e) {
    const std::string what = e.what();
    const bool is_io = dynamic_cast<const IOError*>(&e) != nullptr;
    const bool is_input = dynamic_cast<const InvalidInputError*>(&e) != nullptr;
    EXPECT_EQ(is_io, c.io_error) << what;
    EXPECT_EQ(is_input, !c.io_error) << what;
    EXPECT_NE(what.find(p.string()), std::string::npos) << what;
    EXPECT_NE(what.find(c.problem), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_LT(what.size(), 300u) << what;
  }
}

TEST_P(MeshIoBadInput, CliExitsWithCodeAndOneErrorLine) {
  TempDir dir;
  const fs::path p = make_file(dir);
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = fmt::format("'{}' info '{}' > '{}' 2> '{}'", REODESIC_CLI, p.string(), out.string(),
                                      err.string());
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "the CLI did not exit normally (crashed?)";
  const int code = WEXITSTATUS(status);
  EXPECT_GE(code, 1);
  EXPECT_LE(code, 127);
  const std::string message = read_bytes(err);
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_EQ(message.rfind("reodesic: error: ", 0), 0u) << message;
  EXPECT_NE(message.find(p.string()), std::string::npos) << message;
  EXPECT_EQ(read_bytes(out), "");
}

INSTANTIATE_TEST_SUITE_P(Cases, MeshIoBadInput, ::testing::ValuesIn(bad_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& param_info) { return param_info.param.label; });

}  // namespace
}  // namespace reodesic
