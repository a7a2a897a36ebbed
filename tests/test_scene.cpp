// Scene loading: fields, defaults, motion, channel count, and errors that name
// the JSON path and what was expected.
#include "accumcl/error.hpp"
#include "accumcl/scene.hpp"
#include "cli_runner.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

namespace accumcl {
namespace {

std::string error_of(const std::string& json) {
  try {
    parse_scene(json, ".", "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scene, ParsesEveryObjectType) {
  const std::string dir = testing::temp_dir("scene_types");
  Image sprite(4, 2, 3, 0.25f);
  write_image(dir + "/sprite.exr", sprite);
  const std::string json = R"({
    "width": 64, "height": 32, "frames": [2, 5], "background": [0.1, 0.2, 0.3],
    "objects": [
      {"type": "fence", "period": 16, "duty": 0.25, "color": 1, "position": [3, 0],
       "angle": 90, "motion": {"velocity": [0, 0], "acceleration": [16, 0]}},
      {"type": "star", "center": [32, 16], "radius": 12, "spokes": 36,
       "motion": {"velocity": [4, 0]}},
      {"type": "wheel", "center": [10, 10], "radius": 8, "spokes": 6, "spoke_width": 1,
       "rim_width": 2, "motion": {"angular_velocity": 0.05, "angular_acceleration": 0.01}},
      {"type": "polygon", "points": [[0, 0], [6, 0], [0, 6]], "color": [1, 0, 0], "motion": {}},
      {"type": "image", "path": "sprite.exr", "position": [20, 20], "comment": "a sprite"}
    ]})";
  std::ofstream(dir + "/s.json") << json;
  const Scene s = load_scene(dir + "/s.json");
  EXPECT_EQ(s.width, 64);
  EXPECT_EQ(s.height, 32);
  EXPECT_EQ(s.first_frame, 2);
  EXPECT_EQ(s.last_frame, 5);
  EXPECT_FLOAT_EQ(s.background[2], 0.3f);
  EXPECT_EQ(s.channels, 3);
  ASSERT_EQ(s.objects.size(), 5u);

  const SceneObject& f = s.objects[0];
  ASSERT_NE(f.as<Fence>(), nullptr);
  EXPECT_STREQ(f.type_name(), "fence");
  EXPECT_EQ(f.as<Fence>()->period, 16);
  EXPECT_EQ(f.as<Fence>()->duty, 0.25);
  EXPECT_EQ(f.angle, 0.25);  // 90 degrees in turns
  EXPECT_EQ(f.position.x, 3);
  // position(t) = p0 + v t + a t^2 / 2
  EXPECT_DOUBLE_EQ(f.position_at(3).x, 3 + 16 * 9 / 2.0);

  const SceneObject& st = s.objects[1];
  ASSERT_NE(st.as<Star>(), nullptr);
  EXPECT_EQ(st.as<Star>()->spokes, 36);
  EXPECT_DOUBLE_EQ(st.position_at(-2).x, 32 - 8);
  EXPECT_EQ(st.color[0], 1.0f);  // white by default

  const SceneObject& w = s.objects[2];
  ASSERT_NE(w.as<Wheel>(), nullptr);
  EXPECT_EQ(w.as<Wheel>()->rim_width, 2);
  // angle(t) = theta0 + omega t + alpha t^2 / 2
  EXPECT_DOUBLE_EQ(w.angle_at(2), 0.05 * 2 + 0.01 * 2);

  const SceneObject& p = s.objects[3];
  ASSERT_NE(p.as<Polygon>(), nullptr);
  EXPECT_DOUBLE_EQ(p.position.x, 2);  // the centroid
  ASSERT_EQ(p.as<Polygon>()->points.size(), 3u);
  EXPECT_DOUBLE_EQ(p.as<Polygon>()->points[1].x, 4);  // relative to it

  const SceneObject& im = s.objects[4];
  ASSERT_NE(im.as<ImageObject>(), nullptr);
  EXPECT_EQ(im.as<ImageObject>()->image.width, 4);
  EXPECT_DOUBLE_EQ(im.position.x, 22);  // the centre: corner + size / 2
  EXPECT_DOUBLE_EQ(im.position.y, 21);
}

TEST(Scene, ChannelsFollowTheColours) {
  EXPECT_EQ(parse_scene(R"({"width": 4, "height": 4, "objects": [
      {"type": "star", "center": [2, 2], "radius": 2, "spokes": 4, "color": [0.5, 0.5, 0.5]}]})")
                .channels,
            1);
  EXPECT_EQ(parse_scene(R"({"width": 4, "height": 4, "background": [0, 0, 0.1], "objects": []})")
                .channels,
            3);
  EXPECT_EQ(parse_scene(R"({"width": 4, "height": 4, "objects": [
      {"type": "fence", "period": 2, "color": [1, 0.5, 1]}]})")
                .channels,
            3);
}

TEST(Scene, DefaultsAreDocumented) {
  const Scene s = parse_scene(R"({"width": 8, "height": 2, "objects": [
      {"type": "fence", "period": 4},
      {"type": "wheel", "center": [0, 0], "radius": 32, "spokes": 8}]})");
  EXPECT_EQ(s.first_frame, 0);
  EXPECT_EQ(s.last_frame, 0);
  EXPECT_EQ(s.background[0], 0.0f);
  EXPECT_EQ(s.objects[0].as<Fence>()->duty, 0.5);
  EXPECT_EQ(s.objects[0].position.x, 0);
  const Wheel* w = s.objects[1].as<Wheel>();
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->spoke_width, 2);  // radius / 16
  EXPECT_EQ(w->rim_width, 32.0 / 12.0);
  EXPECT_EQ(w->hub_radius, 2);   // the spoke width
}

TEST(Scene, ErrorsNameThePathAndTheExpectation) {
  const std::string head = R"({"width": 16, "height": 16, "objects": [)";
  auto obj = [&](const std::string& o) { return head + o + "]}"; };
  EXPECT_EQ(error_of(obj(R"({"type":"star","center":[1,1],"radius":2,"spokes":3},
                            {"type":"fence","period":4},
                            {"type":"star","center":[1,1],"radius":2,"spokes":3,
                             "motion":{"velocity":[1]}})")),
            "s.json: objects[2].motion.velocity: expected an array of 2 numbers");
  EXPECT_EQ(error_of(obj(R"({"type":"cube"})")),
            "s.json: objects[0].type: unknown object type \"cube\" (expected fence, star, wheel, "
            "polygon or image)");
  EXPECT_EQ(error_of(obj(R"({"type":"fence","period":-4})")),
            "s.json: objects[0].period: expected a positive number, got -4");
  EXPECT_EQ(error_of(obj(R"({"type":"star","center":[1,1],"radius":2,"spokes":0})")),
            "s.json: objects[0].spokes: expected an integer >= 1, got 0");
  EXPECT_EQ(error_of(obj(R"({"type":"wheel","center":[1,1],"radius":2,"spokes":2.5})")),
            "s.json: objects[0].spokes: expected an integer");
  EXPECT_EQ(error_of(obj(R"({"type":"fence"})")), "s.json: objects[0].period: missing (required)");
  EXPECT_EQ(error_of(obj(R"({"type":"fence","period":4,"speed":3})")),
            "s.json: objects[0].speed: unknown key (expected one of: type, period, duty, color, "
            "position, angle, motion)");
  EXPECT_EQ(error_of(obj(R"({"type":"fence","period":4,"motion":{"velocty":[1,0]}})")),
            "s.json: objects[0].motion.velocty: unknown key (expected one of: velocity, "
            "acceleration, angular_velocity, angular_acceleration)");
  EXPECT_EQ(error_of(obj(R"({"type":"fence","period":4,"duty":1.5})")),
            "s.json: objects[0].duty: expected a number in [0, 1], got 1.5");
  EXPECT_EQ(error_of(obj(R"({"type":"fence","period":4,"color":[1,0]})")),
            "s.json: objects[0].color: expected a number or an array of 1 or 3 numbers");
  EXPECT_EQ(error_of(obj(R"({"type":"polygon","points":[[0,0],[1,1]]})")),
            "s.json: objects[0].points: expected an array of at least 3 points");
  EXPECT_EQ(error_of(obj(R"({"type":"polygon","points":[[0,0],[1,1],[2,"x"]]})")),
            "s.json: objects[0].points[2]: expected an array of 2 numbers");
  EXPECT_NE(error_of(obj(R"({"type":"image","path":"no-such.png"})")).find(
                "s.json: objects[0].path: ./no-such.png: no such file"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"width": 16, "objects": []})"), "s.json: height: missing (required)");
  EXPECT_EQ(error_of(R"({"width": 0, "height": 4, "objects": []})"),
            "s.json: width: expected an integer in [1, 32768], got 0");
  EXPECT_EQ(error_of(R"({"width": 30000, "height": 30000, "objects": []})"),
            "s.json: width x height = 900000000 pixels is too large (at most "
            "268435456)");
  EXPECT_EQ(error_of(R"({"width": 4, "height": 4, "objects": [], "fps": 24})"),
            "s.json: fps: only in a 3D scene (one with a \"camera\" key)");
  EXPECT_EQ(error_of(R"({"width": 4, "height": 4, "objects": [], "speed": 24})"),
            "s.json: speed: unknown key (expected one of: width, height, frames, background, "
            "objects, camera, light_model, lights, fps)");
  EXPECT_EQ(error_of(R"({"width": 4, "height": 4, "frames": [0, 1e300], "objects": []})"),
            "s.json: frames[1]: expected an integer of at most 2^53, got 1e+300");
  EXPECT_EQ(error_of(R"({"width": 4, "height": 4, "frames": [5, 2], "objects": []})"),
            "s.json: frames: expected first <= last");
  EXPECT_EQ(error_of(R"({"width": 4, "height": 4, "objects": {}})"),
            "s.json: objects: expected an array of objects");
  EXPECT_EQ(error_of(R"([1, 2])"), "s.json: expected an object");
  EXPECT_EQ(error_of(R"({"width": 4,)").rfind("s.json: invalid JSON: parse error", 0), 0u);
}

// Issue 12 #8: numbers beyond double range (once the library's raw message,
// exit 1), colours beyond float range (once inf pixels, exit 0) and keys given
// twice (once the last silently won): one line with the file and the JSON
// path, exit 2, from the command.
TEST(SceneCli, OutOfRangeNumbersAndDuplicateKeysNameThePath) {
  const std::string dir = testing::temp_dir("scene_cli_ranges");
  const std::string head = R"({"width": 8, "height": 8, "objects": [)";
  const std::string fence = R"({"type": "fence", "period": 4})";
  // 2^128 is the first double past float range (FLT_MAX < 2^128).
  const std::string past_float = std::to_string(std::ldexp(1.0, 128));
  struct Bad {
    std::string text, path, words;
  };
  const std::vector<Bad> bad = {
      {head + R"({"type": "fence", "period": 1e400}]})", "objects[0].period", "1e400"},
      {head + fence + R"(, {"type": "fence", "period": 4, "color": [1, -1e400, 1]}]})", "objects[1].color[1]",
       "-1e400"},
      {head + R"({"type": "polygon", "points": [[0, 0], [1, 1], [1e999, 0]]}]})", "objects[0].points[2][0]",
       "1e999"},
      {R"({"width": 8, "height": 8, "frames": [0, 1e400], "objects": []})", "frames[1]", "1e400"},
      {R"({"width": 1e400, "height": 8, "objects": []})", "width", "1e400"},
      {head + R"({"type": "fence", "period": 4, "color": 1e300}]})", "objects[0].color", "float range"},
      {head + R"({"type": "fence", "period": 4, "color": [0, 1e308, 0]}]})", "objects[0].color", "float range"},
      {head + R"({"type": "fence", "period": 4, "color": -)" + past_float + "}]}", "objects[0].color",
       "float range"},
      {R"({"width": 8, "height": 8, "background": )" + past_float + R"(, "objects": []})", "background",
       "float range"},
      {head + R"({"type": "fence", "period": 4, "period": 8}]})", "objects[0].period", "twice"},
      {R"({"width": 8, "height": 8, "width": 16, "objects": []})", "width", "twice"},
      {head + fence + R"(, {"type": "fence", "period": 4, "motion": {"velocity": [1, 0], "velocity": [2, 0]}}]})",
       "objects[1].motion.velocity", "twice"},
      {R"({"width": 1e30, "height": 8, "objects": []})", "width", "[1, 32768]"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const std::string path = dir + "/s" + std::to_string(i) + ".json";
    std::ofstream(path) << bad[i].text;
    const auto r = testing::run_cli("render '" + path + "' --samples 2 --out '" + dir + "/x.exr'");
    EXPECT_EQ(r.status, 2) << bad[i].text << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: " + path + ": " + bad[i].path + ": ", 0), 0u) << bad[i].text << "\n" << r.err;
    EXPECT_NE(r.err.find(bad[i].words), std::string::npos) << bad[i].text << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.exr"));
  }
  // The largest float is a colour; the same key in two objects is no duplicate.
  const std::string ok = dir + "/ok.json";
  std::ofstream(ok) << head << R"({"type": "fence", "period": 4, "color": 3.4028234663852886e38},
                                  {"type": "fence", "period": 4, "color": [0, 0, 0]}]})";
  const auto r = testing::run_cli("render '" + ok + "' --samples 2 --quiet --out '" + dir + "/ok.exr'");
  EXPECT_EQ(r.status, 0) << r.err;
}

// Writes a 4 x 2 RGB EXR through OpenImageIO (accumcl's writer refuses NaN)
// in `format`, every value 0.5 but `bad` at the values `at`.
void write_sprite(const std::string& path, OIIO::TypeDesc format, float bad, const std::vector<int>& at) {
  std::vector<float> px(4 * 2 * 3, 0.5f);
  for (int i : at) px[static_cast<std::size_t>(i)] = bad;
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(4, 2, 3, format)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  ASSERT_TRUE(out->close());
}

// Issue 29: a sprite texel that is Inf once painted Inf pixels with exit 0, a
// NaN one failed only when the frame was written, naming no sprite. Refused
// when the scene is loaded: one line with the scene, the JSON path, the
// sprite's file, the first such texel and how many; exit 2, no output.
TEST(SceneCli, SpriteTexelsThatAreNotFiniteAreRefusedNamingTheFile) {
  const std::string dir = testing::temp_dir("scene_cli_sprite_finite");
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  struct Bad {
    std::string file;
    OIIO::TypeDesc format;
    float value;
    std::vector<int> at;  // value indices: (y * 4 + x) * 3 + channel
    std::string words;
  };
  const std::vector<Bad> bad = {
      {"inf.exr", OIIO::TypeDesc::FLOAT, inf, {(1 * 4 + 2) * 3 + 0}, "texel (2, 1) channel 0 is +Inf (1 of 24 values"},
      {"neg_inf_half.exr", OIIO::TypeDesc::HALF, -inf, {(0 * 4 + 3) * 3 + 1, 23}, "texel (3, 0) channel 1 is -Inf (2 of 24"},
      {"nan.exr", OIIO::TypeDesc::FLOAT, nan, {5, 6, 7}, "texel (1, 0) channel 2 is NaN (3 of 24 values"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.file);
    write_sprite(dir + "/" + b.file, b.format, b.value, b.at);
    const std::string scene = dir + "/" + b.file + ".json";
    std::ofstream(scene) << R"({"width": 8, "height": 4, "frames": [0, 1], "objects": [
        {"type": "fence", "period": 4}, {"type": "image", "path": ")" << b.file << R"(", "position": [1, 1]}]})";
    const auto r = testing::run_cli("render '" + scene + "' --samples 2 --out '" + dir + "/x.####.exr'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: " + scene + ": objects[1].path: " + b.file + ": " + b.words, 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("must be finite"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.0000.exr"));
  }
  // The largest finite values are texels.
  write_sprite(dir + "/big.exr", OIIO::TypeDesc::FLOAT, std::numeric_limits<float>::max(), {0, 23});
  EXPECT_NO_THROW(parse_scene(R"({"width": 8, "height": 4, "objects": [{"type": "image", "path": "big.exr"}]})",
                              dir, "s.json"));
}

TEST(Scene, MissingFileIsAnInputError) {
  EXPECT_THROW(load_scene("/nonexistent/scene.json"), InputError);
}

}  // namespace
}  // namespace accumcl
