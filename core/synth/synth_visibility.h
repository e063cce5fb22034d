#ifndef POSESTREAM_CORE_SYNTH_SYNTH_VISIBILITY_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_VISIBILITY_H_

#include "core/geometry/camera.h"
#include "core/synth/synth_occluder.h"
#include "core/synth/synth_person.h"

namespace posestream::core {

// The fraction (0..1) of the person's silhouette, as the camera would see it
// with an unbounded image, that falls inside the picture and is not behind
// `occluder` (optional). Rays are cast on an undistorted grid of about
// `samples` x `samples` over the person's extent and weighted by the lens'
// area change, so that the picture's own pixels are counted; this is how the
// hard suite's sidecar says how much of the person a tracker could see.
// Colour plays no part: camouflage leaves it at 1.
double VisibleFraction(const Camera& camera, const PersonSolids& solids,
                       const Panel* occluder, int samples = 80);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_VISIBILITY_H_
