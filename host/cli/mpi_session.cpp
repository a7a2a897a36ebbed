#include "mpi_session.hpp"

#include "accumcl/output_file.hpp"

#include "accumcl/error.hpp"
#include "accumcl/hash.hpp"

#include <algorithm>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string_view>

#ifdef ACCUMCL_HAVE_MPI
#include <mpi.h>
#endif

namespace accumcl::cli::mpi {
namespace {

bool g_mpi_flag = false;
std::vector<std::string> g_arguments;  // argv[1 ..]

using hash::fnv1a;

// The FNV-1a of a regular file's bytes (at most kMaxHashedBytes of them,
// then its size), or nothing when `path` is not one.
constexpr std::uintmax_t kMaxHashedBytes = std::uintmax_t(256) << 20;
std::optional<std::uint64_t> file_hash(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::uint64_t h = fnv1a("");
  std::vector<char> chunk(1 << 16);
  for (std::uintmax_t read = 0; read < kMaxHashedBytes;) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    h = fnv1a(std::string_view(chunk.data(), got), h);
    read += got;
  }
  return fnv1a(std::to_string(std::filesystem::file_size(path, ec)), h);
}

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

void set_command_line(int argc, const char* const* argv) {
  g_arguments.assign(argv + std::min(argc, 1), argv + argc);
}

std::string command_description() {
  std::string d;
  for (const std::string& a : g_arguments) d += "arg " + a + "\n";
  auto file = [&](const std::string& path) {
    if (const auto h = file_hash(path)) d += "file " + hash::hex16(*h) + " " + path + "\n";
  };
  for (const std::string& a : g_arguments) {
    file(a);
    // A file inside an argument: --filter curve:file=PATH[,...].
    for (std::size_t at = a.find("file="); at != std::string::npos; at = a.find("file=", at + 5)) {
      const std::size_t from = at + 5, to = a.find(',', from);
      file(a.substr(from, to == std::string::npos ? std::string::npos : to - from));
    }
  }
  return d;
}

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

namespace {

// The arguments of a description (its "arg " lines).
std::vector<std::string> arguments_of(const std::string& description) {
  std::vector<std::string> out;
  std::istringstream in(description);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("arg ", 0) == 0) out.push_back(line.substr(4));
  return out;
}

// The first file whose hash differs between two descriptions, or "".
std::string differing_file(const std::string& mine, const std::string& theirs) {
  std::istringstream a(mine);
  for (std::string line; std::getline(a, line);)
    if (line.rfind("file ", 0) == 0 && theirs.find(line + "\n") == std::string::npos) return line.substr(22);
  std::istringstream b(theirs);
  for (std::string line; std::getline(b, line);)
    if (line.rfind("file ", 0) == 0 && mine.find(line + "\n") == std::string::npos) return line.substr(22);
  return "";
}

}  // namespace

void Session::agree_on_command() {
  if (!active_) return;
  const std::string mine = command_description();
  // Rank 0's fingerprint on every rank; each compares its own.
  std::uint64_t fingerprint = fnv1a(mine);
  const std::uint64_t own = fingerprint;
  MPI_Bcast(&fingerprint, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  const int differs = own != fingerprint ? rank_ : size_;
  int first = size_;
  MPI_Allreduce(&differs, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size_) return;
  // Someone differs: rank 0 learns how from the descriptions and says so.
  const std::vector<std::vector<std::uint8_t>> all = gather(std::vector<std::uint8_t>(mine.begin(), mine.end()));
  step([&] {
    if (!root()) return;
    const auto& b = all[static_cast<std::size_t>(first)];
    const std::string theirs(b.begin(), b.end());
    const std::vector<std::string> args0 = arguments_of(mine), args = arguments_of(theirs);
    const std::string r = "rank " + std::to_string(first) + " of " + std::to_string(size_);
    if (args != args0) {
      // The first argument that differs, with its option before it ("--frames 0-3").
      std::size_t i = 0;
      while (i < args.size() && i < args0.size() && args[i] == args0[i]) ++i;
      auto at = [&](const std::vector<std::string>& v) {
        if (i >= v.size()) return std::string("(no argument ") + std::to_string(i + 1) + ")";
        std::string s = v[i];
        if (i > 0 && v[i - 1].rfind("--", 0) == 0 && s.rfind("--", 0) != 0) s = v[i - 1] + " " + s;
        return "'" + echo(s, 60) + "'";
      };
      throw InputError("MPI ranks disagree: " + r + " was started with other arguments than rank 0 (" + at(args) +
                       " against " + at(args0) + "): every rank must run the same command");
    }
    throw InputError("MPI ranks disagree: " + r + " read other bytes than rank 0 from " +
                     echo(differing_file(mine, theirs), 120) +
                     ": every rank must see the same scene and files (a shared file system, or the same copies)");
  });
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
void Session::agree_on_command() {}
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
