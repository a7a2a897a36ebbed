// Temporal resampling of a rendered frame sequence (`accumcl resample`):
// output frame k is the filter-weighted sum of the input frames whose times
// fall in the filter's support around k / out_rate. docs/resample.md.
//
// Three parts, one header each (this one includes them all):
//  - resample_plan.hpp: rates, edge modes, and which input frames feed each
//    output frame with which weights (pure maths on frame numbers);
//  - resample_discover.hpp: which frames of an input pattern exist on disk;
//  - resample_run.hpp: resample_sequence(), which runs the plans on the
//    device through AccumBuffer, decoding the inputs on worker threads
//    (WorkQueue, work_queue.hpp) with a bounded number of frames in memory.
#pragma once

#include "accumcl/resample_discover.hpp"
#include "accumcl/resample_plan.hpp"
#include "accumcl/resample_run.hpp"
