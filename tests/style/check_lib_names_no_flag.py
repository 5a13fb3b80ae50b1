#!/usr/bin/env python3
"""The library speaks no command line: no line under lib/ (the CLI layer lib/cli apart),
code, string or comment, names a flag ("--x") or an exit status number; a message that
tells the user which setting to change names it with io::option("key"), spelled by the
running tool. A decrement such as "--i;" or "--degree[u]" is code, not a flag."""
import os
import re
import sys

root = os.path.join(os.environ["SRC"], "lib")
flag = re.compile(r"(^|[^A-Za-z0-9_\-\])])--([a-z][a-z0-9-]*)")
exit_status = re.compile(r"\b(exit|status|code) ?(64|65|66|70|74)\b")
bad = []
for folder, _, files in os.walk(root):
    if os.path.relpath(folder, root).split(os.sep)[0] == "cli":
        continue
    for name in files:
        if not name.endswith((".cpp", ".hpp", ".in")):
            continue
        path = os.path.join(folder, name)
        where = os.path.relpath(path, os.environ["SRC"])
        for number, line in enumerate(open(path, encoding="utf-8"), 1):
            for m in flag.finditer(line):
                word = m.group(2)
                decrement = re.search(r"--" + re.escape(word) + r"\s*[;,)\][]", line)
                if decrement and "-" not in word:
                    continue
                bad.append(f"{where}:{number}: {line.strip()}")
                break
            if exit_status.search(line):
                bad.append(f"{where}:{number}: {line.strip()}")
if bad:
    print("library lines that name a flag or an exit status:\n" + "\n".join(bad))
    sys.exit(1)
print("lib/ names no flag and no exit status")
