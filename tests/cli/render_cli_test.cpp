// `evorec render` end to end: the PNG shows each detection in its colour with its label, the
// HTML viewer is self-contained and holds every object, and bad inputs give interface.md's codes.
#include <gtest/gtest.h>
#include <png.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace evorec::clitest {
namespace {

struct RenderImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

RenderImage DecodeRenderPng(const std::string& path) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  RenderImage out;
  if (!png_image_begin_read_from_file(&im, path.c_str())) return out;
  im.format = PNG_FORMAT_RGB;
  out.width = int(im.width);
  out.height = int(im.height);
  out.rgb.resize(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, out.rgb.data(), 0, nullptr)) out = {};
  return out;
}

// Pixels where the mug's overlay colour (the palette's first, orange) dominates.
size_t OrangePixels(const RenderImage& im) {
  size_t n = 0;
  for (size_t i = 0; i + 2 < im.rgb.size(); i += 3)
    n += im.rgb[i] > 150 && im.rgb[i] > 1.6 * im.rgb[i + 2] && im.rgb[i + 1] > 0.3 * im.rgb[i];
  return n;
}

RunOptions RenderEnv(const std::string& name, const std::string& value) {
  RunOptions o;
  o.env = {{name, value}};
  return o;
}

class RenderCli : public CliTest {
 protected:
  // A result with the mug at its true pose, and a horse candidate beside it.
  std::string MakeResult(bool with_models = true, const std::string& model = "mug") {
    const nlohmann::json truth = nlohmann::json::parse(ReadAll(in_->truth));
    const nlohmann::json& o = truth["objects"][0];
    nlohmann::json det = {{"model", model}, {"score", 0.93}, {"R", o["R"]}, {"t", o["t"]}};
    nlohmann::json cand = det;
    cand["model"] = "horse";
    cand["score"] = 0.41;
    nlohmann::json r = {{"command", "recognize"},
                        {"status", "ok"},
                        {"detections", {det}},
                        {"candidates", {det, cand}}};
    if (with_models) r["models"] = in_->db;
    const std::string path = tmp_ + "/result.json";
    WriteAll(path, r.dump(2));
    return path;
  }
  std::vector<std::string> Args(const std::string& result, const std::vector<std::string>& extra) {
    return WithOptions({EvorecBin(), "render", "--scene", in_->target, "--result", result,
                        "--width", "320", "--height", "240"},
                       extra);
  }
};

TEST_F(RenderCli, DrawsTheDetectionInItsColourWithItsLabel) {
  const std::string result = MakeResult();
  const Proc p = Exec(Args(result, {"--png", tmp_ + "/a.png"}));
  ASSERT_EQ(p.code, 0) << p.err;
  const RenderImage a = DecodeRenderPng(tmp_ + "/a.png");
  ASSERT_EQ(a.width, 320);
  ASSERT_EQ(a.height, 240);
  // The mug fills much of a view from its sensor; without the detection nothing is orange.
  EXPECT_GT(OrangePixels(a), 3000u);
  WriteAll(tmp_ + "/none.json", R"({"detections": [], "models": ")" + in_->db + "\"}");
  ASSERT_EQ(Exec(Args(tmp_ + "/none.json", {"--png", tmp_ + "/none.png"})).code, 0);
  EXPECT_LT(OrangePixels(DecodeRenderPng(tmp_ + "/none.png")), 20u);
  // The label and legend: the picture without them differs, and only in places.
  ASSERT_EQ(Exec(Args(result, {"--png", tmp_ + "/b.png", "--no-labels"})).code, 0);
  const RenderImage b = DecodeRenderPng(tmp_ + "/b.png");
  ASSERT_EQ(b.rgb.size(), a.rgb.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.rgb.size(); i += 3)
    differ += a.rgb[i] != b.rgb[i] || a.rgb[i + 2] != b.rgb[i + 2];
  EXPECT_GT(differ, 100u);
  EXPECT_LT(differ, a.rgb.size() / 3 / 5);
  // Without a usable font: a warning naming the colours, no labels, still a picture.
  const Proc nofont =
      Exec(Args(result, {"--png", tmp_ + "/c.png"}), RenderEnv("EVOREC_FONT", tmp_ + "/none.ttf"));
  ASSERT_EQ(nofont.code, 0) << nofont.err;
  ASSERT_EQ(WarningLines(nofont.err).size(), 1u) << nofont.err;
  EXPECT_NE(nofont.err.find("mug #ff"), std::string::npos) << nofont.err;
  EXPECT_EQ(ReadAll(tmp_ + "/c.png"), ReadAll(tmp_ + "/b.png"));
}

TEST_F(RenderCli, TheViewerIsSelfContainedAndHoldsEveryObject) {
  const std::string result = MakeResult();
  ASSERT_EQ(Exec(Args(result, {"--html", tmp_ + "/v.html"})).code, 0);
  const std::string html = ReadAll(tmp_ + "/v.html");
  const std::string three = ReadAll("/usr/share/javascript/three/three.min.js");
  ASSERT_FALSE(three.empty());
  EXPECT_NE(html.find(three.substr(three.size() / 2, 200)), std::string::npos);  // inlined
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);  // nothing fetched
  const std::string open = "<script id=\"evorec-data\" type=\"application/json\">";
  const size_t at = html.find(open), end = html.find("</script>", at);
  ASSERT_NE(at, std::string::npos);
  const nlohmann::json data =
      nlohmann::json::parse(html.substr(at + open.size(), end - at - open.size()));
  // The detection, and the horse candidate (the mug's candidate repeats the detection).
  ASSERT_EQ(data["objects"].size(), 2u);
  EXPECT_EQ(data["objects"][0]["label"], "mug");
  EXPECT_FALSE(data["objects"][0]["candidate"].get<bool>());
  EXPECT_EQ(data["objects"][1]["label"], "horse");
  EXPECT_TRUE(data["objects"][1]["candidate"].get<bool>());
  EXPECT_GT(data["objects"][0]["faces"].size(), 300u);
  EXPECT_EQ(data["points"].size() % 3, 0u);
  EXPECT_EQ(data["points"].size(), data["colours"].size());
  EXPECT_GT(data["points"].size(), 3000u);
}

TEST_F(RenderCli, BadInputsAndOutputs) {
  const std::string result = MakeResult();
  const std::string png = tmp_ + "/out.png";
  EXPECT_ONE_ERROR(Exec(Args(result, {"--scene", tmp_ + "/missing.pcd", "--png", png})), 66,
                   "missing.pcd");
  EXPECT_ONE_ERROR(Exec(Args(tmp_ + "/missing.json", {"--png", png})), 66, "missing.json");
  WriteAll(tmp_ + "/bad.json", "{\"detections\": [");
  EXPECT_ONE_ERROR(Exec(Args(tmp_ + "/bad.json", {"--png", png})), 65, "bad.json");
  EXPECT_ONE_ERROR(Exec(Args(MakeResult(false), {"--png", png})), 64, "--models");
  WriteAll(tmp_ + "/deep.json",
           "{\"detections\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  const Proc deep = Exec(Args(tmp_ + "/deep.json", {"--png", png}));
  EXPECT_ONE_ERROR(deep, 65, "nested deeper than 100 levels");
  EXPECT_LT(deep.err.size(), 600u);
  EXPECT_ONE_ERROR(Exec(Args(MakeResult(true, "teapot"), {"--png", png})), 65, "teapot");
  const std::string ok = MakeResult();
  EXPECT_ONE_ERROR(Exec(Args(ok, {})), 64, "--png");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", tmp_ + "/out.jpg"})), 64, "out.jpg");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", png, "--width", "0"})), 64, "--width");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", png, "--shade", "glow"})), 64, "--shade");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", png, "--viewpoint", "1 2"})), 64, "--viewpoint");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", tmp_ + "/no/such/dir/a.png"})), 73, "a.png");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", png, "--html", tmp_ + "/v.png"})), 64, "v.png");
  // three.js missing: refused before anything is written, the PNG included.
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", png, "--html", tmp_ + "/v.html"}),
                        RenderEnv("EVOREC_THREE_JS", tmp_)),
                   69, "libjs-three");
  EXPECT_FALSE(Exists(png));
  // An existing file stays untouched without --force, and is replaced with it.
  WriteAll(png, "precious");
  EXPECT_ONE_ERROR(Exec(Args(ok, {"--png", png})), 73, "--force");
  EXPECT_EQ(ReadAll(png), "precious");
  ASSERT_EQ(Exec(Args(ok, {"--png", png, "--force"})).code, 0);
  EXPECT_EQ(ReadAll(png).substr(1, 3), "PNG");
  EXPECT_TRUE(FilesContaining(tmp_, ".evorec").empty());
  // A device is written through, never replaced.
  EXPECT_EQ(Exec(Args(ok, {"--png", "/dev/null"})).code, 0);
  // An empty scene: the detection alone is drawn (a warning); with no detection, nothing to draw.
  WriteAll(tmp_ + "/empty.pcd",
           "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT "
           "1\nPOINTS 0\nDATA ascii\n");
  const Proc empty = Exec(Args(ok, {"--scene", tmp_ + "/empty.pcd", "--png", tmp_ + "/e.png"}));
  EXPECT_EQ(empty.code, 0) << empty.err;
  EXPECT_EQ(WarningLines(empty.err).size(), 1u) << empty.err;
  WriteAll(tmp_ + "/none.json", R"({"detections": [], "models": ")" + in_->db + "\"}");
  EXPECT_ONE_ERROR(
      Exec(Args(tmp_ + "/none.json", {"--scene", tmp_ + "/empty.pcd", "--png", tmp_ + "/f.png"})),
      65, "nothing to draw");
}

}  // namespace
}  // namespace evorec::clitest
