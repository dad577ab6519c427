#!/usr/bin/env bash
# cmake --install into a temporary prefix, then use the installed tree as a user would:
#  - the consumer project (tests/install/consumer) finds the package and solves a Rosenbrock;
#  - the installed program runs from another folder and finds its data beside itself (not in the
#    source tree: a file removed from the installed data is missing, though the source has it),
#    and writes a replay page (etdmpc view) with nothing but itself;
#  - the installed Python package imports and finds the same data.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
for f in bin/etdmpc include/etdmpc/solvers/problem.hpp include/etdmpc/common/build_info.hpp \
         lib/cmake/etdmpc/etdmpcConfig.cmake share/etdmpc/data/scenarios/paper-example-1.json \
         share/etdmpc/tools/plot_run.py; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$source/tests/install/consumer" -B "$work/consumer" "${generator[@]}" \
      -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" 2>&1 \
  || { cat "$work/configure.log"; fail "the consumer project does not configure"; }
cmake --build "$work/consumer" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "the consumer does not build"; }
"$work/consumer/rosenbrock" | tee "$work/rosenbrock.txt"
grep -q '^pso: ' "$work/rosenbrock.txt" || fail "no PSO line"
grep -q '^nlopt: ' "$work/rosenbrock.txt" || fail "no NLopt line"

# The same source inside another project (add_subdirectory): it configures, and the consumer's
# source compiles against the in-tree targets (compiled only: linking would build everything).
cmake -S "$source/tests/install/subproject" -B "$work/subproject" "${generator[@]}" \
      -DETDMPC_SOURCE="$source" -DCMAKE_BUILD_TYPE=Release >"$work/sub.log" 2>&1 \
  || { cat "$work/sub.log"; fail "add_subdirectory does not configure"; }
if [ ${#generator[@]} -gt 0 ]; then
  object=$(cd "$work/subproject" && ninja -t targets all | grep -o '^[^:]*rosenbrock\.cpp\.o')
  (cd "$work/subproject" && ninja "$object") \
    >"$work/sub-build.log" 2>&1 || { cat "$work/sub-build.log"; fail "add_subdirectory: the consumer does not compile"; }
fi

# The installed program, from a folder that is no checkout.
mkdir -p "$work/elsewhere"
cd "$work/elsewhere"
unset ETDMPC_DATA_DIR
"$prefix/bin/etdmpc" validate paper-example-1 | grep -q ok || fail "validate by shipped name"
rm "$prefix/share/etdmpc/data/scenarios/paper-example-2.json"
if "$prefix/bin/etdmpc" validate paper-example-2 2>"$work/err.txt"; then
  fail "the installed program read the source tree's data, not its own"
fi
grep -q '^error: ' "$work/err.txt" || fail "no one-line error for a missing scenario"
"$prefix/bin/etdmpc" run paper-example-1 --set timing.duration_s=1 \
  --solver '{"backend":"pso","particles":6,"iterations":3}' --out "$work/elsewhere/r.json" >/dev/null
[ -s "$work/elsewhere/r.json" ] || fail "no record from the installed program"
# Its replay page is compiled into the program: nothing beside it is needed.
"$prefix/bin/etdmpc" view "$work/elsewhere/r.json" >/dev/null || fail "view by the installed program"
grep -q 'window.etdmpcView' "$work/elsewhere/r.json.html" || fail "no replay page from the installed program"

# The installed Python package (when it was built).
if [ -d "$prefix/lib/python3/dist-packages/etdmpc" ]; then
  data=$(PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
    'import etdmpc; print(etdmpc.data_path("data"))')
  [ "$data" = "$prefix/share/etdmpc/data" ] || fail "the Python package finds its data at $data"
fi
echo "install test: ok"
