#!/bin/sh
# Installs the Debian packages the build and the tests need, if any is missing.
set -e
pkgs="make gcc clang libpng-dev pkg-config valgrind gcc-arm-none-eabi libnewlib-arm-none-eabi \
gcc-riscv64-unknown-elf libusb-1.0-0-dev liblz4-dev libgpiod-dev \
qemu-system-arm qemu-system-misc"
missing=""
for p in $pkgs; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "installing:$missing"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
fi
