#include "mpi_session.hpp"

#include "accumcl/output_file.hpp"

#include "accumcl/error.hpp"

#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#ifdef ACCUMCL_HAVE_MPI
#include <mpi.h>
#endif

namespace accumcl::cli::mpi {
namespace {

bool g_mpi_flag = false;

// The launchers' variables: Open MPI's mpirun, PMIx (Open MPI 4/5, `srun
// --mpi=pmix`), PMI-1/2 (MPICH's hydra, `srun --mpi=pmi2`), MVAPICH.
constexpr const char* kLauncherVariables[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE",
                                              "PMI_RANK", "MV2_COMM_WORLD_SIZE"};

// The rank the launcher gave this process, read from its environment.
[[maybe_unused]] int rank_from_environment() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "MV2_COMM_WORLD_RANK"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return 0;
}

}  // namespace

void add_mpi_flag(CLI::App& app) {
  app.add_flag("--mpi", g_mpi_flag,
               "Run as one rank of an MPI job (implied when mpirun or srun started the process)");
}

std::string launcher_variable() {
  for (const char* v : kLauncherVariables)
    if (std::getenv(v)) return v;
  return "";
}

Session& Session::get() {
  static Session session;
  return session;
}

#ifdef ACCUMCL_HAVE_MPI

Session::Session() {
  if (!g_mpi_flag && launcher_variable().empty()) return;
  int ready = 0;
  MPI_Initialized(&ready);
  if (!ready) {
    MPI_Init(nullptr, nullptr);
    initialized_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  active_ = true;
  g_prints_once = rank_ == 0;
  accumcl::interrupts_as_rank(rank_ == 0);
}

Session::~Session() {
  if (!initialized_) return;
  int done = 0;
  MPI_Finalized(&done);
  if (!done) MPI_Finalize();
}

void Session::agree(const std::exception_ptr& failure) {
  if (!active_) {
    if (failure) std::rethrow_exception(failure);
    return;
  }
  const int mine = failure ? rank_ : size_;
  int first = size_;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size_) return;
  int status = 1;
  if (rank_ == first) {
    std::string line;
    status = failure_status(failure, line);
    std::cout.flush();
    if (!line.empty()) std::cerr << line << std::endl;
  }
  MPI_Bcast(&status, 1, MPI_INT, first, MPI_COMM_WORLD);
  // Once one rank exits non-zero, the launcher ends the others with SIGTERM;
  // they are leaving anyway, with the agreed status: the interrupt's line
  // ("interrupted by SIGTERM") would only be a second message. Every rank
  // drops the interrupts (accumcl::ignore_interrupts: SIG_IGN alone does not
  // do it while the interrupt thread waits for them) before any rank leaves
  // (the barrier), else a slow rank could still take the launcher's SIGTERM.
  // A rank that hangs on its way out still gets the launcher's SIGKILL.
  std::signal(SIGTERM, SIG_IGN);
  accumcl::ignore_interrupts();
  MPI_Barrier(MPI_COMM_WORLD);
  throw Exit{status};
}

std::int64_t Session::sum(std::int64_t v) const {
  if (!active_) return v;
  std::int64_t r = 0;
  MPI_Allreduce(&v, &r, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return r;
}

double Session::sum(double v) const {
  if (!active_) return v;
  double r = 0;
  MPI_Allreduce(&v, &r, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return r;
}

std::int64_t Session::max(std::int64_t v) const {
  if (!active_) return v;
  std::int64_t r = 0;
  MPI_Allreduce(&v, &r, 1, MPI_INT64_T, MPI_MAX, MPI_COMM_WORLD);
  return r;
}

std::vector<std::vector<std::uint8_t>> Session::gather(const std::vector<std::uint8_t>& mine) const {
  if (!active_) return {mine};
  // MPI counts are ints: a part over 2 GiB goes in pieces of 1 GiB.
  constexpr std::size_t kPiece = std::size_t(1) << 30;
  const auto n = static_cast<long long>(mine.size());
  std::vector<long long> sizes(root() ? static_cast<std::size_t>(size_) : 0);
  MPI_Gather(&n, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  std::vector<std::vector<std::uint8_t>> all;
  if (root()) {
    all.resize(static_cast<std::size_t>(size_));
    all[0] = mine;
    for (int r = 1; r < size_; ++r) {
      std::vector<std::uint8_t>& b = all[static_cast<std::size_t>(r)];
      b.resize(static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)]));
      for (std::size_t at = 0; at < b.size(); at += kPiece)
        MPI_Recv(b.data() + at, static_cast<int>(std::min(kPiece, b.size() - at)), MPI_BYTE, r, 0,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
  } else {
    for (std::size_t at = 0; at < mine.size(); at += kPiece)
      MPI_Send(mine.data() + at, static_cast<int>(std::min(kPiece, mine.size() - at)), MPI_BYTE, 0,
               0, MPI_COMM_WORLD);
  }
  return all;
}

std::vector<std::uint8_t> Session::broadcast(std::vector<std::uint8_t> bytes) const {
  if (!active_) return bytes;
  constexpr std::size_t kPiece = std::size_t(1) << 30;
  long long n = static_cast<long long>(bytes.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  bytes.resize(static_cast<std::size_t>(n));
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE,
              0, MPI_COMM_WORLD);
  return bytes;
}

#else  // built without MPI: every process is a session of one

Session::Session() {
  if (g_mpi_flag)
    throw InputError("--mpi: this accumcl was built without MPI (install libopenmpi-dev "
                     "openmpi-bin and rebuild)");
  const std::string v = launcher_variable();
  if (!v.empty() && rank_from_environment() == 0)
    warn("started by an MPI launcher (" + v + " is set), but this accumcl was built without "
         "MPI: every process runs the whole command");
}

Session::~Session() = default;

void Session::agree(const std::exception_ptr& failure) {
  if (failure) std::rethrow_exception(failure);
}
std::int64_t Session::sum(std::int64_t v) const { return v; }
double Session::sum(double v) const { return v; }
std::int64_t Session::max(std::int64_t v) const { return v; }
std::vector<std::vector<std::uint8_t>> Session::gather(const std::vector<std::uint8_t>& mine) const {
  return {mine};
}
std::vector<std::uint8_t> Session::broadcast(std::vector<std::uint8_t> bytes) const { return bytes; }

#endif

std::string ranks_text() {
  const Session& s = Session::get();
  if (!s.active()) return "";
  return ", on " + std::to_string(s.size()) + (s.size() == 1 ? " rank" : " ranks");
}

}  // namespace accumcl::cli::mpi
