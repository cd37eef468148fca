#!/bin/sh
# Regenerate the KSim fixtures in tests/fixtures/ksim from the Khepera Simulator 2.0's own
# robot.c: see README.md beside this script.
#   KSIM_SRC=DIR   the SRC folder of KSim 2.0 (robot.c, header.h, ...), required
#   POSES=N        sensor poses per world (default 4000)
#   STEPS=N        steps per world (default 4000)
set -eu
: "${KSIM_SRC:?set KSIM_SRC to the SRC folder of KSim 2.0, see tools/ksim-fixtures/README.md}"
POSES=${POSES:-4000}
STEPS=${STEPS:-4000}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
HERE=$ROOT/tools/ksim-fixtures
OUT=$ROOT/tests/fixtures/ksim
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# No fused multiply-adds: KSim's sums must round as two operations, as islands' do. No
# built-in sin or cos: every call goes to the functions linked below.
CFLAGS="-O2 -w -ffp-contract=off -fno-builtin-sin -fno-builtin-cos -I$KSIM_SRC"
gcc $CFLAGS -c "$KSIM_SRC/robot.c" -o "$W/robot.o"
gcc $CFLAGS -c "$HERE/ksim_fixture.c" -o "$W/driver.o"
# islands' own sin and cos (the libm crate, src/math.rs), linked ahead of the C library's.
cargo build --release --quiet --manifest-path "$HERE/portable-math/Cargo.toml" \
  --target-dir "$W/portable-math"
gcc "$W/driver.o" "$W/robot.o" "$W/portable-math/release/libportable_math.a" -lm \
  -o "$W/ksim_fixture"
(cd "$ROOT" && cargo build --release --quiet --example ksim_fixture_input)
INPUT=$ROOT/target/release/examples/ksim_fixture_input

for world in rough smooth; do
  toml=$OUT/$world.toml
  digest=$("$INPUT" "$toml" digest)
  "$INPUT" "$toml" bitmap > "$W/bitmap"
  for kind in sensors steps; do
    if [ $kind = sensors ]; then n=$POSES; what="poses"; else n=$STEPS; what="steps"; fi
    {
      echo "# KSim 2.0's own robot.c on the bitmap of $world.toml (digest $digest), noise neutral."
      if [ $kind = sensors ]; then
        echo "# x y alpha, then KSim's 8 readings (InitSensors). tools/ksim-fixtures/regenerate.sh"
      else
        echo "# x y alpha left right, then KSim's next x y alpha (SolveEffectors, TestCollision)."
        echo "# tools/ksim-fixtures/regenerate.sh"
      fi
      "$INPUT" "$toml" $what "$n" 1 | "$W/ksim_fixture" "$W/bitmap" $kind
    } > "$W/$kind-$world.txt"
    mv "$W/$kind-$world.txt" "$OUT/$kind-$world.txt"
  done
done
wc -l "$OUT"/*.txt
