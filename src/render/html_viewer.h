// A self-contained HTML viewer of a scan and its detections: three.js (Debian's libjs-three)
// and its OrbitControls inlined, the data as JSON in the page; orbit, a toggle per object.
#pragma once
#include <string>
#include <vector>

#include "render/picture.h"

namespace evorec::render {

/// The two scripts the page inlines.
struct ThreeJs {
  std::string three;   ///< three.min.js
  std::string orbit;   ///< examples/js/controls/OrbitControls.js (the UMD build, not the module)
  std::string folder;  ///< where they were found
};

/// The folder searched for three.js: $EVOREC_THREE_JS alone when set, else Debian's
/// /usr/share/javascript/three.
std::vector<std::string> ThreeJsFolders();

/// Reads both scripts from the first folder holding them; Error kUnavailable (69) naming the
/// paths tried and the package (libjs-three) when none does.
ThreeJs FindThreeJs();

/// One object of the viewer.
struct ViewerObject {
  Overlay overlay;  ///< label, colour, model mesh (or points) and pose
  double score = 0.0;
  bool candidate = false;  ///< a candidate (hidden at first, drawn as a wireframe) or a detection
};

/// What the page shows: the picture's scan points and colours, camera and frame.
struct ViewerScene {
  std::string title;
  std::vector<Point> points;                         ///< scan points in the picture's local frame
  std::vector<Rgb> colours;                          ///< one per point
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< caller frame of the local zero
  Eigen::Vector3d eye = Eigen::Vector3d::Zero(), target = Eigen::Vector3d::Zero(),
                  up = Eigen::Vector3d::UnitZ();  ///< local frame
  double point_size = 0.002;                      ///< a scan point's width (m)
  double fov_deg = 50.0;                          ///< the camera's vertical field of view
  std::vector<ViewerObject> objects;
};

/// At most this many scan points go into a page (by stride): a browser holds 300k easily.
inline constexpr size_t kMaxViewerPoints = 300'000;

/// The page. It sets window.evorec = {ready, detections, candidates, drawn, error} once drawn,
/// which the browser test reads.
std::string ViewerHtml(const ViewerScene& scene, const ThreeJs& js);

}  // namespace evorec::render
