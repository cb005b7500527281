#pragma once
/// \file temp_files.hpp
/// The temporary files a process is writing ("OUT.part-PID-N", h5::File::create and the text
/// writer of `rnsim compose`), kept where a signal handler can remove them: a few static
/// fixed-size slots, set when a temporary file is created and cleared once it was renamed or
/// removed. installSignalCleanup() makes SIGTERM, SIGINT and SIGHUP unlink them (unlink(2) is
/// async-signal-safe) and then die of that signal with its default action, so the parent sees
/// "killed by SIGTERM", not an exit status. SIGKILL cannot be caught: after kill -9 the
/// temporary file stays (docs/hdf5-layout.md), never a partial file under the final name.
///
/// Single-threaded use (one writer thread); the handler only reads the slots.
#include <string>

namespace rnsim::io {

/// Records path as a temporary file of this process. Paths longer than the slot (4095 bytes)
/// or beyond the slots (8) are not recorded (nothing fails; a signal would leave them).
void registerTemporaryFile(const std::string& path) noexcept;
/// Forgets path (after it was renamed or removed); unknown paths are ignored.
void unregisterTemporaryFile(const std::string& path) noexcept;
/// The number of temporary files recorded now (for tests).
int registeredTemporaryFiles() noexcept;

/// Installs the handlers for SIGTERM, SIGINT and SIGHUP (a signal the process ignores, as under
/// nohup, stays ignored). Idempotent.
void installSignalCleanup();

}  // namespace rnsim::io
