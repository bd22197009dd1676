#pragma once
// Mesh input and output. Reading keeps the file's vertex order exactly (ground truth refers to it).
#include <filesystem>
#include <optional>

#include <Eigen/Core>

#include "reodesic/core/mesh.h"

namespace reodesic {

// Reads OFF (ASCII, with or without colours, comments), OBJ (v and f lines; polygons fan-triangulated;
// texture and normal indices ignored) and PLY (ASCII and binary, both byte orders, float or double
// coordinates, extra vertex properties skipped) and STL (binary and ASCII; STL has no vertex indices, so
// the vertices are the distinct corner positions in order of first appearance, and triangles that
// share a corner share the vertex), chosen by the file extension (case-insensitive).
// Throws IOError (missing/unreadable file) or InvalidInputError (empty, truncated, wrong header, face
// index out of range, NaN/Inf coordinate, face with fewer than 3 vertices, ...), each with one line
// that names the file and the problem.
// Reading does NOT drop or alter faces: degenerate triangles, repeated corners, duplicate faces,
// non-manifold configurations and unreferenced vertices all come through as they are in the file (the
// operators downstream decide what to do with them; `reodesic info` reports them). The only change is
// that polygons with more than 3 corners become triangle fans (v0 v1 v2), (v0 v2 v3), ... in file
// order. OBJ negative (relative) indices are resolved; OFF and PLY indices are 0-based, OBJ 1-based.
Mesh read_mesh(const std::filesystem::path& path);

// Writes OFF or PLY (by extension; PLY is binary little-endian unless ascii is set). `colors`, if
// given, is #V by 3 in [0, 1] and is written as per-vertex uchar red/green/blue (PLY) or as COFF.
// Writes to a temporary file beside the target and renames it, so no partial file is ever left.
void write_mesh(const std::filesystem::path& path, const Mesh& mesh,
                const std::optional<Eigen::MatrixXd>& colors = std::nullopt, bool ascii = false);

}  // namespace reodesic
