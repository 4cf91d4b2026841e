#pragma once
/// \file MPI ranks for the lanes of sim::run_drops (the only code that includes mpi.h is
/// ranks.cpp). Under `mpirun -n N`, rank 0 runs the command as a single process would and hands
/// the lanes of every run_drops call, one at a time and costliest first, to the other ranks,
/// which run them on their own threads and send the outputs back; rank 0 runs lanes on its own
/// threads too and assembles every output in lane order, so the results are those of a single
/// process. The other ranks never read a file, write anything or print. Without mpirun (or in a
/// build without MPI) nothing changes.
#include <string>

namespace breaksim::parallel {

/// True when this binary was built with MPI (CMake option BREAKSIM_MPI).
bool built_with_mpi();

/// One per process, made at the start of main (after install_signal_cleanup). When the process
/// was started by mpirun with more than one rank, it initialises MPI and, on rank 0, makes
/// sim::run_drops use the ranks.
class Session {
public:
  Session(int& argc, char**& argv);
  ~Session();  ///< rank 0: finish() if not done
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// True on ranks other than 0: call serve() instead of running the command.
  bool worker() const { return rank_ > 0; }
  /// Non-empty if the process cannot take part (e.g. mpirun of a build without MPI): print it
  /// on rank 0 only and exit with code 3.
  const std::string& startup_error() const { return startup_error_; }
  /// Ranks > 0: runs the lanes rank 0 sends until it says stop; returns the exit code (0).
  int serve();
  /// Rank 0: tells the other ranks to stop; every rank: finalises MPI. Idempotent.
  void finish();

private:
  int rank_ = 0, size_ = 1;
  bool mpi_ = false, finished_ = false;
  std::string startup_error_;
};

}  // namespace breaksim::parallel
