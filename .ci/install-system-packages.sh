#!/usr/bin/env bash
# System packages of the report (gaitopt.report) and its tests, on Debian 12:
# - offscreen OpenGL for MuJoCo's renderer: EGL (MUJOCO_GL=egl, the default without a
#   display) through Mesa's software rasteriser, OSMesa (MUJOCO_GL=osmesa) as the other;
# - headless Chromium, which the report test opens the page in, and its WebDriver
#   (chromium-driver), through which Selenium drives the operator page's test;
# - Xvfb, a virtual display for the test of `gaitopt walk --viewer`;
# - a font for the figures (matplotlib falls back to its own otherwise).
# Video encoding needs nothing here: the imageio-ffmpeg wheel ships its ffmpeg.
# Run as root; idempotent.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends \
    libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libosmesa6 \
    chromium chromium-driver fonts-dejavu-core xvfb xauth
