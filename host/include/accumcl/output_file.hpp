// Output files, of every command and every format: each is written under a
// temporary name in its destination's folder and renamed into place once
// complete, so that no half-written file is ever left under the final name
// (a full disk, a failed write, an interrupt). The temporary names being
// written are registered, so that an interrupt removes them
// (install_interrupt_cleanup, docs/reliability.md "Interrupts").
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace accumcl {

// Calls write(tmp) with a temporary path beside `path` ("." + stem +
// ".tmp<pid>_<n>" + extension: a writer that picks the format by the
// extension sees the right one), then renames it to `path`, making the folder
// first when it is missing. Throws IoError when `path` is a directory or the
// rename fails; an exception from write passes through, after the temporary
// file is removed.
void write_file_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);
// write_file_atomically with `text` as the file's bytes.
void write_text_atomically(const std::string& path, std::string_view text);

// A scratch file of the command's own, not an output (the CSV a plot script
// reads): registered while it lives, so that an interrupt removes it too
// (silently: it is no partial output), and removed when it goes out of scope.
class ScratchFile {
 public:
  explicit ScratchFile(std::string path);
  ~ScratchFile();
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// From here on SIGINT, SIGTERM and SIGHUP stop the process with exit status
// 130 and one line on stderr ("<program>: interrupted by SIGINT ..."), after
// the outputs being written are finished or removed: a write under way gets
// up to kInterruptGraceSeconds to complete (and is then renamed into place or
// removed, never left half-written); no new one starts. Finished outputs are
// never touched. Call it once, first thing in main, before any thread starts:
// the signals are blocked in every thread and taken by one thread of its own
// (OpenCL drivers start threads of theirs, which inherit the mask), so no
// handler runs inside a driver's thread. A child process inherits the mask:
// start it with an empty one (posix_spawnattr_setsigmask). A signal the
// parent left ignored (nohup, a shell script's `cmd &`) stays ignored.
void install_interrupt_cleanup(const char* program);
inline constexpr int kInterruptGraceSeconds = 2;
// From here on SIGINT, SIGTERM and SIGHUP are taken and dropped: the process
// is leaving with a status of its own (the ranks of an MPI job that agreed on
// a failure, which the launcher then sends SIGTERM). The signals stay blocked
// (a disposition of SIG_IGN does not discard a blocked signal that sigwait
// takes, on Linux), so this is the only way to quieten them.
void ignore_interrupts();
// This process is one rank of an MPI job. Its launcher passes a Ctrl-C on
// to every rank as SIGTERM and kills the ranks still running soon after the
// first one exits, so an interrupt here removes a write under way at once
// (its file was not complete, and is not renamed into place) instead of
// giving it kInterruptGraceSeconds; only a rank with `prints` (rank 0)
// prints the line, so that it appears once.
void interrupts_as_rank(bool prints);
// Whether an interrupt has arrived. A command's error path calls
// wait_if_interrupted() before it reports a failure the interrupt caused (a
// child process killed by the same Ctrl-C): it does not return then, the
// interrupt's thread ends the process with status 130.
bool interrupted();
void wait_if_interrupted();

}  // namespace accumcl
