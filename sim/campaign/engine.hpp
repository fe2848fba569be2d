// The distributed engine of campaigns and tuning: a list of independent tasks (closed-loop
// runs), each turned into a text record by a work function, spread over the threads of this
// process and, when ars runs under an MPI launcher (mpirun, srun), over its ranks, with dynamic
// load balancing (a rank asks rank 0 for the next task whenever a thread is idle; runs differ in
// length). Rank 0 gathers the records. A record depends only on its task, never on where it
// ran, so the caller's outputs are identical for any number of ranks and threads.
//
// Without MPI at build time (CMake did not find it) or without a launcher, there is one rank.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace ars::campaign {

/// MPI for the lifetime of this object, when this process was started by an MPI launcher
/// (OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK in the environment) and ars was built with
/// MPI; otherwise nothing. One per process, in main().
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

/// This process's rank and the number of ranks (0 and 1 without MPI).
int rank();
int ranks();
/// Whether this build has MPI.
bool built_with_mpi();
/// Why this process cannot go on, or "": started by mpirun or srun as one of several processes
/// in a build without MPI (each would run the whole campaign into the same folder).
std::string launch_problem();

/// Rank 0's `text` on every rank (collective; `text` itself without MPI).
std::string broadcast_from_root(const std::string& text);

/// The work of one task: its record (any text). An exception is reported by distribute().
using Work = std::function<std::string(std::size_t task)>;
/// Called on rank 0, in the calling thread, as each record arrives (in completion order).
using Done = std::function<void(std::size_t task, const std::string& record)>;

/// Runs `work` for each task of `todo` (rank 0's list; the other ranks' lists are ignored) on
/// `threads` threads per rank (>= 1) over every rank; collective: every rank calls it with
/// the same work. On rank 0 `done` receives each record. If a task throws, the other tasks
/// still run and the first error (in task order) is rethrown on rank 0 at the end.
void distribute(const std::vector<std::size_t>& todo, int threads, const Work& work,
                const Done& done);

/// Tasks 0..n-1 over every rank and thread; every rank returns all the records, in task order
/// (for the tuner, whose every rank runs the same optimiser). A task's exception is rethrown
/// on every rank.
std::vector<std::string> distribute_all(std::size_t n, int threads, const Work& work);

}  // namespace ars::campaign
