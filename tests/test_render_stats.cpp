// RenderStats::merge: the one place where frames, bands and ranks are added up.
#include "accumcl/render_stats.hpp"

#include <gtest/gtest.h>

using namespace accumcl;

namespace {

RenderStats adaptive_frame(std::int64_t min, std::int64_t max, double mean, PixelBox capped, std::int64_t capped_tiles) {
  RenderStats s;
  s.frames = 1;
  s.passes = max;
  s.tiles.tiles = 12;
  s.tiles.frames = 1;
  s.tiles.min = min;
  s.tiles.max = max;
  s.tiles.mean = mean;
  s.tiles.capped = capped;
  s.tiles.capped_tiles = capped_tiles;
  s.tiles.capped_pixels = capped_tiles * 256;
  s.tiles.capped_frames = capped_tiles > 0;
  return s;
}

}  // namespace

TEST(RenderStats, MergeOfFramesKeepsExtremesMeansAndTheCappedBox) {
  RenderStats all;
  all.merge(adaptive_frame(4, 64, 10, {}, 0));
  all.merge(adaptive_frame(1, 32, 20, {16, 32, 48, 64}, 2));
  all.merge(adaptive_frame(8, 128, 30, {0, 48, 32, 80}, 3));
  EXPECT_EQ(all.frames, 3);
  EXPECT_EQ(all.passes, 64 + 32 + 128);
  EXPECT_EQ(all.tiles.tiles, 12);
  EXPECT_EQ(all.tiles.frames, 3);
  EXPECT_EQ(all.tiles.min, 1);
  EXPECT_EQ(all.tiles.max, 128);
  EXPECT_DOUBLE_EQ(all.tiles.mean, 20.0);
  EXPECT_EQ(all.tiles.capped_tiles, 5);
  EXPECT_EQ(all.tiles.capped_pixels, 5 * 256);
  EXPECT_EQ(all.tiles.capped_frames, 2);
  EXPECT_EQ(all.tiles.capped.x0, 0);
  EXPECT_EQ(all.tiles.capped.y0, 32);
  EXPECT_EQ(all.tiles.capped.x1, 48);
  EXPECT_EQ(all.tiles.capped.y1, 80);
}

TEST(RenderStats, AStatsWithoutTilesOffersNoMinimum) {
  // A rank that rendered nothing (or a frame of another path) must not pull
  // the minimum to 0.
  RenderStats all;
  all.merge(RenderStats{});
  all.merge(adaptive_frame(5, 9, 7, {}, 0));
  all.merge(RenderStats{});
  EXPECT_EQ(all.tiles.min, 5);
  EXPECT_EQ(all.tiles.max, 9);
  EXPECT_DOUBLE_EQ(all.tiles.mean, 7.0);
  EXPECT_TRUE(all.tiles.capped.empty());
}

TEST(RenderStats, EventsAverageOverSamplesAndBandsAreOneFrame) {
  // Two bands of one exact frame: 100 samples with 3 events each, 300 with 1.
  RenderStats top, bottom, frame;
  top.frames = bottom.frames = 1;
  top.events = 300, top.event_samples = 100, top.max_events = 3;
  bottom.events = 300, bottom.event_samples = 300, bottom.max_events = 1;
  top.passes = bottom.passes = 16;
  top.pixel_passes = 16 * 25, bottom.pixel_passes = 16 * 75;
  frame.merge_band(top);
  frame.merge_band(bottom);
  EXPECT_EQ(frame.frames, 1);
  EXPECT_EQ(frame.passes, 16);
  EXPECT_EQ(frame.pixel_passes, 16 * 100);
  EXPECT_EQ(frame.max_events, 3);
  EXPECT_DOUBLE_EQ(frame.mean_events(), 600.0 / 400.0);
  // Two such frames: the mean over all samples, frames and passes summed.
  RenderStats job;
  job.merge(frame);
  job.merge(frame);
  EXPECT_EQ(job.frames, 2);
  EXPECT_EQ(job.passes, 32);
  EXPECT_DOUBLE_EQ(job.mean_events(), 1.5);
  EXPECT_EQ(RenderStats{}.mean_events(), 0.0);
}
