// The distributed commands' work split over the ranks of an MPI session
// (mpi_session.hpp): render's frames (--split frames) or each frame's passes
// (--split passes). Without an active session each is the single-process
// loop. docs/cluster.md.
#pragma once

#include "accumcl/renderer.hpp"

#include <string_view>

namespace accumcl::cli::distributed {

enum class Split { Frames, Passes };
Split parse_split(std::string_view s);  // "frames" | "passes"; InputError otherwise

// render_frames (accumcl/renderer.hpp) over the session's ranks. Frames: the
// i-th frame of the range goes to rank i mod R, which stores it. Passes:
// rank r accumulates block r of R of each frame's schedule
// (Renderer::accumulate_part), rank 0 adds the blocks up in rank order and
// stores the frame (Renderer::return_parts); one process is one block.
// sink.progress is called on rank 0 only; the stats are those of the whole
// job (on every rank; seconds: rank 0's).
RenderStats render_frames(Renderer& renderer, const FrameRange& range, const FrameSink& sink,
                          Split split);

}  // namespace accumcl::cli::distributed
