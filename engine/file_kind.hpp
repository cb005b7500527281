#pragma once
/// \file file_kind.hpp
/// What kind of file a path names, for the readers of input files (URDF, compositions, YAML
/// configurations, plan files): anything but a regular file is refused before it is opened. A
/// FIFO would block the open or the read until a writer came (a hang), a directory or a device
/// gives a misleading error further on.
#include <sys/stat.h>

#include <string>

namespace rnsim {

/// "" when path is a regular file or does not exist (its reader reports that), else what it is:
/// "a directory", "a FIFO (named pipe)", "a socket", "a device". Symbolic links are followed.
inline std::string notRegularFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "a device";
}

/// Throws Error(path + ": is KIND, not a regular file") when notRegularFile(path) says so.
template <class Error>
void requireRegularFile(const std::string& path) {
  const std::string kind = notRegularFile(path);
  if (!kind.empty()) throw Error(path + ": is " + kind + ", not a regular file");
}

}  // namespace rnsim
