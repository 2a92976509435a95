#pragma once

// `galileo batch`: many solves of one sweep, each case a `galileo solve` of its own process,
// handed out to the ranks of an MPI job as they free up (or run one after another without
// MPI), resumable, with a results table (docs/batch.md).

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace galileo::app {

struct BatchArgs {
  std::string sweep;  ///< the sweep file
  std::string out;    ///< the batch folder
  bool status = false;
  bool quiet = false;
  const std::atomic<bool>* interrupt = nullptr;
};

/// One case of a sweep: a problem file and the `--set` overrides of its grid point.
struct BatchCase {
  std::string id;  ///< "0000", "0001", ... in the order of expansion
  std::string problem;
  std::vector<std::string> overrides;
  int group = 0;           ///< its problem and `cases` entry: warm starts stay within one
  std::vector<int> point;  ///< its indices on the grid's axes
};

/// A sweep file: its cases, in order (each problem, then each point of the grid's product,
/// the last key fastest, then each entry of `cases`), and whether each case starts from the
/// nearest finished one of its group (`warm_start: nearest`).
struct Sweep {
  std::vector<BatchCase> cases;
  bool warm_start_nearest = false;
};
/// Throws Error at the key.
Sweep read_sweep(const std::string& sweep_file);

/// What run_cases does with a case: `run(i, from)` solves case i (on any rank), starting
/// from finished case `from` (-1: its own guess), and returns its status word; on rank 0,
/// `pick(i)` chooses `from` as case i is handed out, and `done(i, status)` hears each end.
struct CaseHooks {
  std::function<std::string(std::size_t, long long)> run;
  std::function<long long(std::size_t)> pick;
  std::function<void(std::size_t, const std::string&)> done;
};

/// Runs the cases `todo` (indices, as rank 0 sees them). Without MPI (or on one rank) they
/// run one after another here; under mpirun or srun rank 0 hands them out as the other ranks
/// free up (dynamic load balancing), and they solve. Once `interrupt` is set no case is
/// handed out. Returns false on a rank other than 0 (which reports nothing).
bool run_cases(const std::vector<std::size_t>& todo, const CaseHooks& hooks,
               const std::atomic<bool>* interrupt);
/// run_cases in this process alone, one case after another.
bool run_cases_here(const std::vector<std::size_t>& todo, const CaseHooks& hooks,
                    const std::atomic<bool>* interrupt);
/// Ends the MPI job on an error of rank 0 (the others would wait for cases); nothing
/// without MPI.
void abort_batch(int code);
/// This process's rank and the job's size (0 and 1 without MPI).
int batch_rank();
int batch_size();

/// `galileo batch SWEEP --out DIR` and `galileo batch --status DIR`.
int run_batch(const BatchArgs& args);

}  // namespace galileo::app
