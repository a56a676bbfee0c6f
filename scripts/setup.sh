#!/usr/bin/env bash
# Installs what vkhr needs when it is missing: a C/C++ toolchain, libshaderc, the Vulkan
# loader, Mesa's lavapipe, the Khronos validation layers, the X11 and Wayland libraries the
# viewer loads, Xvfb, xdotool and imagemagick (the X11 viewer tests), sway and wtype (the
# Wayland viewer test), fontconfig, freetype and a font (the benchmark's PNG charts), and a
# Rust toolchain. Debian 12 / Ubuntu (apt-get) is tested; Fedora (dnf) and Arch (pacman) are
# written from their package names, untested. Safe to run repeatedly.
set -euo pipefail

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

if command -v apt-get >/dev/null 2>&1; then
  # Debian 12 / Ubuntu (tested). The Wayland libraries are the viewer's (winit loads them);
  # sway and wtype run the Wayland viewer test (a headless compositor, keys through it).
  packages=(gcc g++ libc6-dev pkg-config libshaderc-dev glslang-dev spirv-tools
            libvulkan1 mesa-vulkan-drivers vulkan-validationlayers
            libxkbcommon-x11-0 libxcursor1 libxi6 libxrandr2 xvfb xdotool imagemagick
            libwayland-client0 libwayland-cursor0 libxkbcommon0 sway wtype
            libfontconfig1-dev libfreetype-dev fonts-dejavu-core)
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
elif command -v dnf >/dev/null 2>&1; then
  # Fedora (untested: package names from Fedora's repositories).
  echo "setup: Fedora: installing with dnf (untested)"
  $sudo dnf install -y gcc gcc-c++ pkgconf-pkg-config libshaderc-devel \
    vulkan-loader mesa-vulkan-drivers vulkan-validation-layers \
    libxkbcommon-x11 libXcursor libXi libXrandr xorg-x11-server-Xvfb xdotool ImageMagick \
    libwayland-client libwayland-cursor libxkbcommon sway wtype \
    fontconfig-devel freetype-devel dejavu-sans-fonts curl
elif command -v pacman >/dev/null 2>&1; then
  # Arch (untested: package names from Arch's repositories).
  echo "setup: Arch: installing with pacman (untested)"
  $sudo pacman -S --needed --noconfirm base-devel shaderc \
    vulkan-icd-loader vulkan-swrast vulkan-validation-layers \
    libxkbcommon-x11 libxcursor libxi libxrandr xorg-server-xvfb xdotool imagemagick \
    wayland libxkbcommon sway wtype fontconfig freetype2 ttf-dejavu curl
else
  echo "setup: no apt-get, dnf or pacman: install the packages README.md lists for your system" >&2
fi

if ! command -v cargo >/dev/null 2>&1; then
  if [ -x "$HOME/.cargo/bin/cargo" ]; then
    export PATH="$HOME/.cargo/bin:$PATH"
  else
    echo "setup: installing Rust with rustup"
    command -v curl >/dev/null 2>&1 || { $sudo apt-get install -y -qq curl ca-certificates; }
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal
    export PATH="$HOME/.cargo/bin:$PATH"
  fi
fi

# The crate needs Rust 1.95 or newer (egui 0.36); update an older rustup toolchain.
rust_minor=$(rustc --version 2>/dev/null | sed -n 's/^rustc 1\.\([0-9]*\).*/\1/p')
if [ -n "$rust_minor" ] && [ "$rust_minor" -lt 95 ]; then
  if command -v rustup >/dev/null 2>&1; then
    echo "setup: Rust 1.$rust_minor is too old (1.95 needed); updating the stable toolchain"
    rustup update stable && rustup default stable
  else
    echo "setup: Rust 1.$rust_minor is too old (1.95 needed); install a newer toolchain with rustup" >&2
    exit 1
  fi
fi

# A runtime dir keeps the Vulkan loader and Mesa quiet when no session provides one.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="/tmp/xdg-runtime-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
