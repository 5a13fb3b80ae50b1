#!/usr/bin/env bash
# path-follow end to end: a closed loop through its pipes (the drone flies each command,
# a person walks across), the same output again from the recorded stream, the budget's
# fallback, and bad input.
source "$(dirname "$0")/lib.sh"
cp "$SRC/sample_data/problems/crossing.json" "$TMP/walking.json"  # a person walks across
# A budget no replan here reaches: the loop's rows do not depend on the machine's speed.
"$PY" "$SRC/scripts/closed-loop" "$BIN" "$TMP/walking.json" "$TMP/loop" --period 0.3 --budget 30 ||
  fail "the closed loop failed"
checks=$((checks + 1))
cp "$TMP/loop/states.csv" "$TMP/states.csv"
cp "$TMP/loop/commands.csv" "$TMP/loop.csv"
"$PY" - "$TMP/loop.csv" <<'PYEOF' || fail "the closed loop's flight"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) > 20, len(rows)
assert int(rows[-1]["plan"]) > 10, rows[-1]["plan"]  # it replanned along the way
for r in rows:
    t = float(r["t_s"]) + 0.3  # the command is for the next period
    head = (0.0, -10.0 + 1.2 * t)
    d = math.hypot(float(r["x_m"]) - head[0], float(r["y_m"]) - head[1])
    assert d >= 3 * (1 - 1e-6), (t, d)
    assert math.hypot(float(r["vx_mps"]), float(r["vy_mps"])) <= 4 * (1 + 1e-6), r
    assert math.hypot(float(r["ax_mps2"]), float(r["ay_mps2"])) <= 2 * (1 + 1e-6), r
PYEOF
checks=$((checks + 1))
# The recorded stream, twice: byte-identical output, the closed loop's own.
expect 0 'path-follow: followed [0-9]+ states: [0-9]+ replans' "$BIN/path-follow" --problem "$TMP/walking.json" \
  "$TMP/states.csv" --period 0.3 --budget 30 --replans "$TMP/replans.csv" -o "$TMP/a.csv"
expect 0 '' "$BIN/path-follow" --problem "$TMP/walking.json" --period 0.3 --budget 30 --quiet -o "$TMP/b.csv" < "$TMP/states.csv"
check "two runs on the recorded stream are byte-identical" cmp "$TMP/a.csv" "$TMP/b.csv"
check "and the closed loop's" cmp "$TMP/a.csv" "$TMP/loop.csv"
check "each replan's solve time is reported" "$PY" -c "
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert rows and all(float(r['solve_time_ms']) > 0 for r in rows)" "$TMP/replans.csv"
# A budget too small to converge: every replan keeps the first plan, says so, and no
# command breaks a limit.
expect 0 'kept the previous plan' "$BIN/path-follow" --problem "$TMP/walking.json" "$TMP/states.csv" \
  --period 0.3 --budget 1e-6 -o "$TMP/starved.csv"
check "only the first plan" test "$(cut -d, -f2 "$TMP/starved.csv" | tail -n +2 | sort -u)" = 1
check "no command above the limits" "$PY" -c "
import csv, math, sys
for r in csv.DictReader(open(sys.argv[1])):
    assert math.hypot(float(r['vx_mps']), float(r['vy_mps'])) <= 4 * (1 + 1e-6)
    assert math.hypot(float(r['ax_mps2']), float(r['ay_mps2'])) <= 2 * (1 + 1e-6)" "$TMP/starved.csv"
# Broken streams, from the recorded one: a 1 h gap, every state 500 m off (the first one
# far from the problem's start), and the person standing at the drone for four rows. No
# command is farther from the reported state than a period at the acceleration limit
# allows (the commanded position within a_max T^2 / 2 of p + v T), none breaks a limit, none
# is NaN, and a warning says what happened.
"$PY" - "$TMP/states.csv" "$TMP" <<'PYEOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def write(name, rs):
    with open(f"{sys.argv[2]}/{name}.csv", "w") as out:
        w = csv.DictWriter(out, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rs)
gap = [dict(r) for r in rows]
for r in gap[12:]:
    r["t_s"] = "%.6f" % (float(r["t_s"]) + 3600)
write("gap", gap)
jump = [dict(r, x_m="%.6f" % (float(r["x_m"]) + 500)) for r in rows]
write("jump", jump)
person = [dict(r) for r in rows]
for r in person[10:14]:
    r["h1_x_m"], r["h1_y_m"] = r["x_m"], r["y_m"]
write("person", person)
PYEOF
reachable() {  # reachable STATES COMMANDS SLACK_M
  "$PY" - "$@" <<'PYEOF'
import csv, math, sys
period, v_max, a_max, slack = 0.3, 4.0, 2.0, float(sys.argv[3])
states, commands = list(csv.DictReader(open(sys.argv[1]))), list(csv.DictReader(open(sys.argv[2])))
assert len(states) == len(commands) > 20
for s, c in zip(states, commands):
    assert all(math.isfinite(float(v)) for v in c.values()), c
    off = math.hypot(float(c["x_m"]) - float(s["x_m"]) - float(s["vx_mps"]) * period,
                     float(c["y_m"]) - float(s["y_m"]) - float(s["vy_mps"]) * period)
    assert off <= 0.5 * a_max * period ** 2 + slack, (s["t_s"], off)
    assert math.hypot(float(c["vx_mps"]), float(c["vy_mps"])) <= v_max * (1 + 1e-6), c
    assert math.hypot(float(c["ax_mps2"]), float(c["ay_mps2"])) <= a_max * (1 + 1e-6), c
PYEOF
}
follow=("$BIN/path-follow" --problem "$TMP/walking.json" --period 0.3 --budget 30)
expect 0 "t = 3603.6 s: a gap of 3600.3 s in the stream \(more than 10 periods\): the old plan is dropped" \
  "${follow[@]}" "$TMP/gap.csv" -o "$TMP/gap-commands.csv"
check "after the gap: commands from where the drone is" reachable "$TMP/gap.csv" "$TMP/gap-commands.csv" 1e-5
expect 0 "t = 0 s: holding \(braking to a stop where the drone is\): the first state: the drone is 500 m from the plan" \
  "${follow[@]}" "$TMP/jump.csv" --replans "$TMP/jump-replans.csv" -o "$TMP/jump-commands.csv"
check "a hold is told once, not at every period" test "$(grep -c holding "$TMP/err")" = 1
check "500 m off: braking from the reported states" reachable "$TMP/jump.csv" "$TMP/jump-commands.csv" 1e-5
check "every replan of the hold is logged" test "$(grep -c holding "$TMP/jump-replans.csv")" -gt 30
expect 0 "t = 3 s: kept the previous plan: person 1 is 0 m from the drone, inside their 3 m clearance" \
  "${follow[@]}" "$TMP/person.csv" -o "$TMP/person-commands.csv"
check "no NaN reaches the optimiser" bash -c "! grep -q Invalid_Number '$TMP/err'"
# The plan kept for those rows was made at the last replan (2.7 s): the drone's recorded
# states, flown on later plans, are 2 cm from it.
check "the person at the drone: the plan in force" reachable "$TMP/person.csv" "$TMP/person-commands.csv" 0.05
# make closed-loop's comparison under the sample study's truth: the open-loop plan made
# for the person standing where they start passes inside their clearance; the replanning
# flight and the oracle's (planned knowing the walk) keep it, and the replanning flight's
# true arousal integral is below the open loop's.
"$PY" "$SRC/scripts/crossing-demo" "$BIN" "$TMP/walking.json" "$SRC/sample_data/study/truth-model.json" \
  "$TMP/demo" --budget 30 2>/dev/null || fail "crossing-demo failed"
"$PY" - "$TMP/demo/scores.csv" <<'PYEOF' || fail "the three flights' scores"
import csv, sys
rows = {r["path"]: r for r in csv.DictReader(open(sys.argv[1]))}
d = {p: float(r["min_distance_h1_m"]) for p, r in rows.items()}
assert d["open-loop"] < 3 * 0.95 and d["replanning"] >= 3 * (1 - 1e-3) and d["oracle"] >= 3 * (1 - 1e-6), d
a = {p: float(r["arousal_integral_h1"]) for p, r in rows.items()}
assert a["replanning"] < a["open-loop"], a  # the true arousal the replanner saves
PYEOF
checks=$((checks + 1))
# The person who turns to cross (sample_data/problems/corner.json, waypoints): the open
# loop passes inside the clearance of the walk itself; the replanning flight, told where
# the person is, and the oracle's keep it (distances in the .dat files are from the walk,
# not the planner's fitted track), and replanning lowers the true arousal integral.
"$PY" "$SRC/scripts/crossing-demo" "$BIN" "$SRC/sample_data/problems/corner.json" \
  "$SRC/sample_data/study/truth-model.json" "$TMP/corner" --budget 30 2>/dev/null || fail "crossing-demo on corner.json failed"
"$PY" - "$TMP/corner" <<'PYEOF' || fail "the corner's three flights"
import csv, os, sys
walk = {n: min(float(l.split()[3]) for l in open(os.path.join(sys.argv[1], n + ".dat")) if l[0] != "#")
        for n in ("replanning", "open-loop", "oracle")}
assert walk["open-loop"] < 3 * 0.95 and walk["replanning"] >= 3 * (1 - 1e-3) and walk["oracle"] >= 3, walk
rows = {r["path"]: float(r["arousal_integral_h1"]) for r in csv.DictReader(open(os.path.join(sys.argv[1], "scores.csv")))}
assert rows["replanning"] < rows["open-loop"] and rows["oracle"] < rows["open-loop"], rows
PYEOF
checks=$((checks + 1))
# The same person not told (--blind): every replan takes the rest of the problem's track
# from its own time on, and the flight keeps 3 m from the walk.
"$PY" "$SRC/scripts/closed-loop" "$BIN" "$SRC/sample_data/problems/corner.json" "$TMP/blind" --blind \
  --budget 30 2>/dev/null || fail "closed-loop --blind on corner.json failed"
"$PY" - "$TMP/blind" "$SRC/sample_data/problems/corner.json" "$SRC/scripts" <<'PYEOF' || fail "blind replans on the track"
import csv, json, os, sys
sys.path.insert(0, sys.argv[3])
import people
person = json.load(open(sys.argv[2]))["humans"][0]
rows = list(csv.DictReader(open(os.path.join(sys.argv[1], "flight.csv"))))
d = min(people.distance((float(r["x_m"]), float(r["y_m"]), float(r["z_m"])), person, float(r["t_s"]))
        for r in rows)
replans = list(csv.DictReader(open(os.path.join(sys.argv[1], "replans.csv"))))
assert d >= 3 and sum(r["adopted"] == "1" for r in replans) >= len(replans) - 2, (d, len(replans))
PYEOF
checks=$((checks + 1))
# Bad input.
cut -d, -f1-3 "$TMP/states.csv" > "$TMP/novel.csv"
expect 65 "novel.csv:1: missing column 'vx_mps'" "$BIN/path-follow" --problem "$TMP/walking.json" "$TMP/novel.csv"
{ head -3 "$TMP/states.csv"; sed -n 2p "$TMP/states.csv"; } > "$TMP/back.csv"
expect 65 'back.csv:4:1: t_s does not increase' "$BIN/path-follow" --problem "$TMP/walking.json" "$TMP/back.csv" -o "$TMP/back-out.csv"
check "no output left by a failure" test ! -e "$TMP/back-out.csv"
expect 64 'problem' "$BIN/path-follow" "$TMP/states.csv"
done_testing
