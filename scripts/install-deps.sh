#!/usr/bin/env bash
# Installs the system packages clamp builds against (README.md, "Building"): cmake, pkg-config, a C++ compiler,
# Eigen 3.4, FCL 0.7, GTSAM 4.2 and the Boost/TBB headers GTSAM's headers include, a python3 with venv
# and pip for the Python package, and the tools the tests use (Chromium, for the HTML viewer's test).
#
# - Debian 13 (trixie) and newer, Ubuntu 24.04 and newer: everything from the distribution's archive.
# - Debian 12 (bookworm): GTSAM is not in bookworm, so Debian 13's archive is added at pin priority
#   100 (never chosen unless asked for) and GTSAM with its Boost/TBB is taken from it with `-t trixie`.
#
# Idempotent: when every package is already installed it only checks and exits, without touching apt.
# Works as root or through sudo. Set CLAMP_DEPS_DRY_RUN=1 to print what would be installed.
set -euo pipefail

say() { printf 'install-deps: %s\n' "$*"; }
die() { printf 'install-deps: error: %s\n' "$*" >&2; exit 1; }

# `make test` lints with clippy and rustfmt; a rustup toolchain installed with the minimal
# profile has neither. (A toolchain without rustup is left as it is.)
if command -v rustup >/dev/null 2>&1; then
  for component in clippy rustfmt; do
    if ! rustup component list --installed 2>/dev/null | grep -q "^$component"; then
      if [ -n "${CLAMP_DEPS_DRY_RUN:-}" ]; then
        say "would add the Rust component $component"
      else
        say "adding the Rust component $component"
        rustup component add "$component" || die "rustup component add $component failed"
      fi
    fi
  done
fi

if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  die "run as root or install sudo: apt-get needs root to install packages"
fi

OS_RELEASE=${CLAMP_OS_RELEASE:-/etc/os-release}  # overridable to test the detection
[ -r "$OS_RELEASE" ] || die "$OS_RELEASE is missing; cannot tell which distribution this is"
# shellcheck disable=SC1091
. "$OS_RELEASE"
OS_ID=${ID:-unknown}
OS_VERSION=${VERSION_ID:-unknown}
OS_CODENAME=${VERSION_CODENAME:-}

# Packages common to every supported system.
BASE_PKGS=(cmake pkg-config g++ make libeigen3-dev libfcl-dev)
# GTSAM and the headers its own headers pull in.
GTSAM_PKGS=(libgtsam-dev libboost-dev libtbb-dev)
BACKPORT_SUITE=""

# Installing GTSAM from trixie on Debian 12 also installs trixie's base-files, after which
# /etc/os-release reads 13; the archive entry this script added tells such a machine apart.
if [ "$OS_ID:$OS_VERSION" = debian:13 ] && [ -f /etc/apt/sources.list.d/clamp-trixie.sources ]; then
  OS_VERSION=12
fi

version_at_least() { dpkg --compare-versions "$1" ge "$2" 2>/dev/null; }
supported=no
case "$OS_ID" in
  debian)
    if [ "$OS_VERSION" = 12 ]; then
      supported=yes; BACKPORT_SUITE=trixie
    elif [ "$OS_VERSION" = unknown ] || version_at_least "$OS_VERSION" 13; then
      supported=yes  # testing/sid report no VERSION_ID; their archive carries libgtsam-dev
    fi ;;
  ubuntu)
    if version_at_least "$OS_VERSION" 24.04; then supported=yes; fi ;;
esac
if [ "$supported" != yes ]; then
  die "unsupported system '$OS_ID $OS_VERSION' (${PRETTY_NAME:-?}). Supported: Debian 12 (GTSAM from Debian 13 pinned at priority 100), Debian 13+, Ubuntu 24.04+. Elsewhere install cmake, pkg-config, Eigen 3.4, FCL 0.7 and GTSAM 4.2 by hand."
fi

missing=()
for p in "${BASE_PKGS[@]}" "${GTSAM_PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The Python package (python/, `make test-python`, `pip install ./python`) needs a python3 that
# can make virtual environments with pip. Checked by what it can do, not by package name: a
# python3 from pyenv, conda or a source build counts as well as Debian's.
# Debian's own python3 makes one only with python3-venv installed, which only trying shows.
python_venv_works() {
  local dir
  command -v python3 >/dev/null 2>&1 || return 1
  dir=$(mktemp -d) || return 1
  python3 -m venv "$dir/venv" >/dev/null 2>&1 && [ -x "$dir/venv/bin/pip" ]
  local ok=$?
  rm -rf "$dir"
  return $ok
}
if ! python_venv_works; then
  missing+=(python3 python3-venv)
fi

# Tools the tests use: tests/viewer.rs opens the HTML viewer (docs/animation.md) in headless
# Chromium. Checked by what is on PATH (or CLAMP_CHROMIUM, which the test also honours), so a
# Chromium from elsewhere counts. Ubuntu ships it as chromium-browser.
TEST_PKGS=(chromium)
if [ "$OS_ID" = ubuntu ]; then TEST_PKGS=(chromium-browser); fi
chromium_present() {
  if [ -n "${CLAMP_CHROMIUM:-}" ]; then
    [ -x "$CLAMP_CHROMIUM" ]
    return
  fi
  command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1
}
if ! chromium_present; then
  missing+=("${TEST_PKGS[@]}")
fi

if [ ${#missing[@]} -eq 0 ]; then
  say "all system dependencies are present ($OS_ID $OS_VERSION): ${BASE_PKGS[*]} ${GTSAM_PKGS[*]} ${TEST_PKGS[*]}"
  exit 0
fi

say "missing on $OS_ID $OS_VERSION: ${missing[*]}"
if [ "${CLAMP_DEPS_DRY_RUN:-0}" = 1 ]; then
  say "dry run: nothing installed"
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
APT_QUIET=(-q -o Dpkg::Use-Pty=0)

if [ -n "$BACKPORT_SUITE" ]; then
  list=/etc/apt/sources.list.d/clamp-$BACKPORT_SUITE.sources
  pin=/etc/apt/preferences.d/clamp-$BACKPORT_SUITE
  if [ ! -f "$list" ]; then
    say "adding Debian $BACKPORT_SUITE's archive at $list (pinned at priority 100 in $pin)"
    printf 'Types: deb\nURIs: http://deb.debian.org/debian\nSuites: %s\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      "$BACKPORT_SUITE" | "${SUDO[@]}" tee "$list" >/dev/null
  fi
  if [ ! -f "$pin" ]; then
    printf 'Package: *\nPin: release n=%s\nPin-Priority: 100\n' "$BACKPORT_SUITE" | "${SUDO[@]}" tee "$pin" >/dev/null
  fi
fi

say "apt-get update"
"${SUDO[@]}" apt-get update -qq || die "apt-get update failed; check the network and /etc/apt/sources.list.d"

base_missing=()
gtsam_missing=()
for p in "${missing[@]}"; do
  case " ${GTSAM_PKGS[*]} " in
    *" $p "*) gtsam_missing+=("$p") ;;
    *) base_missing+=("$p") ;;
  esac
done

if [ ${#base_missing[@]} -gt 0 ]; then
  say "installing ${base_missing[*]}"
  "${SUDO[@]}" apt-get install -y "${APT_QUIET[@]}" --no-install-recommends "${base_missing[@]}" \
    || die "apt-get install ${base_missing[*]} failed"
fi
if [ ${#gtsam_missing[@]} -gt 0 ]; then
  if [ -n "$BACKPORT_SUITE" ]; then
    # GTSAM, Boost and TBB must come from one release so their ABIs match; all three from trixie.
    say "installing from $BACKPORT_SUITE: ${GTSAM_PKGS[*]}"
    "${SUDO[@]}" apt-get install -y "${APT_QUIET[@]}" --no-install-recommends -t "$BACKPORT_SUITE" "${GTSAM_PKGS[@]}" \
      || die "apt-get install -t $BACKPORT_SUITE ${GTSAM_PKGS[*]} failed"
  else
    say "installing ${gtsam_missing[*]}"
    "${SUDO[@]}" apt-get install -y "${APT_QUIET[@]}" --no-install-recommends "${gtsam_missing[@]}" \
      || die "apt-get install ${gtsam_missing[*]} failed"
  fi
fi

say "done: $(dpkg-query -W -f='${Package} ${Version}\n' libgtsam-dev libeigen3-dev libfcl-dev 2>/dev/null | tr '\n' ';')"
