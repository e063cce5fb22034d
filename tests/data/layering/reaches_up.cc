// A fixture for layering_check_test, never compiled: an evidence source that
// reaches the tracker above it and the wire API. The check must name both.
#include "core/evidence/renderer.h"
#include "core/geometry/camera.h"
#include "core/tracking/particle_filter.h"
#include "proto/posestream/v1/tracker.pb.h"
