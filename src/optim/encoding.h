// The 6-D encoding of a rigid transform searched by the optimizers: 3 rotation parameters that
// cover SO(3) uniformly and 3 translations in a box.
//
// Rotation: Shoemake's uniform map (Graphics Gems III, 1992) from u = x[0..2] in [0,1]^3 to the
// unit quaternion (x,y,z,w) = (sqrt(1-u1) sin 2pi u2, sqrt(1-u1) cos 2pi u2, sqrt(u1) sin 2pi u3,
// sqrt(u1) cos 2pi u3). Uniform u gives Haar-uniform rotations, so a uniformly initialised swarm
// covers every orientation equally (Euler boxes over-sample the poles). u2 and u3 are angles,
// hence periodic; u1 is clamped. The map covers SO(3) twice (q and -q: u2, u3 shifted by 1/2),
// which only doubles the number of equivalent optima. The map itself lives in
// kernels_cl/optim_math.h (evorec_decode_rigid) so kernels decode identically.
#pragma once
#include "core/pose.h"
#include "optim/optimizer.h"

namespace evorec::optim {

/// x -> pose (rotation from x[0..2], translation x[3..5] in metres).
Pose DecodeRigid(const Vec& x);
/// pose -> x, the inverse of DecodeRigid (up to the encoding's periodicity); x[1], x[2] in [0,1).
Vec EncodeRigid(const Pose& pose);
/// The box: x[0] in [0,1], x[1], x[2] periodic in [0,1), x[3..5] in [-r, r] metres with
/// r = translation_range (the paper: 0.1). Throws Error(kUsage) unless r is finite and > 0.
Box RigidBox(double translation_range);

}  // namespace evorec::optim
