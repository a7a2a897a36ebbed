// The progress bar that long commands (render, resample) show on stderr when
// it is a terminal.
#pragma once

#include <cstdint>
#include <string>

namespace accumcl::cli {

// "12.3 s" below a minute, "4m05s" above.
std::string seconds_text(double seconds);

// "\r[#####     ] 5/10 frames, 1.2 s elapsed, ETA 1.2 s", flushed.
void show_progress(std::int64_t done, std::int64_t total, double elapsed_seconds);
// The same inside a heavy frame: "5/10 frames, pass 40960/1000000, ...", the
// bar and the ETA counting the frame's passes done.
void show_progress(std::int64_t done, std::int64_t total, std::int64_t passes_done, std::int64_t passes,
                   double elapsed_seconds);
// "\r[#####     ] 50% of the passes, 1.2 s elapsed, ETA 1.2 s": the same for
// work that is not counted in frames (`unit` follows the percentage).
void show_progress(double done, double total, double elapsed_seconds, const char* unit);

}  // namespace accumcl::cli
