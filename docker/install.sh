#!/usr/bin/env bash
# Idempotent setup (run as root): Debian packages incl. YADE, editable install of this
# repo into Debian's /usr/bin/python3, and optionally a venv with current PyPI releases.
# Usage: bash docker/install.sh [--pypi-venv DIR]     (or LSMPQS_PYPI_VENV=DIR)
#        LSMPQS_VENV_PYTHON=/path/to/python3 picks the venv's interpreter explicitly.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
PY_DEBIAN=/usr/bin/python3
VENV_DIR="${LSMPQS_PYPI_VENV:-}"
log() { echo "[install.sh] $*"; }
die() { echo "[install.sh] ERROR: $*" >&2; exit 1; }

# --- arguments
while (($#)); do
  case "$1" in
    --pypi-venv) VENV_DIR="${2:?--pypi-venv needs a directory}"; shift 2 ;;
    --pypi-venv=*) VENV_DIR="${1#*=}"; shift ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) die "unknown argument: $1" ;;
  esac
done

# --- 1. Debian packages: apt-get only when something is missing
APT_PKGS=(yade python3-numpy python3-scipy python3-skimage python3-numba python3-h5py
          python3-pytest python3-matplotlib python3-vtk9 python3-pip python3-setuptools python3-wheel
          python3-venv make git slurm-wlm munge)
missing=()
for p in "${APT_PKGS[@]}"; do
  [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  ((EUID == 0)) || die "need root to apt-get install: ${missing[*]}"
  log "apt: installing ${missing[*]}"
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
else
  log "apt: all ${#APT_PKGS[@]} packages present"
fi

# --- helper: does python $1 have lsmpqs-yade installed editable from $REPO?
# (reads pip's direct_url.json; each of lsmpqs/, yade_bridge/ that exists must also resolve
#  into $REPO: setuptools' editable finder only maps packages present at install time, so a
#  package added later triggers a reinstall; runs from / so the cwd cannot fake the import)
installed_from_repo() {
  (cd / && "$1" - "$REPO" 2>/dev/null <<'EOF'
import importlib.metadata as md, importlib.util, json, os, sys, urllib.parse
repo = sys.argv[1]
try:
    info = json.loads(md.distribution("lsmpqs-yade").read_text("direct_url.json") or "{}")
except md.PackageNotFoundError:
    sys.exit(1)
path = urllib.parse.unquote(urllib.parse.urlparse(info.get("url", "")).path)
if os.path.realpath(path) != repo or not info.get("dir_info", {}).get("editable"):
    sys.exit(1)
for pkg in ("lsmpqs", "yade_bridge"):
    if os.path.isdir(os.path.join(repo, pkg)):
        spec = importlib.util.find_spec(pkg)
        locs = [os.path.realpath(p) for p in (spec and spec.submodule_search_locations) or []]
        if os.path.join(repo, pkg) not in locs:
            sys.exit(1)
EOF
  )
}

# --- 2. editable install into Debian's python (PEP 660 with Debian's setuptools 66 works:
#        an __editable__ finder + .pth land in /usr/local/lib/python3.11/dist-packages)
if installed_from_repo "$PY_DEBIAN"; then
  log "debian python: lsmpqs-yade already editable-installed from $REPO"
else
  log "debian python: pip install -e $REPO"
  "$PY_DEBIAN" -m pip install --quiet --break-system-packages --root-user-action=ignore \
      --no-deps --no-build-isolation -e "$REPO"
  installed_from_repo "$PY_DEBIAN" || die "editable install into $PY_DEBIAN did not take effect"
fi

# --- numba's kernels compiled once here, so that no user's first run waits for them
(cd / && OMP_NUM_THREADS=1 "$PY_DEBIAN" -m lsmpqs.warmup) | sed 's/^/[install.sh] /'

# --- 3. optional: venv with current PyPI releases, made by a Python other than Debian's
[[ -n "$VENV_DIR" ]] || exit 0
[[ "$VENV_DIR" == /* ]] || VENV_DIR="$PWD/$VENV_DIR"

find_other_python() {  # explicit override, else first python3 on PATH not Debian's, else python3.11/pyenv
  local deb cand real
  deb="$(realpath "$PY_DEBIAN")"
  if [[ -n "${LSMPQS_VENV_PYTHON:-}" ]]; then echo "$LSMPQS_VENV_PYTHON"; return 0; fi
  for cand in $(type -aP python3 python3.11 || true) "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.1[1-9]*/bin/python3; do
    [[ -x "$cand" ]] || continue
    real="$("$cand" -c 'import ensurepip, os, sys, venv; assert sys.version_info >= (3, 10)
print(os.path.realpath(sys.executable))' 2>/dev/null)" || continue
    [[ "$real" != "$deb" ]] && { echo "$real"; return 0; }
  done
  return 1
}

STAMP="$VENV_DIR/.lsmpqs-pyproject.sha256"
want="$(sha256sum "$REPO/pyproject.toml" | cut -d' ' -f1)"
if [[ "$(cat "$STAMP" 2>/dev/null)" == "$want" ]] && installed_from_repo "$VENV_DIR/bin/python" \
   && (cd / && "$VENV_DIR/bin/python" -c "import numpy, scipy, skimage, numba, h5py, pytest") 2>/dev/null; then
  log "venv $VENV_DIR: up to date"
else
  [[ ! -e "$VENV_DIR" || -f "$VENV_DIR/pyvenv.cfg" ]] || die "$VENV_DIR exists and is not a venv"
  t0=$SECONDS
  if ! "$VENV_DIR/bin/python" -c '' 2>/dev/null; then  # (re)create only if missing/broken
    if ! PY_OTHER="$(find_other_python)"; then  # e.g. in the Docker image: a venv of Debian's own
      PY_OTHER="$PY_DEBIAN"                      # python still isolates the PyPI releases
      log "venv $VENV_DIR: no Python other than $PY_DEBIAN found; using it (set LSMPQS_VENV_PYTHON to choose)"
    fi
    log "venv $VENV_DIR: creating with $PY_OTHER"
    "$PY_OTHER" -m venv --clear "$VENV_DIR"
  fi
  log "venv $VENV_DIR: pip install -e $REPO[test] (current PyPI releases)"
  "$VENV_DIR/bin/python" -m pip install --quiet -e "$REPO[test]"
  (cd / && "$VENV_DIR/bin/python" -c "import numpy, scipy, skimage, numba, h5py, pytest") \
    || die "venv $VENV_DIR: imports fail after install"
  echo "$want" >"$STAMP"
  log "venv $VENV_DIR: ready in $((SECONDS - t0)) s"
fi
(cd / && NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$REPO/.numba-cache-pypi}" OMP_NUM_THREADS=1 \
   "$VENV_DIR/bin/python" -m lsmpqs.warmup) | sed 's/^/[install.sh] venv: /'

# --- versions in the venv (metadata only, no imports)
"$VENV_DIR/bin/python" - <<'EOF'
import importlib.metadata as md, platform
pkgs = ("numpy", "scipy", "scikit-image", "numba", "llvmlite", "h5py", "pytest")
print("[install.sh] venv: python", platform.python_version(), *(f"{p}=={md.version(p)}" for p in pkgs))
EOF
