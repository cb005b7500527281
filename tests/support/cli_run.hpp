#pragma once
/// \file cli_run.hpp
/// The rnsim binary run as a user runs it, for the tests of the command line: through the
/// shell, its standard output and standard error kept apart, and how it ended.
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace rnsim::test {

struct CliRun {
  int status = -1;  ///< the exit status (the shell reports a child killed by signal S as 128 + S)
  int signal = 0;   ///< the signal that ended it, 0 for none
  std::string out, err;
};

/// The binary under test: $RNSIM_BINARY_DIR/rnsim, else the build tree's (the compile
/// definition RNSIM_BINARY_DIR that tests/CMakeLists.txt gives every test).
inline std::string rnsimBinary() {
  const char* d = std::getenv("RNSIM_BINARY_DIR");
  return std::string(d ? d : RNSIM_BINARY_DIR) + "/rnsim";
}

/// Runs `PREFIX rnsim ARGS` through the shell; prefix puts something before the binary
/// ("cd 'DIR' && ", "timeout -s KILL 60 "). Standard error goes through a temporary file,
/// removed afterwards.
inline CliRun runRnsim(const std::string& args, const std::string& prefix = "") {
  const char* tmp = std::getenv("TMPDIR");
  std::string err_file = std::string(tmp && *tmp ? tmp : "/tmp") + "/rnsim-cli-stderr-XXXXXX";
  const int fd = ::mkstemp(err_file.data());
  if (fd >= 0) ::close(fd);
  CliRun r;
  FILE* p = popen((prefix + rnsimBinary() + " " + args + " 2>" + err_file).c_str(), "r");
  if (p) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
    const int st = pclose(p);
    if (WIFEXITED(st)) {
      r.status = WEXITSTATUS(st);
      if (r.status > 128) r.signal = r.status - 128;
    } else if (WIFSIGNALED(st)) {
      r.signal = WTERMSIG(st);
    }
  }
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  std::remove(err_file.c_str());
  return r;
}

}  // namespace rnsim::test
