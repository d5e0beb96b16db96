#!/usr/bin/env bash
# objrec gallery: init/add/list/show/rename/remove/export/import on views made
# by `objrec synth`; bad input leaves every file as it was; and the kill
# test: SIGKILL of `gallery add` and `gallery import` at random moments never
# leaves a gallery between two revisions.
objrec=$1 tmp=$2
source "$(dirname "$0")/lib.sh"
rm -rf "$tmp" && mkdir -p "$tmp"
check() {  # check DESCRIPTION COMMAND...: the command must succeed.
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}

"$objrec" --seed 4 synth --out "$tmp/synth" --scenes 0 --objects 3 --views 4 >/dev/null
views=$tmp/synth/views
labels=$(ls "$views" | grep -v _mask | sed 's/__.*//' | sort -u)
[ "$(wc -w <<<"$labels")" -eq 3 ] || { echo "FAIL: synth wrote no views of 3 objects"; exit 1; }
images_of() { ls "$views/$1"__*.png | grep -v _mask.png; }
read -r first second third <<<"$(echo $labels)"

echo "== round trip (at ${SECONDS} s)"
g=$tmp/g.db
expect_ok "init" "created .*g.db \(schema 1, revision 0\)" "$objrec" gallery init --gallery "$g"
expect_error "init on an existing file" "g.db: already exists" "$objrec" gallery init --gallery "$g"
for label in $labels; do
  # shellcheck disable=SC2046
  expect_ok "add $label" "added 4 views to the new object $label" \
    "$objrec" gallery add --gallery "$g" --name "$label" --category toy $(images_of "$label")
done
expect_ok "add a view to an existing object" "added 1 views to the object $first \(revision 4\)" \
  "$objrec" gallery add --gallery "$g" --name "$first" "$(images_of "$second" | head -1)"
listed=$("$objrec" gallery list --gallery "$g")
check "list: revision 4, 3 objects, 13 views" grep -q "revision 4, 3 objects, 13 views" <<<"$listed"
check "list: no models" grep -q "^models: none" <<<"$listed"
expect_ok "show" "^$first: 5 views, category toy" "$objrec" gallery show --gallery "$g" "$first"
[ "$("$objrec" gallery show --gallery "$g" "$first" | grep -c '  view .* mask .*labelled by cli')" -eq 5 ] \
  && echo "ok: show lists 5 masked views" || { echo "FAIL: show"; failures=$((failures + 1)); }
expect_ok "rename" "renamed $first to mug \(revision 5\)" "$objrec" gallery rename --gallery "$g" "$first" mug
expect_ok "list after rename" "mug +5 views" "$objrec" gallery list --gallery "$g"
expect_ok "remove" "removed $third" "$objrec" gallery remove --gallery "$g" "$third"
expect_ok "list after remove" "revision 6, 2 objects, 9 views" "$objrec" gallery list --gallery "$g"
expect_ok "export" "exported .*: 2 objects, 9 views, revision 6" "$objrec" gallery export --gallery "$g" --out "$tmp/export"
check "export: labels.csv lists 9 views" [ "$(tail -n +2 "$tmp/export/labels.csv" | wc -l)" -eq 9 ]
check "export: masks" [ "$(ls "$tmp"/export/views/*_mask.png | wc -l)" -eq 9 ]
expect_ok "import" "imported .*: 2 objects, 9 views, revision 6" "$objrec" gallery import --gallery "$tmp/copy.db" "$tmp/export"
"$objrec" gallery export --gallery "$tmp/copy.db" --out "$tmp/export2" >/dev/null
check "export of the import is identical (diff -r)" diff -r "$tmp/export" "$tmp/export2"
check "list of the import is identical" diff <("$objrec" gallery list --gallery "$g" | sed 1d | grep -v models:) \
  <("$objrec" gallery list --gallery "$tmp/copy.db" | sed 1d | grep -v models:)
expect_ok "the export is a data set" "trained" "$objrec" recognize --recognizer hs_histogram \
  --train "$tmp/export" "$(images_of "$second" | head -1)"

echo "== bad input (at ${SECONDS} s)"
expect_error "list a missing gallery" "none.db: no such gallery" "$objrec" gallery list --gallery "$tmp/none.db"
expect_error "add to a missing gallery" "none.db: no such gallery" \
  "$objrec" gallery add --gallery "$tmp/none.db" --name a "$(images_of "$second" | head -1)"
check "the missing gallery was not created" [ ! -e "$tmp/none.db" ]
printf 'name,size\nmug,3\n' > "$tmp/not_a_gallery.db"
cp "$tmp/not_a_gallery.db" "$tmp/not_a_gallery.orig"
expect_error "list a file that is not a gallery" "not_a_gallery.db: not an objrec gallery" \
  "$objrec" gallery list --gallery "$tmp/not_a_gallery.db"
expect_error "add to a file that is not a gallery" "not_a_gallery.db: not an objrec gallery" \
  "$objrec" gallery add --gallery "$tmp/not_a_gallery.db" --name a "$(images_of "$second" | head -1)"
expect_error "rename in a file that is not a gallery" "not an objrec gallery" \
  "$objrec" gallery rename --gallery "$tmp/not_a_gallery.db" a b
check "the file that is not a gallery is unchanged (cmp)" cmp "$tmp/not_a_gallery.db" "$tmp/not_a_gallery.orig"
python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); c.execute('create table t(x)'); c.commit()" "$tmp/other.db"
cp "$tmp/other.db" "$tmp/other.orig"
expect_error "an SQLite file of another program" "other.db: not an objrec gallery" \
  "$objrec" gallery add --gallery "$tmp/other.db" --name a "$(images_of "$second" | head -1)"
check "the other SQLite file is unchanged (cmp)" cmp "$tmp/other.db" "$tmp/other.orig"
cp "$g" "$tmp/newer.db"
python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); c.execute('pragma user_version = 2'); c.commit(); c.close()" "$tmp/newer.db"
cp "$tmp/newer.db" "$tmp/newer.orig"
expect_error "a gallery of a newer schema" "newer.db: gallery schema 2, this objrec reads 1" \
  "$objrec" gallery list --gallery "$tmp/newer.db"
expect_error "adding to a gallery of a newer schema" "gallery schema 2, this objrec reads 1" \
  "$objrec" gallery add --gallery "$tmp/newer.db" --name a "$(images_of "$second" | head -1)"
check "the newer gallery is unchanged (cmp)" cmp "$tmp/newer.db" "$tmp/newer.orig"
before=$("$objrec" gallery list --gallery "$g")
expect_error "rename to an existing name" "an object named '$second' exists" \
  "$objrec" gallery rename --gallery "$g" mug "$second"
expect_error "rename an unknown object" "no object named 'cup' \(known: " \
  "$objrec" gallery rename --gallery "$g" cup bowl
expect_error "remove an unknown object" "no object named 'cup'" "$objrec" gallery remove --gallery "$g" cup
expect_error "show an unknown object" "no object named 'cup'" "$objrec" gallery show --gallery "$g" cup
printf 'not an image' > "$tmp/broken.png"
expect_error "an image that cannot be read" "broken.png" \
  "$objrec" gallery add --gallery "$g" --name mug "$(images_of "$second" | head -1)" "$tmp/broken.png"
expect_error "a missing image" "nothing.png" "$objrec" gallery add --gallery "$g" --name mug "$tmp/nothing.png"
expect_error "an invalid object name" "invalid object name" \
  "$objrec" gallery add --gallery "$g" --name "a b" "$(images_of "$second" | head -1)"
expect_error "import over an existing file" "copy.db: already exists" \
  "$objrec" gallery import --gallery "$tmp/copy.db" "$tmp/export"
expect_error "import of a folder that is no export" "gallery.json" \
  "$objrec" gallery import --gallery "$tmp/x.db" "$views"
check "a failed import leaves no gallery" [ ! -e "$tmp/x.db" ]
expect_error "export into a folder that is not empty" "must be new or empty" \
  "$objrec" gallery export --gallery "$g" --out "$tmp/export"
check "bad input left the gallery unchanged" [ "$before" = "$("$objrec" gallery list --gallery "$g")" ]

echo "== kill test (at ${SECONDS} s)"
# Each `gallery add` adds 6 whole 640x480 synthetic scene images in one
# transaction (2.6 MB, more than SQLite's page cache, so pages reach the WAL
# before the commit). After a SIGKILL at a random moment the gallery must
# open and hold the revision and view count of before or after that add,
# never anything in between.
"$objrec" --seed 5 synth --out "$tmp/scene" --scenes 1 --objects 3 --views 0 >/dev/null 2>&1
color=$(ls -d "$tmp"/scene/scenes/*/)color.png
many=()
for i in $(seq 6); do many+=("$color"); done
n=${#many[@]}
k=$tmp/kill.db
"$objrec" gallery init --gallery "$k" >/dev/null
state() {  # "revision views" of gallery $1, as `gallery list` reports it.
  local out
  out=$("$objrec" gallery list --gallery "$1") || return 1
  sed -E '1!d; s/.*revision ([0-9]+), [0-9]+ objects, ([0-9]+) views/\1 \2/' <<<"$out"
}
# "revision views" read with Python's sqlite3 after PRAGMA integrity_check;
# fails when the check does.
checked_state() {
  python3 - "$1" <<'PY'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
if c.execute("pragma integrity_check").fetchone()[0] != "ok": sys.exit(1)
print(c.execute("select value from meta where key = 'revision'").fetchone()[0],
      c.execute("select count(*) from views").fetchone()[0])
PY
}
# A random moment in [WINDOW_MS / 3, WINDOW_MS], in seconds, for sleep.
RANDOM=11
moment() {
  local ms=$(($1 / 3 + RANDOM % ($1 - $1 / 3 + 1)))
  printf '%d.%03d' $((ms / 1000)) $((ms % 1000))
}
start=$(date +%s%N)
"$objrec" gallery add --gallery "$k" --name scene --whole_image "${many[@]}" >/dev/null
add_ms=$(( ($(date +%s%N) - start) / 1000000 ))
# Readers while a writer adds: each `gallery list` succeeds and sees the
# gallery before or after the add.
"$objrec" gallery add --gallery "$k" --name scene --whole_image "${many[@]}" >/dev/null &
pid=$!
for i in 1 2 3; do
  now=$(state "$k") || now="(failed)"
  [ "$now" = "1 $n" ] || [ "$now" = "2 $((2 * n))" ] ||
    { echo "FAIL: a reader during an add: '$now'"; failures=$((failures + 1)); }
done
wait "$pid" && echo "ok: 3 readers while a writer added" ||
  { echo "FAIL: the add with readers"; failures=$((failures + 1)); }
kills=0 unchanged=0 added=0 i=0
before=$(checked_state "$k")
# Until 20 adds were killed. The window starts at the duration of one add;
# it shrinks when an add ended before its kill and grows when killed, so
# that the moments cover the whole add, its commit and its end, whatever
# the machine's load.
window_ms=$add_ms
while [ "$kills" -lt 20 ] && [ "$i" -lt 40 ]; do
  i=$((i + 1))
  read -r rev count <<<"$before"
  "$objrec" gallery add --gallery "$k" --name scene --whole_image "${many[@]}" >/dev/null 2>&1 &
  pid=$!
  sleep "$(moment "$window_ms")"
  if kill -9 "$pid" 2>/dev/null; then
    kills=$((kills + 1)) window_ms=$((window_ms * 21 / 20))
  else
    window_ms=$((window_ms * 4 / 5))
  fi
  wait "$pid" 2>/dev/null
  # Every third time objrec is the first to open the gallery after the kill
  # (read-only, recovering the WAL), else Python (read-write).
  if [ $((i % 3)) -eq 1 ]; then
    if ! now=$(state "$k"); then
      echo "FAIL: kill $i: the gallery does not open"; failures=$((failures + 1)); break
    fi
  fi
  if ! checked=$(checked_state "$k"); then
    echo "FAIL: kill $i: integrity_check"; failures=$((failures + 1)); break
  fi
  before=$checked
  [ $((i % 3)) -eq 1 ] || now=$checked
  if [ "$now" != "$checked" ]; then
    echo "FAIL: kill $i: objrec says '$now', sqlite3 '$checked'"; failures=$((failures + 1))
  elif [ "$now" = "$rev $count" ]; then unchanged=$((unchanged + 1))
  elif [ "$now" = "$((rev + 1)) $((count + n))" ]; then added=$((added + 1))
  else echo "FAIL: kill $i: at '$now', neither '$rev $count' nor '$((rev + 1)) $((count + n))'"; failures=$((failures + 1)); fi
done
echo "ok: $i adds of $n views (the first took ${add_ms} ms), $kills killed: $unchanged left the gallery as before, $added complete"
[ "$kills" -ge 20 ] || { echo "FAIL: only $kills of $i adds were killed"; failures=$((failures + 1)); }
expect_ok "the gallery works after the kills" "added $n views" \
  "$objrec" gallery add --gallery "$k" --name scene --whole_image "${many[@]}"
# The same for import: afterwards there is no gallery or a complete one.
expected=$(state "$g")
start=$(date +%s%N)
"$objrec" gallery import --gallery "$tmp/imported.db" "$tmp/export" >/dev/null
import_ms=$(( ($(date +%s%N) - start) / 1000000 ))
complete=0 absent=0
for i in $(seq 1 6); do
  target=$tmp/import_$i.db
  "$objrec" gallery import --gallery "$target" "$tmp/export" >/dev/null 2>&1 &
  pid=$!
  sleep "$(moment $((import_ms + 20)))"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  if [ ! -e "$target" ]; then absent=$((absent + 1))
  elif [ "$(state "$target")" = "$expected" ] && [ "$(checked_state "$target")" = "$expected" ]; then
    complete=$((complete + 1))
  else echo "FAIL: import $i: a partial gallery: $(state "$target" 2>&1)"; failures=$((failures + 1)); fi
done
echo "ok: 6 killed imports (${import_ms} ms each): $absent left no gallery, $complete a complete one"
finish
