#pragma once
/// \file sweep_mpi.hpp
/// `mpirun -np R rnsim sweep SWEEP.yaml --out RESULTS.h5`: a sweep's cases over MPI ranks
/// (docs/sweeps.md, "Across machines: MPI"). Built only with RNSIM_HAVE_MPI (CMake option
/// RNSIM_MPI).
///
/// Rank 0 runs the sweep as a threaded run does (runSweep: journal, snapshots, the one results
/// file, serial HDF5; it is the only writer) and hands case indices to the other ranks through a
/// SweepRemote; ranks > 0 run cases and send their rows back (sweepRowText). Only the main thread
/// of each rank calls MPI (MPI_THREAD_FUNNELED).
///
/// Messages, all on a duplicate of MPI_COMM_WORLD and sent with MPI_Isend (a blocking MPI_Send
/// spins until the receiver takes the message), between rank 0 and a rank r > 0:
///   r -> 0  request   (empty)      give me a case; r keeps threads + 2 cases in hand (running,
///                                  queued, asked for), so that it never waits for an answer
///           row       (text)       a finished case, sweepRowText
///           fail      (text)       a failure outside a case's own (rank 0 stops the sweep)
///           bye       (empty)      r's last message
///   0 -> r  case      (long long)  the answer to one request: a case index, -1 for none left
///           stop      (empty)      sent once to every rank at the end (or when the sweep stops):
///                                  r drops what it holds, says bye and returns
/// MPI preserves the order of messages between two ranks, so a bye is the last of its rank's.
#include <memory>
#include <string>

#include "experiments/sweep.hpp"

namespace rnsim::mpi {

/// Whether this process was started by mpirun / mpiexec (OMPI_COMM_WORLD_SIZE, PMIX_RANK or
/// PMI_RANK set). Without a launcher rnsim never initialises MPI.
bool underMpiLauncher();

/// MPI for the lifetime of main, under a launcher only: MPI_Init_thread(MPI_THREAD_FUNNELED),
/// communication errors returned (and thrown as std::runtime_error naming the rank) rather than
/// fatal, and on ranks > 0 std::cout and std::cerr silenced: rank 0 speaks for all (a rank > 0
/// writes to stderr only a failure it cannot hand to rank 0). The destructor finalises MPI.
/// Without a launcher it does nothing. One per process.
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

int rank();   ///< this process' rank (0 without MPI)
int ranks();  ///< the number of ranks (1 without MPI)

/// The worker number of thread t of rank r in the results' worker column: 10000 r + t (rank
/// 0's threads are 0, 1, ...; rank 1's 10000, 10001, ...).
constexpr int kWorkerStride = 10000;

/// Whether the ranks (more than one) have yet to agree that every one of them read and checked
/// the sweep: until then a rank that fails must call agreeSetup(status, line), not just exit, or
/// the others would wait for it.
bool setupPending();

/// This rank's setup failed (status: its exit status, line: the one line it would print): joins
/// the agreement (collective, once) and returns the status of the lowest failing rank, whose line
/// rank 0 prints on stderr (naming the rank when it is another: "rnsim: error: rank 2: ..."); every
/// rank exits with it.
/// Without a pending agreement returns status.
int agreeSetup(int status, const std::string& line);

/// The sweep command's start on every rank, once each has read and checked the sweep file and
/// the model (a failure before this goes through agreeSetup). Without MPI or with one rank:
/// returns -1 and does nothing (a threaded run). With more ranks (identity: sweepIdentity of the
/// rank's sweep; a rank whose identity is not rank 0's, another sweep file, model file or case
/// count as on a machine with other files, fails the agreement with status 2):
/// * a rank > 0 checks every case (checkSweepCases) and agrees; then, unless run.dry_run, it
///   runs the cases rank 0 hands it on run.threads threads (0: one) until told to stop, writing
///   their plan files to run.trajectories_dir if set (rank 0's folder: a shared file system on
///   several machines); returns its exit status;
/// * rank 0 of a dry run checks and agrees likewise and returns -1 (it prints, the others not);
/// * rank 0 of a run sets remote (the other ranks, for runSweep) and run.threads (0: one) and
///   returns -1 at once: runSweep checks the cases while the other ranks do, and the remote's
///   first poll (or its stop) completes the agreement; a rank that failed its setup then ends
///   the sweep (an exception naming it). An exception on rank 0 before that goes through main's
///   agreeSetup as any failure before the agreement; one after it stops the other ranks (the
///   remote's destructor).
int startSweepRanks(const SweepCases& cases, const Model& model, const std::string& identity,
                    SweepOptions& run, std::unique_ptr<SweepRemote>& remote);

}  // namespace rnsim::mpi
