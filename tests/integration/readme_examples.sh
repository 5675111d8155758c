#!/usr/bin/env bash
# The README's example blocks run as written (issue 25): every fenced block right after a line
# `<!-- readme-example: NAME -->` is extracted and run by bash in the repository's folder with
# two substitutions only: `build/bin/heatmpc` becomes the binary under test and port 8080 a free
# one (a developer's demo may hold 8080). Every curl in it must succeed: a `curl` first on the
# PATH runs the real one with --fail-with-body, so an HTTP error fails the block, and the
# block runs under `set -euo pipefail`. A README without such a block fails: the check would
# otherwise pass by checking nothing.
set -euo pipefail
HEATMPC=${1:?usage: $0 path/to/heatmpc}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-readme.XXXXXX")
cleanup() {
  pkill -f -- "--data-dir $WORK/" 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
unset HEATMPC_TOKEN

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
mkdir "$WORK/bin" "$WORK/blocks"
cat > "$WORK/bin/curl" <<'EOF'
#!/usr/bin/env bash
exec /usr/bin/curl --fail-with-body "$@"
EOF
chmod +x "$WORK/bin/curl"

awk -v dir="$WORK/blocks" '
  /^<!-- readme-example: [a-z0-9-]+ -->$/ { name = $3; want = 1; next }
  want && /^```/ { want = 0; inside = 1; next }
  inside && /^```/ { inside = 0; next }
  inside { print > (dir "/" name ".sh") }
' "$ROOT/README.md"
blocks=("$WORK"/blocks/*.sh)
[ -e "${blocks[0]}" ] || { echo "FAIL: no readme-example block in README.md"; exit 1; }

for block in "${blocks[@]}"; do
  name=$(basename "$block" .sh)
  # mktemp -d in the block makes its data folder; keep it inside $WORK so cleanup finds it.
  sed -e "s#build/bin/heatmpc#$HEATMPC#g" -e "s#127\.0\.0\.1:8080#127.0.0.1:$port#g" \
      -e "s#mktemp -d)#mktemp -d $WORK/data.XXXXXX)/#" "$block" > "$WORK/$name.run.sh"
  echo "readme_examples: running block '$name' ($(wc -l < "$block") lines)"
  if ! (cd "$ROOT" && PATH="$WORK/bin:$PATH" timeout 600 bash -euo pipefail "$WORK/$name.run.sh" \
          > "$WORK/$name.out" 2>&1); then
    echo "FAIL: README block '$name' failed; its output:"
    tail -40 "$WORK/$name.out"
    exit 1
  fi
done
echo "readme_examples: ok (${#blocks[@]} block(s))"
