#!/usr/bin/env bash
# Every command example of README.md runs as written (ctest integration_readme_examples_test).
#
#   readme_examples_test.sh SIEVEBENCH README.md        run the README's examples
#   readme_examples_test.sh --self-test SIEVEBENCH      check that the runner itself catches failures
#
# Extraction (generic, so examples added anywhere are covered):
#   * every fenced block opened by ```sh or ```bash is run, in document order, each in its own
#     `bash -euo pipefail` (any failing command fails the block), with the working directory a fresh
#     scratch directory shared by all blocks, in which build/cli/sievebench is the binary under test
#     (the README's `B=build/cli/sievebench`) and B is preset to it;
#   * a block whose opening fence is directly preceded by the line `<!-- readme-test: skip -->`
#     (optionally `<!-- readme-test: skip: reason -->`) is not run: the set-up itself, long benchmarks;
#   * a fenced block of any language directly preceded by `<!-- readme-test: file NAME -->` is
#     written to NAME in the scratch directory before any block runs (example inputs such as
#     sweep.json); NAME is a plain file name.
# Each block has a time limit (README_BLOCK_TIMEOUT_S, default 900 s). The test fails when a block
# fails or when no block ran; each failure is reported with the README line of its fence and the
# tail of its output.
set -uo pipefail

extract() {  # extract README OUTDIR: writes OUTDIR/NNN.{sh,file}, OUTDIR/NNN.line and OUTDIR/NNN.name
  awk -v out="$2" '
    BEGIN { n = 0; inblock = 0; prev = "" }
    {
      if (!inblock && $0 ~ /^```/) {
        lang = substr($0, 4); gsub(/[ \t].*$/, "", lang)
        kind = ""
        if (prev ~ /^<!-- readme-test: skip(:.*)? -->$/) kind = "skip"
        else if (prev ~ /^<!-- readme-test: file [A-Za-z0-9._-]+ -->$/) {
          kind = "file"; name = prev; sub(/^<!-- readme-test: file /, "", name); sub(/ -->$/, "", name)
        } else if (lang == "sh" || lang == "bash") kind = "sh"
        inblock = 1; n++
        base = sprintf("%s/%03d", out, n)
        if (kind != "") {
          print NR > (base ".line")
          if (kind == "file") print name > (base ".name")
          target = (kind == "skip") ? (base ".skip") : (base "." kind)
          printf "" > target
        } else target = ""
        prev = $0; next
      }
      if (inblock && $0 ~ /^```[ \t]*$/) { inblock = 0; prev = $0; next }
      if (inblock && target != "") print >> target
      prev = $0
    }' "$1"
}

# run_examples SIEVEBENCH README: 0 when every block passed and at least one ran.
run_examples() {
  local exe readme scratch blocks failed=0 ran=0 skipped=0
  exe=$(readlink -f "$1")
  readme=$(readlink -f "$2")
  scratch=$(mktemp -d "${TMPDIR:-/tmp}/readme_examples.XXXXXX")
  blocks="$scratch/.readme"
  mkdir -p "$blocks" "$scratch/build/cli"
  ln -s "$exe" "$scratch/build/cli/sievebench"
  extract "$readme" "$blocks"
  for f in "$blocks"/*.file; do
    [ -e "$f" ] || continue
    cp "$f" "$scratch/$(cat "${f%.file}.name")"
  done
  local list
  list=$(ls "$blocks" | grep -E '\.(sh|skip)$' | sort)
  for name in $list; do
    local f="$blocks/$name" line
    line=$(cat "${f%.*}.line")
    if [[ $name == *.skip ]]; then
      skipped=$((skipped + 1))
      echo "README.md:$line: skipped (marked readme-test: skip)"
      continue
    fi
    ran=$((ran + 1))
    local log="$blocks/${name%.sh}.log" rc
    (cd "$scratch" && B=build/cli/sievebench timeout "${README_BLOCK_TIMEOUT_S:-900}" bash -euo pipefail "$f") \
      >"$log" 2>&1 </dev/null
    rc=$?
    if [ "$rc" -eq 0 ]; then
      echo "README.md:$line: ok"
    else
      failed=$((failed + 1))
      echo "README.md:$line: FAILED (exit $rc); the block:"
      sed 's/^/    | /' "$f"
      echo "  last lines of its output:"
      tail -n 40 "$log" | sed 's/^/    > /'
    fi
  done
  echo "README examples: $ran blocks run, $failed failed, $skipped skipped (scratch: $scratch)"
  if [ "$failed" -eq 0 ] && [ "$ran" -gt 0 ]; then
    rm -rf "$scratch"
    return 0
  fi
  return 1
}

self_test() {
  local exe=$1 dir rc=0
  dir=$(mktemp -d "${TMPDIR:-/tmp}/readme_selftest.XXXXXX")
  # A README with a passing block, a skipped failing block, a file block and a block that uses it.
  cat >"$dir/ok.md" <<'EOF'
```sh
$B --version
```
<!-- readme-test: skip: would fail -->
```sh
false
```
<!-- readme-test: file input.txt -->
```text
hello
```
```bash
grep -q hello input.txt
test -x build/cli/sievebench
```
EOF
  # A README whose second command fails inside an otherwise good block (the -e must catch it).
  cat >"$dir/bad.md" <<'EOF'
```sh
$B --version
$B no-such-command
$B --version
```
EOF
  printf 'no blocks here\n' >"$dir/empty.md"
  if ! run_examples "$exe" "$dir/ok.md"; then echo "self-test: a good README failed"; rc=1; fi
  if run_examples "$exe" "$dir/bad.md" >/dev/null; then echo "self-test: a failing block passed"; rc=1; fi
  if run_examples "$exe" "$dir/empty.md" >/dev/null; then echo "self-test: a README without blocks passed"; rc=1; fi
  rm -rf "$dir"
  [ "$rc" -eq 0 ] && echo "self-test: ok"
  return "$rc"
}

if [ "${1:-}" = "--self-test" ]; then
  self_test "$2"
  exit $?
fi
[ $# -eq 2 ] || { echo "usage: $0 SIEVEBENCH README.md | --self-test SIEVEBENCH" >&2; exit 2; }
run_examples "$1" "$2"
