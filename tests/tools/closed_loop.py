#!/usr/bin/python3
"""closed_loop.py PATH_FOLLOW PROBLEM STATES_OUT COMMANDS_OUT [ARGS...]: path-follow in a loop.

The drone flies each command exactly: the state path-follow commands for t + period is the
state it reports at t + period, row by row through the pipes (one row out, one row back),
until it is at the goal and at rest. The person walks as the problem says (no columns of
theirs). Writes the rows sent (STATES_OUT) and the rows received (COMMANDS_OUT).
"""
import subprocess
import sys


def main():
    tool, problem, states_out, commands_out = sys.argv[1:5]
    proc = subprocess.Popen([tool, "--problem", problem, "--quiet", *sys.argv[5:]],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
    sent = ["t_s,x_m,y_m,vx_mps,vy_mps"]
    proc.stdin.write(sent[0] + "\n")
    proc.stdin.flush()
    received = [proc.stdout.readline().rstrip("\n")]  # after the input's header
    header = received[0].split(",")
    t, state = 0.0, (-20.0, 0.0, 0.0, 0.0)
    for _ in range(400):
        row = f"{t:.6f},{state[0]:.6f},{state[1]:.6f},{state[2]:.6f},{state[3]:.6f}"
        sent.append(row)
        proc.stdin.write(row + "\n")
        proc.stdin.flush()
        line = proc.stdout.readline().rstrip("\n")
        if not line:
            sys.exit("path-follow ended early")
        received.append(line)
        c = dict(zip(header, line.split(",")))
        state = tuple(float(c[k]) for k in ("x_m", "y_m", "vx_mps", "vy_mps"))
        t = round(t + 0.3, 6)
        if abs(state[0] - 20) < 1e-6 and abs(state[1]) < 1e-6 and abs(state[2]) < 1e-9:
            break
    proc.stdin.close()
    if proc.wait() != 0:
        sys.exit("path-follow failed")
    open(states_out, "w").write("\n".join(sent) + "\n")
    open(commands_out, "w").write("\n".join(received) + "\n")


if __name__ == "__main__":
    main()
