#!/usr/bin/env bash
# What CI runs in the built image: the image's default command (the Dockerfile's CMD, given as
# the arguments) in its smoke form, i.e. with the 'smoke' line of cases/fracture.table, then the
# fast part of the test suite under Debian's python. Run at the Dockerfile's WORKDIR, e.g.
#   docker run --rm lsmpqs-yade bash docker/smoke.sh make fracture
# (.ci/image.sh runs it the same way in a clean root file system, with the CMD read from the Dockerfile).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
(($#)) || { echo "usage: bash docker/smoke.sh DEFAULT-COMMAND... (the Dockerfile's CMD)" >&2; exit 2; }

# the fast tests: solver kernels, input checks, scene and HDF5 attributes, the CI path itself
FAST_TESTS=(tests/test_inputs.py tests/test_scene.py tests/test_kernels.py tests/test_docker_ci.py)

line="$(awk '$1 == "smoke" { print NR; exit }' cases/fracture.table)"
[[ -n "$line" ]] || { echo "[smoke.sh] no 'smoke' line in cases/fracture.table" >&2; exit 1; }
export YADE_BATCH="cases/fracture.table:$line"

t0=$SECONDS
echo "[smoke.sh] YADE_BATCH=$YADE_BATCH $*"
"$@"
echo "[smoke.sh] timing: smoke ($*, table line $line) $((SECONDS - t0)) s"

t0=$SECONDS
unset YADE_BATCH
/usr/bin/python3 -m pytest -m "not yade" -x -q -p no:cacheprovider "${FAST_TESTS[@]}"
echo "[smoke.sh] timing: fast tests $((SECONDS - t0)) s"
