// The distributed commands' work split over the ranks of an MPI session
// (mpi_session.hpp): render's frames. Without an active session each is the single-process
// loop. docs/cluster.md.
#pragma once

#include "accumcl/renderer.hpp"

namespace accumcl::cli::distributed {

// render_frames (accumcl/renderer.hpp) over the session's ranks: the i-th
// frame of the range goes to rank i mod R, which stores it. sink.progress is
// called on rank 0 only; the stats are those of the whole job (on every
// rank; seconds: rank 0's).
RenderStats render_frames(Renderer& renderer, const FrameRange& range, const FrameSink& sink);

}  // namespace accumcl::cli::distributed
