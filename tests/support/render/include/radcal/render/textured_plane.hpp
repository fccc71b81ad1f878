// TexturedPlane: a flat rectangle with a gray-level picture on it, the one primitive of the
// renderer.
//
// Synthetic camera tests need images whose geometry is known exactly: a chessboard whose corners
// sit where sim::CheckerboardCorners says, a room whose walls are where the radar simulator put its
// scatterers. Rectangles with textures are enough for both, and a ray meets a plane in closed form,
// so every pixel of a rendered image has an exact 3D point behind it.
//
// The plane's own frame: T_w_plane maps plane coordinates into the world; its x and y axes span the
// rectangle [0, width_m) x [0, height_m), its z axis is the normal, and its origin is the texture's
// corner (0, 0). Texel (u, v) (column u, row v) covers x in [u, u + 1) * width_m / cols and y in
// [v, v + 1) * height_m / rows, so texel centres are at (u + 1/2, v + 1/2) texel widths and the
// bilinear lookup interpolates between them. Planes are seen from both sides.
//
// Far planes seen at grazing angles cover many texels per pixel; sampling the full-resolution
// texture there aliases into noise that changes from frame to frame and looks like texture to a
// tracker. The renderer therefore samples `pyramid`, successively halved copies of the texture (box
// filtered), at the level whose texel matches the footprint of one sub-sample. BuildTexturePyramid
// fills it; a plane without a pyramid is sampled at full resolution only.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "radcal/geometry/se3.hpp"

namespace radcal::render {

struct TexturedPlane {
  geometry::SE3<double> T_w_plane;
  /// Extent along the plane's x and y axes [m].
  double width_m = 0.0;
  double height_m = 0.0;
  /// CV_8UC1.
  cv::Mat texture;
  /// Levels 1, 2, ... of the texture (level k has about cols / 2^k columns), CV_8UC1; may be empty.
  std::vector<cv::Mat> pyramid;
};

/// Fills plane->pyramid from plane->texture, halving until a side would drop below 4 texels.
void BuildTexturePyramid(TexturedPlane* plane);

}  // namespace radcal::render
