#!/usr/bin/env bash
# The install space works alone: installs this catkin build (DESTDIR, as a package build does)
# into a scratch folder under the build directory, then, in an `env -i` environment that sources
# only that install space's setup.bash, checks that
#   - rospack finds topspin in the install space;
#   - every topspin/ class of the installed nodelet_plugins.xml is exported to the nodelet
#     loader and defined in the installed library, whose ldd is clean (no "not found");
#   - the installed `topspin` does not link Google Benchmark (topspin_bench does);
#   - nothing installed names the source tree, the build or the devel space;
#   - `topspin --help` and `topspin bench --help` run;
#   - `roslaunch topspin demo.launch` (positions mode, 2 shots) writes its summary.
# usage: check_install.sh SOURCE_DIR BUILD_DIR DEVEL_DIR     (run by topspin_test_install_space)
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: check_install.sh SOURCE_DIR BUILD_DIR DEVEL_DIR" >&2; exit 2; }
src_link="${1%/}" build="${2%/}" devel="${3%/}"
src="$(cd "$src_link" && pwd -P)"
scratch="$build/topspin_install_test"
launch_pid=""

step() { echo "check_install: $*"; }
fail() { echo "check_install: FAIL: $*" >&2; exit 1; }
cleanup() {
  set +e
  if [ -n "$launch_pid" ] && kill -0 "$launch_pid" 2>/dev/null; then
    kill -INT -- "-$launch_pid" 2>/dev/null
    for _ in $(seq 1 100); do kill -0 "$launch_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$launch_pid" 2>/dev/null
  fi
  rm -rf "$scratch"
}
trap cleanup EXIT
rm -rf "$scratch"
mkdir -p "$scratch/home"

# ---- install (cmake_install.cmake copies what is built; it builds nothing) ----
prefix="$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")"
[ -n "$prefix" ] || fail "no CMAKE_INSTALL_PREFIX in $build/CMakeCache.txt"
inst="$scratch/root$prefix"
step "installing $build into DESTDIR $scratch/root (prefix $prefix)"
(cd "$scratch" && DESTDIR="$scratch/root" cmake -P "$build/cmake_install.cmake" >install.log 2>&1) ||
  { tail -20 "$scratch/install.log" >&2; fail "install failed"; }
[ -f "$inst/setup.bash" ] || fail "no setup.bash in the install space $inst"

port="$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
# A command in an environment that knows only the install space (and a private master port).
# setup.bash must see no arguments (it hands them to its _setup_util.py).
# shellcheck disable=SC2016  # $1 and $@ belong to the inner shell
ienv=(env -i HOME="$scratch/home" PATH=/usr/bin:/bin ROS_HOME="$scratch/home/.ros"
  ROS_MASTER_URI="http://127.0.0.1:$port" bash -c
  'set +u; inst=$1; shift; cmd=("$@"); set --; source "$inst/setup.bash"; set -u; exec "${cmd[@]}"'
  check_install "$inst")
in_install() { "${ienv[@]}" "$@"; }

# ---- the package ----
found="$(in_install rospack find topspin)"
[ "$found" = "$inst/share/topspin" ] || fail "rospack find topspin: '$found', want $inst/share/topspin"
step "rospack find topspin: $found"

# ---- the nodelets ----
xml="$inst/share/topspin/nodelet_plugins.xml"
[ -f "$xml" ] || fail "no installed nodelet_plugins.xml"
# `rosrun nodelet declared_nodelets` lists nothing for ANY package on Debian without
# `rosdep update` (its rospkg reads format-2 dependencies through rosdep's database; there is
# no network here), so ask rospack for the nodelet plugin exports, which is what the nodelet
# loader (pluginlib's ClassLoader) itself reads.
exports="$(in_install rospack plugins --attrib=plugin nodelet)"
grep -qx "topspin $xml" <<<"$exports" ||
  fail "the nodelet loader does not see $xml; rospack plugins says: $exports"
libpath="$(sed -n 's/.*<library path="\([^"]*\)".*/\1/p' "$xml")"
lib="$inst/share/topspin/../../$libpath.so"
[ -f "$lib" ] || lib="$inst/$libpath.so"
[ -f "$lib" ] || fail "the library $libpath of nodelet_plugins.xml is not installed"
ldd_out="$(in_install ldd "$lib")"
if grep -q 'not found' <<<"$ldd_out"; then fail "ldd $lib: $(echo "$ldd_out" | grep 'not found')"; fi
symbols="$(nm -DC "$lib")"
classes=0
while read -r name type; do
  grep -qF "$type::onInit()" <<<"$symbols" || fail "$name ($type): no onInit in $lib"
  classes=$((classes + 1))
done < <(tr '\n' ' ' <"$xml" | grep -o '<class name="topspin/[A-Za-z]*" *type="[A-Za-z:]*"' |
         sed 's/<class name="\([^"]*\)" *type="\([^"]*\)"/\1 \2/')
[ "$classes" -ge 7 ] || fail "only $classes topspin/ classes in $xml"
step "$classes topspin/ nodelets exported and defined in $lib (ldd clean)"

# ---- the programs ----
for p in "$inst"/lib/topspin/*; do
  # Python nodes (scripts/link_relay, scripts/two_machines_check) live here too: ELF only.
  [ "$(head -c 4 "$p" | tr -d '\177')" = ELF ] || continue
  ldd_out="$(in_install ldd "$p")"
  if grep -q 'not found' <<<"$ldd_out"; then fail "ldd $p: $(echo "$ldd_out" | grep 'not found')"; fi
done
ldd_out="$(in_install ldd "$inst/lib/topspin/topspin_bench")"
grep -q libbenchmark <<<"$ldd_out" ||
  fail "topspin_bench does not link libbenchmark (the check below would prove nothing)"
ldd_out="$(in_install ldd "$inst/lib/topspin/topspin")"
if grep -q libbenchmark <<<"$ldd_out"; then
  fail "the installed topspin links libbenchmark"
fi
help="$(in_install rosrun topspin topspin --help)" || fail "topspin --help failed: $help"
grep -q 'subcommands:' <<<"$help" || fail "topspin --help: $help"
bench_help="$(in_install rosrun topspin topspin bench --help)" || fail "topspin bench --help failed: $bench_help"
grep -q 'suites:' <<<"$bench_help" || fail "topspin bench --help: $bench_help"
step "topspin --help and topspin bench --help run; only topspin_bench links libbenchmark"

# ---- nothing installed points into the source tree, the build or the devel space ----
# (share/topspin/cmake/ is catkin's config for downstream CMake: it lists the parent
# workspaces it was configured with; the install prefix itself lies inside the source tree
# here, so it is taken out before searching; byte-code caches aside, see below)
/usr/bin/python3 - "$inst" "$prefix" "$src" "$src_link" "$build" "$devel" <<'PY' || fail "installed files point into the build"
import os, sys
inst, prefix, *paths = sys.argv[1:]
bad = []
for root, dirs, files in os.walk(inst):
    # genpy's install rule copies the devel space's __pycache__ with the messages: byte code
    # that names the devel .py it was compiled from (python recompiles it; not our rule).
    if (os.path.relpath(root, inst) == os.path.join("share", "topspin", "cmake")
            or os.path.basename(root) == "__pycache__"):
        dirs[:] = []
        continue
    for f in files:
        p = os.path.join(root, f)
        # catkin's _setup_util.py at the install root lists the parent workspaces the build was
        # configured with (the devel space, once its setup.bash was sourced): catkin's chaining,
        # like share/topspin/cmake/, not a path our install rules put there.
        if f == "_setup_util.py" and os.path.samefile(root, inst):
            continue
        if os.path.islink(p):
            data = os.readlink(p).encode()
        else:
            data = open(p, "rb").read()
        data = data.replace(prefix.encode(), b"")
        for s in paths:
            if (s + "/").encode() in data or data.endswith(s.encode()):
                bad.append("%s names %s" % (os.path.relpath(p, inst), s))
for b in bad:
    print("check_install: " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
PY
step "no installed file names $src, $build or $devel"

# ---- a short launch from the install space ----
step "roslaunch topspin demo.launch shots:=2 (master port $port)"
summary="$scratch/summary.json"
# Its own session (setsid keeps the pid: a background job is no group leader), so that the
# cleanup stops roslaunch with everything it started.
setsid "${ienv[@]}" roslaunch topspin demo.launch shots:=2 realtime_priority:=0 \
  summary_json:="$summary" summary_table:="$scratch/summary.txt" >"$scratch/launch.log" 2>&1 &
launch_pid=$!
# Bounded poll on the event (the summary written), failing at once if the launch ends first.
for _ in $(seq 1 750); do
  [ -s "$summary" ] && break
  kill -0 "$launch_pid" 2>/dev/null || { tail -30 "$scratch/launch.log" >&2; fail "demo.launch ended without a summary"; }
  sleep 0.1
done
[ -s "$summary" ] || { tail -30 "$scratch/launch.log" >&2; fail "no summary within 75 s"; }
grep -q '"shots": 2' "$summary" || fail "the summary is not of 2 shots: $(cat "$summary")"
step "the demo wrote its summary of 2 shots"
echo "check_install: OK"
