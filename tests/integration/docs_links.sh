#!/usr/bin/env bash
# The documentation's links lead somewhere (issue 25): every relative markdown link and image
# in README.md, data/README.md and docs/**/*.md names a file or folder of the repository (an
# anchor after '#' must be a heading of the target page), and every page named in the text as
# docs/<page>.md exists. Links inside code blocks and to http(s) addresses are not checked.
# And the repository stands alone: no file of it points into a folder beside the checkout.
# The binary argument ctest passes to every integration test is not used.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
python3 - "$ROOT" <<'EOF'
import os, re, sys

root = sys.argv[1]
pages = [os.path.join(root, "README.md"), os.path.join(root, "data", "README.md")]
for folder, _, files in os.walk(os.path.join(root, "docs")):
    pages += [os.path.join(folder, f) for f in files if f.endswith(".md")]

def prose(text):
    """The page without fenced code blocks and inline code spans."""
    text = re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)

def slugs(path):
    """GitHub's heading anchors of a markdown page."""
    seen, out = {}, set()
    for line in open(path, encoding="utf-8").read().splitlines():
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        slug = re.sub(r"[^\w\- ]", "", m.group(1).replace("`", "").lower()).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out

failures = []
for page in sorted(pages):
    text = open(page, encoding="utf-8").read()
    rel = os.path.relpath(page, root)
    for target in re.findall(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", prose(text)):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        full = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
        if not os.path.exists(full):
            failures.append(f"{rel}: link to {target}: no such file")
        elif anchor and full.endswith(".md") and anchor not in slugs(full):
            failures.append(f"{rel}: link to {target}: no such heading")
    for named in sorted(set(re.findall(r"\bdocs/[\w./-]*?\.md\b", text))):
        if not os.path.exists(os.path.join(root, named)):
            failures.append(f"{rel}: names {named}: no such page")

outside = re.compile(r"\.\./" + "shared/|" + r"\bshared/" + r"(design|seed)/")
for top in ["README.md", "CMakeLists.txt", "api", "cmake", "core", "data", "db", "docs",
            "examples", "houses", "packaging", "scripts", "server", "service", "tests",
            "web-static"]:
    start = os.path.join(root, top)
    walk = [(root, [], [top])] if os.path.isfile(start) else os.walk(start)
    for folder, _, files in walk:
        for name in files:
            path = os.path.join(folder, name)
            try:
                text = open(path, encoding="utf-8").read()
            except (UnicodeDecodeError, OSError):
                continue  # binary data, images
            for number, line in enumerate(text.splitlines(), 1):
                if outside.search(line):
                    failures.append(f"{os.path.relpath(path, root)}:{number}: points outside "
                                    f"the repository: {line.strip()[:80]}")

for f in failures:
    print("FAIL:", f)
if failures:
    sys.exit(1)
print(f"docs_links: ok ({len(pages)} pages)")
EOF
