#!/usr/bin/env bash
# Installs the Debian 12 packages rotrax needs to build, test and demo, when any is missing.
# Sourced or run as root; it only calls apt-get when something is absent. Packages are installed
# with --no-install-recommends, so a Recommends the suite needs is listed here by name.
#   deps.sh build   what ./run-demo.sh needs
#   deps.sh test    build + test packages, then `check` (what ./run-tests.sh needs)
#   deps.sh all     test + the benchmark packages
#   deps.sh check   installs nothing: fails, naming it, on the first command or Python module the
#                   suite uses that is absent (every import in tests/ and sim/ *.py is tried)
set -euo pipefail

ROTRAX_BUILD_PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
  libmodbus-dev nlohmann-json3-dev
)
# python3-serial-asyncio: pymodbus.client imports it, python3-pymodbus only recommends it.
# fonts-dejavu-core: `rotrax plot` asks gnuplot for 'DejaVu Sans' (apt's first pick for fontconfig anyway).
# clang-14 + libclang-rt-14-dev (a Recommends of clang's, so listed): the libFuzzer stage of run-tests.sh.
# clang-format-14: the test that the tree follows .clang-format.
ROTRAX_TEST_PACKAGES=(
  python3 python3-scipy python3-numpy python3-pymodbus python3-serial python3-serial-asyncio
  python3-can can-utils gnuplot-nox fonts-dejavu-core
  qemu-system-x86 busybox-static cpio kmod iproute2
  clang-14 libclang-rt-14-dev clang-format-14
)

# Only for the benchmarks run by hand (tests/bench/latency_vs_cyclictest.sh).
ROTRAX_BENCH_PACKAGES=(rt-tests)

# Programs the tests and the vcan harness (sim/vcan_vm/vcan_vm.sh) execute; `check` wants each on PATH.
ROTRAX_TEST_COMMANDS=(
  python3 gnuplot candump cansend qemu-system-x86_64 busybox cpio gzip ip unshare
  apt-get apt-cache dpkg ldd timeout base64 tar awk clang++-14 clang-format-14
)

rotrax_install() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "rotrax: installing Debian packages: ${missing[*]}"
    if [ "$(id -u)" -ne 0 ]; then
      echo "rotrax: need root to install them (or install by hand: apt-get install ${missing[*]})" >&2
      return 1
    fi
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

# Fails loudly, with the name, on a command or Python module the suite needs and does not find.
rotrax_check() {
  local here bad=0
  here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  local hint="not installed: bash .ci/deps.sh test as root; if it was, a package is missing from the lists in .ci/deps.sh"
  for c in "${ROTRAX_TEST_COMMANDS[@]}"; do
    command -v "$c" >/dev/null || { echo "rotrax: FAIL: command '$c' not found ($hint)" >&2; bad=1; }
  done
  [ -x /usr/bin/python3 ] || return 1
  ROTRAX_HINT="$hint" /usr/bin/python3 - "$here" <<'PY' || bad=1
# Imports every module the Python files in tests/ and sim/ import (absolute imports; those inside
# a try that catches ImportError are optional and skipped), so a missing package shows up here.
import ast, importlib, os, pathlib, sys
root = pathlib.Path(sys.argv[1])
def optional(node, parents):
    for p in parents:
        if isinstance(p, ast.Try):
            for h in p.handlers:
                names = [h.type] if not isinstance(h.type, ast.Tuple) else h.type.elts
                if h.type is None or any(getattr(n, "id", "") in ("ImportError", "ModuleNotFoundError", "Exception") for n in names):
                    return True
    return False
wanted = {}  # module -> first file using it
def walk(node, parents, path):
    for child in ast.iter_child_nodes(node):
        if not optional(child, parents + [node]):
            local = lambda m: (path.parent / (m.split(".")[0] + ".py")).exists()
            if isinstance(child, ast.Import):
                for a in child.names:
                    if not local(a.name): wanted.setdefault(a.name, path)
            elif isinstance(child, ast.ImportFrom) and child.level == 0 and child.module:
                if not local(child.module):
                    wanted.setdefault(child.module, path)
                    for a in child.names:
                        if a.name != "*": wanted.setdefault(child.module + ":" + a.name, path)
            walk(child, parents + [node], path)
for sub in ("tests", "sim"):
    for f in sorted((root / sub).rglob("*.py")):
        walk(ast.parse(f.read_text(), str(f)), [], f.relative_to(root))
bad = 0
failed = set()
for name, path in sorted(wanted.items()):
    mod, _, attr = name.partition(":")
    if mod in failed:
        continue  # already reported
    try:
        m = importlib.import_module(mod)
        if attr and not hasattr(m, attr):
            importlib.import_module(mod + "." + attr)  # `from pkg import submodule`
    except Exception as e:
        print(f"rotrax: FAIL: python3 cannot import '{name.replace(':', '.')}' (used by {path}): "
              f"{type(e).__name__}: {e} ({os.environ['ROTRAX_HINT']})", file=sys.stderr)
        bad = 1
        failed.add(mod)
if not bad:
    print(f"rotrax: deps check: {len(wanted)} Python imports and the test commands are all there")
sys.exit(bad)
PY
  return "$bad"
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  case "${1:-test}" in
    build) rotrax_install "${ROTRAX_BUILD_PACKAGES[@]}" ;;
    test) rotrax_install "${ROTRAX_BUILD_PACKAGES[@]}" "${ROTRAX_TEST_PACKAGES[@]}" && rotrax_check ;;
    all) rotrax_install "${ROTRAX_BUILD_PACKAGES[@]}" "${ROTRAX_TEST_PACKAGES[@]}" "${ROTRAX_BENCH_PACKAGES[@]}" && rotrax_check ;;
    check) rotrax_check ;;
    *) echo "usage: deps.sh [build|test|all|check]" >&2; exit 2 ;;
  esac
fi
