#!/usr/bin/env bash
# On-line learning end to end: objrec learn (--name, --names, --labels,
# --interactive from a pipe), objrec train (full, incremental, up to date),
# objrec recognize --gallery with stored models, stale models, bad input that
# leaves the gallery unchanged, a reader recognizing while a writer learns,
# SIGKILL of learn and train at random moments, and a grey gallery's
# default set (grey NBNN too, kept by name).
objrec=$1 tmp=$2
source "$(dirname "$0")/lib.sh"
rm -rf "$tmp" && mkdir -p "$tmp"
check() {  # check DESCRIPTION COMMAND...: the command must succeed.
  local what=$1; shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
# Fast recognizers keep the many trainings of this test short; the default
# set is exercised by the recognize test and the demo.
fast=(--recognizer hs_histogram --recognizer silhouette --recognizer shape)

"$objrec" --log-level warn synth --out "$tmp/s" --scenes 3 --objects 3 --views 2 --seed 5 >/dev/null
mapfile -t labels < <(ls "$tmp/s/view_frames" | grep __0 | sed 's/__0$//')
scene=$tmp/s/scenes/scene_000
g=$tmp/g.db

expect_error "learn into a missing gallery" "g.db" \
  "$objrec" learn --gallery "$g" --name x "$tmp/s/view_frames/${labels[0]}__0"
check "the missing gallery was not created" [ ! -e "$g" ]
expect_error "recognize with a missing gallery" "g.db" "$objrec" recognize --gallery "$g" "$scene"
check "recognize did not create it" [ ! -e "$g" ]
"$objrec" gallery init --gallery "$g" >/dev/null

# Teach each object from one of its single-object frames, naming only.
expect_ok "learn the first object (no training with one object)" "not training yet" \
  "$objrec" --log-level warn learn --gallery "$g" --name "${labels[0]}" "$tmp/s/view_frames/${labels[0]}__0"
expect_ok "a second object, stored only" "stored 1 views; gallery revision 2" \
  "$objrec" --log-level warn learn --gallery "$g" --no-train --name "${labels[1]}" "$tmp/s/view_frames/${labels[1]}__0"
expect_ok "train" "full training of hs_histogram, silhouette, shape" \
  "$objrec" --log-level warn train --gallery "$g" "${fast[@]}"
expect_ok "train again: up to date" "up to date" "$objrec" --log-level warn train --gallery "$g" "${fast[@]}"
expect_ok "learn a third object: incremental, same recognizers" "incremental training on 3 views of 3 objects" \
  "$objrec" --log-level warn learn --gallery "$g" --name "${labels[2]}" "$tmp/s/view_frames/${labels[2]}__0"
for l in "${labels[@]}"; do
  "$objrec" --log-level warn learn --gallery "$g" --no-train --name "$l" "$tmp/s/view_frames/${l}__1" >/dev/null
done

# Stale models are refused with the command to run.
expect_error "stale models" "stale .*run: objrec train --gallery" "$objrec" recognize --gallery "$g" "$scene"
expect_ok "retrain with the stored options" "incremental training of hs_histogram, silhouette, shape" \
  "$objrec" --log-level warn train --gallery "$g"
expect_ok "unknown negatives are another training" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --unknown-negatives 2
expect_ok "and are kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_error "a negative count" "unknown-negatives" "$objrec" train --gallery "$g" --unknown-negatives -1
expect_ok "failure copies are another training" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --failure-copies 2
expect_ok "and are kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_error "too many failure copies" "failure-copies" "$objrec" train --gallery "$g" --failure-copies 9
expect_ok "another failure kind is another training" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --failure-rank 0 --failure-probability 0.3
expect_ok "and is kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_error "failure rank 1" "failure_rank must be 0" "$objrec" train --gallery "$g" --failure-rank 1
expect_ok "another shortlist depth is another training" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --shortlist 3
expect_ok "and is kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_ok "another depth under every recognizer is another training" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --shortlist-each 2
expect_ok "and is kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_error "a shortlist of no object" "shortlist and shortlist_each are both 0" \
  "$objrec" train --gallery "$g" --shortlist 0 --shortlist-each 0
expect_ok "objects held out as unknowns are another training too" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --unknown-objects 0.5
expect_error "held-out objects need a shared fusion" "only a fusion shared by all objects" \
  "$objrec" train --gallery "$g" --features rank
expect_ok "turned views are another training too" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --turned-views 0.8,0.6
expect_ok "and are kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_error "a turned-view factor out of range" "turned views: expected" "$objrec" train --gallery "$g" --turned-views 1.5
expect_ok "a classifier's own parameters are another training too" "full because the stored models were trained with other options" \
  "$objrec" --log-level warn train --gallery "$g" --classifier svm:cost=0.5
expect_ok "and are kept as the stored option" "up to date" "$objrec" --log-level warn train --gallery "$g"
expect_error "a classifier key of another type" "classifier svm: unknown option 'max_depth'" \
  "$objrec" train --gallery "$g" --classifier svm:max_depth=3

echo "== a fusion lent by a gallery of two views per object to one of one view"
expect_ok "save the gallery's fusion" "wrote the fusion model" \
  "$objrec" --log-level warn train --gallery "$g" --save-fusion "$tmp/lent.fusion"
one=$tmp/one.db
"$objrec" gallery init --gallery "$one" >/dev/null
for l in "${labels[@]}"; do
  "$objrec" --log-level warn learn --gallery "$one" --no-train --name "$l" "$tmp/s/view_frames/${l}__0" >/dev/null
done
expect_ok "train with the lent fusion" "full training of hs_histogram, silhouette, shape and the given fusion on 3 views" \
  "$objrec" --log-level warn train --gallery "$one" "${fast[@]}" --turned-views 0.8,0.6 --fusion-model "$tmp/lent.fusion"
expect_ok "a later training keeps it" "up to date" \
  "$objrec" --log-level warn train --gallery "$one" --save-fusion "$tmp/kept.fusion"
check "the stored fusion is the lent one" cmp -s "$tmp/lent.fusion" "$tmp/kept.fusion"
expect_ok "recognize with the lent fusion" "candidates" \
  "$objrec" --log-level warn recognize --gallery "$one" "$scene"
expect_error "a fusion of other recognizers" "the given fusion model fuses hs_histogram, silhouette, shape; these views train hs_histogram$" \
  "$objrec" --log-level warn train --gallery "$one" --recognizer hs_histogram --fusion-model "$tmp/lent.fusion"
head -c 100 "$tmp/lent.fusion" >"$tmp/cut.fusion"
expect_error "a truncated fusion file" "fusion model: truncated blob" \
  "$objrec" train --gallery "$one" --fusion-model "$tmp/cut.fusion"
expect_error "--fusion-model with --own-fusion" "excludes" \
  "$objrec" train --gallery "$one" --fusion-model "$tmp/lent.fusion" --own-fusion
"$objrec" --log-level warn train --gallery "$one" --save-fusion "$tmp/after.fusion" >/dev/null
check "refused trainings left the lent fusion stored" cmp -s "$tmp/lent.fusion" "$tmp/after.fusion"
expect_ok "--own-fusion learns the gallery's own again" "full training of hs_histogram, silhouette, shape and the fusion on" \
  "$objrec" --log-level warn train --gallery "$one" --own-fusion
expect_ok "a rank-feature fusion" "wrote the fusion model" \
  "$objrec" --log-level warn train --gallery "$one" --features rank --save-fusion "$tmp/rank.fusion"
expect_error "a fusion tied to its objects" "is tied to the objects it was trained on" \
  "$objrec" --log-level warn train --gallery "$one" --fusion-model "$tmp/rank.fusion"
expect_error "--fusion-model with an option of how to learn one" "excludes" \
  "$objrec" train --gallery "$one" --fusion-model "$tmp/lent.fusion" --classifier svm
expect_ok "the lent fusion again" "and the given fusion" \
  "$objrec" --log-level warn train --gallery "$one" --fusion-model "$tmp/lent.fusion"
expect_ok "an option of how to learn a fusion learns one" "full training of hs_histogram, silhouette, shape and the fusion on" \
  "$objrec" --log-level warn train --gallery "$one" --classifier svm:cost=0.5

expect_ok "recognize a scene with the stored models" "3 candidates" \
  "$objrec" --log-level warn recognize --gallery "$g" --json "$tmp/r.json" "$scene"
python3 - "$tmp/r.json" "${labels[@]}" <<'PY' && echo "ok: every object named once" || { echo "FAIL: scene answers"; failures=$((failures + 1)); }
import json, sys
[r] = json.load(open(sys.argv[1]))["results"]
assert {c["label"] for c in r["candidates"]} == set(sys.argv[2:]), r["candidates"]
PY
# The same stored models give the same answers again.
"$objrec" --log-level warn recognize --gallery "$g" --json "$tmp/r2.json" "$scene" >/dev/null
check "stored models answer the same twice" cmp -s <(grep -v '"time_ms"\|"read"\|"segment"\|"recognize"' "$tmp/r.json") \
  <(grep -v '"time_ms"\|"read"\|"segment"\|"recognize"' "$tmp/r2.json")

# A scene's candidates named from a labels file and from a pipe.
scene2=$tmp/s/scenes/scene_001
printf 'input,candidate,name\nscene_001,0,%s\n' "${labels[0]}" > "$tmp/labels.csv"
expect_ok "learn from a labels file" "stored 1 views" \
  "$objrec" --log-level warn learn --gallery "$g" --no-train --labels "$tmp/labels.csv" "$scene2"
out=$(printf 'x_first\n=\n\n' | "$objrec" --log-level warn learn --gallery "$g" --no-train --interactive \
  --annotate "$tmp/ann" "$tmp/s/scenes/scene_002" 2>"$tmp/ask.txt")
if grep -q "stored 2 views" <<<"$out" && grep -q "0 = x_first, 1 = x_first" <<<"$out" \
  && [ "$(grep -o "name?" "$tmp/ask.txt" | wc -l)" -eq 3 ] && [ -s "$tmp/ann/scene_002_candidates.png" ]; then
  echo "ok: interactive naming from a pipe (= repeats, Enter skips)"
else echo "FAIL: interactive: $out / $(cat "$tmp/ask.txt")"; failures=$((failures + 1)); fi

# Bad input: each a one-line error, the gallery unchanged.
before=$("$objrec" gallery list --gallery "$g")
expect_error "invalid name" "invalid object name" "$objrec" learn --gallery "$g" --name "bad name" "$scene"
expect_error "two naming ways" "exactly one of" "$objrec" learn --gallery "$g" --name a --interactive "$scene"
printf 'not an image' > "$tmp/broken.png"
expect_error "unreadable image" "broken.png" "$objrec" learn --gallery "$g" --name a "$tmp/broken.png"
expect_error "too many names" "3 names for" "$objrec" learn --gallery "$g" --names a,b,c "$tmp/s/view_frames/${labels[0]}__0"
printf 'just text\n' > "$tmp/not_a_gallery.db"
cp "$tmp/not_a_gallery.db" "$tmp/not_a_gallery.orig"
expect_error "not a gallery" "not_a_gallery.db" "$objrec" learn --gallery "$tmp/not_a_gallery.db" --name a "$scene"
expect_error "recognize: not a gallery" "not_a_gallery.db" "$objrec" recognize --gallery "$tmp/not_a_gallery.db" "$scene"
check "the file that is not a gallery is unchanged" cmp -s "$tmp/not_a_gallery.db" "$tmp/not_a_gallery.orig"
check "bad input left the gallery unchanged" [ "$before" = "$("$objrec" gallery list --gallery "$g")" ]

expect_ok "train after the pipe and file" "training" "$objrec" --log-level warn train --gallery "$g"

echo "== a reader recognizing while a writer learns and trains (at ${SECONDS} s)"
r=$tmp/reader.db
"$objrec" gallery init --gallery "$r" >/dev/null
"$objrec" --log-level warn learn --gallery "$r" --no-train --name "${labels[0]}" "$tmp/s/view_frames/${labels[0]}__0" >/dev/null
"$objrec" --log-level warn learn --gallery "$r" --no-train --name "${labels[1]}" "$tmp/s/view_frames/${labels[1]}__0" >/dev/null
"$objrec" --log-level warn train --gallery "$r" "${fast[@]}" >/dev/null
(for k in 1 2 3; do
  "$objrec" --log-level warn learn --gallery "$r" --names "${labels[0]},${labels[1]}" "$scene" >/dev/null 2>&1 || echo "writer failed" >&2
done) 2>"$tmp/writer.err" &
writer=$!
ok=0 stale=0 bad=0
while kill -0 "$writer" 2>/dev/null || [ $((ok + stale + bad)) -lt 3 ]; do
  if err=$("$objrec" --log-level warn recognize --gallery "$r" "$scene" 2>&1 >/dev/null); then ok=$((ok + 1))
  elif grep -q "stale" <<<"$err"; then stale=$((stale + 1))
  else bad=$((bad + 1)); echo "reader: $err"; fi
  [ $((ok + stale + bad)) -lt 60 ] || break
done
wait "$writer"
if [ "$bad" -eq 0 ] && [ "$ok" -ge 1 ] && [ ! -s "$tmp/writer.err" ]; then
  echo "ok: reader: $ok answers, $stale stale refusals, no other error; the writer never failed"
else echo "FAIL: reader: $ok ok, $stale stale, $bad bad; writer: $(cat "$tmp/writer.err")"; failures=$((failures + 1)); fi

echo "== SIGKILL of learn and train (at ${SECONDS} s)"
k=$tmp/kill.db
cp "$r" "$k"
# "revision views models_revision", after PRAGMA integrity_check.
checked_state() {
  python3 - "$1" <<'PY'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
if c.execute("pragma integrity_check").fetchone()[0] != "ok": sys.exit(1)
meta = dict(c.execute("select key, value from meta"))
print(meta["revision"], c.execute("select count(*) from views").fetchone()[0], meta.get("models_revision", -1))
PY
}
start=$(date +%s%N)
"$objrec" --log-level warn learn --gallery "$k" --names "${labels[0]},${labels[1]}" "$scene" >/dev/null
run_ms=$(( ($(date +%s%N) - start) / 1000000 ))
read -r -a wait_s <<<"$(python3 -c "import random; random.seed(3); print(*(round(random.uniform(0.05, $run_ms / 1000), 3) for _ in range(24)))")"
kills=0 i=0 states=0
while [ "$i" -lt 24 ]; do
  read -r rev views models <<<"$(checked_state "$k")"
  if [ $((i % 2)) -eq 0 ]; then
    "$objrec" --log-level warn learn --gallery "$k" --names "${labels[0]},${labels[1]}" "$scene" >/dev/null 2>&1 &
  else
    "$objrec" --log-level warn train --full --gallery "$k" >/dev/null 2>&1 &
  fi
  pid=$!
  sleep "${wait_s[$i]}"
  kill -9 "$pid" 2>/dev/null && kills=$((kills + 1))
  wait "$pid" 2>/dev/null
  i=$((i + 1))
  if ! now=$(checked_state "$k"); then echo "FAIL: kill $i: integrity"; failures=$((failures + 1)); break; fi
  read -r rev2 views2 models2 <<<"$now"
  # learn: views and revision as before or one add of 2 views later, models
  # as before or trained on the new revision; train: only the models move.
  if [ "$rev2 $views2" = "$rev $views" ] || [ "$rev2 $views2" = "$((rev + 1)) $((views + 2))" ]; then
    if [ "$models2" = "$models" ] || [ "$models2" = "$rev2" ]; then states=$((states + 1)); continue; fi
  fi
  echo "FAIL: kill $i: from '$rev $views $models' to '$now'"; failures=$((failures + 1))
done
echo "ok: $i runs (learn ${run_ms} ms), $kills killed, $states consistent states"
"$objrec" --log-level warn train --gallery "$k" >/dev/null
expect_ok "the killed gallery still recognizes" "3 candidates" "$objrec" --log-level warn recognize --gallery "$k" "$scene"

# A gallery of grey views: its first training without --recognizer adds grey
# NBNN to the default set, stores the specs, and keeps them when a colour
# view comes.
mkdir -p "$tmp/grey"
python3 - "$tmp/grey" "$(dirname "$0")" <<'PY'
import sys
sys.path.insert(0, sys.argv[2])
from pngfile import png_bytes
def png(path, f, colour=False, w=96, h=96):
    rows = b"".join(b"\x00" + bytes(v for x in range(w) for v in f(x, y)) for y in range(h))
    open(path, "wb").write(png_bytes(w, h, rows, colour_type=2 if colour else 0))
d = sys.argv[1]
for v in range(2):
    png(f"{d}/a{v}.png", lambda x, y: [120 + (x // 6 + y // 6 + v) % 2 * 100 if 20 < x < 76 and 20 < y < 76 else 0])
    png(f"{d}/b{v}.png", lambda x, y: [90 + (x * x + y * y + 50 * v) // 300 % 3 * 60 if (x - 48) ** 2 + (y - 48) ** 2 < 900 else 0])
png(f"{d}/c0.png", lambda x, y: [200, 40, 40] if 20 < x < 76 and 30 < y < 66 else [0, 0, 0], colour=True)
PY
gg=$tmp/grey.db
"$objrec" gallery init --gallery "$gg" >/dev/null
"$objrec" gallery add --gallery "$gg" --name boxy "$tmp/grey/a0.png" "$tmp/grey/a1.png" >/dev/null
"$objrec" gallery add --gallery "$gg" --name round "$tmp/grey/b0.png" "$tmp/grey/b1.png" >/dev/null
expect_ok "a grey gallery's first training adds grey NBNN" "silhouette, correlogram:h_bins=1,s_bins=1,v_bins=16,bands=3, bow:descriptor=gray,size_reference=moments,classifier=nbnn" \
  "$objrec" --log-level warn train --gallery "$gg"
expect_ok "then it is up to date" "up to date" "$objrec" --log-level warn train --gallery "$gg"
"$objrec" gallery add --gallery "$gg" --name red "$tmp/grey/c0.png" >/dev/null
expect_ok "a colour view later: the stored set, incrementally" "incremental training of .*classifier=nbnn.* on 5 views of 3 objects" \
  "$objrec" --log-level warn train --gallery "$gg"
expect_ok "a full training keeps it too" "classifier=nbnn" "$objrec" --log-level warn train --gallery "$gg" --full
finish
