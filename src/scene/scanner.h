// The two sensors of `evorec-scene pile`, both ray cast against the scene's triangles:
// a laser scanner (an angular grid, ~0.1-0.5 mm range noise, fewer returns at grazing angles) and
// a structured-light depth camera (pinhole image, depth-dependent axial noise, disparity
// quantisation, projector shadows, no returns at grazing angles, flying pixels at depth edges;
// an organized cloud with NaN for missing pixels).
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

#include "core/cloud.h"
#include "scene/random.h"
#include "scene/raycast.h"

namespace evorec::scene {

/// Where the sensor is; its image's vertical follows +z of the scene.
struct Viewpoint {
  Eigen::Vector3d origin = Eigen::Vector3d(0, -0.6, 0.6);
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();
};

/// The sensor's axes: forward (optical axis), right and down (the image's x and y).
struct SensorFrame {
  Eigen::Vector3d forward, right, down;
};
SensorFrame FrameOf(const Viewpoint& view);

struct LaserParams {
  double step_deg = 0.18;                     ///< angular step of the grid (both axes)
  double fov_h_deg = 40.0, fov_v_deg = 30.0;  ///< grid extent (FitLaserFov sets it to the scene)
  double sigma_base = 1e-4;                   ///< m, range noise at normal incidence ...
  double sigma_per_m = 2e-4;      ///< ... plus this per metre of range, / cos(incidence)
  double sigma_max = 5e-4;        ///< m
  double full_return_deg = 60.0;  ///< every return up to this incidence angle,
  double no_return_deg = 85.0;    ///< none beyond; linear in cos between
};

struct DepthCameraParams {
  int width = 640, height = 480;
  double fx = 570.3, fy = 570.3;            ///< pixels (Kinect-class, ~58 x 46 degrees)
  double baseline = 0.075;                  ///< m, projector to camera along the image's x
  double disparity_step = 0.125;            ///< pixels (sub-pixel disparity resolution)
  double min_range = 0.4, max_range = 3.5;  ///< m, depth along the optical axis
  double full_return_deg = 60.0, no_return_deg = 78.0;
  double edge_jump = 0.02;          ///< m: a depth step this large between neighbours is an edge
  double flying_probability = 0.5;  ///< of an edge pixel taking a depth between the two sides
  /// Axial noise sigma(z) = a + b (z - c)^2 (Nguyen, Izadi, Lovell 2012, Kinect v1).
  double noise_a = 0.0012, noise_b = 0.0019, noise_c = 0.4;
};

/// A scan and what each owner of the scene's triangles contributed.
struct Scan {
  Cloud cloud;                          ///< scene frame, sensor_origin set
  size_t width = 0, height = 0;         ///< organized layout (depth camera), else 0
  std::vector<uint32_t> owner;          ///< per cloud point (kNoOwner for a NaN pixel)
  std::vector<size_t> visible_rays;     ///< per owner: grid rays whose first surface it is
  std::vector<size_t> unoccluded_rays;  ///< per owner: grid rays that meet it at all
  std::vector<size_t> points;           ///< per owner: finite points of the cloud
  nlohmann::ordered_json description;
};

/// Casts the noise-free rays from o; fills scan's visible_rays and unoccluded_rays (and zeroes
/// its points) per owner.
std::vector<RayHit> CastRays(const RayCaster& scene, const Eigen::Vector3d& o,
                             const std::vector<Eigen::Vector3d>& dirs, Scan* scan);
/// Fits the laser's grid to the angular extent of these scene points (plus a margin).
void FitLaserFov(const Viewpoint& view, const std::vector<Eigen::Vector3d>& corners,
                 LaserParams* params);
Scan ScanLaser(const RayCaster& scene, const Viewpoint& view, const LaserParams& params, Rng& rng);
Scan ScanDepthCamera(const RayCaster& scene, const Viewpoint& view, const DepthCameraParams& params,
                     Rng& rng);
/// Whether p lies inside the laser's grid / the camera's image and range.
bool LaserSees(const Viewpoint& view, const LaserParams& params, const Eigen::Vector3d& p);
bool CameraSees(const Viewpoint& view, const DepthCameraParams& params, const Eigen::Vector3d& p);
/// sigma(z) of the camera's axial noise.
double AxialSigma(const DepthCameraParams& params, double z);
/// z after the disparity quantisation of the camera.
double QuantizeDepth(const DepthCameraParams& params, double z);

}  // namespace evorec::scene
