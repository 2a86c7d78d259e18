// Tessera's whole public API in one include.
#pragma once

#include <tessera/animation.h>
#include <tessera/camera.h>
#include <tessera/error.h>
#include <tessera/frame_camera.h>
#include <tessera/gbuffer.h>
#include <tessera/gltf.h>
#include <tessera/image.h>
#include <tessera/image_output.h>
#include <tessera/light.h>
#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/output.h>
#include <tessera/plane.h>
#include <tessera/progress.h>
#include <tessera/renderer.h>
#include <tessera/scene.h>
#include <tessera/shading.h>
#include <tessera/stats.h>
#include <tessera/texture.h>
