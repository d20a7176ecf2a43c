// The --save-labels output: the scene coloured by detection with the posed models overlaid, as
// a binary little-endian PLY with x y z red green blue.
#pragma once
#include <string>

#include "detect/detector.h"
#include "io/model_db.h"

namespace evorec::detect {

/// RGB of detection i (a fixed palette, repeating); unlabeled scene points are grey.
void LabelColour(int i, unsigned char rgb[3]);
/// The PLY file's bytes: every point of result.scene (grey, or its detection's colour), then
/// up to `model_points` points of each posed model in a lighter shade of that colour.
std::string LabelsPly(const DetectResult& result, const io::ModelDatabase& db,
                      size_t model_points = 3000);

}  // namespace evorec::detect
