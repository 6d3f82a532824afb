#!/bin/bash
# Builds DAQP, qpOASES, OSQP (+QDLDL) from source, prepares the header-only qpmad and eiquadprog,
# and builds the comparison harness compare_qp and the reproducer daqp_repro against OUR solver as
# it is in this working tree (include/, src/core/qp.cpp, bench/qp_instances.h).
# Same flags for everything: -O3 -DNDEBUG -ffp-contract=off (no -march=native).
#
#   QP_COMPARE_SRC    directory holding the solvers' sources, one sub-directory each (see README.md)
#                     default: ${TMPDIR:-/tmp}/cbf_teleop_qp_compare/src
#   QP_COMPARE_BUILD  build directory, default: ${TMPDIR:-/tmp}/cbf_teleop_qp_compare/build
#   HARNESS_ONLY=1    rebuild only our solver, compare_qp and daqp_repro (solver libraries kept)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
SRC=${QP_COMPARE_SRC:-${TMPDIR:-/tmp}/cbf_teleop_qp_compare/src}
B=${QP_COMPARE_BUILD:-${TMPDIR:-/tmp}/cbf_teleop_qp_compare/build}
FLAGS="-O3 -DNDEBUG -ffp-contract=off"

# --- the pinned upstream sources: <dir under $SRC> <repository> <commit> (README.md) ------------
missing=0
check_src() {
  if [ ! -f "$SRC/$1/$4" ]; then
    echo "error: $SRC/$1 is missing (no $4). Put $2 at commit $3 there:" >&2
    echo "  git clone $2 $SRC/$1 && git -C $SRC/$1 checkout $3" >&2
    missing=1
  fi
}
check_src daqp       https://github.com/darnstrom/daqp.git             11e0fd8e690af8e000cb189136406fb8a8cdf067 include/api.h
check_src qpmad      https://github.com/asherikov/qpmad.git            a39cd7067824b915cf939e63eded7f9e3afc8c2e include/qpmad/solver.h
check_src eiquadprog https://github.com/stack-of-tasks/eiquadprog.git  11a688b4aec48d1d3d5d5679e14997e566ca381e include/eiquadprog/eiquadprog-rt.hpp
check_src qpOASES    https://github.com/coin-or/qpOASES.git            9e40af7d170f440b7887fc4f9cf162f3f3ae24e8 include/qpOASES.hpp
check_src osqp       https://github.com/osqp/osqp.git                  1572ae068e9ce9ca723cf8223548ade1ff7acc29 include/public/osqp.h
check_src qdldl      https://github.com/osqp/qdldl.git                 138fdac58b9cd1c4137ff1b99152c8108a6cff5b include/qdldl.h
if [ $missing -ne 0 ]; then
  echo "(QP_COMPARE_SRC=$SRC; see $HERE/README.md)" >&2
  exit 1
fi
SRC=$(cd "$SRC" && pwd)
mkdir -p "$B"/obj/{daqp,qpoases,ours} "$B"/lib
B=$(cd "$B" && pwd)

# --- our solver, from this working tree --------------------------------------------------------
OURS_INC="-I$REPO/include -I/usr/include/eigen3"
g++ -std=c++17 $FLAGS $OURS_INC -c "$REPO/src/core/qp.cpp" -o "$B/obj/ours/qp.o"

if [ -z "${HARNESS_ONLY:-}" ]; then
  # --- DAQP (C API). Built without its CMake defaults PROFILING (clock_gettime around every
  # solve) and FASTER_MATH (-fassociative-math ...) so that the flags are the same for all.
  rm -f "$B"/obj/daqp/*.o
  for f in "$SRC"/daqp/src/*.c; do
    gcc -std=c99 $FLAGS -I"$SRC/daqp/include" -c "$f" -o "$B/obj/daqp/$(basename "$f" .c).o"
  done
  rm -f "$B/lib/libdaqp.a"
  ar rcs "$B/lib/libdaqp.a" "$B"/obj/daqp/*.o

  # --- qpOASES (dense, no sparse solver, no console output) -----------------------------------
  rm -f "$B"/obj/qpoases/*.o
  pids=()
  for f in "$SRC"/qpOASES/src/*.cpp; do
    g++ $FLAGS -D__NO_COPYRIGHT__ -DLINUX -DSOLVER_NONE -D__SUPPRESSANYOUTPUT__ \
      -I"$SRC/qpOASES/include" -c "$f" -o "$B/obj/qpoases/$(basename "$f" .cpp).o" &
    pids+=($!)
    if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
  for p in "${pids[@]}"; do wait "$p"; done
  rm -f "$B/lib/libqpOASES.a"
  ar rcs "$B/lib/libqpOASES.a" "$B"/obj/qpoases/*.o

  # --- qpmad: header-only; config.h generated with the CMake defaults (all options OFF) -------
  mkdir -p "$B/qpmad_include/qpmad"
  cp "$SRC"/qpmad/include/qpmad/*.h "$B/qpmad_include/qpmad/"
  sed -e 's|#cmakedefine \(.*\)|/* #undef \1 */|' "$SRC/qpmad/include/qpmad/config.h.in" \
    > "$B/qpmad_include/qpmad/config.h"

  # --- eiquadprog: RtEiquadprog is header-only (eiquadprog-rt.hpp/.hxx) ------------------------

  # --- OSQP 1.0 (builtin algebra = QDLDL) via its CMake; QDLDL from $SRC/qdldl, no download ----
  cmake -S "$SRC/osqp" -B "$B/osqp" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_FLAGS_RELEASE="$FLAGS" -DCMAKE_C_FLAGS="" \
    -DFETCHCONTENT_SOURCE_DIR_QDLDL="$SRC/qdldl" -DFETCHCONTENT_FULLY_DISCONNECTED=ON \
    -DOSQP_BUILD_SHARED_LIB=OFF -DOSQP_BUILD_STATIC_LIB=ON -DOSQP_BUILD_DEMO_EXE=OFF \
    -DOSQP_BUILD_UNITTESTS=OFF -DOSQP_ENABLE_PRINTING=OFF -DOSQP_ENABLE_PROFILING=OFF \
    -DOSQP_ENABLE_INTERRUPT=OFF -DOSQP_ALGEBRA_BACKEND=builtin > "$B/osqp_cmake.log"
  cmake --build "$B/osqp" -j2 > "$B/osqp_build.log"
fi
OSQP_LIB=$(find "$B/osqp" -name libosqpstatic.a -o -name libosqp.a | head -1)
OSQP_CFG=$(find "$B/osqp" -name osqp_configure.h | head -1)
if [ -z "$OSQP_LIB" ] || [ -z "$OSQP_CFG" ] || [ ! -f "$B/lib/libdaqp.a" ]; then
  echo "error: solver libraries not found in $B (run without HARNESS_ONLY first)" >&2
  exit 1
fi

# --- harness -----------------------------------------------------------------------------------
g++ -std=c++17 $FLAGS $OURS_INC \
  -I"$SRC/daqp/include" -I"$SRC/qpOASES/include" -I"$B/qpmad_include" \
  -I"$SRC/eiquadprog/include" -I"$SRC/osqp/include/public" -I"$(dirname "$OSQP_CFG")" \
  "$HERE/compare_qp.cpp" "$B/obj/ours/qp.o" "$B/lib/libdaqp.a" "$B/lib/libqpOASES.a" \
  "$OSQP_LIB" -lbenchmark -lpthread -lm -o "$B/compare_qp"
# --- DAQP disagreement reproducer (README.md) --------------------------------------------------
g++ -std=c++17 $FLAGS $OURS_INC -I"$SRC/daqp/include" \
  "$HERE/daqp_repro.cpp" "$B/obj/ours/qp.o" "$B/lib/libdaqp.a" -lm -o "$B/daqp_repro"
echo "built $B/compare_qp and $B/daqp_repro (ours from $REPO, $(git -C "$REPO" describe --always --dirty 2>/dev/null || echo 'not a git checkout'))"
