#pragma once
/// \file temp_dir.hpp
/// A scratch directory for tests that write files: TempDir("rnsim-cli-") makes a fresh, empty
/// directory <temp>/rnsim-cli-XXXXXX (<temp> is $TMPDIR or /tmp, std::filesystem::
/// temp_directory_path) and its destructor removes it with everything in it. With the environment
/// variable RNSIM_KEEP_TMP set (to anything but "" or "0") it is kept and its path printed to
/// stderr, for looking at what a test wrote. Header-only: no build change for its users.
#include <stdlib.h>  // mkdtemp

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace rnsim::test {

class TempDir {
 public:
  /// Creates <temp>/<prefix>XXXXXX; std::runtime_error when that fails.
  explicit TempDir(const std::string& prefix = "rnsim-") {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      throw std::runtime_error("TempDir: mkdtemp(" + tmpl + ") failed");
    }
    path_ = tmpl;
  }
  ~TempDir() {
    if (keep()) {
      std::fprintf(stderr, "RNSIM_KEEP_TMP: kept %s\n", path_.c_str());
      return;
    }
    std::error_code ec;  // a destructor does not throw: a failed removal leaves the directory
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  /// The directory, without a trailing '/'.
  const std::string& path() const { return path_; }
  /// path() + "/" + name.
  std::string file(const std::string& name) const { return path_ + "/" + name; }

  /// True when RNSIM_KEEP_TMP asks to keep test directories.
  static bool keep() {
    const char* v = std::getenv("RNSIM_KEEP_TMP");
    return v != nullptr && v[0] != '\0' && std::string(v) != "0";
  }

 private:
  std::string path_;
};

}  // namespace rnsim::test
