// --schedule FILE: a table of passes replayed as it is (load_schedule_csv,
// docs/render.md), its bad files (one line, exit 2), and the Renderer's lens.
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace accumcl {
namespace {

using testing::run_cli;
using testing::temp_dir;

std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The message load_schedule_csv throws for `text`, or "" when it loads.
std::string refusal(const std::string& path) {
  try {
    load_schedule_csv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScheduleTable, WhatScheduleCsvWritesReadsBackBitForBit) {
  const std::string dir = temp_dir("schedule_table_roundtrip");
  ScheduleOptions o;
  o.samples = 50;
  o.points = PointSet::Sobol;
  o.weighting = Weighting::Importance;
  o.joint = true;
  o.spatial = parse_filter("gaussian:sigma=0.8");
  o.seed = 9;
  for (bool lens : {false, true}) {
    o.lens = lens;
    const Schedule s = make_schedule(*parse_filter("gaussian"), o, 6);
    const std::string path = write_file(dir, lens ? "lens.csv" : "plain.csv", schedule_csv(s, lens));
    const std::vector<Pass> got = load_schedule_csv(path);
    ASSERT_EQ(got.size(), s.passes.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      const Pass& a = got[i];
      const Pass& b = s.passes[i];
      EXPECT_EQ(a.t, b.t);
      EXPECT_EQ(a.weight, b.weight);
      EXPECT_EQ(a.dx, b.dx);
      EXPECT_EQ(a.dy, b.dy);
      EXPECT_EQ(a.lu, lens ? b.lu : 0.0);
      EXPECT_EQ(a.lv, lens ? b.lv : 0.0);
      if (lens) {
        EXPECT_TRUE(b.lu != 0 || b.lv != 0 || i == 0);
      }
    }
  }
}

// The Red Book's 8-point jitter table (accum.c's j8, in pixels) as a program
// would write it: columns in its own order, a byte order mark, CRLF, spaces
// and a '+', a blank line at the end; the column names decide.
TEST(ScheduleTable, TheColumnNamesDecideAndSpreadsheetHabitsAreRead) {
  const std::string dir = temp_dir("schedule_table_names");
  const double j8[8][2] = {{-0.334818, 0.435331}, {0.286438, -0.393495}, {0.459462, 0.141540},
                           {-0.414498, -0.192829}, {-0.183790, 0.082102}, {-0.079263, -0.317383},
                           {0.102254, 0.299133}, {0.164216, -0.054399}};
  std::string text = "\xEF\xBB\xBF" "dx, dy ,index,weight,t,lv,lu\r\n";
  for (int i = 0; i < 8; ++i)
    text += std::to_string(-j8[i][0]) + ", " + std::to_string(j8[i][1]) + "," + std::to_string(i) +
            ",+0.125,0,0.5,-0.25\r\n";
  text += "\r\n";
  const std::vector<Pass> got = load_schedule_csv(write_file(dir, "j8.csv", text));
  ASSERT_EQ(got.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(got[i].dx, std::stod(std::to_string(-j8[i][0])));
    EXPECT_EQ(got[i].dy, std::stod(std::to_string(j8[i][1])));
    EXPECT_EQ(got[i].weight, 0.125);
    EXPECT_EQ(got[i].t, 0.0);
    EXPECT_EQ(got[i].lu, -0.25);
    EXPECT_EQ(got[i].lv, 0.5);
  }
}

struct BadFile {
  const char* name;
  std::string text;
  std::string message;  // after "PATH: "
};

std::vector<BadFile> bad_files() {
  const std::string h = "index,t,weight,dx,dy\n";
  return {
      {"empty.csv", "", "empty: expected the header index,t,weight,dx,dy[,lu,lv]"},
      {"unknown.csv", "index,t,weight,dx,dy,speed\n0,0,1,0,0,3\n",
       "row 1, column 6: unknown column \"speed\" (the header is index,t,weight,dx,dy[,lu,lv])"},
      {"noheader.csv", "0,0,1,0,0\n",
       "row 1, column 1: unknown column \"0\" (the header is index,t,weight,dx,dy[,lu,lv])"},
      {"twice.csv", "index,t,weight,dx,dy,t\n", "row 1: column t appears twice"},
      {"missing.csv", "index,t,weight,dx\n0,0,1,0\n",
       "row 1: missing column dy (the header is index,t,weight,dx,dy[,lu,lv])"},
      {"halflens.csv", "index,t,weight,dx,dy,lu\n0,0,1,0,0,0\n",
       "row 1: missing column lv (the header is index,t,weight,dx,dy[,lu,lv])"},
      {"norows.csv", h, "no passes (a header and no rows)"},
      {"x.csv", h + "0,0,0.25,0,0\n1,0,0.25,0,0\n2,0,0.25,0,x\n",
       "row 4, column dy: expected a number, got \"x\""},
      {"blankfield.csv", h + "0,0,1,,0\n", "row 2, column dx: expected a number, got \"\""},
      {"nan.csv", h + "0,nan,1,0,0\n", "row 2, column t: \"nan\" is not a finite number"},
      {"inf.csv", h + "0,0,-inf,0,0\n", "row 2, column weight: \"-inf\" is not a finite number"},
      {"huge.csv", h + "0,0,1e999,0,0\n", "row 2, column weight: \"1e999\" is out of the range of a double"},
      {"fields.csv", h + "0,0,1,0\n", "row 2: 4 fields, the header has 5"},
      {"order.csv", h + "0,0,0.5,0,0\n2,0,0.5,0,0\n",
       "row 3, column index: expected 1 (passes numbered 0, 1, ... in order), got 2"},
      {"start.csv", h + "1,0,1,0,0\n", "row 2, column index: expected 0 (passes numbered 0, 1, ... in order), got 1"},
      {"fraction.csv", h + "0.5,0,1,0,0\n",
       "row 2, column index: expected 0 (passes numbered 0, 1, ... in order), got 0.5"},
      {"late.csv", h + "0,2e6,1,0,0\n", "row 2, column t: 2000000 frames is beyond the bound of +-1000000"},
      {"far.csv", h + "0,0,1,0,-20000\n", "row 2, column dy: -20000 pixels is beyond the bound of +-10000"},
      {"lens.csv", "index,t,weight,dx,dy,lu,lv\n0,0,1,0,0,0.8,0.8\n",
       "row 2, columns lu, lv: (0.80000000000000004, 0.80000000000000004) lies outside the unit disk "
       "(lu^2 + lv^2 = 1.2800000000000002); the camera's aperture sets the lens's size"},
      {"hole.csv", h + "0,0,0.5,0,0\n\n1,0,0.5,0,0\n", "row 3: empty row"},
      {"long.csv", h + "0,0,1,0," + std::string(5000, '0') + "\n", "row 2: longer than 4096 characters"},
  };
}

TEST(ScheduleTable, EachBadFileIsRefusedNamingTheRowAndColumn) {
  const std::string dir = temp_dir("schedule_table_bad");
  for (const BadFile& b : bad_files()) {
    const std::string path = write_file(dir, b.name, b.text);
    EXPECT_EQ(refusal(path), path + ": " + b.message) << b.name;
  }
  const std::string none = dir + "/nosuch.csv";
  EXPECT_EQ(refusal(none), none + ": cannot read (No such file or directory)");
  EXPECT_EQ(refusal(dir), dir + ": is a directory, not a schedule CSV");
  // At the bounds, and a lens on the circle printed to 17 digits: accepted.
  const std::string edge = write_file(dir, "edge.csv",
                                      "index,t,weight,dx,dy,lu,lv\n0,-1e6,1,10000,-10000,0.70710678118654757,"
                                      "0.70710678118654757\n");
  EXPECT_EQ(refusal(edge), "");
}

// --- accumcl render --schedule FILE -----------------------------------------------

const char* kFence = R"({"width": 64, "height": 8, "frames": [0, 2],
  "objects": [{"type": "fence", "period": 8, "position": [0.3, 0],
               "motion": {"velocity": [5, 0], "acceleration": [3, 0]}}]})";

// Edges in every direction, moving: a pass's dx, dy and t all show.
const char* kStar = R"({"width": 24, "height": 24, "frames": [0, 2],
  "objects": [{"type": "star", "center": [12, 11], "radius": 9, "spokes": 7,
               "motion": {"velocity": [1.5, -1], "angular_velocity": 0.02}}]})";

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

class ScheduleTableCli : public testing::DeviceTest {};

// What `accumcl schedule` prints, given back to `render --schedule`, renders
// the same file as the options that drew it: joint (each pass point-sampled
// at its offset) and not (the per-pixel pattern of --spatial-samples).
TEST_F(ScheduleTableCli, TheScheduleItPrintsIsReplayedExactly) {
  const std::string dir = temp_dir("schedule_table_replay");
  const std::string scene = write_file(dir, "star.json", kStar);
  struct Case {
    std::string drawn;   // the schedule options
    std::string render;  // render's options beside them (the pattern)
    std::string frames;
  };
  const Case cases[] = {
      {"--filter gaussian --samples 8 --points sobol --seed 3 --joint", "--joint", "0"},
      {"--filter triangle --samples 6 --points grid", "--spatial-samples 4", "0-2"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto printed = run_cli("schedule " + c.drawn);
    ASSERT_EQ(printed.status, 0) << printed.err;
    const std::string n = std::to_string(k);
    const std::string csv = write_file(dir, std::string("s").append(n).append(".csv"), printed.out);
    const std::string a = dir + "/a" + n + ".####.exr", b = dir + "/b" + n + ".####.exr";
    const auto drawn = run_cli("render '" + scene + "' --quiet --frames " + c.frames + " " + c.drawn + " " + c.render +
                               " --out '" + a + "'");
    ASSERT_EQ(drawn.status, 0) << drawn.err;
    const auto replayed = run_cli("render '" + scene + "' --quiet --frames " + c.frames + " --schedule '" + csv + "' " +
                                  c.render + " --out '" + b + "'");
    ASSERT_EQ(replayed.status, 0) << replayed.err;
    EXPECT_EQ(replayed.err, "") << c.drawn;
    const FrameRange range = parse_frame_range(c.frames);
    for (std::int64_t f = range.first; f <= range.last; ++f) {
      const std::string fa = frame_path(a, f), fb = frame_path(b, f);
      ASSERT_TRUE(std::filesystem::exists(fb)) << fb;
      // The files differ in their capDate; the pixels must not.
      const Image ia = read_image(fa), ib = read_image(fb);
      EXPECT_EQ(ia.channels, ib.channels);
      EXPECT_EQ(ia.pixels, ib.pixels) << c.drawn << " frame " << f;
    }
    ++k;
  }
}

// The same passes in every frame, t relative to the frame: frame 2 of the
// table equals the library's frame 2 with the table, and differs from frame 2
// of the random schedule the table was printed from (which draws anew).
TEST_F(ScheduleTableCli, TheSamePassesInEveryFrame) {
  const std::string dir = temp_dir("schedule_table_frames");
  const std::string scene = write_file(dir, "fence.json", kFence);
  const std::string drawn = "--filter box --samples 5 --points random --seed 8";
  const auto printed = run_cli("schedule " + drawn + " --frame 0");
  ASSERT_EQ(printed.status, 0) << printed.err;
  const std::string csv = write_file(dir, "r.csv", printed.out);
  const auto r = run_cli("render '" + scene + "' --quiet --frames 2 --schedule '" + csv + "' --out '" + dir + "/t.exr'");
  ASSERT_EQ(r.status, 0) << r.err;
  RenderOptions o;
  o.schedule.table = std::make_shared<const std::vector<Pass>>(load_schedule_csv(csv));
  o.spatial_samples = kDefaultSpatialSamples;
  Renderer table(device(), load_scene(scene), o);
  EXPECT_EQ(read_image(dir + "/t.exr").pixels, table.render(2).pixels);
  RenderOptions g;
  g.filter = parse_filter("box");
  g.schedule.samples = 5;
  g.schedule.points = PointSet::Random;
  g.schedule.seed = 8;
  g.spatial_samples = kDefaultSpatialSamples;
  Renderer random(device(), load_scene(scene), g);
  EXPECT_NE(read_image(dir + "/t.exr").pixels, random.render(2).pixels);
  EXPECT_EQ(table.render(0).pixels, random.render(0).pixels);  // the frame it was printed for
}

TEST_F(ScheduleTableCli, BadFilesExitTwoWithOneLine) {
  const std::string dir = temp_dir("schedule_table_cli_bad");
  const std::string scene = write_file(dir, "fence.json", kFence);
  const std::string out = dir + "/never.exr";
  for (const BadFile& b : bad_files()) {
    const std::string path = write_file(dir, b.name, b.text);
    const auto r = run_cli("render '" + scene + "' --frames 0 --schedule '" + path + "' --out '" + out + "'");
    EXPECT_EQ(r.status, 2) << b.name << "\n" << r.err;
    EXPECT_EQ(r.err, "accumcl: " + path + ": " + b.message + "\n") << b.name;
    EXPECT_EQ(lines(r.err), 1) << b.name;
  }
}

TEST_F(ScheduleTableCli, OptionsThatConflictWithAFileExitTwoWithOneLine) {
  const std::string dir = temp_dir("schedule_table_cli_conflicts");
  const std::string scene = write_file(dir, "fence.json", kFence);
  const std::string out = dir + "/never.exr";
  const std::string good = write_file(dir, "good.csv", "index,t,weight,dx,dy\n0,-0.25,0.5,0,0\n1,0.25,0.5,0,0\n");
  const std::string base = "render '" + scene + "' --frames 0 --schedule '" + good + "' --out '" + out + "' ";
  for (const char* opt : {"--samples 4", "--filter gaussian", "--weighting importance", "--points sobol", "--seed 3",
                          "--normalize exact", "--scramble shift", "--shutter-offset 0.5"}) {
    const auto r = run_cli(base + opt);
    EXPECT_EQ(r.status, 2) << opt << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << opt << "\n" << r.err;
    const std::string name = std::string(opt).substr(0, std::string(opt).find(' '));
    EXPECT_EQ(r.err.rfind("accumcl: " + name + ": --schedule " + good + " gives the passes", 0), 0u) << r.err;
  }
  const auto empty = run_cli("render '" + scene + "' --frames 0 --schedule '' --out '" + out + "'");
  EXPECT_EQ(empty.status, 2) << empty.err;
  EXPECT_EQ(empty.err, "accumcl: --schedule: expected the name of a CSV file, got ''\n");
  const auto exact = run_cli(base + "--integrate exact");
  EXPECT_EQ(exact.status, 2) << exact.err;
  EXPECT_EQ(lines(exact.err), 1) << exact.err;
  EXPECT_NE(exact.err.find("--schedule"), std::string::npos) << exact.err;
  // Weights the target cannot draw: the T-buffer takes M equal weights.
  const auto tbuffer = run_cli(base + "--hardware tbuffer:4");
  EXPECT_EQ(tbuffer.status, 2) << tbuffer.err;
  EXPECT_EQ(lines(tbuffer.err), 1) << tbuffer.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // The same table with the T-buffer's two equal weights renders.
  const auto two = run_cli(base + "--hardware tbuffer:2 --quiet");
  EXPECT_EQ(two.status, 0) << two.err;
}

// The lens: drawn where the scene's camera has an aperture, and only there.
TEST_F(ScheduleTableCli, TheRendererDrawsALensWhereTheCameraHasAnAperture) {
  Scene scene;
  scene.width = 8;
  scene.height = 8;
  RenderOptions o;
  o.filter = parse_filter("box");
  o.schedule.samples = 16;
  o.schedule.points = PointSet::Sobol;
  o.spatial_samples = 1;
  auto lens_of = [&](const Scene& s) {
    Renderer r(device(), s, o);
    int off = 0;
    for (const Pass& p : r.schedule(0).passes) {
      EXPECT_LE(p.lu * p.lu + p.lv * p.lv, 1 + 4e-16);
      off += p.lu != 0 || p.lv != 0;
    }
    return off;
  };
  EXPECT_EQ(lens_of(scene), 0);  // 2D
  auto world = std::make_shared<World>();
  scene.world = world;
  EXPECT_EQ(lens_of(scene), 0);  // a pinhole
  world->camera.aperture = 0.25;
  EXPECT_EQ(lens_of(scene), 16);
  o.schedule.lens = true;  // the renderer decides, not the caller
  scene.world = nullptr;
  EXPECT_EQ(lens_of(scene), 0);
  // A 3D scene file's camera.
  const std::string dir = temp_dir("schedule_table_lens");
  auto camera = [&](const std::string& aperture) {
    return write_file(dir, "c" + aperture + ".json",
                      R"({"width": 8, "height": 8, "camera": {"yfov": 45, "near": 1, "far": 10, "target": [0, 0, -5],)"
                      R"( "aperture": )" + aperture + R"(, "focus": 5}, "objects": [{"type": "mesh",)"
                      R"( "positions": [[0, 0, -5], [1, 0, -5], [0, 1, -5]], "indices": [[0, 1, 2]]}]})");
  };
  EXPECT_EQ(lens_of(load_scene(camera("0.3"))), 16);
  EXPECT_EQ(lens_of(load_scene(camera("0"))), 0);
}

}  // namespace
}  // namespace accumcl
