// `galileo batch` over MPI: rank 0 hands the cases out one at a time as the other ranks ask
// for work (dynamic load balancing: solve times differ by 100x), and learns each case's
// status with the next request. Each rank writes its cases' files itself, so rank 0 only
// passes indices. MPI is started only when the process was launched by mpirun or srun.
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "batch_command.hpp"

namespace galileo::app {
namespace {

constexpr int kAsk = 1;   // rank -> 0: Request (its last case and status)
constexpr int kGive = 2;  // 0 -> rank: the next case (-1: no more) and its start

struct Request {
  long long last = -1;
  char status[48] = {};
};

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

// MPI, started on first use under a launcher and finalized at exit.
struct Mpi {
  bool on = false;
  int rank = 0, size = 1;
  Mpi() {
    if (!launched_by_mpi()) return;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    on = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
  ~Mpi() {
    int finalized = 0;
    if (on && (MPI_Finalized(&finalized), !finalized)) MPI_Finalize();
  }
};

Mpi& mpi() {
  static Mpi m;
  return m;
}

// Rank 0: waits for the next request without spinning a core (MPI_Recv polls busily), so
// that it can share a machine's cores with the ranks that solve.
MPI_Status wait_request(Request* r) {
  MPI_Request req;
  MPI_Irecv(r, sizeof *r, MPI_BYTE, MPI_ANY_SOURCE, kAsk, MPI_COMM_WORLD, &req);
  MPI_Status st;
  for (int done = 0; MPI_Test(&req, &done, &st), !done;)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return st;
}

}  // namespace

int batch_rank() { return mpi().rank; }
int batch_size() { return mpi().size; }

void abort_batch(int code) {
  if (mpi().on && mpi().size > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

bool run_cases(const std::vector<std::size_t>& todo, const CaseHooks& hooks,
               const std::atomic<bool>* interrupt) {
  const Mpi& m = mpi();
  if (m.size == 1) return run_cases_here(todo, hooks, interrupt);
  if (m.rank == 0) {
    std::size_t next = 0;
    for (int working = m.size - 1; working > 0;) {
      Request r;
      const MPI_Status st = wait_request(&r);
      if (r.last >= 0) hooks.done(static_cast<std::size_t>(r.last), r.status);
      long long give[2] = {-1, -1};  // the case, and the case it starts from
      if (!(interrupt != nullptr && interrupt->load()) && next < todo.size()) {
        give[0] = static_cast<long long>(todo[next++]);
        give[1] = hooks.pick(static_cast<std::size_t>(give[0]));
      }
      if (give[0] < 0) --working;
      MPI_Send(give, 2, MPI_LONG_LONG, st.MPI_SOURCE, kGive, MPI_COMM_WORLD);
    }
    return true;
  }
  Request r;
  for (;;) {
    MPI_Send(&r, sizeof r, MPI_BYTE, 0, kAsk, MPI_COMM_WORLD);
    long long give[2] = {-1, -1};
    MPI_Recv(give, 2, MPI_LONG_LONG, 0, kGive, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (give[0] < 0) break;
    const std::string status = hooks.run(static_cast<std::size_t>(give[0]), give[1]);
    r.last = give[0];
    std::memset(r.status, 0, sizeof r.status);
    std::strncpy(r.status, status.c_str(), sizeof r.status - 1);
  }
  return false;
}

}  // namespace galileo::app
