#include "parallel/ranks.hpp"

#include <cstdlib>
#include <string>

#ifdef BREAKSIM_HAVE_MPI
#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <deque>
#include <exception>
#include <iostream>
#include <memory>
#include <mutex>
#include <new>
#include <numeric>
#include <thread>
#include <utility>

#include <time.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "model/tavares.hpp"
#include "parallel/codec.hpp"
#include "sim/drop.hpp"
#endif

namespace breaksim::parallel {

namespace {

// The size and rank the launcher gives the process (Open MPI's mpirun, or a PMI launcher such
// as MPICH's or Slurm's); size 1 when it was not started by one.
int launcher_value(const char* open_mpi, const char* pmi, int fallback) {
  for (const char* name : {open_mpi, pmi}) {
    if (const char* v = std::getenv(name)) return std::atoi(v);
  }
  return fallback;
}

}  // namespace

#ifndef BREAKSIM_HAVE_MPI

bool built_with_mpi() { return false; }

Session::Session(int&, char**&) {
  size_ = launcher_value("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", 1);
  rank_ = launcher_value("OMPI_COMM_WORLD_RANK", "PMI_RANK", 0);
  if (size_ > 1) {
    // Every rank would run the whole command and write the same outputs: refuse instead.
    startup_error_ =
        "this breaksim was built without MPI (configure with -DBREAKSIM_MPI=ON and libopenmpi-dev "
        "installed); run it without mpirun";
  }
}

Session::~Session() = default;

int Session::serve() { return 0; }

void Session::finish() { finished_ = true; }

#else

bool built_with_mpi() { return true; }

namespace {

enum Tag : int {
  kTagSpecs = 1,   // rank 0 -> worker: the specs of a run (codec encode_specs)
  kTagReady = 2,   // worker -> rank 0: int, the worker's thread count for the run
  kTagJob = 3,     // rank 0 -> worker: 3 x int64 (job index, spec, lane)
  kTagResult = 4,  // worker -> rank 0: ResultHeader, then codec encode_lane
  kTagError = 5,   // worker -> rank 0: codec encode_error
  kTagStop = 6,    // rank 0 -> worker: no payload
};

using SteadyClock = std::chrono::steady_clock;

// What rank 0 needs of a lane output while the run goes on; the rest is decoded at the end.
struct ResultHeader {
  std::int64_t job = 0;
  double seconds = 0, cpu_seconds = 0;  // the lane's wall and CPU time (unit: s)
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int resolve_threads(int threads, std::size_t jobs) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min(threads, static_cast<int>(std::max<std::size_t>(1, jobs))));
}

Bytes receive(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_BYTE, &n);
  Bytes b(static_cast<std::size_t>(n));
  MPI_Recv(b.data(), n, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return b;
}

void send(const Bytes& b, int to, int tag) { MPI_Send(b.data(), static_cast<int>(b.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD); }

char error_kind(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const InputError&) {
    return 'i';
  } catch (const std::bad_alloc&) {
    return 'm';
  } catch (...) {
    return 'e';
  }
}

std::string error_text(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown exception";
  }
}

/// Threads of one process running lanes from a queue (rank 0: the run's queue; workers: the
/// lanes rank 0 sent). Only the owning thread calls MPI; the pool never does.
class LanePool {
public:
  struct Done {
    std::size_t job = 0;
    int lane = 0;
    sim::LaneOutput output;
    std::exception_ptr error;
  };

  LanePool(const std::vector<sim::DropSpec>& specs, int threads, SteadyClock::time_point t0) : specs_(specs), t0_(t0) {
    for (int k = 0; k < threads; ++k) threads_.emplace_back([this] { work(); });
  }
  ~LanePool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
      queue_.clear();
    }
    work_cv_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  LanePool(const LanePool&) = delete;
  LanePool& operator=(const LanePool&) = delete;

  void push(std::size_t job, const sim::LaneJob& lane) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.emplace_back(job, lane);
    }
    work_cv_.notify_one();
  }
  /// Takes the next queued job for another rank; false if none is left.
  bool take(std::size_t& job, sim::LaneJob& lane) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) return false;
    job = queue_.front().first;
    lane = queue_.front().second;
    queue_.pop_front();
    return true;
  }
  /// Drops the queued jobs; returns how many.
  std::size_t cancel() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t n = queue_.size();
    queue_.clear();
    return n;
  }
  /// The jobs finished since the last call; waits up to `timeout` for one if there is none.
  std::vector<Done> wait(std::chrono::microseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (done_.empty() && timeout.count() > 0) done_cv_.wait_for(lock, timeout, [this] { return !done_.empty(); });
    std::vector<Done> out;
    out.swap(done_);
    return out;
  }

private:
  void work() {
    for (;;) {
      std::pair<std::size_t, sim::LaneJob> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        work_cv_.wait(lock, [this] { return closing_ || !queue_.empty(); });
        if (closing_) return;
        job = queue_.front();
        queue_.pop_front();
      }
      Done d;
      d.job = job.first;
      d.lane = job.second.lane;
      try {
        d.output = sim::run_timed_lane(specs_, job.second, t0_);
      } catch (...) {
        d.error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.push_back(std::move(d));
      }
      done_cv_.notify_one();
    }
  }

  const std::vector<sim::DropSpec>& specs_;
  SteadyClock::time_point t0_;
  std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  std::deque<std::pair<std::size_t, sim::LaneJob> > queue_;
  std::vector<Done> done_;
  bool closing_ = false;
  std::vector<std::thread> threads_;
};

// How long the thread that talks MPI sleeps between polls: MPI's own blocking calls spin, which
// would take a core from the lanes.
constexpr std::chrono::microseconds kPollBusy{1000}, kPollIdle{5000};

/// Rank 0's executor: its own threads and the other ranks take lanes from one queue.
class RankExecutor : public sim::LaneExecutor {
public:
  explicit RankExecutor(int size) : size_(size) {}

  void run(const std::vector<sim::DropSpec>& specs, const std::vector<sim::LaneJob>& jobs, int threads,
           SteadyClock::time_point t0, std::vector<sim::LaneOutput>& outputs,
           const std::function<void(int, int)>& progress) override {
    const int workers = size_ - 1;
    const std::size_t total = jobs.size();
    // Costliest lanes first (a breaking lane costs about 100 unbroken ones), so that the last
    // lanes handed out are short: the estimate is the model's P0 at the nominal energy.
    std::vector<double> cost(specs.size(), 1.0);
    for (std::size_t k = 0; k < specs.size(); ++k) {
      const double e = 0.5 * specs[k].impact_velocity * specs[k].impact_velocity;
      try {
        cost[k] = 1 + 99 * model::breakage_probability(specs[k].material, specs[k].size, e);
      } catch (const std::exception&) {
        cost[k] = 1;  // left to the lane to report
      }
    }
    std::vector<std::size_t> order(total);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return cost[jobs[a].spec] > cost[jobs[b].spec]; });

    const Bytes spec_bytes = encode_specs(specs, threads);
    for (int r = 1; r <= workers; ++r) send(spec_bytes, r, kTagSpecs);
    // BREAKSIM_MPI_ROOT_LANES=0: rank 0 only hands out lanes and gathers (for many ranks, or
    // to check that every lane can come from another rank).
    const char* root_lanes = std::getenv("BREAKSIM_MPI_ROOT_LANES");
    const bool root_runs_lanes = !root_lanes || std::string(root_lanes) != "0";
    LanePool pool(specs, root_runs_lanes ? resolve_threads(threads, total) : 0, t0);
    for (std::size_t j : order) pool.push(j, jobs[j]);

    std::vector<int> lanes(static_cast<std::size_t>(size_), 0);
    std::vector<double> lane_seconds(static_cast<std::size_t>(size_), 0.0), lane_cpu(lane_seconds);
    // The outputs of other ranks, kept as received and decoded after the last lane on every
    // thread: rank 0's one MPI thread only receives and hands out lanes while the run goes on.
    std::vector<Bytes> received(total);
    std::vector<double> arrived(total, 0.0);
    double gather_seconds = 0, gather_cpu_seconds = 0, received_bytes = 0, largest_message = 0, longest_lane = 0;
    int ready = 0;
    std::size_t completed = 0, expected = total;
    char kind = 0;
    std::string error;
    auto fail = [&](char k, const std::string& message) {
      if (kind == 0) {
        kind = k;
        error = message;
      }
      expected -= pool.cancel();
    };
    auto send_job = [&](int r) {
      std::size_t j = 0;
      sim::LaneJob lane;
      if (kind != 0 || !pool.take(j, lane)) return false;
      const std::int64_t msg[3] = {static_cast<std::int64_t>(j), static_cast<std::int64_t>(lane.spec), lane.lane};
      MPI_Send(msg, 3, MPI_INT64_T, r, kTagJob, MPI_COMM_WORLD);
      return true;
    };
    std::size_t reported = total + 1;
    while (ready < workers || completed < expected) {
      bool any = false;
      for (;;) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
        if (!flag) break;
        any = true;
        const auto g0 = SteadyClock::now();
        const double c0 = thread_cpu_seconds();
        const int r = st.MPI_SOURCE;
        Bytes b = receive(st);
        received_bytes += static_cast<double>(b.size());
        largest_message = std::max(largest_message, static_cast<double>(b.size()));
        if (st.MPI_TAG == kTagReady) {
          ++ready;
          int worker_threads = 1;
          if (b.size() == sizeof(int)) std::memcpy(&worker_threads, b.data(), sizeof(int));
          // Two lanes per thread in flight: a worker never waits for its next lane.
          for (int k = 0; k < 2 * worker_threads && send_job(r); ++k) {
          }
        } else if (st.MPI_TAG == kTagResult) {
          ResultHeader h;
          if (b.size() >= sizeof h) std::memcpy(&h, b.data(), sizeof h);
          const std::size_t j = static_cast<std::size_t>(h.job);
          ++completed;
          if (b.size() < sizeof h || h.job < 0 || j >= total || !received[j].empty()) {
            fail('e', "MPI message from rank " + std::to_string(r) + ": not a lane output of this run");
            continue;
          }
          // On this clock: the lane ended when its output arrived.
          arrived[j] = std::chrono::duration<double>(SteadyClock::now() - t0).count();
          received[j] = std::move(b);
          ++lanes[static_cast<std::size_t>(r)];
          lane_seconds[static_cast<std::size_t>(r)] += h.seconds;
          longest_lane = std::max(longest_lane, h.seconds);
          lane_cpu[static_cast<std::size_t>(r)] += h.cpu_seconds;
          send_job(r);
        } else if (st.MPI_TAG == kTagError) {
          char k = 'e';
          std::string message;
          const std::size_t j = decode_error(b, k, message);
          ++completed;
          fail(k, "drop " + std::to_string(jobs.at(j).lane) + " (rank " + std::to_string(r) + "): " + message);
        }
        gather_seconds += std::chrono::duration<double>(SteadyClock::now() - g0).count();
        gather_cpu_seconds += thread_cpu_seconds() - c0;
      }
      for (LanePool::Done& d : pool.wait(any ? std::chrono::microseconds(0) : kPollBusy)) {
        ++completed;
        if (d.error) {
          fail(error_kind(d.error), "drop " + std::to_string(d.lane) + ": " + error_text(d.error));
        } else {
          ++lanes[0];
          lane_seconds[0] += d.output.t_end - d.output.t_start;
          longest_lane = std::max(longest_lane, d.output.t_end - d.output.t_start);
          lane_cpu[0] += d.output.cpu_seconds;
          outputs[d.job] = std::move(d.output);
        }
      }
      if (progress && kind == 0 && completed != reported) {
        reported = completed;
        progress(static_cast<int>(completed), static_cast<int>(total));
      }
    }
    const auto d0 = SteadyClock::now();
    if (kind == 0) decode_all(received, arrived, threads, outputs);
    const double decode_seconds = std::chrono::duration<double>(SteadyClock::now() - d0).count();
    if (std::getenv("BREAKSIM_MPI_STATS")) {
      const double mean = std::accumulate(lane_seconds.begin(), lane_seconds.end(), 0.0) / size_;
      const double busiest = *std::max_element(lane_seconds.begin(), lane_seconds.end());
      const nlohmann::json j = {{"ranks", size_},
                                {"lanes", total},
                                {"wall_seconds", std::chrono::duration<double>(SteadyClock::now() - t0).count()},
                                {"gather_seconds", gather_seconds},
                                {"gather_cpu_seconds", gather_cpu_seconds},
                                {"decode_seconds", decode_seconds},
                                {"received_bytes", received_bytes},
                                {"largest_message_bytes", largest_message},
                                {"lanes_per_rank", lanes},
                                {"lane_seconds_per_rank", lane_seconds},
                                {"lane_cpu_seconds_per_rank", lane_cpu},
                                {"longest_lane_seconds", longest_lane},
                                {"load_balance", mean > 0 ? busiest / mean : 1.0}};
      std::cerr << "breaksim-mpi-stats " << j.dump() << "\n";
    }
    if (kind == 'i') throw InputError(error);
    if (kind == 'm') throw std::bad_alloc();
    if (kind != 0) throw std::runtime_error(error);
  }

private:
  // Decodes the outputs received from other ranks on `threads` threads (after the run: they are
  // free), each into its lane's slot, with its times on this clock.
  static void decode_all(std::vector<Bytes>& received, const std::vector<double>& arrived, int threads,
                         std::vector<sim::LaneOutput>& outputs) {
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::exception_ptr error;
    auto work = [&] {
      for (std::size_t j = next++; j < received.size(); j = next++) {
        if (received[j].empty()) continue;
        try {
          const Bytes body(received[j].begin() + static_cast<std::ptrdiff_t>(sizeof(ResultHeader)), received[j].end());
          sim::LaneOutput o;
          if (decode_lane(body, o) != j) throw std::runtime_error("MPI message: a lane output under another job");
          const double seconds = o.t_end - o.t_start;
          o.t_end = arrived[j];
          o.t_start = arrived[j] - seconds;
          outputs[j] = std::move(o);
        } catch (const std::exception& e) {
          // A message that does not decode is a fault of the program, not of the input.
          std::lock_guard<std::mutex> lock(mutex);
          if (!error) error = std::make_exception_ptr(std::runtime_error(e.what()));
        }
        Bytes().swap(received[j]);
      }
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < resolve_threads(threads, received.size()); ++k) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }

  int size_;
};

std::unique_ptr<RankExecutor> g_executor;

// Test hook: BREAKSIM_MPI_FAULT=throw makes rank 1 fail its first lane with an exception,
// BREAKSIM_MPI_FAULT=kill makes it die by SIGKILL there (a killed rank).
void injected_fault(int rank) {
  const char* f = std::getenv("BREAKSIM_MPI_FAULT");
  if (rank != 1 || !f) return;
  if (std::string(f) == "kill") std::raise(SIGKILL);
  if (std::string(f) == "throw") throw std::runtime_error("injected fault (BREAKSIM_MPI_FAULT)");
}

}  // namespace

Session::Session(int& argc, char**& argv) {
  if (launcher_value("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", 1) <= 1) return;  // not under mpirun: as today
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED) {
    startup_error_ = "the MPI library does not support threads (MPI_THREAD_SERIALIZED)";
    return;
  }
  if (rank_ == 0 && size_ > 1) {
    g_executor = std::make_unique<RankExecutor>(size_);
    sim::set_lane_executor(g_executor.get());
  }
}

Session::~Session() { finish(); }

int Session::serve() {
  std::vector<sim::DropSpec> specs;
  std::unique_ptr<LanePool> pool;
  std::string spec_error;
  char spec_error_kind = 0;
  int outstanding = 0;
  bool first_lane = true;
  for (;;) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      const Bytes b = receive(st);
      if (st.MPI_TAG == kTagStop) break;
      if (st.MPI_TAG == kTagSpecs) {
        pool.reset();
        spec_error.clear();
        spec_error_kind = 0;
        int threads = 0;
        std::size_t total = 0;
        try {
          decode_specs(b, specs, threads);
          for (const sim::DropSpec& s : specs) total += static_cast<std::size_t>(std::max(0, s.count));
        } catch (...) {
          spec_error_kind = error_kind(std::current_exception());
          spec_error = error_text(std::current_exception());
          specs.clear();
        }
        const int n = resolve_threads(threads, total);
        if (spec_error_kind == 0) pool = std::make_unique<LanePool>(specs, n, SteadyClock::now());
        MPI_Send(&n, static_cast<int>(sizeof n), MPI_BYTE, 0, kTagReady, MPI_COMM_WORLD);
      } else if (st.MPI_TAG == kTagJob && b.size() == 3 * sizeof(std::int64_t)) {
        std::int64_t msg[3];
        std::memcpy(msg, b.data(), sizeof msg);
        const std::size_t job = static_cast<std::size_t>(msg[0]);
        const sim::LaneJob lane{static_cast<std::size_t>(msg[1]), static_cast<int>(msg[2])};
        char kind = spec_error_kind;
        std::string message = spec_error;
        if (kind == 0 && first_lane) {
          first_lane = false;
          try {
            injected_fault(rank_);
          } catch (const std::exception& e) {
            kind = 'e';
            message = e.what();
          }
        }
        if (kind == 0 && (!pool || lane.spec >= specs.size())) {
          kind = 'e';
          message = "a lane of no run";
        }
        if (kind != 0) {
          send(encode_error(job, kind, message), 0, kTagError);
        } else {
          pool->push(job, lane);
          ++outstanding;
        }
      }
    }
    if (pool && outstanding > 0) {
      for (LanePool::Done& d : pool->wait(flag ? std::chrono::microseconds(0) : kPollBusy)) {
        --outstanding;
        if (d.error) {
          send(encode_error(d.job, error_kind(d.error), error_text(d.error)), 0, kTagError);
        } else {
          const ResultHeader h{static_cast<std::int64_t>(d.job), d.output.t_end - d.output.t_start, d.output.cpu_seconds};
          Bytes msg(sizeof h);
          std::memcpy(msg.data(), &h, sizeof h);
          const Bytes body = encode_lane(d.job, d.output);
          msg.insert(msg.end(), body.begin(), body.end());
          send(msg, 0, kTagResult);
        }
      }
    } else if (!flag) {
      std::this_thread::sleep_for(kPollIdle);
    }
  }
  pool.reset();
  finish();
  return 0;
}

void Session::finish() {
  if (finished_) return;
  finished_ = true;
  if (!mpi_) return;
  if (rank_ == 0 && g_executor) {
    sim::set_lane_executor(nullptr);
    g_executor.reset();
    for (int r = 1; r < size_; ++r) MPI_Send(nullptr, 0, MPI_BYTE, r, kTagStop, MPI_COMM_WORLD);
  }
  MPI_Finalize();
}

#endif

}  // namespace breaksim::parallel
