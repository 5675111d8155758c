#!/usr/bin/env bash
# The service's lock rules, checked (issue 25): clang-15's thread-safety analysis
# (-Wthread-safety) over every service/*.cc, with the include paths and definitions of the
# real build (compile_commands.json), any finding an error. service/thread_annotations.h
# holds the annotated Mutex/MutexLock/ReaderLock/WriterLock and the GUARDED_BY/REQUIRES
# macros the headers use. First the check must reject tests/layering/thread_safety_bad.cc,
# a counter touched without its mutex: a check that cannot fail checks nothing.
set -euo pipefail
BUILD=${1:?usage: $0 BUILD_DIR}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
CLANGXX=${HEATMPC_CLANGXX:-clang++-15}
command -v "$CLANGXX" > /dev/null ||
  { echo "FAIL: $CLANGXX is not installed (scripts/install-deps.sh installs clang-15)"; exit 1; }
[ -f "$BUILD/compile_commands.json" ] || { echo "FAIL: no $BUILD/compile_commands.json"; exit 1; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-tsa.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

# One line per service source: the file, then the -I/-isystem/-D/-std flags of its command.
python3 - "$BUILD/compile_commands.json" "$ROOT" > "$WORK/commands" <<'PY'
import json, shlex, sys
entries, root = json.load(open(sys.argv[1])), sys.argv[2]
for e in entries:
    f = e["file"]
    if not f.startswith(root + "/service/"):
        continue
    args = e.get("arguments") or shlex.split(e["command"])
    keep, i = [], 0
    while i < len(args):
        a = args[i]
        if a in ("-I", "-isystem", "-D"):
            keep += [a, args[i + 1]]; i += 2; continue
        if a.startswith(("-I", "-isystem", "-D", "-std=")):
            keep.append(a)
        i += 1
    print(shlex.join([f] + keep))
PY
[ -s "$WORK/commands" ] || { echo "FAIL: no service/ source in compile_commands.json"; exit 1; }
flags=(-fsyntax-only -Wno-unknown-warning-option -Wthread-safety -Werror=thread-safety)

std=$(head -1 "$WORK/commands" | grep -o -- '-std=[a-z+0-9]*' | head -1)
if "$CLANGXX" "${flags[@]}" "${std:--std=c++20}" -I "$ROOT" "$ROOT/tests/layering/thread_safety_bad.cc" \
     > "$WORK/bad.out" 2>&1; then
  echo "FAIL: the analysis accepted tests/layering/thread_safety_bad.cc (an unguarded write)"
  exit 1
fi
grep -q "requires holding mutex 'mutex_'" "$WORK/bad.out" ||
  { echo "FAIL: thread_safety_bad.cc failed for another reason:"; cat "$WORK/bad.out"; exit 1; }
echo "thread_safety: the analysis rejects an unguarded write, as it must"

fails=0
while IFS= read -r line; do
  eval "set -- $line"
  file=$1; shift
  name=$(basename "$file")
  (
    rc=0
    "$CLANGXX" "${flags[@]}" "$@" "$file" > "$WORK/$name.out" 2>&1 || rc=$?
    echo "$rc" > "$WORK/$name.rc"
  ) &
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do wait -n || true; done
done < "$WORK/commands"
wait
count=0
for rc in "$WORK"/*.rc; do
  count=$((count + 1))
  if [ "$(cat "$rc")" != 0 ]; then
    fails=$((fails + 1))
    echo "FAIL: $(basename "$rc" .rc):"
    cat "${rc%.rc}.out"
  fi
done
expected=$(wc -l < "$WORK/commands")
[ "$count" = "$expected" ] || { echo "FAIL: $count of $expected sources analysed"; exit 1; }
[ "$fails" = 0 ] || exit 1
echo "thread_safety: ok ($count service/ sources, no finding)"
