// Mesh reading and writing.
//
// Why not CGAL's reader (CGAL 5.5.1, CGAL::IO::read_OFF / read_OBJ / read_PLY into a polygon soup)?
// It was tried case by case first and reads every *well-formed* file we need, in order, but on bad
// input it falls short of what `reodesic` promises (one clear line naming the problem; never a crash
// or a hang):
//   - PLY: a binary face whose list count is corrupt (2e9) makes it allocate ~5 GB and run for more
//     than 20 s; a negative count, or random bytes after a valid header, escape as std::length_error;
//     a header without `property z` is accepted and gives garbage points; -1 indices wrap to 2^64-1.
//   - OBJ: `f 1 2 x` silently drops the bad index (leaving a 2-gon), `f 0 1 2` wraps around, a valid
//     `l` (polyline) statement fails the whole file, out-of-range indices are not checked.
//   - OFF: a face index `1.5` is read as 1 without complaint.
//   - All: the answer is a bool, so the cause (truncated? which line? NaN?) is lost; warnings go to
//     std::cerr; the point type must be a CGAL kernel point (std::array does not compile).
// The formats are small, so this file holds careful readers instead (STL's came later) (about as long as the glue
// and post-checks CGAL would have needed). Each reads the whole file into memory once and parses it
// with std::from_chars: a 60K-vertex OFF takes a few tens of milliseconds.
#include "reodesic/io/mesh_io.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>

#include "reodesic/core/errors.h"
#include "reodesic/io/atomic_file.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------------
// Shared pieces

// What a reader produces before it becomes a Mesh: flat xyz and flat triangle corners.
struct Soup {
  std::vector<double> xyz;
  std::vector<int> tris;
  int num_vertices() const { return static_cast<int>(xyz.size() / 3); }
};

// Every reader error goes through here so that each message starts with the file name.
class Reporter {
 public:
  explicit Reporter(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInputError(fmt::format("{}: {}", file_, what));
  }
  [[noreturn]] void fail_at(long long line, const std::string& what) const {
    throw InvalidInputError(fmt::format("{}: line {}: {}", file_, line, what));
  }

 private:
  std::string file_;
};

// A token quoted in an error message: short and printable, so random bytes cannot break the one line.
std::string quote(std::string_view token) {
  std::string out;
  for (char c : token.substr(0, 24)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (token.size() > 24) out += "...";
  return "'" + out + "'";
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Parses a whole token as a double. Accepts a leading '+'. Out-of-range values are not a parse
// error: overflow becomes +-inf (then rejected as non-finite by the caller), underflow becomes 0 or
// a denormal, as strtod does.
bool parse_double(std::string_view token, double& out) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range && ptr == last) {
    out = std::strtod(std::string(token).c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && ptr == last && first != last;
}

bool parse_int(std::string_view token, long long& out) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last && first != last;
}

// Splits one line into whitespace-separated tokens.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : s_(line) {}
  bool next(std::string_view& token) {
    while (i_ < s_.size() && is_space(s_[i_])) ++i_;
    if (i_ >= s_.size()) return false;
    const std::size_t start = i_;
    while (i_ < s_.size() && !is_space(s_[i_])) ++i_;
    token = s_.substr(start, i_ - start);
    return true;
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

// Walks the lines of a text, cutting `#` comments and trailing carriage returns, and skipping lines
// that are then blank.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    while (pos_ < text_.size()) {
      const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
      std::string_view l = text_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++line_no_;
      if (const std::size_t hash = l.find('#'); hash != std::string_view::npos) l = l.substr(0, hash);
      while (!l.empty() && is_space(l.back())) l.remove_suffix(1);
      std::size_t lead = 0;
      while (lead < l.size() && is_space(l[lead])) ++lead;
      l.remove_prefix(lead);
      if (!l.empty()) {
        line = l;
        return true;
      }
    }
    return false;
  }
  long long line_no() const { return line_no_; }
  std::size_t bytes_left() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  long long line_no_ = 0;
};

// Text formats must be text: a NUL or other control byte means a binary or corrupt file, which would
// otherwise surface as a puzzling parse error far into it.
// The offset of the first control byte that text does not hold, or the size if there is none.
std::size_t first_binary_byte(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v') return i;
  }
  return text.size();
}

void require_text(std::string_view text, const char* format, const Reporter& report) {
  if (const std::size_t i = first_binary_byte(text); i < text.size())
    report.fail(fmt::format("not a text {} file (binary byte 0x{:02x} at offset {})", format,
                            static_cast<unsigned char>(text[i]), i));
}

void check_coordinate(double value, std::string_view token, long long vertex, const Reporter& report,
                      long long line) {
  if (!std::isfinite(value))
    report.fail_at(line, fmt::format("vertex {} has a non-finite coordinate {}", vertex, quote(token)));
}

// Polygons become triangle fans (v0 v1 v2), (v0 v2 v3), ...: exact for the convex polygons that
// mesh files hold, and it keeps the file's corner order (hence orientation).
void add_fan(const std::vector<int>& polygon, std::vector<int>& tris) {
  for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
    tris.push_back(polygon[0]);
    tris.push_back(polygon[k]);
    tris.push_back(polygon[k + 1]);
  }
}

// ---------------------------------------------------------------------------------------------------
// OFF (ASCII): [ST][C][N][4]OFF, then "#V #F [#E]", then one vertex a line (x y z [w] [anything
// else: normals, colours, texture coordinates, ignored]), then one face a line (n i1 .. in [colour]).

Soup read_off(std::string_view text, const Reporter& report) {
  require_text(text, "OFF", report);
  Lines lines(text);
  std::string_view line, token;
  if (!lines.next(line)) report.fail("no OFF header (the file holds only comments or blanks)");

  Tokens header(line);
  header.next(token);
  bool homogeneous = false;
  std::vector<std::string_view> counts;
  long long probe = 0;
  if (parse_int(token, probe)) {
    // Geomview allows the keyword to be left out; the line then holds the counts.
    counts.push_back(token);
  } else {
    std::string_view kw = token;
    if (kw.size() < 3 || kw.substr(kw.size() - 3) != "OFF")
      report.fail_at(lines.line_no(), fmt::format("not an OFF file: header {} where 'OFF' was expected",
                                                  quote(token)));
    std::string_view prefix = kw.substr(0, kw.size() - 3);
    if (prefix.starts_with("ST")) prefix.remove_prefix(2);
    if (prefix.starts_with("C")) prefix.remove_prefix(1);
    if (prefix.starts_with("N")) prefix.remove_prefix(1);
    if (prefix.starts_with("4")) {
      homogeneous = true;
      prefix.remove_prefix(1);
    }
    if (prefix.starts_with("n"))
      report.fail_at(lines.line_no(), "nOFF (vertices of arbitrary dimension) is not supported");
    if (!prefix.empty())
      report.fail_at(lines.line_no(), fmt::format("not an OFF file: unknown header {}", quote(token)));
  }
  while (header.next(token)) {
    if (token == "BINARY") report.fail_at(lines.line_no(), "binary OFF is not supported (only ASCII)");
    counts.push_back(token);
  }
  if (counts.empty()) {
    if (!lines.next(line)) report.fail("truncated: the OFF header has no vertex and face counts");
    Tokens count_tokens(line);
    while (count_tokens.next(token)) counts.push_back(token);
  }
  long long nv = -1, nf = -1, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parse_int(counts[0], nv) || !parse_int(counts[1], nf) ||
      (counts.size() == 3 && !parse_int(counts[2], ne)))
    report.fail_at(lines.line_no(), "expected the counts '#vertices #faces [#edges]' after the OFF header");
  if (nv < 0 || nf < 0 || ne < 0) report.fail_at(lines.line_no(), "negative vertex, face or edge count");
  if (nv == 0) report.fail("the mesh has no vertices");
  if (nf == 0) report.fail("the mesh has no faces");
  // Each vertex line needs at least "0 0 0" and each face line "3 0 0 0"; checking this before
  // allocating turns a corrupt or absurd count into a clear message instead of a huge allocation.
  const auto left = static_cast<long long>(lines.bytes_left());
  if (nv > std::numeric_limits<int>::max() || nf > std::numeric_limits<int>::max() ||
      nv * 6 + nf * 8 > left + 2)
    report.fail(fmt::format("truncated: the header declares {} vertices and {} faces, but only {} bytes "
                            "follow",
                            nv, nf, left));

  Soup soup;
  soup.xyz.reserve(static_cast<std::size_t>(nv) * 3);
  for (long long i = 0; i < nv; ++i) {
    if (!lines.next(line))
      report.fail(fmt::format("truncated: the header declares {} vertices, the file has {}", nv, i));
    Tokens t(line);
    double c[4] = {0, 0, 0, 1};
    const int want = homogeneous ? 4 : 3;
    for (int k = 0; k < want; ++k) {
      if (!t.next(token))
        report.fail_at(lines.line_no(), fmt::format("vertex {} has fewer than {} coordinates", i, want));
      if (!parse_double(token, c[k]))
        report.fail_at(lines.line_no(), fmt::format("vertex {}: {} is not a number", i, quote(token)));
      check_coordinate(c[k], token, i, report, lines.line_no());
    }
    if (homogeneous && c[3] == 0)
      report.fail_at(lines.line_no(), fmt::format("vertex {} has homogeneous coordinate w = 0", i));
    for (int k = 0; k < 3; ++k) {
      soup.xyz.push_back(c[k] / c[3]);
      if (!std::isfinite(soup.xyz.back()))
        report.fail_at(lines.line_no(), fmt::format("vertex {} is at infinity (x/w overflows)", i));
    }
  }

  soup.tris.reserve(static_cast<std::size_t>(nf) * 3);
  std::vector<int> polygon;
  for (long long f = 0; f < nf; ++f) {
    if (!lines.next(line))
      report.fail(fmt::format("truncated: the header declares {} faces, the file has {}", nf, f));
    Tokens t(line);
    long long n = 0;
    if (!t.next(token) || !parse_int(token, n))
      report.fail_at(lines.line_no(), fmt::format("face {}: {} is not a vertex count", f, quote(token)));
    if (n < 3)
      report.fail_at(lines.line_no(), fmt::format("face {} has {} vertices (at least 3 needed)", f, n));
    polygon.clear();
    for (long long k = 0; k < n; ++k) {
      long long index = 0;
      if (!t.next(token))
        report.fail_at(lines.line_no(), fmt::format("face {} declares {} vertices but lists {}", f, n, k));
      if (!parse_int(token, index))
        report.fail_at(lines.line_no(), fmt::format("face {}: {} is not a vertex index", f, quote(token)));
      if (index < 0 || index >= nv)
        report.fail_at(lines.line_no(), fmt::format("face {} refers to vertex {}, but the vertices are "
                                                    "0..{}",
                                                    f, index, nv - 1));
      polygon.push_back(static_cast<int>(index));
    }
    // Anything left on the line is a face colour: ignored.
    add_fan(polygon, soup.tris);
  }
  return soup;
}

// ---------------------------------------------------------------------------------------------------
// OBJ: `v x y z [w] [r g b]` and `f i[/t[/n]] ...` lines (1-based, negative = relative to the last
// vertex so far); every other statement (vn, vt, g, o, s, usemtl, mtllib, l, p, ...) is ignored.

Soup read_obj(std::string_view text, const Reporter& report) {
  require_text(text, "OBJ", report);
  Lines lines(text);
  std::string_view line, token;
  Soup soup;
  struct FaceRef {
    long long index, line, face;
  };
  std::vector<FaceRef> refs;  // positive indices are checked once the vertex count is known
  std::vector<int> polygon;
  long long face = 0;
  while (lines.next(line)) {
    Tokens t(line);
    t.next(token);
    if (token == "v") {
      const long long vertex = soup.num_vertices();
      for (int k = 0; k < 3; ++k) {
        double c = 0;
        if (!t.next(token))
          report.fail_at(lines.line_no(), fmt::format("vertex {} has fewer than 3 coordinates", vertex));
        if (!parse_double(token, c))
          report.fail_at(lines.line_no(), fmt::format("vertex {}: {} is not a number", vertex, quote(token)));
        check_coordinate(c, token, vertex, report, lines.line_no());
        soup.xyz.push_back(c);
      }
    } else if (token == "f" || token == "fo") {
      polygon.clear();
      while (t.next(token)) {
        // "i", "i/t", "i//n", "i/t/n": only the position index matters.
        const std::string_view position = token.substr(0, token.find('/'));
        long long index = 0;
        if (!parse_int(position, index))
          report.fail_at(lines.line_no(), fmt::format("face {}: {} is not a vertex index", face, quote(token)));
        if (index == 0)
          report.fail_at(lines.line_no(), fmt::format("face {}: vertex index 0 (OBJ indices start at 1)", face));
        if (index < 0) {
          index += soup.num_vertices();
          if (index < 0)
            report.fail_at(lines.line_no(), fmt::format("face {}: relative index {} reaches before the first "
                                                        "vertex",
                                                        face, quote(position)));
        } else {
          index -= 1;
          refs.push_back({index, lines.line_no(), face});
        }
        if (index > std::numeric_limits<int>::max())
          report.fail_at(lines.line_no(), fmt::format("face {}: vertex index {} is too large", face, index));
        polygon.push_back(static_cast<int>(index));
      }
      if (polygon.size() < 3)
        report.fail_at(lines.line_no(),
                       fmt::format("face {} has {} vertices (at least 3 needed)", face, polygon.size()));
      add_fan(polygon, soup.tris);
      ++face;
    }
  }
  const long long nv = soup.num_vertices();
  if (nv == 0) report.fail("the mesh has no vertices (no 'v' lines)");
  if (face == 0) report.fail("the mesh has no faces (no 'f' lines)");
  for (const FaceRef& r : refs)
    if (r.index >= nv)
      report.fail_at(r.line, fmt::format("face {} refers to vertex {} (1-based), but there are only {} "
                                         "vertices",
                                         r.face, r.index + 1, nv));
  return soup;
}

// ---------------------------------------------------------------------------------------------------
// PLY: header of elements and their properties, then ASCII or binary (either byte order) data. Only
// `vertex` x, y, z and `face` vertex_indices / vertex_index are kept; every other property and
// element is read past.

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool ply_type_from_name(std::string_view name, PlyType& type) {
  struct Entry {
    std::string_view name;
    PlyType type;
  };
  static constexpr Entry table[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Entry& e : table)
    if (e.name == name) {
      type = e.type;
      return true;
    }
  return false;
}

std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

bool ply_is_integral(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // the item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
};

PlyHeader read_ply_header(std::string_view text, const Reporter& report) {
  // The header is ASCII lines ending in "\n" (or "\r\n"); it ends at the line "end_header".
  PlyHeader h;
  std::size_t pos = 0;
  long long line_no = 0;
  bool have_format = false, ended = false;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) break;
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    Tokens t(line);
    std::string_view kw;
    if (line_no == 1) {
      if (!t.next(kw) || kw != "ply" || t.next(kw)) report.fail("not a PLY file (the first line is not 'ply')");
      continue;
    }
    if (!t.next(kw)) continue;
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") {
      ended = true;
      break;
    }
    if (kw == "format") {
      std::string_view f, version;
      t.next(f);
      t.next(version);
      if (f == "ascii") h.format = PlyFormat::Ascii;
      else if (f == "binary_little_endian") h.format = PlyFormat::BinaryLittle;
      else if (f == "binary_big_endian") h.format = PlyFormat::BinaryBig;
      else report.fail_at(line_no, fmt::format("unknown PLY format {}", quote(f)));
      if (version != "1.0") report.fail_at(line_no, fmt::format("unsupported PLY version {}", quote(version)));
      have_format = true;
    } else if (kw == "element") {
      std::string_view name, count;
      long long n = -1;
      if (!t.next(name) || !t.next(count) || !parse_int(count, n) || n < 0)
        report.fail_at(line_no, "malformed 'element NAME COUNT' line");
      h.elements.push_back({std::string(name), n, {}});
    } else if (kw == "property") {
      if (h.elements.empty()) report.fail_at(line_no, "'property' before any 'element'");
      PlyProperty p;
      std::string_view a, b, c, d;
      t.next(a);
      if (a == "list") {
        p.is_list = true;
        if (!t.next(b) || !t.next(c) || !t.next(d) || !ply_type_from_name(b, p.count_type) ||
            !ply_type_from_name(c, p.type))
          report.fail_at(line_no, "malformed 'property list COUNT_TYPE ITEM_TYPE NAME' line");
        if (!ply_is_integral(p.count_type)) report.fail_at(line_no, "a list count type must be an integer type");
        p.name = std::string(d);
      } else {
        if (!ply_type_from_name(a, p.type) || !t.next(b))
          report.fail_at(line_no, fmt::format("malformed property line (unknown type {}?)", quote(a)));
        p.name = std::string(b);
      }
      h.elements.back().properties.push_back(p);
    } else {
      report.fail_at(line_no, fmt::format("unknown PLY header keyword {}", quote(kw)));
    }
  }
  if (line_no == 0 && pos == 0) report.fail("not a PLY file (no header line)");
  if (!ended) report.fail("truncated PLY header (no 'end_header' line)");
  if (!have_format) report.fail("the PLY header has no 'format' line");
  h.body_offset = pos;
  return h;
}

// Binary PLY data, with bounds checked on every read so a short or corrupt file cannot run past the
// end of the buffer.
class BinaryCursor {
 public:
  BinaryCursor(std::string_view data, bool swap) : data_(data), swap_(swap) {}
  std::size_t left() const { return data_.size() - pos_; }
  bool skip(std::size_t n) {
    if (n > left()) return false;
    pos_ += n;
    return true;
  }
  // Reads one value of type t; false at the end of the data.
  bool read(PlyType t, double& out) {
    switch (t) {
      case PlyType::Int8: return get<std::int8_t>(out);
      case PlyType::UInt8: return get<std::uint8_t>(out);
      case PlyType::Int16: return get<std::int16_t>(out);
      case PlyType::UInt16: return get<std::uint16_t>(out);
      case PlyType::Int32: return get<std::int32_t>(out);
      case PlyType::UInt32: return get<std::uint32_t>(out);
      case PlyType::Float32: return get<float>(out);
      case PlyType::Float64: return get<double>(out);
    }
    return false;
  }

 private:
  template <class T>
  bool get(double& out) {
    if (sizeof(T) > left()) return false;
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, data_.data() + pos_, sizeof(T));
    if (swap_) std::reverse(bytes, bytes + sizeof(T));
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    out = static_cast<double>(value);
    pos_ += sizeof(T);
    return true;
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  bool swap_;
};

// ASCII PLY data as a stream of tokens (line breaks carry no meaning), with line numbers for errors.
class AsciiCursor {
 public:
  explicit AsciiCursor(std::string_view data, long long first_line) : data_(data), line_(first_line) {}
  bool next(std::string_view& token) {
    while (pos_ < data_.size() && (is_space(data_[pos_]) || data_[pos_] == '\n')) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= data_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_]) && data_[pos_] != '\n') ++pos_;
    token = data_.substr(start, pos_ - start);
    return true;
  }
  long long line() const { return line_; }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  long long line_;
};

Soup read_ply(std::string_view text, const Reporter& report) {
  const PlyHeader h = read_ply_header(text, report);
  const std::string_view body = text.substr(h.body_offset);

  // Find the vertex coordinates and the face list, and check that the data can hold the elements
  // the header declares before reserving memory for them.
  const PlyElement* vertex_element = nullptr;
  const PlyElement* face_element = nullptr;
  int xyz_index[3] = {-1, -1, -1};
  int face_list = -1;
  long double min_bytes = 0;
  for (const PlyElement& e : h.elements) {
    std::size_t per_instance = 0;
    for (const PlyProperty& p : e.properties)
      per_instance += h.format == PlyFormat::Ascii ? 2 : ply_size(p.is_list ? p.count_type : p.type);
    min_bytes += static_cast<long double>(per_instance) * static_cast<long double>(e.count);
    if (e.name == "vertex" && !vertex_element) {
      vertex_element = &e;
      for (int i = 0; i < static_cast<int>(e.properties.size()); ++i) {
        const PlyProperty& p = e.properties[static_cast<std::size_t>(i)];
        for (int k = 0; k < 3; ++k)
          if (!p.is_list && p.name.size() == 1 && p.name[0] == "xyz"[k]) xyz_index[k] = i;
      }
    } else if (e.name == "face" && !face_element) {
      face_element = &e;
      for (int i = 0; i < static_cast<int>(e.properties.size()); ++i) {
        const PlyProperty& p = e.properties[static_cast<std::size_t>(i)];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index") && face_list < 0) face_list = i;
      }
    }
  }
  if (!vertex_element) report.fail("the PLY header declares no 'vertex' element");
  for (int k = 0; k < 3; ++k)
    if (xyz_index[k] < 0)
      report.fail(fmt::format("the PLY 'vertex' element has no '{}' property", "xyz"[k]));
  if (!face_element) report.fail("the PLY header declares no 'face' element");
  if (face_list < 0)
    report.fail("the PLY 'face' element has no 'vertex_indices' (or 'vertex_index') list property");
  if (!ply_is_integral(face_element->properties[static_cast<std::size_t>(face_list)].type))
    report.fail("the PLY face index type must be an integer type");
  const long long nv = vertex_element->count, nf = face_element->count;
  if (nv == 0) report.fail("the mesh has no vertices");
  if (nf == 0) report.fail("the mesh has no faces");
  if (nv > std::numeric_limits<int>::max() || nf > std::numeric_limits<int>::max() ||
      min_bytes > static_cast<long double>(body.size()) + 1)
    report.fail(fmt::format("truncated: the header declares {} vertices and {} faces, but only {} bytes of "
                            "data follow",
                            nv, nf, body.size()));

  Soup soup;
  soup.xyz.reserve(static_cast<std::size_t>(nv) * 3);
  soup.tris.reserve(static_cast<std::size_t>(nf) * 3);
  std::vector<int> polygon;
  const bool ascii = h.format == PlyFormat::Ascii;
  const bool host_little = std::endian::native == std::endian::little;
  BinaryCursor bin(body, !ascii && ((h.format == PlyFormat::BinaryLittle) != host_little));
  const long long header_lines = std::count(text.begin(), text.begin() + static_cast<long>(h.body_offset), '\n');
  AsciiCursor asc(body, header_lines + 1);
  std::string_view token;

  // Reads one scalar of type t into `value`; `element` and `instance` name it in errors.
  auto read_value = [&](PlyType t, double& value, const char* element, long long instance) {
    if (ascii) {
      if (!asc.next(token))
        report.fail(fmt::format("truncated: the data ends inside {} {}", element, instance));
      bool ok = false;
      if (ply_is_integral(t)) {
        long long v = 0;
        ok = parse_int(token, v);
        value = static_cast<double>(v);
      } else {
        ok = parse_double(token, value);
      }
      if (!ok)
        report.fail_at(asc.line(), fmt::format("{} {}: {} is not {}", element, instance, quote(token),
                                               ply_is_integral(t) ? "an integer" : "a number"));
    } else if (!bin.read(t, value)) {
      report.fail(fmt::format("truncated: the data ends inside {} {}", element, instance));
    }
  };
  auto skip_property = [&](const PlyProperty& p, const char* element, long long instance) {
    double count = 1;
    if (p.is_list) {
      read_value(p.count_type, count, element, instance);
      if (count < 0)
        report.fail(fmt::format("{} {}: negative list length {}", element, instance, static_cast<long long>(count)));
    }
    if (!ascii) {
      const long double bytes = static_cast<long double>(count) * static_cast<long double>(ply_size(p.type));
      if (bytes > static_cast<long double>(bin.left()) || !bin.skip(static_cast<std::size_t>(bytes)))
        report.fail(fmt::format("truncated: the data ends inside {} {}", element, instance));
      return;
    }
    // Values that are not kept are not checked either: a writer's odd choice for an extra property
    // (say "0.5" for a uchar) must not make the mesh unreadable.
    for (long long k = 0; k < static_cast<long long>(count); ++k)
      if (!asc.next(token)) report.fail(fmt::format("truncated: the data ends inside {} {}", element, instance));
  };

  for (const PlyElement& e : h.elements) {
    if (e.properties.empty()) continue;  // nothing stored, however large its count
    const bool is_vertex = &e == vertex_element, is_face = &e == face_element;
    const char* label = is_vertex ? "vertex" : is_face ? "face" : e.name.c_str();
    for (long long i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (int pi = 0; pi < static_cast<int>(e.properties.size()); ++pi) {
        const PlyProperty& p = e.properties[static_cast<std::size_t>(pi)];
        if (is_vertex && !p.is_list && (pi == xyz_index[0] || pi == xyz_index[1] || pi == xyz_index[2])) {
          double value = 0;
          read_value(p.type, value, label, i);
          if (!std::isfinite(value))
            report.fail(fmt::format("vertex {} has a non-finite coordinate ({})", i, value));
          for (int k = 0; k < 3; ++k)
            if (pi == xyz_index[k]) xyz[k] = value;
        } else if (is_face && pi == face_list) {
          double count = 0;
          read_value(p.count_type, count, label, i);
          if (count < 3)
            report.fail(fmt::format("face {} has {} vertices (at least 3 needed)", i, static_cast<long long>(count)));
          // A corrupt count must not make us loop or allocate far past what the file can hold.
          if (!ascii && count * static_cast<double>(ply_size(p.type)) > static_cast<double>(bin.left()))
            report.fail(fmt::format("truncated: face {} declares {} vertices, more than the data left", i,
                                    static_cast<long long>(count)));
          polygon.clear();
          for (long long k = 0; k < static_cast<long long>(count); ++k) {
            double index = 0;
            read_value(p.type, index, label, i);
            if (index < 0 || index >= static_cast<double>(nv))
              report.fail(fmt::format("face {} refers to vertex {}, but the vertices are 0..{}", i,
                                      static_cast<long long>(index), nv - 1));
            polygon.push_back(static_cast<int>(index));
          }
          add_fan(polygon, soup.tris);
        } else {
          skip_property(p, label, i);
        }
      }
      if (is_vertex) soup.xyz.insert(soup.xyz.end(), xyz, xyz + 3);
    }
  }
  return soup;
}

// ---------------------------------------------------------------------------------------------------
// Files

std::string lowercase_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string read_whole_file(const fs::path& path, const std::string& name) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw IOError(fmt::format("{}: no such file", name));
  if (fs::is_directory(st)) throw IOError(fmt::format("{}: is a folder, not a mesh file", name));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IOError(fmt::format("{}: cannot open for reading ({})", name, std::strerror(errno)));
  std::string data;
  if (fs::is_regular_file(st)) {
    const auto size = fs::file_size(path, ec);
    if (!ec) {
      data.resize(static_cast<std::size_t>(size));
      in.read(data.data(), static_cast<std::streamsize>(size));
      data.resize(static_cast<std::size_t>(in.gcount()));
      if (in.bad()) throw IOError(fmt::format("{}: read error", name));
      return data;
    }
  }
  std::ostringstream all;
  all << in.rdbuf();
  if (in.bad()) throw IOError(fmt::format("{}: read error", name));
  return std::move(all).str();
}

Mesh to_mesh(const Soup& soup) {
  Mesh mesh;
  const Eigen::Index nv = soup.num_vertices();
  const Eigen::Index nt = static_cast<Eigen::Index>(soup.tris.size() / 3);
  mesh.V.resize(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i)
    for (Eigen::Index k = 0; k < 3; ++k) mesh.V(i, k) = soup.xyz[static_cast<std::size_t>(3 * i + k)];
  mesh.F.resize(nt, 3);
  for (Eigen::Index i = 0; i < nt; ++i)
    for (Eigen::Index k = 0; k < 3; ++k) mesh.F(i, k) = soup.tris[static_cast<std::size_t>(3 * i + k)];
  return mesh;
}

// ---------------------------------------------------------------------------------------------------
// STL (binary and ASCII). STL lists every triangle with its own three corners; the mesh's vertices are
// the distinct corner positions (bit-identical coordinates), numbered in order of first appearance, so
// the triangles share them and the surface is connected. Binary: 80-byte header, uint32 count, then
// 50 bytes a triangle (normal, three corners as little-endian float32, attribute). A file whose size is
// exactly that is binary even if it starts with "solid" (many exporters write that into the header).

struct StlCorners {
  Soup soup;
  std::map<std::array<double, 3>, int> index;  // position -> vertex
  void add(const std::array<double, 3>& p) {
    const auto [it, fresh] = index.emplace(p, soup.num_vertices());
    if (fresh) soup.xyz.insert(soup.xyz.end(), p.begin(), p.end());
    soup.tris.push_back(it->second);
  }
};

// A little-endian uint32 at `p`, on any host.
std::uint32_t little_endian_u32(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 | static_cast<std::uint32_t>(b[2]) << 16 |
         static_cast<std::uint32_t>(b[3]) << 24;
}

Soup read_stl(std::string_view data, const Reporter& report) {
  StlCorners c;
  const std::uint32_t count = data.size() >= 84 ? little_endian_u32(data.data() + 80) : 0;
  const bool binary = data.size() >= 84 && data.size() == 84 + 50 * static_cast<std::uint64_t>(count);
  if (binary) {
    if (count == 0) report.fail("binary STL with no triangles");
    for (std::uint32_t t = 0; t < count; ++t)
      for (int k = 0; k < 3; ++k) {
        std::array<double, 3> p{};
        for (int d = 0; d < 3; ++d) {
          const std::uint32_t bits =
              little_endian_u32(data.data() + 84 + 50 * static_cast<std::size_t>(t) + 12 + 12 * k + 4 * d);
          p[static_cast<std::size_t>(d)] = static_cast<double>(std::bit_cast<float>(bits));
          if (!std::isfinite(p[static_cast<std::size_t>(d)]))
            report.fail(fmt::format("binary STL: triangle {} has a non-finite coordinate", t));
        }
        c.add(p);
      }
    return std::move(c.soup);
  }
  std::string_view head = data.substr(0, std::min<std::size_t>(data.size(), 512));
  while (!head.empty() && is_space(head.front())) head.remove_prefix(1);
  // Text after "solid" makes it ASCII; a binary byte means a binary file of the wrong size instead.
  if (!head.starts_with("solid") || first_binary_byte(data) < data.size()) {
    if (data.size() >= 84)
      report.fail(fmt::format("binary STL header declares {} triangles ({} bytes), but the file has {} bytes", count,
                              84 + 50 * static_cast<std::uint64_t>(count), data.size()));
    report.fail(fmt::format("truncated: {} bytes is too short for a binary STL and it is no ASCII STL", data.size()));
  }
  Lines lines(data);
  std::string_view line;
  int in_facet = -1;  // corners seen in the open facet, -1 outside one
  long long facet_line = 0;
  while (lines.next(line)) {
    Tokens tokens(line);
    std::string_view word;
    tokens.next(word);
    if (word == "facet") {
      if (in_facet >= 0) report.fail_at(lines.line_no(), "'facet' inside another facet");
      in_facet = 0;
      facet_line = lines.line_no();
    } else if (word == "vertex") {
      if (in_facet < 0) report.fail_at(lines.line_no(), "'vertex' outside a facet");
      std::array<double, 3> p{};
      for (int d = 0; d < 3; ++d) {
        std::string_view token;
        if (!tokens.next(token)) report.fail_at(lines.line_no(), "vertex with fewer than 3 coordinates");
        if (!parse_double(token, p[static_cast<std::size_t>(d)]))
          report.fail_at(lines.line_no(), fmt::format("{} is not a number", quote(token)));
        check_coordinate(p[static_cast<std::size_t>(d)], token, c.soup.num_vertices(), report, lines.line_no());
      }
      if (++in_facet > 3) report.fail_at(facet_line, "facet with more than 3 vertices");
      c.add(p);
    } else if (word == "endfacet") {
      if (in_facet != 3)
        report.fail_at(facet_line, fmt::format("facet with {} vertices (expected 3)", std::max(in_facet, 0)));
      in_facet = -1;
    }
    // solid, outer loop, endloop, endsolid and the facet normal carry nothing the mesh needs.
  }
  if (in_facet >= 0) report.fail_at(facet_line, "truncated: the last facet has no 'endfacet'");
  if (c.soup.tris.empty()) report.fail("no faces");
  return std::move(c.soup);
}

// ---------------------------------------------------------------------------------------------------
// Writing

void check_writable(const std::string& name, const Mesh& mesh, const std::optional<Eigen::MatrixXd>& colors) {
  auto fail = [&](const std::string& what) {
    throw InvalidInputError(fmt::format("cannot write '{}': {}", name, what));
  };
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3) fail("the mesh must be #V by 3 positions and #F by 3 triangles");
  if (!mesh.V.allFinite()) fail("the mesh has a non-finite vertex coordinate");
  if (mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows()))
    fail("a face index is out of range");
  if (colors && (colors->rows() != mesh.V.rows() || colors->cols() != 3))
    fail(fmt::format("colours must be #V by 3 ({} by 3), not {} by {}", mesh.V.rows(), colors->rows(),
                     colors->cols()));
}

unsigned char to_byte(double c) {
  if (!(c > 0)) return 0;  // also NaN
  if (c >= 1) return 255;
  return static_cast<unsigned char>(std::lround(c * 255.0));
}

template <class T>
void put_little_endian(fmt::memory_buffer& buf, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  buf.append(reinterpret_cast<const char*>(bytes), reinterpret_cast<const char*>(bytes) + sizeof(T));
}

// Formatting into memory, handed to the stream in chunks of about 1 MiB.
struct ChunkedOutput {
  explicit ChunkedOutput(std::ostream& stream) : os(stream) {}
  std::ostream& os;
  fmt::memory_buffer buf;
  void flush(bool force) {
    if (force || buf.size() > (1u << 20)) {
      os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  }
};

// Formats the file in memory chunks; `{}` prints a double as its shortest exact decimal, so an ASCII
// file reads back to the same bits.
void write_off(std::ostream& os, const Mesh& mesh, const std::optional<Eigen::MatrixXd>& colors) {
  ChunkedOutput chunks{os};
  fmt::memory_buffer& buf = chunks.buf;
  auto out = std::back_inserter(buf);
  auto flush = [&](bool force) { chunks.flush(force); };
  fmt::format_to(out, "{}\n{} {} 0\n", colors ? "COFF" : "OFF", mesh.V.rows(), mesh.F.rows());
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    fmt::format_to(out, "{} {} {}", mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
    if (colors)
      fmt::format_to(out, " {} {} {} 255", to_byte((*colors)(i, 0)), to_byte((*colors)(i, 1)),
                     to_byte((*colors)(i, 2)));
    buf.push_back('\n');
    flush(false);
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    fmt::format_to(out, "3 {} {} {}\n", mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2));
    flush(false);
  }
  flush(true);
}

void write_ply(std::ostream& os, const Mesh& mesh, const std::optional<Eigen::MatrixXd>& colors, bool ascii) {
  ChunkedOutput chunks{os};
  fmt::memory_buffer& buf = chunks.buf;
  auto out = std::back_inserter(buf);
  auto flush = [&](bool force) { chunks.flush(force); };
  // Doubles, so that what is read back is bit-identical to what was written.
  fmt::format_to(out, "ply\nformat {} 1.0\ncomment written by reodesic\nelement vertex {}\n"
                      "property double x\nproperty double y\nproperty double z\n",
                 ascii ? "ascii" : "binary_little_endian", mesh.V.rows());
  if (colors) fmt::format_to(out, "property uchar red\nproperty uchar green\nproperty uchar blue\n");
  fmt::format_to(out, "element face {}\nproperty list uchar int vertex_indices\nend_header\n", mesh.F.rows());
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    if (ascii) {
      fmt::format_to(out, "{} {} {}", mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
      if (colors)
        fmt::format_to(out, " {} {} {}", to_byte((*colors)(i, 0)), to_byte((*colors)(i, 1)),
                       to_byte((*colors)(i, 2)));
      buf.push_back('\n');
    } else {
      for (int k = 0; k < 3; ++k) put_little_endian(buf, mesh.V(i, k));
      if (colors)
        for (int k = 0; k < 3; ++k) buf.push_back(static_cast<char>(to_byte((*colors)(i, k))));
    }
    flush(false);
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (ascii) {
      fmt::format_to(out, "3 {} {} {}\n", mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2));
    } else {
      buf.push_back(static_cast<char>(3));
      for (int k = 0; k < 3; ++k) put_little_endian(buf, static_cast<std::int32_t>(mesh.F(f, k)));
    }
    flush(false);
  }
  flush(true);
}

}  // namespace

Mesh read_mesh(const fs::path& path) {
  const std::string name = path.string();
  const Reporter report(name);
  const std::string ext = lowercase_extension(path);
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl")
    report.fail(ext.empty() ? std::string("no file extension (expected .off, .obj, .ply or .stl)")
                            : fmt::format("unsupported mesh file extension {} (expected .off, .obj, .ply or .stl)",
                                          quote(ext)));
  const std::string data = read_whole_file(path, name);
  if (data.empty()) report.fail("the file is empty");
  std::string_view text(data);
  if (ext == ".stl") return to_mesh(read_stl(text, report));  // binary: no byte-order mark to strip
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte-order mark
  const Soup soup = ext == ".off" ? read_off(text, report) : ext == ".obj" ? read_obj(text, report)
                                                                           : read_ply(text, report);
  return to_mesh(soup);
}

void write_mesh(const fs::path& path, const Mesh& mesh, const std::optional<Eigen::MatrixXd>& colors, bool ascii) {
  const std::string name = path.string();
  const std::string ext = lowercase_extension(path);
  if (ext != ".off" && ext != ".ply")
    throw InvalidInputError(fmt::format("cannot write '{}': unsupported mesh file extension (expected .off or .ply)",
                                        name));
  check_writable(name, mesh, colors);
  if (ext == ".off")
    write_file_atomically(path, [&](std::ostream& os) { write_off(os, mesh, colors); }, false);
  else
    write_file_atomically(path, [&](std::ostream& os) { write_ply(os, mesh, colors, ascii); }, !ascii);
}

}  // namespace reodesic
