#!/usr/bin/env python3
"""Every tool against its inputs with one number replaced by an extreme value.

For each input of a tool (CSV or JSON) and each numeric column or member, one value is
replaced by 1e308, -1e308 and 1e-308 (and, in JSON, by 1e400, which overflows a double).
The tool must end within a time limit with exit 0 or 65 (path-plan: also 1, "no path"),
never 70 or a signal; after a failure no output may exist; and its outputs must hold no NaN or infinity that the run on the
unchanged inputs does not have. (A JSON null is not counted: the writers refuse NaN, so a
null is always a member that does not apply.)

usage: extreme_values.py BIN WORKDIR CASE...   (cases: see CASES below)
"""
import concurrent.futures
import csv
import io
import json
import math
import os
import re
import subprocess
import sys

EXTREMES = ["1e308", "-1e308", "1e-308"]
JSON_ONLY = ["1e400"]
TIME_LIMIT_S = 20  # a hang is what this catches; a loaded machine must not look like one


def numeric_cells(path):
    """(row, column) of one numeric cell per column of a CSV file: the middle data row."""
    lines = open(path).read().splitlines()
    data = [i for i, line in enumerate(lines) if line and not line.startswith("#")]
    header, rows = data[0], data[1:]
    middle = rows[len(rows) // 2]
    fields = next(csv.reader([lines[middle]]))
    return [(middle, c) for c, f in enumerate(fields) if re.fullmatch(r"[-+0-9.eE]+", f)]


def replace_cell(path, cell, value, out):
    lines = open(path).read().splitlines()
    row, column = cell
    fields = next(csv.reader([lines[row]]))
    fields[column] = value
    lines[row] = ",".join(fields)
    open(out, "w").write("\n".join(lines) + "\n")


def numeric_members(document, pointer=""):
    """JSON pointers of the numbers (not booleans); of arrays only the first and last."""
    if isinstance(document, dict):
        for key, value in document.items():
            yield from numeric_members(value, pointer + "/" + key)
    elif isinstance(document, list):
        picks = sorted({0, len(document) - 1}) if document else []
        for i in picks:
            yield from numeric_members(document[i], pointer + "/" + str(i))
    elif isinstance(document, (int, float)) and not isinstance(document, bool):
        yield pointer


def replace_member(path, pointer, value, out):
    marker = "__EXTREME__"
    document = json.load(open(path))
    parts = pointer.split("/")[1:]
    target = document
    for part in parts[:-1]:
        target = target[int(part)] if isinstance(target, list) else target[part]
    last = parts[-1]
    if isinstance(target, list):
        target[int(last)] = marker
    else:
        target[last] = marker
    open(out, "w").write(json.dumps(document).replace('"' + marker + '"', value))


def non_finite(path):
    """The non-finite numbers of an output (CSV cells or JSON numbers; a folder's files)."""
    if os.path.isdir(path):
        return [f"{name}: {f}" for name in sorted(os.listdir(path))
                for f in non_finite(os.path.join(path, name))]
    text = open(path).read()
    if path.endswith(".json"):
        found = []

        def walk(value, pointer):
            if isinstance(value, dict):
                for k, v in value.items():
                    walk(v, pointer + "/" + k)
            elif isinstance(value, list):
                for i, v in enumerate(value):
                    walk(v, pointer + "/" + str(i))
            elif isinstance(value, float) and not math.isfinite(value):
                found.append(pointer + " = " + repr(value))

        walk(json.loads(text), "")
        return found
    found = []
    for line in text.splitlines():
        if line.startswith("#"):
            continue
        for field in next(csv.reader(io.StringIO(line)), []):
            if field.strip().lower() in ("nan", "-nan", "inf", "-inf", "infinity", "-infinity"):
                found.append(field)
    return found


class Case:
    """A tool command with named inputs; outputs are files the command writes."""

    def __init__(self, name, command, inputs, outputs, allowed=(0, 65)):
        self.name, self.command, self.inputs, self.outputs = name, command, inputs, outputs
        self.allowed = allowed

    def run(self, bin_dir, work, replaced):
        """Runs with `replaced` = {input name: path} in a new folder `work`; returns the exit
        code, stderr and the non-finite numbers of each output."""
        os.makedirs(work, exist_ok=True)
        paths = dict(self.inputs)
        paths.update(replaced)
        outputs = {o: os.path.join(work, o) for o in self.outputs}
        keys = {o.replace(".", "_"): path for o, path in outputs.items()}
        argv = [a.format(bin=bin_dir, **paths, **keys) for a in self.command]
        try:
            done = subprocess.run(argv, capture_output=True, text=True, timeout=TIME_LIMIT_S)
        except subprocess.TimeoutExpired:
            return None, "timed out", {}
        written = {o: non_finite(p) for o, p in outputs.items() if os.path.exists(p)}
        return done.returncode, done.stderr, written


def variants(case, work):
    """(description, {input: replaced path}) for every extreme value of every input."""
    count = 0
    for name, path in case.inputs.items():
        is_json = path.endswith(".json")
        spots = list(numeric_members(json.load(open(path)))) if is_json else numeric_cells(path)
        for spot in spots:
            for value in EXTREMES + (JSON_ONLY if is_json else []):
                count += 1
                tag = f"{count:04d}_" + re.sub(r"[^A-Za-z0-9]+", "_", f"{name}_{spot}")
                out = os.path.join(work, "inputs", tag + os.path.splitext(path)[1])
                os.makedirs(os.path.dirname(out), exist_ok=True)
                (replace_member if is_json else replace_cell)(path, spot, value, out)
                yield f"{name} {spot} = {value}", {name: out}, tag


def check_case(case, bin_dir, work):
    code, err, baseline = case.run(bin_dir, os.path.join(work, "baseline"), {})
    if code != 0:
        return [f"{case.name}: the unchanged inputs fail with {code}: {err.strip()}"], 0
    problems, runs = [], 0
    jobs = list(variants(case, os.path.join(work, case.name)))

    def one(job):
        what, replaced, tag = job
        code, err, written = case.run(bin_dir, os.path.join(work, case.name, "runs", tag), replaced)
        bad = []
        if code not in case.allowed:
            bad.append(f"{case.name}: {what}: exit {code}: {err.strip()[-300:]}")
        elif code != 0 and written:
            bad.append(f"{case.name}: {what}: exit {code} left {sorted(written)}")
        for output, found in written.items():
            new = [f for f in found if f not in baseline.get(output, [])]
            if new:
                bad.append(f"{case.name}: {what}: {output} holds {new[:3]}")
        return bad

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for bad in pool.map(one, jobs):
            problems += bad
            runs += 1
    return problems, runs


def main(bin_dir, work, cases):
    sample = os.path.join(work, "study")
    subprocess.run([f"{bin_dir}/vr-simulate", "--subjects", "1", "--seed", "3", "--quiet",
                    "-o", sample], check=True)
    p01 = os.path.join(sample, "P01")
    samples = os.path.join(work, "samples.csv")
    subprocess.run([f"{bin_dir}/feature-extract", p01, "--phasic", f"{p01}/truth.csv",
                    "--phasic-column", "driver_true", "--rate", "2", "--quiet", "-o", samples],
                   check=True)
    model = os.path.join(work, "model.json")
    subprocess.run([f"{bin_dir}/hmm-fit", samples, "--degree", "1", "-K", "1", "--quiet",
                    "-o", model], check=True)
    problem = os.path.join(work, "problem.json")
    json.dump({"format": "saferoute-path-problem", "format_version": 1, "dimension": 2,
               "altitude_m": 1.6,
               "start": {"position_m": [3, 40], "velocity_mps": [0, -5]},
               "goal": {"position_m": [3, -40], "velocity_mps": [0, -5]},
               "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 1.5},
               "humans": [{"head_position_m": [0, 0, 1.2], "clearance_m": 2}],
               "obstacles": [{"shape": "circle", "center_m": [8, 12], "radius_m": 1.5}],
               "penalty": {"gamma": 10, "threshold": 1.5},
               "polynomial": {"degree": 6, "quadrature_nodes": 30}}, open(problem, "w"))
    initial = os.path.join(work, "initial.json")
    subprocess.run([f"{bin_dir}/path-plan", "--problem", problem, "--model", model, "--starts",
                    "1", "--quiet", "-o", initial], check=True)
    # A stream of drone states for path-follow: the initial path's samples (extra columns
    # are ignored), one replan per second.
    states = os.path.join(work, "states.csv")
    subprocess.run([f"{bin_dir}/path-plan", "--problem", problem, "--model", model, "--starts",
                    "1", "--quiet", "-o", os.devnull, "--samples", "12", "--samples-out", states],
                   check=True)
    params = os.path.join(work, "params.json")
    subprocess.run([f"{bin_dir}/vr-simulate", "--print-params"], check=True,
                   stdout=open(params, "w"))
    all_cases = {
        "eda-preprocess": Case("eda-preprocess",
                               ["{bin}/eda-preprocess", "{eda}", "-q", "-o", "{out_csv}",
                                "--report", "{report_json}", "--events", "{events}",
                                "--measures", "{measures_csv}"],
                               {"eda": f"{p01}/eda.csv", "events": f"{p01}/events.csv"},
                               ["out.csv", "report.json", "measures.csv"]),
        "feature-extract": Case("feature-extract",
                                ["{bin}/feature-extract", p01, "--robot", "{robot}", "--events",
                                 "{events}", "--study", "{study}", "--phasic", "{phasic}",
                                 "--phasic-column", "driver_true", "--rate", "2", "-q", "-o",
                                 "{samples_csv}"],
                                {"robot": f"{p01}/robot.csv", "events": f"{p01}/events.csv",
                                 "study": f"{sample}/study.json", "phasic": f"{p01}/truth.csv"},
                                ["samples.csv"]),
        "hmm-fit": Case("hmm-fit",
                        ["{bin}/hmm-fit", "{samples}", "--degree", "2", "-K", "2", "--max-iter",
                         "30", "-q", "-o", "{model_json}", "--posteriors", "{post_csv}"],
                        {"samples": samples}, ["model.json", "post.csv"]),
        "arousal-eval": Case("arousal-eval",
                             ["{bin}/arousal-eval", "--model", "{model}", "{samples}", "-q",
                              "-o", "{table_csv}", "--predictions", "{pred_csv}"],
                             {"model": model, "samples": samples}, ["table.csv", "pred.csv"]),
        "path-plan": Case("path-plan",
                          ["{bin}/path-plan", "--problem", "{problem}", "--model", "{model}",
                           "--initial", "{initial}", "--starts", "1", "-q", "-o", "{path_json}",
                           "--samples", "50", "--samples-out", "{samples_csv}"],
                          {"problem": problem, "model": model, "initial": initial},
                          ["path.json", "samples.csv"],
                          allowed=(0, 1, 65)),
        "arousal-track": Case("arousal-track",
                              ["{bin}/arousal-track", "--model", "{model}", "{samples}", "-q",
                               "-o", "{track_csv}"],
                              {"model": model, "samples": samples}, ["track.csv"]),
        "eda-track": Case("eda-track",
                          ["{bin}/eda-track", "{eda}", "--tau1", "0.75", "--tau2", "2", "-q", "-o",
                           "{live_csv}"],
                          {"eda": f"{p01}/eda.csv"}, ["live.csv"]),
        "arousal-track --phasic": Case("arousal-track --phasic",
                                       ["{bin}/arousal-track", "--model", "{model}", "{samples}",
                                        "--phasic", "{phasic}", "--phasic-column", "driver_true",
                                        "--y-scale", "1", "--y-window", "0.5", "-q", "-o",
                                        "{track_csv}"],
                                       {"model": model, "samples": samples,
                                        "phasic": f"{p01}/truth.csv"}, ["track.csv"]),
        "path-follow": Case("path-follow",
                            ["{bin}/path-follow", "--problem", "{problem}", "--model", "{model}",
                             "{states}", "--period", "1", "-q", "-o", "{commands_csv}"],
                            {"problem": problem, "model": model, "states": states},
                            ["commands.csv"]),
        "path-eval": Case("path-eval",
                          ["{bin}/path-eval", "{path}", "--model", "{model}", "--model",
                           "{truth}", "--problem", "{problem}", "-q", "-o", "{scores_csv}"],
                          {"path": initial, "model": model,
                           "truth": f"{sample}/truth-model.json", "problem": problem},
                          ["scores.csv"]),
        "vr-simulate": Case("vr-simulate",
                            ["{bin}/vr-simulate", "--params", "{params}", "--subjects", "1",
                             "--rate", "4", "--robot-rate", "5", "-q", "--force", "-o",
                             "{study}"],
                            {"params": params}, ["study"]),
    }
    problems = []
    for name in cases:
        found, runs = check_case(all_cases[name], bin_dir, os.path.join(work, name))
        print(f"{name}: {runs} runs, {len(found)} problems")
        problems += found
    for p in problems:
        print("FAIL:", p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2], sys.argv[3:]))
