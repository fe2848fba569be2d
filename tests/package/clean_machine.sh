#!/usr/bin/env bash
# The Debian packages on a clean Debian 12: a minimal bookworm root made by debootstrap (only
# Debian's mirror is needed), the packages from `cpack -G DEB` installed into it with apt-get
# (which fetches their dependencies, recommends included), then, inside it: ars-gen on the
# reference description, ars sim on an installed scenario with its plots, the Python module, and
# tests/consumer built against /usr (the README's "Use it from your project").
#
#   tests/package/clean_machine.sh DEB_DIR [ROOT]     (as root, from the top of a checkout)
#
# DEB_DIR holds the .debs (e.g. build/deb after `cd build && cpack -G DEB -B deb`); ROOT (default
# build/clean-root) is made anew. Takes a few minutes, most of it downloading. Not part of
# .ci/run, which checks with `apt-get --simulate` that the dependencies resolve.
set -euo pipefail
debs=$(realpath "$1")
root=$(realpath -m "${2:-build/clean-root}")
top=$(pwd)
command -v debootstrap >/dev/null || apt-get install -y -q debootstrap >/dev/null
rm -rf "$root"
debootstrap --variant=minbase bookworm "$root" http://deb.debian.org/debian >"$root.log" 2>&1 ||
  { echo "clean_machine: debootstrap failed (see $root.log)" >&2; exit 1; }
echo "clean_machine: bookworm minbase in $root, $(chroot "$root" dpkg -l | grep -c '^ii') packages"
mkdir -p "$root/tmp/debs" "$root/tmp/repo/tests" "$root/tmp/shared/models" "$root/tmp/work"
cp "$debs"/*.deb "$root/tmp/debs/"
cp -r "$top/tests/consumer" "$root/tmp/repo/tests/"
cp "$top/README.md" "$top/models/reference.yaml" "$root/tmp/repo/"
cp "$top/../shared/models/unitree_z1.urdf" "$root/tmp/shared/models/"  # tests/consumer/my_arm.yaml's arm
ln -s /usr "$root/tmp/work/prefix"  # run.cmake's prefix: the packages install into /usr
mount --bind /proc "$root/proc"
trap 'umount "$root/proc"' EXIT
chroot "$root" /bin/bash -euo pipefail -c '
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null
  apt-get install -y -q /tmp/debs/*.deb >/tmp/install.log 2>&1 ||
    { tail -20 /tmp/install.log; exit 1; }
  echo "clean_machine: installed $(ls /tmp/debs | tr "\n" " ")-> $(dpkg -l | grep -c "^ii") packages"
  cd /tmp
  ars-gen --version
  ars-gen /tmp/repo/reference.yaml --out /tmp/gen --quiet
  test -s /tmp/gen/reference.c -a -s /tmp/gen/reference.json
  ars sim /usr/share/ars/scenarios/fig3_velocity_robust.yaml --out /tmp/fig3 --quiet
  for f in log.csv summary.json velocity.png thrust.png; do test -s /tmp/fig3/$f; done
  python3 -c "import ars; m = ars.reference(); print(\"clean_machine:\", m)"
  cmake -DSTEP=consumer -DWORK=/tmp/work -DSOURCE=/tmp/repo -P /tmp/repo/tests/consumer/run.cmake \
    >/tmp/consumer.log 2>&1 || { tail -30 /tmp/consumer.log; exit 1; }
  grep "every check passed" /tmp/consumer.log
'
echo "clean_machine: ars-gen, ars sim (with plots), import ars and tests/consumer work on a clean Debian 12"
