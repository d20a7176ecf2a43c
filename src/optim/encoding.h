// The 6-D encoding of a rigid transform searched by the optimizers: 3 rotation parameters that
// cover SO(3) uniformly and 3 translations in a box.
#pragma once
#include "core/pose.h"
#include "optim/optimizer.h"

namespace evorec::optim {

/// x -> pose (rotation from x[0..2], translation x[3..5] in metres).
Pose DecodeRigid(const Vec& x);
/// pose -> x, the inverse of DecodeRigid (up to the encoding's periodicity).
Vec EncodeRigid(const Pose& pose);
/// The box: full rotation range, translation within ±translation_range (m) on each axis.
Box RigidBox(double translation_range);

}  // namespace evorec::optim
