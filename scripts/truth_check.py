#!/usr/bin/python3
"""truth_check.py STUDY FEATURES PREDICTIONS HMM_NAME LS_NAME [OTHER_NAME...]

Compares arousal-eval's predictions with a simulated study's hidden truth and prints JSON:
- attention_agreement: share of samples whose Viterbi state (attentive_<HMM_NAME>) equals
  the simulator's attentive flag at that time;
- rmse_<name>: RMSE of each model's f_beta against the true arousal response over the
  truly attentive samples, both in the units of y (arousal_true divided by the subject's
  normalisation, read from FEATURES/<subject>.csv's '# y = phasic / S' line).
"""
import csv
import json
import math
import re
import sys


def truth_table(path):
    rows = list(csv.DictReader(open(path)))
    t = [float(r["t_s"]) for r in rows]
    return t, [int(r["attentive"]) for r in rows], [float(r["arousal_true"]) for r in rows]


def scale_of(path):
    with open(path) as f:
        m = re.match(r"# y = phasic / ([0-9.eE+-]+)", f.readline())
    if not m:
        raise SystemExit(f"{path}: no normalisation line")
    return float(m.group(1))


def compare(study, features, predictions, hmm, ls, *others):
    """The measures above as a dict; predictions: a CSV path."""
    rows = list(csv.DictReader(open(predictions)))
    cache = {}
    agree = total = 0
    sq = {name: 0.0 for name in (hmm, ls) + others}
    n_att = 0
    for r in rows:
        s = r["subject"]
        if s not in cache:
            cache[s] = truth_table(f"{study}/{s}/truth.csv") + (scale_of(f"{features}/{s}.csv"),)
        t, att, arousal, scale = cache[s]
        ts = float(r["t_s"])
        rate = 1.0 / (t[1] - t[0])
        i = min(len(t) - 1, max(0, round(ts * rate)))  # nearest truth sample
        total += 1
        agree += int(r[f"attentive_{hmm}"]) == att[i]
        if att[i]:
            # arousal_true between the two truth samples around ts, in y units
            j = min(len(t) - 2, int(ts * rate))
            a = (ts - t[j]) * rate
            target = ((1 - a) * arousal[j] + a * arousal[j + 1]) / scale
            n_att += 1
            for name in sq:
                sq[name] += (float(r[f"yhat_{name}"]) - target) ** 2
    out = {"samples": total, "attention_agreement": agree / total, "attentive_samples": n_att}
    out.update({f"rmse_{name}": math.sqrt(sq[name] / n_att) for name in sq})
    return out


def main(study, features, predictions, hmm, ls, *others):
    print(json.dumps(compare(study, features, predictions, hmm, ls, *others)))


if __name__ == "__main__":
    if len(sys.argv) < 6:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
