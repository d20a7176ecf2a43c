// BOP's pose-error functions and average recall (Hodan et al., BOP Challenge 2020; the BOP
// toolkit's pose_error.py, visibility.py, misc.py and eval_bop19_pose.py): MSSD, MSPD and VSD
// over a model's symmetries, and AR = mean of AR_VSD, AR_MSSD and AR_MSPD. Units are metres.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/pose.h"
#include "io/bop_dataset.h"
#include "render/raster.h"

namespace evorec::eval {

/// BOP 2019/2020's thresholds: MSSD and VSD correctness in fractions of the diameter, and VSD's
/// misalignment tolerances tau, all 0.05, 0.10, ..., 0.50.
std::vector<double> BopFractions();
/// MSPD correctness in pixels: 5, 10, ..., 50, times image width / 640.
std::vector<double> MspdThresholdsPx(int image_width);
/// VSD's visibility tolerance delta (15 mm: BOP's value for every dataset but ITODD's 5 mm).
constexpr double kVsdDelta = 0.015;

/// The toolkit's symmetry transforms S (p -> R p + t, model frame): the identity and each
/// discrete symmetry, each composed with every rotation of each continuous symmetry
/// discretized in steps of 2 pi / ceil(pi / max_step). Unlike the toolkit (whose continuous
/// rotations start at one step, so a perfect estimate of a cylinder scores one step's error),
/// the zero rotation is included.
std::vector<Pose> SymmetryTransforms(const std::vector<Pose>& discrete,
                                     const std::vector<io::BopContinuousSymmetry>& continuous,
                                     double max_step = 0.01);

/// Maximum Symmetry-aware Surface Distance: min over S of max over x of
/// ||est x - gt S x|| (model points x in the model file's frame).
double Mssd(const Pose& est, const Pose& gt, const std::vector<Eigen::Vector3d>& points,
            const std::vector<Pose>& symmetries);
/// Maximum Symmetry-aware Projection Distance (pixels): the same over the projections by K
/// (poses model -> camera).
double Mspd(const Pose& est, const Pose& gt, const Eigen::Matrix3d& K,
            const std::vector<Eigen::Vector3d>& points, const std::vector<Pose>& symmetries);

/// Visible Surface Discrepancy for each tau (metres), with BOP 2019's visibility masks: `test`
/// is the measured depth, `est` and `gt` the model rendered at the two poses (metres along the
/// optical axis, 0 = none; all of one size), compared as distances along the pixel rays. 1 when
/// neither pose shows any visible surface.
std::vector<double> Vsd(const render::DepthImage& test, const render::DepthImage& est,
                        const render::DepthImage& gt, const Eigen::Matrix3d& K, double delta,
                        const std::vector<double>& taus);

}  // namespace evorec::eval
