#include "experiments/io/temp_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>

namespace rnsim::io {

namespace {

constexpr int kSlots = 8;
constexpr std::size_t kPathMax = 4096;

// a slot is in use when used[i] is 1; its path is written before used[i] is set, and used[i] is
// cleared before the path is touched again, so the handler never reads a half-written path
char paths[kSlots][kPathMax];
volatile std::sig_atomic_t used[kSlots];

extern "C" void removeAndDie(int sig) {
  const int saved = errno;
  for (int i = 0; i < kSlots; ++i)
    if (used[i]) ::unlink(paths[i]);
  // the default action, delivered when the handler returns (the signal is blocked until then)
  struct sigaction dfl;
  std::memset(&dfl, 0, sizeof dfl);
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
  errno = saved;
}

}  // namespace

void registerTemporaryFile(const std::string& path) noexcept {
  if (path.size() >= kPathMax) return;
  for (int i = 0; i < kSlots; ++i) {
    if (used[i]) continue;
    std::memcpy(paths[i], path.c_str(), path.size() + 1);
    used[i] = 1;
    return;
  }
}

void unregisterTemporaryFile(const std::string& path) noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (used[i] && path == paths[i]) {
      used[i] = 0;
      return;
    }
}

int registeredTemporaryFiles() noexcept {
  int n = 0;
  for (int i = 0; i < kSlots; ++i) n += used[i] ? 1 : 0;
  return n;
}

void installSignalCleanup() {
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    struct sigaction old;
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = removeAndDie;
    sigfillset(&sa.sa_mask);  // no other handled signal interrupts the cleanup
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace rnsim::io
