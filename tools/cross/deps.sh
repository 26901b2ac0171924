#!/bin/sh
# Installs the Debian packages of a cross target when root, else prints the exact
# commands; aarch64 also needs cmocka for arm64, from Debian multiarch.
# Usage: tools/cross/deps.sh aarch64-linux-gnu | arm-linux-gnueabihf | arm-none-eabi [run]
# ("run": also the emulator for the Cortex-M7 image, installed when root, else a hint)
set -eu
triple=${1:?target triple}
case "$triple" in
  aarch64-linux-gnu)   arch=arm64 ;;
  arm-linux-gnueabihf) arch=armhf ;;
  arm-none-eabi)       arch= ;;
  *) echo "deps.sh: no package list for $triple; install its gcc, libc and qemu-user yourself" >&2
     exit 0 ;;
esac
if [ -n "$arch" ]; then
  qemu=qemu-user
  pkgs="gcc-$triple libc6-dev-$arch-cross $qemu libcmocka-dev:$arch"
else
  pkgs="gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi"
fi
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=""
for p in $pkgs; do
  installed "$p" || missing="$missing $p"
done
# Running the Cortex-M7 image needs an emulated board: wanted, not required.
if [ -z "$arch" ] && [ "${2:-}" = run ] && ! installed qemu-system-arm; then
  if [ "$(id -u)" -eq 0 ]; then
    missing="$missing qemu-system-arm"
  else
    echo "deps.sh: qemu-system-arm not installed: the image will be built, not run" >&2
    echo "  to run it, as root:  apt-get install -y qemu-system-arm" >&2
  fi
fi
[ -z "$missing" ] && exit 0
foreign=""
if [ -n "$arch" ] && ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
  foreign=$arch
fi
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "deps.sh: installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  [ -n "$foreign" ] && dpkg --add-architecture "$foreign"
  apt-get update -qq || { echo "deps.sh: apt-get update failed" >&2; exit 1; }
  apt-get install -y -qq --no-install-recommends $missing >/dev/null ||
    { echo "deps.sh: apt-get install$missing failed" >&2; exit 1; }
else
  echo "deps.sh: missing packages:$missing" >&2
  echo "run as root:" >&2
  [ -n "$foreign" ] && echo "  dpkg --add-architecture $foreign" >&2
  echo "  apt-get update && apt-get install -y$missing" >&2
  exit 1
fi
