#!/usr/bin/env bash
# The defaults documented in schemas/study.schema.json are the simulator's defaults, and the
# schema rejects what it must (so validation can fail).
source "$(dirname "$0")/lib.sh"
expect 0 '' "$BIN/vr-simulate" --print-params
cp "$TMP/out" "$TMP/params.json"
"$PY" - "$SRC/schemas/study.schema.json" "$TMP/params.json" <<'PYEOF' || fail "schema defaults differ from the code's"
import json, sys
schema = json.load(open(sys.argv[1]))
params = json.load(open(sys.argv[2]))
sections = schema["properties"]["simulation"]["properties"]["parameters"]["properties"]
compared = 0
for name, section in sections.items():
    if section.get("type") != "object":
        continue
    assert set(section["properties"]) == set(params[name]), (name, set(section["properties"]) ^ set(params[name]))
    for key, prop in section["properties"].items():
        assert "default" in prop, (name, key, "has no documented default")
        assert prop["default"] == params[name][key], (name, key, prop["default"], params[name][key])
        compared += 1
print(f"{compared} documented defaults match", file=sys.stderr)
PYEOF
checks=$((checks + 1))
"$BIN/vr-simulate" --subjects 1 -o "$TMP/s" --quiet
"$PY" - "$TMP/s/study.json" "$TMP" <<'PYEOF'
import json, sys
doc = json.load(open(sys.argv[1]))
bad = dict(doc); bad["format_version"] = 2
json.dump(bad, open(sys.argv[2] + "/bad1.json", "w"))
bad = json.loads(json.dumps(doc)); bad["simulation"]["parameters"]["eda"]["rate"] = 3
json.dump(bad, open(sys.argv[2] + "/bad2.json", "w"))
bad = json.loads(json.dumps(doc)); del bad["participants"]
json.dump(bad, open(sys.argv[2] + "/bad3.json", "w"))
PYEOF
for n in 1 2 3; do
  expect 1 '' "$PY" "$SRC/tests/tools/validate_json.py" "$SRC/schemas/study.schema.json" "$TMP/bad$n.json"
done
done_testing
