#include "radcal/render/textured_plane.hpp"

#include <cassert>
#include <opencv2/imgproc.hpp>

namespace radcal::render {

void BuildTexturePyramid(TexturedPlane* plane) {
  assert(plane != nullptr && plane->texture.type() == CV_8UC1);
  plane->pyramid.clear();
  cv::Mat level = plane->texture;
  while (level.cols / 2 >= 4 && level.rows / 2 >= 4) {
    cv::Mat next;
    // INTER_AREA at an exact factor of two is the 2 x 2 box average; for an odd side it still maps
    // the whole extent onto the whole extent, which is what the texel convention needs.
    cv::resize(level, next, cv::Size(level.cols / 2, level.rows / 2), 0.0, 0.0, cv::INTER_AREA);
    plane->pyramid.push_back(next);
    level = next;
  }
}

}  // namespace radcal::render
