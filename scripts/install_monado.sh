#!/usr/bin/env bash
# Install Monado (the open-source OpenXR runtime) for squidgets3d's live VR tests.
#
#   scripts/install_monado.sh            install (or confirm) Monado; prints what it did
#   scripts/install_monado.sh --print    print where Monado is (system or sysroot) and exit
#
# Debian 13 (trixie) and later: installs the distribution's packages with apt-get (needs root).
# Debian 12 (bookworm): Monado is not packaged and trixie's binaries need a newer glibc, so the
# trixie packages are downloaded with a private apt configuration (own sources list, lists,
# cache and an empty dpkg status: the system's apt state is never touched) and unpacked with
# `dpkg -x` into <repo>/.cache/monado/sysroot. Programs that load the runtime then run through
# the sysroot's own dynamic loader (see vr/monado.py and docs/vr.md).
#
# Idempotent: a second run finds the stamp of the finished install and returns at once.
# Exits non-zero with a message on any failure.
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CACHE_DIR="${SQUIDGETS3D_MONADO_CACHE:-$REPO_ROOT/.cache/monado}"
SYSROOT="$CACHE_DIR/sysroot"
STAMP="$CACHE_DIR/sysroot.done"

# The runtime, its service, a software Vulkan driver (lavapipe, for the null compositor) and
# the GL/EGL libraries the headset frame loop uses.
PACKAGES=(
    monado-service libopenxr1-monado mesa-vulkan-drivers
    libgl1 libglx-mesa0 libgl1-mesa-dri libegl1 libegl-mesa0
)
SYSTEM_PACKAGES=(monado-service libopenxr1-monado mesa-vulkan-drivers)

log() { echo "install_monado: $*"; }
die() {
    echo "install_monado: ERROR: $*" >&2
    exit 1
}

debian_major() {
    local version
    version="$(cat /etc/debian_version 2>/dev/null || echo unknown)"
    case "$version" in
        [0-9]*) echo "${version%%.*}" ;;
        trixie* | forky* | sid*) echo 13 ;;
        bookworm*) echo 12 ;;
        *) echo 0 ;;
    esac
}

system_has_monado() {
    command -v monado-service >/dev/null 2>&1 \
        && ls /usr/lib/*/libopenxr_monado.so* >/dev/null 2>&1
}

if [[ "${1:-}" == "--print" ]]; then
    if [[ -f "$STAMP" ]]; then
        echo "sysroot $SYSROOT"
    elif system_has_monado; then
        echo "system $(command -v monado-service)"
    else
        echo "none"
        exit 1
    fi
    exit 0
fi

install_system() {
    if system_has_monado; then
        log "Monado already installed by the system: $(command -v monado-service); nothing to do"
        return 0
    fi
    if [[ "$(id -u)" != 0 ]]; then
        die "Monado is missing; installing the distribution's packages needs root: " \
            "sudo apt-get install ${SYSTEM_PACKAGES[*]}"
    fi
    log "installing the distribution's packages: ${SYSTEM_PACKAGES[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q || die "apt-get update failed"
    apt-get install -y -q --no-install-recommends "${SYSTEM_PACKAGES[@]}" \
        || die "apt-get install ${SYSTEM_PACKAGES[*]} failed"
    system_has_monado || die "packages installed but monado-service/libopenxr_monado.so not found"
    log "done: $(command -v monado-service)"
}

# The mirror this machine already uses (deb822 sources first, then the one-line format).
debian_mirror() {
    local uri=""
    if [[ -f /etc/apt/sources.list.d/debian.sources ]]; then
        uri="$(awk '
            /^URIs:/ { uris = $2 }
            /^Suites:/ { if ($0 !~ /security/ && uris != "") { print uris; exit } }
            /^$/ { uris = "" }
        ' /etc/apt/sources.list.d/debian.sources)"
    fi
    if [[ -z "$uri" && -f /etc/apt/sources.list ]]; then
        uri="$(awk '$1 == "deb" && $0 !~ /security/ {
            for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) { print $i; exit }
        }' /etc/apt/sources.list)"
    fi
    echo "${uri:-http://deb.debian.org/debian}"
}

# dpkg -x runs no maintainer scripts, so the links update-alternatives would make (for BLAS and
# LAPACK, which live in subfolders) are made here.
link_alternatives() {
    local libdir="$1/usr/lib/x86_64-linux-gnu" sub lib
    for sub in blas lapack; do
        [[ -d "$libdir/$sub" ]] || continue
        for lib in "$libdir/$sub"/lib*.so.[0-9]; do
            [[ -e "$lib" && ! -e "$libdir/$(basename "$lib")" ]] || continue
            ln -s "$sub/$(basename "$lib")" "$libdir/$(basename "$lib")"
        done
    done
}

install_sysroot() {
    if [[ -f "$STAMP" && -x "$SYSROOT/usr/bin/monado-service" ]]; then
        log "Monado sysroot already present: $SYSROOT (remove $CACHE_DIR to reinstall)"
        return 0
    fi
    command -v apt-get >/dev/null || die "apt-get not found: this script needs a Debian system"
    command -v dpkg >/dev/null || die "dpkg not found: this script needs a Debian system"
    local started apt_dir mirror keyring
    started="$(date +%s)"
    apt_dir="$CACHE_DIR/apt"
    mirror="$(debian_mirror)"
    keyring=/usr/share/keyrings/debian-archive-keyring.gpg
    [[ -f "$keyring" ]] || die "$keyring missing (install debian-archive-keyring)"
    mkdir -p "$apt_dir/lists/partial" "$apt_dir/archives/partial" "$apt_dir/etc/preferences.d" \
        "$apt_dir/etc/sources.list.d"
    : >"$apt_dir/status"
    echo "deb [signed-by=$keyring] $mirror trixie main" >"$apt_dir/etc/sources.list"
    # Extra configuration read after the system's: private state, no system hooks.
    cat >"$apt_dir/apt.conf" <<EOF
Dir::Etc::SourceList "$apt_dir/etc/sources.list";
Dir::Etc::SourceParts "$apt_dir/etc/sources.list.d";
Dir::Etc::Preferences "$apt_dir/etc/preferences";
Dir::Etc::PreferencesParts "$apt_dir/etc/preferences.d";
Dir::State "$apt_dir";
Dir::State::Lists "$apt_dir/lists";
Dir::State::status "$apt_dir/status";
Dir::Cache "$apt_dir";
Dir::Cache::Archives "$apt_dir/archives";
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
APT::Architecture "$(dpkg --print-architecture)";
APT::Install-Recommends "false";
APT::Install-Suggests "false";
#clear APT::Update::Post-Invoke-Success;
#clear APT::Update::Post-Invoke;
#clear DPkg::Post-Invoke;
#clear DPkg::Pre-Invoke;
EOF
    local apt=(apt-get -c "$apt_dir/apt.conf" -q -y)
    log "Debian $(cat /etc/debian_version): fetching trixie's Monado into a private sysroot"
    log "mirror $mirror, apt state in $apt_dir"
    "${apt[@]}" update >"$apt_dir/update.log" 2>&1 \
        || die "apt-get update (private trixie lists) failed; see $apt_dir/update.log"
    "${apt[@]}" -d install --no-install-recommends "${PACKAGES[@]}" >"$apt_dir/download.log" 2>&1 \
        || die "downloading ${PACKAGES[*]} failed; see $apt_dir/download.log"
    local debs=("$apt_dir"/archives/*.deb)
    [[ -e "${debs[0]}" ]] || die "no .deb downloaded; see $apt_dir/download.log"
    log "downloaded ${#debs[@]} packages ($(du -sh "$apt_dir/archives" | cut -f1))"
    rm -rf "$SYSROOT.partial"
    mkdir -p "$SYSROOT.partial"
    local deb
    for deb in "${debs[@]}"; do
        dpkg -x "$deb" "$SYSROOT.partial" || die "dpkg -x $deb failed"
    done
    [[ -x "$SYSROOT.partial/usr/bin/monado-service" ]] \
        || die "monado-service missing from the unpacked packages"
    [[ -e "$SYSROOT.partial/usr/lib/x86_64-linux-gnu/ld-linux-x86-64.so.2" ]] \
        || die "the sysroot has no dynamic loader (libc6 not in the download?)"
    link_alternatives "$SYSROOT.partial"
    rm -rf "$SYSROOT"
    mv "$SYSROOT.partial" "$SYSROOT"
    # The .debs are no longer needed once unpacked; the lists make a reinstall quicker.
    rm -f "$apt_dir"/archives/*.deb
    printf '%s\n' "${PACKAGES[@]}" >"$STAMP"
    log "unpacked into $SYSROOT ($(du -sh "$SYSROOT" | cut -f1)) in $(($(date +%s) - started)) s"
}

major="$(debian_major)"
if [[ "$major" -ge 13 ]]; then
    install_system
elif [[ "$major" -eq 12 ]]; then
    if system_has_monado; then
        log "Monado already installed by the system: $(command -v monado-service); nothing to do"
    else
        install_sysroot
    fi
else
    die "unsupported system (/etc/debian_version: $(cat /etc/debian_version 2>/dev/null \
|| echo missing)); install Monado (monado-service, libopenxr_monado.so) by hand"
fi
