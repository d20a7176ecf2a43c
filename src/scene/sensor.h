// A virtual range sensor: a spherical (azimuth, elevation) image whose bins hold the triangles
// seen through them, so every surface sample can be tested for visibility by an exact ray cast.
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace evorec::scene {

/// Where the sensor is and how fine it sees; the optical axis points from origin to look_at.
struct RangeSensor {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d(0, 0, 1);
  Eigen::Vector3d up = Eigen::Vector3d(0, 0, 1);  ///< hint for the image's vertical
  double fov_h_deg = 60.0;                         ///< horizontal field of view (azimuth span)
  double fov_v_deg = 45.0;                         ///< vertical field of view (elevation span)
  int width = 640;                                 ///< azimuth bins
  int height = 480;                                ///< elevation bins
};

/// What blocks the line of sight to one point.
struct Occlusion {
  bool in_view = false;   ///< inside the field of view and in front of the sensor
  bool by_self = false;   ///< a triangle of the point's own owner lies in front of it
  bool by_other = false;  ///< a triangle of another owner lies in front of it
  bool Visible() const { return in_view && !by_self && !by_other; }
};

/// Triangles binned by the sensor's (azimuth, elevation) image; each has an owner id
/// (object instance, distractor, plane) so occlusion by itself and by others can be told apart.
class SensorImage {
 public:
  explicit SensorImage(const RangeSensor& sensor);
  /// Adds triangles given in the scene frame.
  void AddTriangles(const std::vector<Eigen::Vector3d>& vertices,
                    const std::vector<std::array<uint32_t, 3>>& faces, uint32_t owner);
  /// Casts the ray from the sensor to p (a point on a surface of `owner`).
  Occlusion Query(const Eigen::Vector3d& p, uint32_t owner) const;
  /// Image bin of p (row * width + col), or -1 outside the field of view.
  int64_t Bin(const Eigen::Vector3d& p) const;
  const RangeSensor& sensor() const { return sensor_; }

 private:
  struct Triangle {
    Eigen::Vector3d a, e1, e2;
    uint32_t owner;
  };
  bool Angles(const Eigen::Vector3d& p, double* az, double* el) const;
  void Insert(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
              uint32_t owner, int depth);

  RangeSensor sensor_;
  Eigen::Vector3d forward_, right_, up_;
  double half_h_, half_v_, bin_h_, bin_v_;
  std::vector<Triangle> triangles_;
  std::vector<std::vector<uint32_t>> bins_;
};

}  // namespace evorec::scene
