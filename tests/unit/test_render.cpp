#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "rgnf/errors.h"
#include "rgnf/eval/image.h"
#include "rgnf/eval/render.h"
#include "rgnf/mesh/primitives.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

RenderOptions small() {
  RenderOptions o;
  o.width = 96;
  o.height = 72;
  o.supersample = 2;
  return o;
}

TEST(Render, SphereIsInTheMiddleOnTheBackground) {
  const Image img = render_mesh(icosphere(3), small());
  ASSERT_EQ(img.width, 96);
  ASSERT_EQ(img.height, 72);
  const std::uint8_t* corner = img.pixel(0, 0);
  const std::uint8_t* centre = img.pixel(48, 36);
  EXPECT_GT(corner[0], 230);  // light background
  EXPECT_EQ(centre[3], 255);
  EXPECT_GT(std::abs(int(centre[0]) - int(corner[0])) + std::abs(int(centre[2]) - int(corner[2])), 20);
  // The silhouette is round: the sphere spans about the same width and height.
  auto is_bg = [&](int x, int y) { return std::abs(int(img.pixel(x, y)[1]) - int(img.pixel(0, y)[1])) < 3; };
  int w = 0, h = 0;
  for (int x = 0; x < img.width; ++x) w += !is_bg(x, 36);
  for (int y = 0; y < img.height; ++y) h += !is_bg(48, y);
  EXPECT_GT(w, 40);
  EXPECT_NEAR(w, h, 4);
}

TEST(Render, IsDeterministic) {
  const TriMesh cube = grid_cube(6);
  const Image a = render_mesh(cube, small()), b = render_mesh(cube, small());
  EXPECT_TRUE(a.rgba == b.rgba);
}

TEST(Render, OptionsChangeThePicture) {
  const TriMesh s = icosphere(2);
  RenderOptions flat = small(), smooth = small(), noao = small(), side = small();
  flat.shading = Shading::kFlat;
  smooth.shading = Shading::kSmooth;
  noao.ambient_occlusion = false;
  side.view = parse_view("right");
  const Image a = render_mesh(s, flat), b = render_mesh(s, smooth);
  EXPECT_FALSE(a.rgba == b.rgba);
  const TriMesh torus_mesh = torus(1.0, 0.4, 48, 16);
  EXPECT_FALSE(render_mesh(torus_mesh, small()).rgba == render_mesh(torus_mesh, noao).rgba) << "occlusion darkens the hole";
  EXPECT_FALSE(render_mesh(torus_mesh, small()).rgba == render_mesh(torus_mesh, side).rgba);
}

TEST(Render, SmoothShadingKeepsCreasesSharp) {
  // On a cube every face is planar: with creases split, smooth shading is exactly flat shading;
  // averaging across the 90-degree edges (crease 180) rounds them visibly.
  const TriMesh cube = grid_cube(4);
  RenderOptions flat = small(), creased = small(), rounded = small();
  flat.shading = Shading::kFlat;
  creased.shading = rounded.shading = Shading::kSmooth;
  rounded.crease_angle_deg = 180.0;
  const Image a = render_mesh(cube, flat), b = render_mesh(cube, creased), c = render_mesh(cube, rounded);
  EXPECT_TRUE(a.rgba == b.rgba);
  EXPECT_FALSE(a.rgba == c.rgba);
  RenderOptions bad = small();
  bad.crease_angle_deg = -1;
  EXPECT_THROW(render_mesh(cube, bad), InvalidInputError);
}

TEST(Render, FaceColorsShow) {
  const TriMesh s = icosphere(3);
  const RowMatrixX3d red = highlight_colors(s.F.rows(), [&] {
    std::vector<std::int32_t> all(static_cast<size_t>(s.F.rows()));
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int32_t>(i);
    return all;
  }());
  const Image img = render_mesh(s, small(), &red);
  const std::uint8_t* c = img.pixel(48, 36);
  EXPECT_GT(c[0], 2 * c[1]);
  EXPECT_GT(c[0], 2 * c[2]);
  RowMatrixX3d wrong(3, 3);
  wrong.setZero();
  EXPECT_THROW(render_mesh(s, small(), &wrong), InvalidInputError);
}

TEST(Render, FixedFrameKeepsTheCamera) {
  // With the frame of a big sphere, a small sphere appears smaller than when framed on itself.
  TriMesh big = icosphere(2), little = icosphere(2);
  big.V *= 2.0;
  RenderOptions own = small(), shared = small();
  shared.frame = frame_of(big);
  auto width_at_middle = [](const Image& img) {
    int w = 0;
    for (int x = 0; x < img.width; ++x) w += std::abs(int(img.pixel(x, 36)[1]) - int(img.pixel(0, 36)[1])) >= 3;
    return w;
  };
  EXPECT_LT(width_at_middle(render_mesh(little, shared)), 0.7 * width_at_middle(render_mesh(little, own)));
}

TEST(Render, ColorMapRunsBlueToRed) {
  const Eigen::Vector3d lo = blue_to_red(0.0), hi = blue_to_red(1.0), mid = blue_to_red(0.5);
  EXPECT_GT(lo.z(), lo.x() + 0.5);
  EXPECT_GT(hi.x(), hi.z() + 0.5);
  EXPECT_GT(mid.y(), mid.z());
  EXPECT_TRUE(blue_to_red(-3.0) == lo);
  EXPECT_TRUE(blue_to_red(7.0) == hi);
  VectorXd angles(2);
  angles << 0.0, 30.0;
  const RowMatrixX3d c = angle_colors(angles, 30.0);
  EXPECT_TRUE(Eigen::Vector3d(c.row(0).transpose()) == lo);
  EXPECT_TRUE(Eigen::Vector3d(c.row(1).transpose()) == hi);
  EXPECT_THROW(angle_colors(angles, 0.0), InvalidInputError);
}

TEST(Render, ViewsParse) {
  EXPECT_EQ(parse_view("front").azimuth_deg, 0.0);
  EXPECT_EQ(parse_view("back").azimuth_deg, 180.0);
  EXPECT_NEAR(parse_view("top").elevation_deg, 89.9, 1e-12);
  const RenderView v = parse_view("45,-10");
  EXPECT_EQ(v.azimuth_deg, 45.0);
  EXPECT_EQ(v.elevation_deg, -10.0);
  EXPECT_THROW(parse_view("sideways"), InvalidInputError);
  EXPECT_THROW(parse_view("10,95"), InvalidInputError);
  EXPECT_THROW(parse_view("10,20,30"), InvalidInputError);
}

TEST(Render, BadOptionsThrow) {
  RenderOptions o = small();
  o.width = 4;
  EXPECT_THROW(render_mesh(icosphere(1), o), InvalidInputError);
  o = small();
  o.supersample = 9;
  EXPECT_THROW(render_mesh(icosphere(1), o), InvalidInputError);
  TriMesh bad = icosphere(1);
  bad.F(0, 1) = 1000;
  EXPECT_THROW(render_mesh(bad, small()), InvalidInputError);
}

TEST(Image, PngRoundTrip) {
  Image img(7, 5, {10, 20, 30, 255});
  img.pixel(3, 2)[0] = 200;
  img.pixel(6, 4)[3] = 128;
  const std::string path = test::temp_dir() + "/a.png";
  write_png(path, img);
  const Image back = read_png(path);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_TRUE(back.rgba == img.rgba);
}

TEST(Image, ReadErrorsAreClear) {
  const std::string dir = test::temp_dir();
  EXPECT_THROW(read_png(dir + "/missing.png"), IoError);
  { std::ofstream(dir + "/junk.png") << "this is not a png"; }
  EXPECT_THROW(read_png(dir + "/junk.png"), FormatError);
  EXPECT_THROW(write_png(dir + "/no/such/folder/x.png", Image(2, 2)), IoError);
  EXPECT_THROW(Image(0, 3), InvalidInputError);
}

TEST(Image, TextAndTiles) {
  Image img(60, 12, {255, 255, 255, 255});
  draw_text(img, 1, 1, "RGNF 0.3", 1, {0, 0, 0, 255});
  int ink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) ink += img.pixel(x, y)[0] == 0;
  EXPECT_GT(ink, 40);
  EXPECT_EQ(text_width("AB", 1), 11);
  EXPECT_EQ(text_width("AB", 2), 22);
  EXPECT_EQ(text_height(3), 21);
  // Lower case draws as upper case.
  Image a(20, 10), b(20, 10);
  draw_text(a, 0, 0, "ab", 1, {0, 0, 0, 255});
  draw_text(b, 0, 0, "AB", 1, {0, 0, 0, 255});
  EXPECT_TRUE(a.rgba == b.rgba);
  const Image sheet = tile_images({Image(10, 8, {255, 0, 0, 255}), Image(10, 8, {0, 255, 0, 255}), Image(10, 8, {0, 0, 255, 255})}, 2, 2);
  EXPECT_EQ(sheet.width, 2 * 10 + 3 * 2);
  EXPECT_EQ(sheet.height, 2 * 8 + 3 * 2);
  EXPECT_EQ(sheet.pixel(3, 3)[0], 255);
  EXPECT_EQ(sheet.pixel(15, 3)[1], 255);
  EXPECT_EQ(sheet.pixel(3, 13)[2], 255);
  EXPECT_EQ(sheet.pixel(15, 13)[0], 255);  // empty slot: background
  EXPECT_THROW(tile_images({Image(2, 2), Image(3, 3)}, 2, 0), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
