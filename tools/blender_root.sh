#!/usr/bin/env bash
# A real Blender binary for the test tier: Debian trixie's Blender 4.3 in a minbase chroot.
#
#   tools/blender_root.sh ensure          create the root if missing (idempotent; ~2 min the first time)
#   tools/blender_root.sh exec CMD ARGS   run CMD inside the root (e.g. blender, xvfb-run ...)
#   tools/blender_root.sh path            print the root's location
#   tools/blender_root.sh status          exit 0 if the root is ready, 1 if not
#
# The root lives at ${OPENPORTALS_BLENDER_ROOT:-/var/cache/openportals/trixie}, so it survives
# between runs on one machine; a missing or half-built root is (re)built. Needs root (chroot,
# mount) and the network to Debian's archive. The mirror is the one the host's apt already uses
# (or OPENPORTALS_DEBIAN_MIRROR).
#
# `exec` runs CMD in a private mount namespace (unshare -m): /proc, /dev, /sys, /tmp, the repo
# and every directory in OPENPORTALS_BLENDER_BINDS (colon-separated) are bound at the same paths
# inside the root, so a path means the same thing inside and outside. The namespace, and with it
# every mount, disappears when CMD exits, however it exits; nothing is left mounted on the host.
# The command's working directory is kept when it is under a bound directory.
set -euo pipefail

ROOT="${OPENPORTALS_BLENDER_ROOT:-/var/cache/openportals/trixie}"
SUITE="${OPENPORTALS_BLENDER_SUITE:-trixie}"
# blender + what headless/Xvfb runs need; python3-numpy for the add-on (Debian's blender does not
# pull it in; official builds bundle it); x11-apps (xwd) + netpbm grab and convert screenshots.
PACKAGES="blender xvfb xauth mesa-utils libgl1-mesa-dri python3-numpy x11-apps netpbm"
REV=1  # bump when the set-up steps change: an existing root is then brought up to date
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
MARK="$ROOT/.openportals-ready"

log() { echo "blender_root: $*" >&2; }
die() { echo "blender_root: ERROR: $*" >&2; exit 1; }

need_root() { [ "$(id -u)" = 0 ] || die "must run as root (chroot and mount)"; }

# The Debian mirror the host's apt uses (deb822 "URIs:" or one-line "deb URL suite"), security excluded.
host_mirror() {
    local f url
    for f in /etc/apt/sources.list.d/*.sources /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
        [ -r "$f" ] || continue
        url="$(grep -hoE '^(URIs:[[:space:]]*|deb[[:space:]]+(\[[^]]*\][[:space:]]+)?)https?://[^[:space:]]+' "$f" 2>/dev/null \
               | grep -oE 'https?://[^[:space:]]+' | grep -E '/debian/?$' | grep -v security | head -n1 || true)"
        if [ -n "$url" ]; then echo "${url%/}"; return; fi
    done
    echo "http://deb.debian.org/debian"
}

ready() { [ -f "$MARK" ] && [ "$(cat "$MARK")" = "$REV $PACKAGES" ]; }

# Refuse to delete anything that has a mount below it (a bound /dev or repo would go with it).
safe_rm() {
    local d="$1"
    [ -e "$d" ] || return 0
    if awk -v d="$d" '$5 == d || index($5, d "/") == 1 {found=1} END {exit !found}' /proc/self/mountinfo; then
        die "$d has mounts below it; unmount them first (see /proc/self/mountinfo)"
    fi
    rm -rf --one-file-system "$d"
}

host_tool() {  # ensure a host command exists, installing its Debian package if not
    command -v "$1" >/dev/null 2>&1 && return
    log "installing $2 on the host"
    apt-get update -qq || die "apt-get update failed on the host (network down?)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$2" >/dev/null || die "could not install $2 on the host"
}

# Run inside a private mount namespace: bind the system dirs, run "$@" in the chroot.
in_root() {
    unshare --mount --propagation private -- "$HERE/blender_root.sh" _ns "$@"
}

# (already in a private mount namespace) mount what the chroot needs; all of it vanishes with us.
ns_mounts() {
    if ! mountpoint -q "$ROOT/proc"; then mount -t proc proc "$ROOT/proc"; fi
    if ! mountpoint -q "$ROOT/dev"; then mount --rbind /dev "$ROOT/dev"; fi
    if ! mountpoint -q "$ROOT/sys"; then mount --rbind -o ro /sys "$ROOT/sys" 2>/dev/null || mount --rbind /sys "$ROOT/sys"; fi
    local d binds="/tmp:$REPO${OPENPORTALS_BLENDER_BINDS:+:$OPENPORTALS_BLENDER_BINDS}"
    local IFS=:
    for d in $binds; do
        [ -n "$d" ] && [ -d "$d" ] || continue
        d="$(cd "$d" && pwd -P)"
        mkdir -p "$ROOT$d"
        mountpoint -q "$ROOT$d" || mount --bind "$d" "$ROOT$d"
    done
    cp -L /etc/resolv.conf "$ROOT/etc/resolv.conf" 2>/dev/null || true
}

build() {
    need_root
    host_tool debootstrap debootstrap
    host_tool unshare util-linux
    local mirror t0 t1 tmp
    mirror="${OPENPORTALS_DEBIAN_MIRROR:-$(host_mirror)}"
    t0=$(date +%s)
    mkdir -p "$(dirname "$ROOT")"
    if [ ! -f "$ROOT/.openportals-base" ]; then
        tmp="$ROOT.partial"
        # $ROOT appears only complete (renamed from .partial); anything else there is not ours.
        if [ -e "$ROOT" ] && [ -n "$(ls -A "$ROOT" 2>/dev/null)" ]; then
            die "$ROOT exists but is not a root made by this script (no .openportals-base); remove it or set OPENPORTALS_BLENDER_ROOT"
        fi
        safe_rm "$tmp"; rmdir "$ROOT" 2>/dev/null || true
        log "debootstrap --variant=minbase $SUITE $tmp $mirror"
        debootstrap --variant=minbase "$SUITE" "$tmp" "$mirror" >"$(dirname "$ROOT")/debootstrap.log" 2>&1 \
            || { tail -n 20 "$(dirname "$ROOT")/debootstrap.log" >&2
                 die "debootstrap of $SUITE from $mirror failed (network down or mirror unreachable?); log: $(dirname "$ROOT")/debootstrap.log"; }
        # Keep the root lean: no docs, man pages or translations.
        cat >"$tmp/etc/dpkg/dpkg.cfg.d/01-openportals-nodoc" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/locale/*
path-exclude /usr/share/info/*
EOF
        printf 'APT::Install-Recommends "false";\nAPT::Install-Suggests "false";\n' >"$tmp/etc/apt/apt.conf.d/01-openportals"
        touch "$tmp/.openportals-base"
        mv "$tmp" "$ROOT"
    fi
    log "installing $PACKAGES in the root"
    in_root env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin DEBIAN_FRONTEND=noninteractive LC_ALL=C.UTF-8 sh -ec "
        [ -e /etc/mtab ] || ln -s ../proc/self/mounts /etc/mtab
        apt-get update -qq
        apt-get install -y -qq $PACKAGES >/dev/null
        apt-get clean
        rm -rf /var/lib/apt/lists/*" \
        || die "apt-get install of '$PACKAGES' in $ROOT failed (network down or mirror unreachable?)"
    in_root /usr/bin/blender --version >/dev/null 2>&1 || die "blender installed in $ROOT but does not start"
    echo "$REV $PACKAGES" >"$MARK"
    t1=$(date +%s)
    log "root ready in $((t1 - t0)) s, $(du -sh --one-file-system "$ROOT" | cut -f1) at $ROOT"
}

ensure() {
    ready && return 0
    need_root
    mkdir -p "$(dirname "$ROOT")"
    # One builder at a time (several engineers or test sessions may share the machine).
    exec 9>"$ROOT.lock"
    flock 9
    ready || build
    exec 9>&-
}

case "${1:-}" in
    ensure) ensure ;;
    status) ready ;;
    path) echo "$ROOT" ;;
    exec)
        shift
        [ $# -gt 0 ] || die "usage: $0 exec CMD [ARGS...]"
        ensure
        in_root "$@" ;;
    _ns)  # internal: inside the private namespace
        shift
        ns_mounts
        wd="$(pwd -P)"
        # Keep a minimal, known environment; pass through what Blender and the tests use.
        envs=(PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME="${HOME:-/root}" LC_ALL=C.UTF-8 TMPDIR="${TMPDIR:-/tmp}")
        while IFS= read -r kv; do envs+=("$kv"); done < <(env | grep -E '^(BLENDER_[A-Z_]*|OPENPORTALS_[A-Z_]*|LIBGL_[A-Z_]*|MESA_[A-Z_]*|GALLIUM_[A-Z_]*|DISPLAY|XAUTHORITY|CI|PYTHONUNBUFFERED)=' || true)
        mkdir -p "$ROOT${HOME:-/root}"
        exec chroot "$ROOT" /usr/bin/env -i "${envs[@]}" /bin/sh -c \
            'cd "$1" 2>/dev/null || cd /; shift; exec "$@"' _ "$wd" "$@" ;;
    *) sed -n '2,17p' "$0" >&2; exit 2 ;;
esac
