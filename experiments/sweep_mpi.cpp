// A sweep's cases over MPI ranks: the session, the setup agreement, rank 0's SweepRemote and the
// loop of the other ranks (experiments/sweep_mpi.hpp has the protocol).
#include "experiments/sweep_mpi.hpp"

#include <mpi.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <list>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "engine/error.hpp"

namespace rnsim::mpi {

namespace {

enum Tag : int { kRequest = 1, kCase, kRow, kFail, kBye, kStop, kSetupLine };

struct State {
  bool active = false;  // MPI initialised by the Session
  bool agreed = false;
  int rank = 0, size = 1;
  MPI_Comm comm = MPI_COMM_NULL;
  std::streambuf* cout_buf = nullptr;  // rank > 0: the silenced streams' buffers
  std::streambuf* cerr_buf = nullptr;
};
State state;

// a failed MPI call as an exception naming the peer rank
void check(int rc, const char* call, int peer) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING] = {};
  int len = 0;
  MPI_Error_string(rc, text, &len);
  std::string what = std::string("MPI: ") + call;
  if (peer >= 0) what += " with rank " + std::to_string(peer);
  throw std::runtime_error(what + " failed: " + std::string(text, static_cast<std::size_t>(len)));
}

void sendText(int peer, int tag, const std::string& text) {
  check(MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, peer, tag, state.comm), "MPI_Send", peer);
}

// the messages of the sweep, sent without waiting: a blocking MPI_Send of even a short message
// spins here until the receiver takes it (measured: 0.55 ms of CPU per row on average, up to a
// poll period of the other side), CPU the rank's worker threads need. Each message is kept until
// MPI has sent it; MPI keeps the order of the messages from one rank to another
class Outbox {
 public:
  Outbox() = default;
  Outbox(const Outbox&) = delete;
  Outbox& operator=(const Outbox&) = delete;
  ~Outbox() {  // only after an exception: cancel what is still pending
    for (Message& m : pending_) {
      MPI_Cancel(&m.request);
      MPI_Request_free(&m.request);
    }
  }
  void text(int peer, int tag, std::string text) {
    Message& m = pending_.emplace_back();
    m.text = std::move(text);
    check(MPI_Isend(m.text.data(), static_cast<int>(m.text.size()), MPI_CHAR, peer, tag, state.comm, &m.request),
          "MPI_Isend", peer);
    progress();
  }
  void index(int peer, long long i) {
    Message& m = pending_.emplace_back();
    m.index = i;
    check(MPI_Isend(&m.index, 1, MPI_LONG_LONG, peer, kCase, state.comm, &m.request), "MPI_Isend", peer);
    progress();
  }
  // forgets the messages MPI has sent
  void progress() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      check(MPI_Test(&it->request, &done, MPI_STATUS_IGNORE), "MPI_Test", -1);
      it = done ? pending_.erase(it) : std::next(it);
    }
  }
  // waits (sleeping) until every message is sent: the receivers take them all
  void flush() {
    for (progress(); !pending_.empty(); progress()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }

 private:
  struct Message {
    std::string text;
    long long index = 0;
    MPI_Request request = MPI_REQUEST_NULL;
  };
  std::list<Message> pending_;  // stable addresses: MPI reads the buffers until sent
};

// the message found by a probe, as text (an empty one for the empty messages)
std::string receiveText(const MPI_Status& probed) {
  int n = 0;
  check(MPI_Get_count(&probed, MPI_CHAR, &n), "MPI_Get_count", probed.MPI_SOURCE);
  std::string text(static_cast<std::size_t>(n), '\0');
  check(MPI_Recv(text.data(), n, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, state.comm, MPI_STATUS_IGNORE),
        "MPI_Recv", probed.MPI_SOURCE);
  return text;
}

long long receiveIndex(const MPI_Status& probed) {
  long long i = -1;
  check(MPI_Recv(&i, 1, MPI_LONG_LONG, probed.MPI_SOURCE, kCase, state.comm, MPI_STATUS_IGNORE), "MPI_Recv",
        probed.MPI_SOURCE);
  return i;
}

// a message waiting from source (MPI_ANY_SOURCE for any), without blocking
bool probe(int source, MPI_Status& st) {
  int flag = 0;
  check(MPI_Iprobe(source, MPI_ANY_TAG, state.comm, &flag, &st), "MPI_Iprobe", source);
  return flag != 0;
}

// waits (sleeping, not spinning: the rank's cores belong to the cases) for a message from source
MPI_Status waitFor(int source) {
  MPI_Status st;
  while (!probe(source, st)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return st;
}

// ---- the setup agreement ----

struct Agreement {
  int status = 0;  // the lowest failing rank's (0: every rank set up)
  int first = -1;  // that rank
  std::string line;  // its line, on rank 0
};

// what each rank says in the agreement: its status, and the identity of its sweep (none after a
// failure)
struct Word {
  int status;
  char identity[64];
};

// collective: every rank's status and sweep identity (a rank whose identity is not rank 0's
// fails with status 2); the line of the lowest failing rank goes to rank 0. Waits sleeping
// (MPI's blocking collectives spin, taking the core of a rank still checking cases)
Agreement agree(int status, const std::string& line, const std::string& identity) {
  state.agreed = true;  // once, even when the collective fails
  Word mine{status, {}};
  identity.copy(mine.identity, sizeof mine.identity - 1);
  std::vector<Word> all(static_cast<std::size_t>(state.size));
  MPI_Request req;
  check(MPI_Iallgather(&mine, sizeof mine, MPI_BYTE, all.data(), sizeof mine, MPI_BYTE, state.comm, &req),
        "MPI_Iallgather", -1);
  for (int done = 0;;) {
    check(MPI_Test(&req, &done, MPI_STATUS_IGNORE), "MPI_Test", -1);
    if (done) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  Agreement a;
  const std::string first_id = all[0].identity;
  for (int r = 0; r < state.size && a.first < 0; ++r) {
    const Word& w = all[static_cast<std::size_t>(r)];
    if (w.status != 0) {
      a.first = r;
      a.status = w.status;
      if (r == 0) a.line = line;
      else if (state.rank == r) sendText(0, kSetupLine, line);
      else if (state.rank == 0) a.line = receiveText(waitFor(r));
    } else if (w.identity != first_id) {
      a.first = r;
      a.status = 2;
      a.line = "rnsim: error: its sweep is not rank 0's (the sweep file, the model file or the number of cases "
               "differ: " + std::string(w.identity) + " against " + first_id + ")";
    }
  }
  return a;
}

// a failing rank's line as rank 0 says it, naming that rank after the line's kind:
// "rnsim: error: rank 2: FILE: ..."; {the kind's prefix ("rnsim: error: "), the rest}
std::pair<std::string, std::string> lineOfRank(const std::string& line, int r) {
  std::size_t at = line.rfind("rnsim: ", 0) == 0 ? line.find(": ", 7) : std::string::npos;
  at = at == std::string::npos ? 0 : at + 2;
  return {line.substr(0, at), "rank " + std::to_string(r) + ": " + line.substr(at)};
}

// an agreement's outcome: rank 0 prints the failing rank's line; the status every rank exits with
// (0: go on)
int report(const Agreement& a) {
  if (a.status != 0 && state.rank == 0) {
    if (a.first == 0) {
      std::cerr << a.line << "\n";
    } else {
      const auto [kind, rest] = lineOfRank(a.line, a.first);
      std::cerr << kind << rest << "\n";
    }
  }
  return a.status;
}

// ---- rank 0 ----

class RanksRemote final : public SweepRemote {
 public:
  explicit RanksRemote(const std::string& identity)
      : identity_(identity), given_(static_cast<std::size_t>(state.size)), bye_(static_cast<std::size_t>(state.size), false) {}
  ~RanksRemote() override {
    // before the agreement (an exception on rank 0 before runSweep's loop): main's agreeSetup
    // tells the other ranks, which have not started
    if (stopped_ || setupPending()) return;
    try {
      stop();
    } catch (const std::exception& e) {  // the sweep fails with its own exception; say this one
      std::cerr << "rnsim: stopping the MPI ranks: " << e.what() << "\n";
    }
  }

  void poll(const std::function<long long()>& take, const std::function<void(SweepRow&&)>& finish) override {
    agreeOnce();
    out_.progress();
    MPI_Status st;
    for (int n = 0; n < 1000 && probe(MPI_ANY_SOURCE, st); ++n) {  // bounded: progress and snapshots go on
      const int r = st.MPI_SOURCE;
      auto who = [r] { return "MPI: rank " + std::to_string(r); };
      std::set<long long>& given = given_[static_cast<std::size_t>(r)];
      switch (st.MPI_TAG) {
        case kRequest: {
          receiveText(st);
          const long long i = take();
          out_.index(r, i);
          if (i >= 0) {
            given.insert(i);
            ++outstanding_;
          }
          break;
        }
        case kRow: {
          const std::string text = receiveText(st);
          SweepRow row;
          try {
            row = sweepRowFromText(text);
          } catch (const std::exception& e) {
            throw std::runtime_error(who() + " sent a row that does not read: " + e.what());
          }
          if (given.erase(row.index) == 0)
            throw std::runtime_error(who() + " sent a row of case " + std::to_string(row.index) + ", not given to it");
          --outstanding_;
          finish(std::move(row));
          break;
        }
        case kFail:
          throw std::runtime_error(who() + ": " + receiveText(st));
        case kBye:
          receiveText(st);
          bye_[static_cast<std::size_t>(r)] = true;
          if (!given.empty())
            throw std::runtime_error(who() + " stopped with " + std::to_string(given.size()) + " cases unfinished");
          break;
        default:
          throw std::runtime_error(who() + " sent a message of unknown tag " + std::to_string(st.MPI_TAG));
      }
    }
  }

  long long outstanding() const override { return outstanding_; }

  // every rank gets one stop and answers with its bye (one that said bye already is not waited
  // for); what comes before a bye (requests, rows of a stopped sweep) is dropped
  void stop() override {
    if (stopped_) return;
    stopped_ = true;
    agreeOnce();  // a sweep without a case to run (all in the journal) never polled
    if (!started_) return;
    for (int r = 1; r < state.size; ++r) out_.text(r, kStop, "");
    for (int r = 1; r < state.size; ++r)
      while (!bye_[static_cast<std::size_t>(r)]) {
        const MPI_Status st = waitFor(r);
        receiveText(st);
        if (st.MPI_TAG == kBye) bye_[static_cast<std::size_t>(r)] = true;
      }
    out_.flush();  // the stops and the last answers: every rank takes them before it returns
  }

 private:
  // the setup agreement, at the first poll or stop: runSweep has checked the cases meanwhile, and
  // the other ranks too. A rank that failed its setup ends the sweep (all of them returned)
  void agreeOnce() {
    if (agreed_) return;
    agreed_ = true;
    const Agreement a = agree(0, "", identity_);
    started_ = a.status == 0;
    if (started_) return;
    const std::string what = lineOfRank(a.line, a.first).second;  // main prints its kind
    if (a.status == 2) throw InputError(what);
    throw std::runtime_error(what);
  }

  std::string identity_;                     // of rank 0's sweep
  Outbox out_;
  std::vector<std::set<long long>> given_;  // per rank: the cases handed out, not yet finished
  std::vector<bool> bye_;
  long long outstanding_ = 0;
  bool agreed_ = false, started_ = false, stopped_ = false;
};

// ---- ranks > 0 ----

// the rank's worker threads and what they share with its main thread (the only one calling MPI)
class RankWorkers {
 public:
  RankWorkers(const SweepCases& cases, const Model& model, int threads, const std::string& trajectories_dir)
      : cases_(cases), model_(model), trajectories_dir_(trajectories_dir) {
    for (int t = 0; t < threads; ++t) pool_.emplace_back([this, t] { work(t); });
  }
  ~RankWorkers() { close(); }

  // no more cases for the threads: each returns after its current case (its row still kept)
  void close() {
    {
      const std::lock_guard<std::mutex> g(m_);
      closing_ = true;
    }
    has_work_.notify_all();
    for (std::thread& t : pool_)
      if (t.joinable()) t.join();
  }
  void add(long long i) {
    {
      const std::lock_guard<std::mutex> g(m_);
      queue_.push_back(i);
    }
    has_work_.notify_one();
  }
  struct Taken {
    std::vector<std::string> rows;
    std::string failure;
    std::size_t held = 0;  // cases queued or running
  };
  // the rows finished so far, the first failure, the cases held. Waits for a row: up to 1 ms when
  // no case is queued (a thread may be waiting for rank 0's answer, to be read at once), else up
  // to 10 ms or until the queue runs empty (the main thread need not wake more often)
  Taken take() {
    std::unique_lock<std::mutex> lock(m_);
    if (queue_.empty())
      main_wake_.wait_for(lock, std::chrono::milliseconds(1), [&] { return !rows_.empty() || !failure_.empty(); });
    else
      main_wake_.wait_for(lock, std::chrono::milliseconds(10),
                        [&] { return !rows_.empty() || !failure_.empty() || queue_.empty(); });
    Taken t;
    t.rows.swap(rows_);
    t.failure = failure_;
    t.held = queue_.size() + static_cast<std::size_t>(running_);
    return t;
  }

 private:
  void work(int t) {
    const int worker = state.rank * kWorkerStride + t;
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      has_work_.wait(lock, [&] { return closing_ || !queue_.empty(); });
      if (closing_) return;
      const long long i = queue_.front();
      queue_.pop_front();
      ++running_;
      if (queue_.empty()) main_wake_.notify_one();  // the main thread looks for rank 0's answers more often
      lock.unlock();
      std::string text, failure;
      try {
        // --keep-trajectories: the plan file written before the row is sent (rank 0 journals it)
        text = sweepRowText(runSweepCase(cases_, model_, i, worker,
                                         trajectories_dir_.empty() ? "" : sweepTrajectoryPath(trajectories_dir_, i)));
      } catch (const std::exception& e) {  // not a case's own failure (those are rows)
        failure = "case " + std::to_string(i) + ": " + e.what();
      } catch (...) {
        failure = "case " + std::to_string(i) + ": an unknown exception";
      }
      lock.lock();
      --running_;
      if (failure.empty()) rows_.push_back(std::move(text));
      else if (failure_.empty()) failure_ = failure;
      main_wake_.notify_one();
    }
  }

  const SweepCases& cases_;
  const Model& model_;
  const std::string trajectories_dir_;  // "" without --keep-trajectories
  std::mutex m_;
  std::condition_variable has_work_, main_wake_;
  std::deque<long long> queue_;
  std::vector<std::string> rows_;
  std::string failure_;
  int running_ = 0;
  bool closing_ = false;
  std::vector<std::thread> pool_;
};

}  // namespace

bool underMpiLauncher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK");
}

Session::Session() {
  if (!underMpiLauncher()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);  // errors here are fatal
  state.active = true;
  if (provided < MPI_THREAD_FUNNELED) {
    std::fprintf(stderr, "rnsim: MPI provides thread support level %d, MPI_THREAD_FUNNELED (%d) is needed\n",
                 provided, MPI_THREAD_FUNNELED);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Comm_dup(MPI_COMM_WORLD, &state.comm);
  MPI_Comm_set_errhandler(state.comm, MPI_ERRORS_RETURN);
  MPI_Comm_rank(state.comm, &state.rank);
  MPI_Comm_size(state.comm, &state.size);
  if (state.rank > 0) {
    state.cout_buf = std::cout.rdbuf(nullptr);  // a stream without a buffer writes nothing
    state.cerr_buf = std::cerr.rdbuf(nullptr);
  }
}

Session::~Session() {
  if (!state.active) return;
  if (state.rank > 0) {
    std::cout.rdbuf(state.cout_buf);
    std::cerr.rdbuf(state.cerr_buf);
  }
  std::cout.flush();
  std::cerr.flush();
  MPI_Comm_free(&state.comm);
  MPI_Finalize();
  state.active = false;
}

int rank() { return state.rank; }
int ranks() { return state.size; }

bool setupPending() { return state.active && state.size > 1 && !state.agreed; }

int agreeSetup(int status, const std::string& line) {
  return setupPending() ? report(agree(status, line, "")) : status;
}

namespace {

// a rank > 0 after the agreement: asks rank 0 for cases, runs them on its threads, sends each row,
// until rank 0 says stop; its exit status (1 after a failure, which rank 0 reports). Never throws
int runWorkerRank(const SweepCases& cases, const Model& model, int threads, const std::string& trajectories_dir) {
  int threads_here = threads > 0 ? threads : 1;
#ifdef RNSIM_CHECK_MALLOC
  threads_here = 1;  // as runSweep: Eigen's no-malloc flag is process-wide
#endif
  try {
    Outbox out;  // declared before the workers: their destructor joins the threads first
    RankWorkers workers(cases, model, threads_here, trajectories_dir);
    const std::size_t ahead = static_cast<std::size_t>(threads_here) + 2;  // cases in hand
    std::size_t asked = 0;  // requests not yet answered
    bool none_left = false, stopped = false, failed = false;
    while (!stopped) {
      MPI_Status st;
      while (!stopped && probe(0, st)) {
        if (st.MPI_TAG == kCase) {
          const long long i = receiveIndex(st);
          --asked;
          if (i >= 0) workers.add(i);
          else none_left = true;
        } else {  // kStop
          receiveText(st);
          stopped = true;
        }
      }
      if (stopped) break;
      RankWorkers::Taken t = workers.take();
      out.progress();
      for (std::string& row : t.rows) out.text(0, kRow, std::move(row));
      if (!t.failure.empty()) {
        out.text(0, kFail, t.failure);
        failed = true;
        break;
      }
      if (none_left && asked == 0 && t.held == 0) break;  // every row sent
      for (; !none_left && t.held + asked < ahead; ++asked) out.text(0, kRequest, "");
    }
    workers.close();  // a stopped or failed rank's running cases finish, their rows dropped
    out.text(0, kBye, "");
    while (!stopped) {  // rank 0's one stop; answers to requests before it are dropped
      const MPI_Status st = waitFor(0);
      if (st.MPI_TAG == kCase) receiveIndex(st);
      else {
        receiveText(st);
        stopped = st.MPI_TAG == kStop;
      }
    }
    out.flush();  // rank 0 takes every message up to the bye
    return failed ? 1 : 0;
  } catch (const std::exception& e) {
    // rank 0 cannot be told (or the protocol broke): say it here and end the job
    std::fprintf(stderr, "rnsim: rank %d: %s (aborting the MPI job)\n", state.rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

}  // namespace

int startSweepRanks(const SweepCases& cases, const Model& model, const std::string& identity,
                    SweepOptions& run, std::unique_ptr<SweepRemote>& remote) {
  if (!setupPending()) return -1;  // no MPI, or one rank: a threaded run
  if (run.threads == 0) run.threads = 1;  // one thread per rank
  if (state.rank == 0 && !run.dry_run) {
    remote = std::make_unique<RanksRemote>(identity);
    return -1;
  }
  checkSweepCases(cases, model);  // as rank 0's runSweep does, at the same time
  if (const int status = report(agree(0, "", identity))) return status;
  if (state.rank == 0) return -1;  // a dry run: rank 0 prints it
  return run.dry_run ? 0 : runWorkerRank(cases, model, run.threads, run.trajectories_dir);
}

}  // namespace rnsim::mpi
