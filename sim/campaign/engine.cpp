#include "sim/campaign/engine.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#ifdef ARS_WITH_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: no MPI C++ bindings to link
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace ars::campaign {

namespace {

// A record that carries a task's exception instead of a result.
constexpr char kErrorMark = '\x01';

[[maybe_unused]] bool g_mpi = false;  // MPI_Init was called (only with ARS_WITH_MPI)
int g_rank = 0, g_ranks = 1;

// The threads of one rank: they take tasks from an inbox and leave records in an outbox.
class Pool {
 public:
  explicit Pool(const Work& work, int threads) : work_(work) {
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { loop(); });
  }
  ~Pool() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    more_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  void push(std::size_t task) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      inbox_.push_back(task);
    }
    more_.notify_one();
  }
  /// Threads neither busy nor with a task waiting for them.
  int idle() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(threads_.size()) - busy_ - static_cast<int>(inbox_.size());
  }
  /// Nothing waiting, nothing running, nothing to collect.
  bool empty() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return inbox_.empty() && busy_ == 0 && outbox_.empty();
  }
  /// The records finished since the last call; waits up to `wait` for one.
  std::vector<std::pair<std::size_t, std::string>> take(std::chrono::microseconds wait) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (outbox_.empty() && wait.count() > 0)
      finished_.wait_for(lock, wait, [this] { return !outbox_.empty(); });
    std::vector<std::pair<std::size_t, std::string>> out;
    out.swap(outbox_);
    return out;
  }

 private:
  void loop() {
    for (;;) {
      std::size_t task = 0;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        more_.wait(lock, [this] { return closed_ || !inbox_.empty(); });
        if (inbox_.empty()) return;
        task = inbox_.front();
        inbox_.pop_front();
        ++busy_;
      }
      std::string record;
      try {
        record = work_(task);
      } catch (const std::exception& e) {
        record = std::string(1, kErrorMark) + e.what();
      } catch (...) {
        record = std::string(1, kErrorMark) + "unknown exception";
      }
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        --busy_;
        outbox_.emplace_back(task, std::move(record));
      }
      finished_.notify_one();
    }
  }

  const Work& work_;
  std::mutex mutex_;
  std::condition_variable more_, finished_;
  std::deque<std::size_t> inbox_;
  std::vector<std::pair<std::size_t, std::string>> outbox_;
  int busy_ = 0;
  bool closed_ = false;
  std::vector<std::thread> threads_;
};

// Rank 0's bookkeeping of records: `done` for results, the first error in task order.
struct Collector {
  const Done& done;
  std::map<std::size_t, std::string> errors;
  std::size_t received = 0;
  void operator()(std::size_t task, const std::string& record) {
    ++received;
    if (!record.empty() && record[0] == kErrorMark)
      errors.emplace(task, record.substr(1));
    else
      done(task, record);
  }
  void rethrow() const {
    if (!errors.empty()) throw std::runtime_error(errors.begin()->second);
  }
};

void distribute_local(const std::vector<std::size_t>& todo, int threads, const Work& work,
                      Collector& collect) {
  Pool pool(work, std::max(1, std::min<int>(threads, static_cast<int>(todo.size()))));
  for (std::size_t t : todo) pool.push(t);
  while (collect.received < todo.size())
    for (auto& [task, record] : pool.take(std::chrono::microseconds(100000))) collect(task, record);
}

#ifdef ARS_WITH_MPI
constexpr int kRequest = 1, kAssign = 2, kResult = 3;
// How long an idle rank waits on its own threads before it looks at MPI again. A wait on the
// pool (not a sleep) wakes at once when a run finishes; 2 ms is far below a run's length and keeps
// an idle rank from taking CPU from the threads that simulate (a 200 us sleep cost about 15% of
// a core per rank on this 2-core machine).
constexpr auto kPoll = std::chrono::microseconds(2000);

void distribute_root(const std::vector<std::size_t>& todo, int threads, const Work& work,
                     Collector& collect) {
  std::deque<std::size_t> pending(todo.begin(), todo.end());
  Pool pool(work, threads);
  int stopped = 0;
  std::vector<char> buffer;
  bool active = true;
  while (collect.received < todo.size() || stopped < g_ranks - 1) {
    const auto wait = active ? std::chrono::microseconds(0) : kPoll;
    active = false;
    // This rank's own threads first take from the same queue as every other rank.
    for (int k = pool.idle(); k > 0 && !pending.empty(); --k) {
      pool.push(pending.front());
      pending.pop_front();
      active = true;
    }
    for (auto& [task, record] : pool.take(wait)) {
      collect(task, record);
      active = true;
    }
    for (;;) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) break;
      active = true;
      int bytes = 0;
      MPI_Get_count(&status, MPI_BYTE, &bytes);
      buffer.resize(static_cast<std::size_t>(std::max(bytes, 1)));
      MPI_Recv(buffer.data(), bytes, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      if (status.MPI_TAG == kRequest) {
        std::uint64_t want = 0;
        std::memcpy(&want, buffer.data(), sizeof want);
        std::vector<std::uint64_t> assign;
        while (assign.size() < want && !pending.empty()) {
          assign.push_back(pending.front());
          pending.pop_front();
        }
        if (assign.empty()) ++stopped;
        MPI_Send(assign.data(), static_cast<int>(assign.size() * sizeof(std::uint64_t)), MPI_BYTE,
                 status.MPI_SOURCE, kAssign, MPI_COMM_WORLD);
      } else if (status.MPI_TAG == kResult) {
        std::uint64_t task = 0;
        std::memcpy(&task, buffer.data(), sizeof task);
        collect(static_cast<std::size_t>(task),
                std::string(buffer.data() + sizeof task,
                            static_cast<std::size_t>(bytes) - sizeof task));
      }
    }
  }
}

void distribute_worker(int threads, const Work& work) {
  Pool pool(work, threads);
  bool stopped = false, requested = false;
  std::vector<char> buffer;
  bool active = true;
  for (;;) {
    const auto wait = active ? std::chrono::microseconds(0) : kPoll;
    active = false;
    for (auto& [task, record] : pool.take(wait)) {
      std::string message(sizeof(std::uint64_t), '\0');
      const std::uint64_t t = task;
      std::memcpy(message.data(), &t, sizeof t);
      message += record;
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kResult,
               MPI_COMM_WORLD);
      active = true;
    }
    if (!stopped && !requested) {
      if (const int idle = pool.idle(); idle > 0) {
        const std::uint64_t want = static_cast<std::uint64_t>(idle);
        MPI_Send(&want, sizeof want, MPI_BYTE, 0, kRequest, MPI_COMM_WORLD);
        requested = true;
        active = true;
      }
    }
    if (requested) {
      int flag = 0;
      MPI_Status status;
      MPI_Iprobe(0, kAssign, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        int bytes = 0;
        MPI_Get_count(&status, MPI_BYTE, &bytes);
        buffer.resize(static_cast<std::size_t>(std::max(bytes, 1)));
        MPI_Recv(buffer.data(), bytes, MPI_BYTE, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        const std::size_t count = static_cast<std::size_t>(bytes) / sizeof(std::uint64_t);
        for (std::size_t i = 0; i < count; ++i) {
          std::uint64_t task = 0;
          std::memcpy(&task, buffer.data() + i * sizeof task, sizeof task);
          pool.push(static_cast<std::size_t>(task));
        }
        stopped = count == 0;
        requested = false;
        active = true;
      }
    }
    if (stopped && pool.empty()) return;
  }
}
#endif

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
#ifdef ARS_WITH_MPI
  const bool launched =
      std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
  if (!launched) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_ranks);
  g_mpi = true;
#else
  (void)argc, (void)argv;
#endif
}

MpiSession::~MpiSession() {
#ifdef ARS_WITH_MPI
  if (g_mpi) MPI_Finalize();
  g_mpi = false;
  g_rank = 0, g_ranks = 1;
#endif
}

int rank() { return g_rank; }
int ranks() { return g_ranks; }
bool built_with_mpi() {
#ifdef ARS_WITH_MPI
  return true;
#else
  return false;
#endif
}

std::string launch_problem() {
  if (built_with_mpi()) return {};
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* value = std::getenv(name);
    if (value && std::atoi(value) > 1)
      return std::string("started as one of ") + value + " processes (" + name +
             "), but this build has no MPI (configured without libopenmpi-dev or with "
             "-DARS_WITH_MPI=OFF): every process would run the whole campaign; rebuild with MPI, "
             "or run one process with --jobs N threads";
  }
  return {};
}

std::string broadcast_from_root(const std::string& text) {
#ifdef ARS_WITH_MPI
  if (g_ranks > 1) {
    std::uint64_t size = text.size();
    MPI_Bcast(&size, sizeof size, MPI_BYTE, 0, MPI_COMM_WORLD);
    std::string out = g_rank == 0 ? text : std::string(size, '\0');
    MPI_Bcast(out.data(), static_cast<int>(size), MPI_BYTE, 0, MPI_COMM_WORLD);
    return out;
  }
#endif
  return text;
}

void distribute(const std::vector<std::size_t>& todo, int threads, const Work& work,
                const Done& done) {
  Collector collect{done, {}, 0};
  threads = std::max(1, threads);
#ifdef ARS_WITH_MPI
  if (g_ranks > 1) {
    if (g_rank == 0) {
      distribute_root(todo, threads, work, collect);
      collect.rethrow();
    } else {
      distribute_worker(threads, work);
    }
    return;
  }
#endif
  if (!todo.empty()) distribute_local(todo, threads, work, collect);
  collect.rethrow();
}

std::vector<std::string> distribute_all(std::size_t n, int threads, const Work& work) {
  std::vector<std::size_t> todo(n);
  for (std::size_t i = 0; i < n; ++i) todo[i] = i;
  std::vector<std::string> records(n);
  std::string error;
  try {
    distribute(todo, threads, work,
               [&](std::size_t task, const std::string& record) { records[task] = record; });
  } catch (const std::exception& e) {
    error = e.what();
  }
#ifdef ARS_WITH_MPI
  if (g_ranks > 1) {
    // Rank 0 has every record (or the error): all of it to every rank, lengths first.
    std::vector<std::uint64_t> sizes(n + 1);
    std::string all;
    if (g_rank == 0) {
      for (std::size_t i = 0; i < n; ++i) sizes[i] = records[i].size(), all += records[i];
      sizes[n] = error.size();
      all += error;
    }
    MPI_Bcast(sizes.data(), static_cast<int>(sizes.size() * sizeof(std::uint64_t)), MPI_BYTE, 0,
              MPI_COMM_WORLD);
    std::uint64_t total = 0;
    for (std::uint64_t s : sizes) total += s;
    all.resize(total);
    MPI_Bcast(all.data(), static_cast<int>(total), MPI_BYTE, 0, MPI_COMM_WORLD);
    std::size_t at = 0;
    for (std::size_t i = 0; i < n; ++i) records[i] = all.substr(at, sizes[i]), at += sizes[i];
    error = all.substr(at, sizes[n]);
  }
#endif
  if (!error.empty()) throw std::runtime_error(error);
  return records;
}

}  // namespace ars::campaign
