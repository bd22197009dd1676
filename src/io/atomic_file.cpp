#include "reodesic/io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <system_error>

#include <fmt/core.h>
#include <unistd.h>

#include "reodesic/core/errors.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;

// A name no other writer uses: the process id keeps concurrent processes apart, the counter keeps
// threads of this process apart, the random part guards against a stale file left by a crash of an
// earlier process that had the same id. Hidden (leading dot) so that globs over the folder skip it.
fs::path temporary_path_beside(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  static const unsigned long long salt = std::random_device{}();
  const std::string name = fmt::format(".{}.tmp.{}.{}.{:x}", path.filename().string(),
                                       static_cast<long long>(::getpid()), counter++, salt);
  return path.parent_path() / name;
}

void remove_quietly(const fs::path& p) {
  std::error_code ignored;
  fs::remove(p, ignored);
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  const std::string target = path.string();
  if (path.filename().empty()) throw IOError(fmt::format("cannot write '{}': not a file name", target));
  const fs::path temp = temporary_path_beside(path);
  try {
    std::ofstream out;
    out.open(temp, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                          : std::ios::out | std::ios::trunc);
    if (!out) {
      const int err = errno;
      throw IOError(fmt::format("cannot write '{}': {}", target,
                                err != 0 ? std::strerror(err) : "cannot create a file in its folder"));
    }
    write(out);
    out.flush();
    if (!out) throw IOError(fmt::format("cannot write '{}': writing failed (disk full?)", target));
    out.close();
    if (out.fail()) throw IOError(fmt::format("cannot write '{}': closing the file failed", target));
    std::error_code ec;
    // rename() replaces an existing target in one step on POSIX, so readers see the old or the new
    // file, never a mix.
    fs::rename(temp, path, ec);
    if (ec) throw IOError(fmt::format("cannot write '{}': {}", target, ec.message()));
  } catch (const Error&) {
    remove_quietly(temp);
    throw;
  } catch (const std::exception& e) {
    remove_quietly(temp);
    throw IOError(fmt::format("cannot write '{}': {}", target, e.what()));
  } catch (...) {
    remove_quietly(temp);
    throw IOError(fmt::format("cannot write '{}': unknown error", target));
  }
}

}  // namespace reodesic
