#include "experiments/cli_util.hpp"

#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "engine/error.hpp"
#include "engine/file_kind.hpp"

namespace rnsim::cli {

std::vector<std::string> joinNegativeValues(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool long_opt = a.size() > 2 && a.compare(0, 2, "--") == 0 && a.find('=') == std::string::npos;
    if (long_opt && i + 1 < args.size()) {
      const std::string& v = args[i + 1];
      if (v.size() > 1 && v[0] == '-' &&
          (std::isdigit(static_cast<unsigned char>(v[1])) || v[1] == '.')) {
        out.push_back(a + "=" + v);
        ++i;
        continue;
      }
    }
    out.push_back(a);
  }
  return out;
}

void rejectEmptyValues(const std::vector<std::string>& args) {
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") return;  // what follows is positional
    if (a.size() > 3 && a.compare(0, 2, "--") == 0 && a.back() == '=' && a.find('=') == a.size() - 1)
      throw InputError(a.substr(0, a.size() - 1) + ": empty value");
  }
}

namespace {

std::string directoryPart(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string basePart(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

void checkOutputFile(const std::string& out, const std::string& where, const std::vector<InputFile>& inputs,
                     bool force, const std::string& force_spelling) {
  const std::string dir = directoryPart(out);
  if (access(dir.c_str(), W_OK) != 0)
    throw IoError(where + ": " + out + ": directory '" + dir + "' does not exist or is not writable");
  struct stat st;
  if (stat(out.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw IoError(where + ": " + out + " is a directory: name the file to write");
  // the output as the rename will see it: its directory resolved, then the name in it (a final
  // symbolic link is followed by stat, so a link to an input is that input)
  char resolved[PATH_MAX];
  if (!realpath(dir.c_str(), resolved))
    throw IoError(where + ": " + out + ": directory '" + dir + "': " + std::strerror(errno));
  const std::string canonical = std::string(resolved) + (std::strcmp(resolved, "/") == 0 ? "" : "/") + basePart(out);
  struct stat out_st;
  if (stat(canonical.c_str(), &out_st) == 0) {
    for (const InputFile& in : inputs) {
      struct stat in_st;
      if (in.path.empty() || stat(in.path.c_str(), &in_st) != 0) continue;
      if (in_st.st_dev == out_st.st_dev && in_st.st_ino == out_st.st_ino)
        throw IoError(where + ": " + out + " is the same file as the input " + in.path + " (" + in.where +
                      "): writing it would destroy the input; choose another output");
    }
  }
  struct stat link_st;
  if (!force && lstat(out.c_str(), &link_st) == 0)
    throw IoError(where + ": " + out + " exists: pass " + force_spelling + " to replace it");
}

void checkInputFile(const std::string& path, const std::string& where, const std::string& what) {
  struct stat st;
  if (access(path.c_str(), R_OK) != 0 || stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    throw IoError(where + ": " + path + ": cannot open the " + what);
}

std::vector<std::string> compositionSources(const std::string& yaml_path) {
  std::vector<std::string> sources;
  if (!notRegularFile(yaml_path).empty()) return sources;  // its reader refuses it
  try {
    const YAML::Node root = YAML::LoadFile(yaml_path);
    if (!root.IsMap()) return sources;
    auto add = [&](const YAML::Node& node) {
      if (node && node.IsMap() && node["urdf"] && node["urdf"].IsScalar())
        sources.push_back(relativeToFileOf(yaml_path, node["urdf"].Scalar()));
    };
    add(root["base"]);
    if (root["arms"] && root["arms"].IsSequence())
      for (const YAML::Node& arm : root["arms"]) add(arm);
  } catch (const YAML::Exception&) {
    sources.clear();
  }
  return sources;
}

std::string relativeToFileOf(const std::string& file, const std::string& path) {
  const std::filesystem::path p(path);
  if (path.empty() || p.is_absolute()) return path;
  const std::filesystem::path dir = std::filesystem::path(file).parent_path();
  return dir.empty() ? path : (dir / p).string();
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string closestName(const std::string& word, const std::vector<std::string>& candidates) {
  auto bare = [](const std::string& s) { return s.substr(std::min(s.find_first_not_of('-'), s.size())); };
  const std::string w = bare(word);
  const std::size_t limit = std::max<std::size_t>(1, w.size() / 3);
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const std::string& c : candidates) {
    const std::size_t dist = editDistance(w, bare(c));
    if (dist < best_d) {
      best_d = dist;
      best = c;
    }
  }
  return best_d <= limit ? best : "";
}

std::string keySuggestion(const std::string& key, const std::vector<std::string>& keys) {
  std::string underscored = key;
  std::replace(underscored.begin(), underscored.end(), '-', '_');
  if (underscored != key && std::find(keys.begin(), keys.end(), underscored) != keys.end())
    return " (YAML keys use underscores: '" + underscored + "')";
  const std::string close = closestName(underscored, keys);
  if (close.empty() || editDistance(underscored, close) > 2) return "";
  return " (did you mean '" + close + "'?)";
}

}  // namespace rnsim::cli
