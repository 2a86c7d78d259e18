// Animation helpers for the layers above the scene (the public API is
// <tessera/animation.h>).
#pragma once

#include <tessera/camera.h>
#include <tessera/scene.h>

namespace tessera {

// Where `camera` is in `posed` (poseScene's output for `scene`): when it is a
// copy of one of scene.cameras, that camera as posed; otherwise `camera`
// unchanged. The rule poseScene applies to scene.camera, for a camera held
// elsewhere (RenderSettings::camera).
Camera posedCamera(const Scene& scene, const Scene& posed, const Camera& camera);

}  // namespace tessera
