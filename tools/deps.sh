#!/bin/sh
# Installs the Debian packages a make target needs, when run as root; otherwise prints
# the exact apt-get line. Usage: tools/deps.sh build|sim|test|check|fuzz|lint
set -eu
what=${1:-build}
# libexpat1-dev: the XML parser of the host layer's URDF reader (host/urdf.c, docs/urdf.md)
# libnanopb-dev: nanopb's runtime and headers, the EGM codec (port/egm.c, docs/egm.md)
# libadmesh-dev: the STL reader of the mesh part shape (host/shape_file.c, docs/scenarios.md)
pkgs_build="gcc make libc6-dev libexpat1-dev libnanopb-dev libadmesh-dev"
# The simulated plants and the demo's plots.
pkgs_sim="$pkgs_build libode-dev libsundials-dev libccd-dev gnuplot-nox"
# iproute2: the vcan test creates vcan0 where the kernel has CAN; parallel, python3: tools/sweep;
# pkgconf (pkg-config): tests/tools/test_install.sh builds against an installed tree with it
# g++ liburdfdom-dev libkdl-parser-dev liborocos-kdl-dev: the KDL oracle (tests/host/kdl_oracle.cpp, C++)
# nanopb protobuf-compiler python3-protobuf: tests/tools/test_egm.sh regenerates the EGM
# code to compare it with the committed one, and its Python peer is protoc's output
# slurmctld slurmd slurm-client munge openssh-server rsync: tests/tools/test_sweep_cluster.sh
# runs tools/sweep on a one-node Slurm of its own (munged authenticates it) and through
# sshd on 127.0.0.1, --transfer copying with rsync; it starts and stops every daemon itself
# (Debian's packages would also start and enable their services, sshd on port 22 among
# them: below, the ones installed here are neither started nor left enabled)
pkgs_test="$pkgs_sim libcmocka-dev liblapack-dev libblas-dev iproute2 parallel python3 pkgconf \
  g++ liburdfdom-dev libkdl-parser-dev liborocos-kdl-dev nanopb protobuf-compiler python3-protobuf \
  slurmctld slurmd slurm-client munge openssh-server rsync"
# make check: the tests again under ASan/UBSan (gcc's own runtimes) and valgrind memcheck
pkgs_check="$pkgs_test valgrind"
# make fuzz: clang with libFuzzer (libclang-rt-dev: the fuzzer and sanitizer runtimes)
pkgs_fuzz="$pkgs_build clang libclang-rt-dev"
# make lint: the two static analysers of docs/static-analysis.md
pkgs_lint="cppcheck clang-tidy"
case "$what" in
  build) want=$pkgs_build ;;
  sim)   want=$pkgs_sim ;;
  test)  want=$pkgs_test ;;
  check) want=$pkgs_check ;;
  fuzz)  want=$pkgs_fuzz ;;
  lint)  want=$pkgs_lint ;;
  *) echo "deps.sh: unknown set '$what' (build|sim|test|check|fuzz|lint)" >&2; exit 2 ;;
esac
missing=""
for p in $want; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "deps.sh: installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  # A fresh machine has no package lists yet; update once, then install.
  apt-get update -qq || { echo "deps.sh: apt-get update failed" >&2; exit 1; }
  # The tests run their own daemons on loopback: a package's service must not start (a
  # policy-rc.d answering 101 forbids it, Debian's way) nor come up at the next boot.
  policy=""
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    policy=/usr/sbin/policy-rc.d
    printf '#!/bin/sh\nexit 101\n' > "$policy" && chmod 755 "$policy"
  fi
  if apt-get install -y -qq --no-install-recommends $missing >/dev/null; then rc=0; else rc=$?; fi
  [ -n "$policy" ] && rm -f "$policy"
  [ "$rc" -eq 0 ] || { echo "deps.sh: apt-get install$missing failed" >&2; exit 1; }
  for p in $missing; do
    case "$p" in
      openssh-server) unit=ssh ;;
      slurmctld|slurmd|munge) unit=$p ;;
      *) continue ;;
    esac
    if command -v systemctl >/dev/null 2>&1; then
      systemctl disable --now "$unit" >/dev/null 2>&1 || true
    fi
    echo "deps.sh: $p installed for the tests; its service $unit is not started or enabled"
  done
else
  echo "deps.sh: missing packages:$missing" >&2
  echo "run as root:  apt-get update && apt-get install -y$missing" >&2
  exit 1
fi
