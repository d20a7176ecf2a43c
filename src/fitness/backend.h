// The backend-agnostic fitness interface: a backend holds uploaded clouds and evaluates, in one
// call, a whole batch of (reference, pose) pairs. CPU, OpenCL and CUDA implement it.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "core/pose.h"
#include "device/kind.h"
#include "geometry/closest_grid.h"
#include "geometry/icp.h"

namespace evorec::fitness {

/// The compute API a backend runs on (the device loop's DeviceKind is the same enum).
using BackendKind = device::Kind;
/// exact: brute-force nearest neighbour (the paper); field: trilinear distance-field lookups.
enum class Strategy { kExact, kField };

/// One candidate: reference index `reference` under the pose p_scene = R p_ref + t (R row-major).
struct PoseQuery {
  int reference = 0;
  float R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float t[3] = {0, 0, 0};
};

/// The query posing `reference` by `pose` (row-major R, rounded to float).
inline PoseQuery QueryFor(int reference, const Pose& pose) {
  PoseQuery q;
  q.reference = reference;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) q.R[3 * r + c] = float(pose.R(r, c));
    q.t[r] = float(pose.t[r]);
  }
  return q;
}

/// Options of the reference-centric (scene) fitness.
struct ReferenceCentricOptions {
  float tau = 0.01f;        ///< robust truncation distance (m): rho(d2) = min(d2, tau^2)
  bool visibility = false;  ///< count only reference points whose posed normal faces `viewpoint`
  float viewpoint[3] = {0, 0, 0};
};

/// A search objective over the reference-centric fitness (the detector's): per pose,
/// f = F / divisor - inliers / N_R, with F and inliers from EvaluateReferenceCentric(options) and
/// N_R all points of the posed reference, so a pose showing a sliver of the model cannot win by
/// fitting it. The host loop and the device loop (src/resident) both evaluate it.
struct SceneObjective {
  ReferenceCentricOptions options;
  double divisor = 1.0;  ///< usually tau^2, making F / divisor a share in [0, 1]
};

/// One run of Backend::RunGridIcp: reference `reference` from `pose` (reference -> target).
struct IcpStart {
  int reference = 0;
  Pose pose;
};

/// The loop of Backend::RunGridIcp: geometry::Icp's monotone point-to-point one, target to
/// model, pairs from the reference's closest-point grid.
struct GridIcpOptions {
  int max_iterations = 20;
  double min_improvement = 1e-3;
  int min_pairs = 3;
};

/// Where fields are computed: auto = on the device for GPUs (brute force, fast there), on the
/// host for CPU devices (kd-tree); host/device force one.
enum class FieldBuild { kAuto, kHost, kDevice };

struct BackendOptions {
  BackendKind kind = BackendKind::kAuto;
  Strategy strategy = Strategy::kField;
  float field_voxel = 0.0f;  ///< field resolution (m); 0 picks the measured default
  /// With field_voxel 0: samples along the longest side of each field's padded box (0 = the
  /// default, 128), so every model gets the same relative resolution.
  int field_samples = 0;
  int threads = 0;                             ///< CPU threads; 0 = all cores
  int device_index = 0;                        ///< GPU / OpenCL device ordinal
  FieldBuild field_build = FieldBuild::kAuto;  ///< where fields are built
  /// CUDA, field strategy: lookups through 3-D textures (hardware trilinear filtering with
  /// 8-bit weights: the bound in tests/fitness/oracle.h widens by the voxel/512 it moves a point;
  /// measured faster on an H100, tools/bench/NOTES-fitness.md). Ignored by the other backends.
  bool texture = true;
  /// CPU backend, field strategy: AVX2 lookups, 8 points at a time, when the CPU has AVX2 (the
  /// same values as the portable loop, which false forces). Ignored by the other backends.
  bool simd = true;
};

/// Geometry and size of a squared-distance field (all zero when the strategy builds none).
struct FieldInfo {
  float origin[3] = {0, 0, 0};  ///< position of sample (0,0,0) in the cloud's frame (m)
  float voxel = 0.0f;           ///< sample spacing (m)
  int dims[3] = {0, 0, 0};      ///< samples along x, y, z
  size_t bytes = 0;             ///< device memory of the field
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual BackendKind kind() const = 0;                          ///< kCpu, kOpenCL or kCuda
  std::string name() const { return device::KindName(kind()); }  ///< "cpu", "opencl" or "cuda"
  virtual std::string device() const = 0;                        ///< human-readable device name
  virtual Strategy strategy() const = 0;
  /// Runs on a GPU, where brute-force batches (EvaluateTargetCentricExact) are cheap.
  virtual bool on_gpu() const { return false; }

  /// Uploads a reference cloud (normals needed only for visibility); returns its index.
  virtual int AddReference(const Cloud& reference) = 0;
  /// Releases every reference and its field (host and device copies); the next AddReference
  /// returns 0 again. Call it before reusing a backend for another model set: device buffers
  /// are kept and refilled, so a backend serving database after database does not grow.
  virtual void ClearReferences() = 0;
  /// Sets the cloud the references are matched against (the target, or the scene).
  virtual void SetTarget(const Cloud& target) = 0;
  /// Points of uploaded reference `reference` (0 when there is none of that index).
  virtual size_t ReferencePoints(int reference) const = 0;

  /// Paper §4.1: F = (1/N_T) sum_{p in T} min_{q in R'} ||p - q||^2, one value per query.
  virtual void EvaluateTargetCentric(const std::vector<PoseQuery>& queries,
                                     std::vector<float>& fitness) = 0;
  /// The same fitness by brute force whatever strategy() is (N_T x N_R distances per query): the
  /// exact values a field-based search's winners are ranked by, fast on a GPU. With
  /// `inlier_distance` (one per query), also the number of target points within it of the posed
  /// reference in `inliers`.
  virtual void EvaluateTargetCentricExact(const std::vector<PoseQuery>& queries,
                                          std::vector<float>& fitness,
                                          const std::vector<float>* inlier_distance = nullptr,
                                          std::vector<uint32_t>* inliers = nullptr) = 0;
  /// F = (1/N_R) sum_{q in R'} rho(min_{p in S} ||q - p||^2) and per query the number of posed
  /// reference points within tau of the scene. With visibility, N_R counts visible points only.
  virtual void EvaluateReferenceCentric(const std::vector<PoseQuery>& queries,
                                        const ReferenceCentricOptions& options,
                                        std::vector<float>& fitness,
                                        std::vector<uint32_t>& inliers) = 0;

  /// Gives reference `reference` (the index AddReference gave it, by convention; the device loop
  /// keeps its references elsewhere) the points and the closest-point grid over them (its own
  /// frame, indices into `points`) that RunGridIcp pairs with; the backend shares the grid.
  /// ClearReferences drops them.
  virtual void SetReferenceGrid(int reference, const std::vector<Point>& points,
                                std::shared_ptr<const geometry::ClosestPointGrid> grid) = 0;
  /// One ICP per start, all in one batch: geometry::Icp with the start reference's grid (every
  /// point of `target` paired with the grid's reference point nearest to its pre-image), the
  /// pose, fitness over those pairs, steps kept and pairs of each. Throws std::invalid_argument
  /// for a start whose reference has no grid. The CPU backend runs geometry::Icp itself (double
  /// precision): the reference the device kernels (kernels_cl/icp.cl, float) are checked
  /// against. Results agree to float rounding where the runs converge alike.
  virtual std::vector<geometry::IcpResult> RunGridIcp(const std::vector<Point>& target,
                                                      const std::vector<IcpStart>& starts,
                                                      const GridIcpOptions& options) = 0;

  /// Bytes held on the device for clouds and fields.
  virtual size_t DeviceBytes() const = 0;

  /// The field of reference `reference` (target-centric field strategy); built or not yet.
  virtual FieldInfo ReferenceField(int reference) const { return {}; }
  /// The field of the target/scene (reference-centric field strategy).
  virtual FieldInfo TargetField() const { return {}; }
};

/// Creates the backend asked for. With kAuto: CUDA if a GPU is present, else OpenCL, else CPU;
/// `note` receives one line saying which was picked and why others were skipped.
/// A backend asked for by name that is unavailable throws Error(kUnavailable).
std::unique_ptr<Backend> CreateBackend(const BackendOptions& options, std::string* note = nullptr);

/// One line per backend/device found, for `evorec devices`, and which `auto` picks.
struct DeviceInfo {
  std::string backend;   ///< cpu / opencl / cuda
  std::string name;      ///< device name
  std::string detail;    ///< memory, compute units, platform, driver
  bool on_host = false;  ///< runs on the host's own cores (an OpenCL CPU device such as PoCL)
};
std::vector<DeviceInfo> ListDevices(std::string* auto_pick = nullptr);

}  // namespace evorec::fitness
