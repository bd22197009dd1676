#pragma once
// Writing output files so that no partial file is ever left behind: the content goes to a temporary
// file in the same folder, which is renamed over the target only once it is complete.
#include <filesystem>
#include <functional>
#include <ostream>

namespace reodesic {

// Calls write(stream) on a temporary file beside `path`, then renames it to `path`. On any exception
// (from write or from the file system) the temporary file is removed and an IOError naming `path` is
// thrown (or the original reodesic::Error rethrown).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary = false);

}  // namespace reodesic
