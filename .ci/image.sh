#!/usr/bin/env bash
# The Docker image's steps, run for real without a Docker engine (as root, on Debian):
#   1. a clean Debian bookworm root file system (debootstrap --variant=minbase, from the mirror
#      this machine's apt uses; debootstrap is apt-get installed if missing),
#   2. the checkout copied in at the Dockerfile's WORKDIR (what `COPY . .` copies),
#   3. the Dockerfile's RUN steps (bash docker/install.sh ...) with chroot, its ENV applied,
#   4. docker/smoke.sh with the Dockerfile's CMD: the default command in its smoke form, then
#      the fast tests.
# Steps 3 and 4 are read from docker/Dockerfile (.ci/image.py refuses instructions this script
# does not carry out). Everything runs in a private mount namespace; /proc, /sys, /dev, /dev/pts
# and /dev/shm are unmounted in a trap whatever happens, and the root file system is removed.
# Usage: bash .ci/image.sh            (LSMPQS_CI_ROOTFS_DIR: where the root file system goes, /var/tmp)
#        bash .ci/image.sh --print    what it would run in the root file system (at WORKDIR), nothing done
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
SUITE=bookworm
PY=/usr/bin/python3
log() { echo "[ci-image] $*"; }
die() { echo "[ci-image] ERROR: $*" >&2; exit 1; }
[[ -x "$PY" ]] || PY=python3

steps="$("$PY" "$REPO/.ci/image.py" steps "$REPO/docker/Dockerfile")" || die "docker/Dockerfile: see above"
workdir="" build=() cmd=""   # build: the RUN and ENV steps in order, as "run<TAB>..." / "env<TAB>K=V"
while IFS=$'\t' read -r kind value; do
  case "$kind" in
    workdir) workdir="$value" ;;
    run|env) build+=("$kind"$'\t'"$value") ;;
    cmd) cmd="$value" ;;
    *) die "unknown step '$kind' from .ci/image.py" ;;
  esac
done <<<"$steps"
eval "cmd_words=($cmd)"   # shlex.join output of the exec-form CMD
BASE_ENV=(PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root)

if [[ "${1:-}" == "--print" ]]; then
  echo "WORKDIR $workdir"
  for b in "${build[@]}"; do
    case "${b%%$'\t'*}" in
      run) echo "RUN ${b#*$'\t'}" ;;
      env) echo "ENV ${b#*$'\t'}" ;;
    esac
  done
  echo "SMOKE bash docker/smoke.sh ${cmd_words[*]}"
  exit 0
fi
(($# == 0)) || [[ "$1" == --inner ]] || die "unknown argument: $1"

# --- inner part: in a private mount namespace (unshare), everything below the root file system
if [[ "${1:-}" == --inner ]]; then
  ROOT="$2"
  mounts=()
  unmount_all() {
    local rc=$? i
    for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do
      umount "${mounts[i]}" 2>/dev/null || umount -l "${mounts[i]}" || echo "[ci-image] could not unmount ${mounts[i]}" >&2
    done
    exit $rc
  }
  trap unmount_all EXIT
  trap 'exit 143' TERM INT HUP
  mnt() { mount "$@"; mounts+=("${@: -1}"); }
  in_root() {  # in_root DIR ENV... -- COMMAND...: run COMMAND in the root file system at DIR, clean environment
    local dir="$1" e=(); shift
    while [[ "$1" != -- ]]; do e+=("$1"); shift; done; shift
    /usr/bin/env -i "${e[@]}" /usr/sbin/chroot "$ROOT" /usr/bin/env -C "$dir" "$@" </dev/null
  }

  mirror="$("$PY" "$REPO/.ci/image.py" mirror "$SUITE")" || die "no $SUITE mirror in this machine's apt configuration"
  log "debootstrap --variant=minbase $SUITE $ROOT $mirror"
  t0=$SECONDS
  debootstrap --variant=minbase "$SUITE" "$ROOT" "$mirror" >"$ROOT.debootstrap.log" 2>&1 \
    || { tail -n 30 "$ROOT.debootstrap.log" >&2; die "debootstrap failed"; }
  t_debootstrap=$((SECONDS - t0))
  log "timing: debootstrap $t_debootstrap s"

  # a throwaway root file system: dpkg need not fsync every file it unpacks
  echo force-unsafe-io >"$ROOT/etc/dpkg/dpkg.cfg.d/ci-unsafe-io"
  # what debian:bookworm has: the suite, its updates and security, as this machine's apt has them
  rm -f "$ROOT/etc/apt/sources.list.d/"*
  "$PY" "$REPO/.ci/image.py" sources "$SUITE" >"$ROOT/etc/apt/sources.list"
  cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
  mnt -t proc proc "$ROOT/proc"
  mnt -t sysfs sysfs "$ROOT/sys"
  mnt --bind /dev "$ROOT/dev"
  mnt --bind /dev/pts "$ROOT/dev/pts"
  mnt -t tmpfs shm "$ROOT/dev/shm"

  # COPY . . at WORKDIR
  mkdir -p "$ROOT$workdir"
  "$PY" "$REPO/.ci/image.py" context "$REPO" | tar -C "$REPO" --null -T - -cf - | tar -C "$ROOT$workdir" -xf -
  log "checkout copied to $workdir ($(find "$ROOT$workdir" -type f | wc -l) files)"

  t0=$SECONDS envs=()
  for b in "${build[@]}"; do
    value="${b#*$'\t'}"
    case "${b%%$'\t'*}" in
      env) envs+=("$value") ;;
      run) log "RUN $value"
           in_root "$workdir" "${BASE_ENV[@]}" "${envs[@]}" -- /bin/sh -c "$value" || die "RUN $value: failed" ;;
    esac
  done
  t_install=$((SECONDS - t0))
  log "timing: install (the Dockerfile's RUN) $t_install s"

  t0=$SECONDS
  in_root "$workdir" "${BASE_ENV[@]}" "${envs[@]}" -- bash docker/smoke.sh "${cmd_words[@]}" \
    || die "bash docker/smoke.sh ${cmd_words[*]}: failed"
  log "timing: debootstrap $t_debootstrap s, install $t_install s, smoke and fast tests $((SECONDS - t0)) s"
  exit 0
fi

# --- outer part: root, debootstrap, a fresh directory; removed whatever happens
((EUID == 0)) || die "needs root (debootstrap, mount, chroot)"
if ! command -v debootstrap >/dev/null; then
  log "apt: installing debootstrap"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends debootstrap </dev/null \
    || { apt-get update -q </dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
           --no-install-recommends debootstrap </dev/null; } || die "cannot install debootstrap"
fi
parent="${LSMPQS_CI_ROOTFS_DIR:-/var/tmp}"
case "$(realpath -m "$parent")/" in "$REPO"/*) die "the root file system must not go inside the repository" ;; esac
ROOT="$(mktemp -d "$parent/lsmpqs-ci-rootfs.XXXXXX")"
chmod 755 "$ROOT"   # its / as in an image (mktemp's 0700 locks out apt's _apt user and any non-root step)
remove_root() {
  local rc=$?
  if findmnt -rno TARGET | grep -q "^$ROOT/"; then   # never reached: the mounts live in the namespace
    echo "[ci-image] still mounted under $ROOT; left in place" >&2
  else
    t0=$SECONDS
    rm -rf --one-file-system "$ROOT" "$ROOT.debootstrap.log"
    log "root file system $ROOT removed in $((SECONDS - t0)) s"
  fi
  exit $rc
}
trap remove_root EXIT
trap 'exit 143' TERM INT HUP
t0=$SECONDS
unshare --mount --propagation private bash "${BASH_SOURCE[0]}" --inner "$ROOT"
log "timing: total $((SECONDS - t0)) s (load average $(cut -d' ' -f1-3 /proc/loadavg))"
