#!/usr/bin/env bash
# Install the Debian packages the project needs, when missing (Mesa EGL/llvmpipe, Xvfb,
# Chromium for the browser tests, glslangValidator, SPIRV-Cross (HLSL export run on Mesa) and
# Mesa's lavapipe Vulkan driver (WGSL export run by wgpu) for the exported-shader tests; node and npm
# for the glTF validator of the bake tests unless they are already on PATH).
set -euo pipefail
packages=(libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 xvfb xauth chromium glslang-tools spirv-cross
    mesa-vulkan-drivers)
missing=()
for package in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
        || missing+=("$package")
done
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing Debian packages: ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
    sudo_cmd=()
elif command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
else
    echo "error: missing Debian packages ${missing[*]} and no root to install them" >&2
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
