// The MPI layer of the distributed commands (render, study, resample): which
// process this is, the collective agreement on failures, and the few
// collectives the commands need. Only mpi_session.cpp includes <mpi.h>; built
// without MPI (CMake says "MPI off") every process is a session of one.
// docs/cluster.md.
//
// A session is active when the process was started by an MPI launcher
// (mpirun/mpiexec of Open MPI or MPICH, Slurm's srun with PMI or PMIx: the
// environment says so) or the command got --mpi; otherwise nothing here
// touches MPI and the command behaves exactly as a single process.
//
// Failures: every rank runs the same steps. A step that throws on some rank
// is agreed on by every rank at the end of the step: the lowest failing rank
// prints its one line (failure_status's wording), and every rank throws
// Exit{that rank's status}, so that each exits with it and no rank waits in a
// collective for one that left. Ranks therefore call step() the same number
// of times, and the data collectives only between steps.
#pragma once

#include "command.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

namespace accumcl::cli::mpi {

// Adds --mpi ("run as one rank of an MPI job") to a distributed command.
void add_mpi_flag(CLI::App& app);

class Session {
 public:
  // The process's session, MPI initialised on first use when it is active
  // (and finalized at exit).
  static Session& get();

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  // Runs f() on every rank and agrees on the outcome (see above). f may hold
  // steps of its own: an Exit from an inner step passes through unchanged.
  template <class F>
  void step(F&& f) {
    if (!active_) {
      f();
      return;
    }
    std::exception_ptr failure;
    try {
      f();
    } catch (const Exit&) {
      throw;
    } catch (...) {
      failure = std::current_exception();
    }
    agree(failure);
  }

  // The agreement itself: collective; throws Exit when any rank failed.
  void agree(const std::exception_ptr& failure);

  // Collective, before a command's first step: every rank must have been
  // started with the same arguments (set_command_line) and read the same
  // bytes from the files they name. Else rank 0 prints one line naming the
  // first rank that differs and how, and every rank throws Exit{2}.
  void agree_on_command();

  // Data collectives (every rank, between steps). One process: the value.
  std::int64_t sum(std::int64_t v) const;
  double sum(double v) const;
  std::int64_t max(std::int64_t v) const;
  // Rank 0 receives every rank's bytes in rank order (each rank's own
  // length); the other ranks get an empty list.
  std::vector<std::vector<std::uint8_t>> gather(const std::vector<std::uint8_t>& mine) const;
  // Rank 0's bytes on every rank.
  std::vector<std::uint8_t> broadcast(std::vector<std::uint8_t> bytes) const;

  ~Session();

 private:
  Session();
  bool active_ = false;
  bool initialized_ = false;
  int rank_ = 0;
  int size_ = 1;
};

// Runs a distributed command's body: as it is without a session, as one
// step under MPI (so that a failure anywhere ends every rank).
template <class F>
int run(F&& body) {
  Session& s = Session::get();
  int status = 0;
  if (s.active()) s.agree_on_command();
  s.step([&] { status = body(); });
  return status;
}

// The process's arguments (main's argv), for agree_on_command.
void set_command_line(int argc, const char* const* argv);

// What agree_on_command compares: the arguments after the program's name,
// and for each argument that names a regular file (the scene; a
// `file=PATH` inside one, a shutter curve's) its path and the FNV-1a of its
// bytes. Exposed for tests; one line per argument, then per file.
std::string command_description();

// The environment variable that says an MPI launcher started this process
// ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", ...), or "" when none.
std::string launcher_variable();

// ", on 3 ranks" for a summary line under MPI, "" otherwise.
std::string ranks_text();

}  // namespace accumcl::cli::mpi
