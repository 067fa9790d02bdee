#!/usr/bin/env bash
# System packages armswing needs beyond its Python wheels: headless OpenGL for
# MuJoCo's offscreen renderer (the video and filmstrip of `armswing jump --video`).
#   libosmesa6                         OSMesa, software GL without display/GPU (MUJOCO_GL=osmesa, the default)
#   libegl1 libegl-mesa0 libgl1        EGL + GL dispatch (MUJOCO_GL=egl)
#   libgl1-mesa-dri                    Mesa's drivers, llvmpipe software rasteriser for EGL
#   chromium                           headless browser for the report test (tests/evaluation)
# Video encoding needs no system package: imageio-ffmpeg ships its ffmpeg binary.
# Idempotent: does nothing (and needs no network) when everything is installed.
# Run as root (or with sudo available), before the Python tests (tests/render renders,
# tests/evaluation opens the report in Chromium).
set -euo pipefail

PACKAGES=(libosmesa6 libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri chromium)

missing=()
for pkg in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done

if [ "${#missing[@]}" -eq 0 ]; then
    echo "install-system-deps: all present (${PACKAGES[*]})"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
echo "install-system-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-system-deps: done"
