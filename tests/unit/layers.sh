#!/bin/sh
# layers.sh: tools/check-layers holds on src/ and can fail: a copy of src/
# where scene.c includes gpu.h and <vulkan/vulkan.h>, mesh_off.c includes
# renderer.h, and a new module sits in no layer gives exit 1 with each line.
set -u
. "$(dirname "$0")/../lib.sh"
expect src-holds 0 '' -- tools/check-layers src
mkdir -p "$T/src" && cp src/*.c src/*.h "$T/src/"
sed -i 's/^#include "scene.h"$/#include "scene.h"\n#include "gpu.h"\n#include <vulkan\/vulkan.h>/' "$T/src/scene.c"
sed -i 's/^#include "mesh_load.h"$/#include "mesh_load.h"\n#include "renderer.h"/' "$T/src/mesh_off.c"
echo '/* a module nobody placed */' >"$T/src/newmod.c"
expect scene-includes-gpu 1 "scene.c:[0-9]+: scene.c \(scene, layer 1\) includes gpu.h \(device, layer 2\)" -- tools/check-layers "$T/src"
expect scene-includes-vulkan 1 "scene.c:[0-9]+: scene.c \(scene, layer 1\) includes <vulkan/vulkan.h>: only the device layer" -- tools/check-layers "$T/src"
expect mesh-includes-renderer 1 "mesh_off.c:[0-9]+: mesh_off.c \(scene, layer 1\) includes renderer.h \(frame, layer 3\)" -- tools/check-layers "$T/src"
expect new-module-unplaced 1 "newmod.c: module newmod is in no layer" -- tools/check-layers "$T/src"
finish layers
