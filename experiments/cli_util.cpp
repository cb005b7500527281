#include "experiments/cli_util.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "engine/error.hpp"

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

}  // namespace rnsim::cli
