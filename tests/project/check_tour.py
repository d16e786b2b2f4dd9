"""project.readme_tour_lines: every `$ ` command of README.md's tour (but the Slurm example, which
needs a cluster) is a line of tools/tour.sh, in the README's order. A line may go on in the
script with a check of its exit code (`|| [ $? = 4 ]`) or a comment; the script's other lines make
the files the tour reads. Usage: python3 check_tour.py README.md tools/tour.sh"""
import re
import sys

readme, script = sys.argv[1:3]
text = open(readme).read()
tour = text[text.index("## A tour of the commands"):text.index("## Lighting quality against the path tracer")]
wanted = []
for line in tour.splitlines():
    if not line.startswith("$ ") or line.startswith("$ tools/slurm/"):
        continue
    wanted.append(re.sub(r"\s{2,}# .*$", "", line[2:]).rstrip())
lines = [l.strip() for l in open(script).read().splitlines()]
at = 0
missing = []
for cmd in wanted:
    found = None
    for i in range(at, len(lines)):
        rest = lines[i][len(cmd):] if lines[i].startswith(cmd) else None
        if rest is not None and (rest == "" or re.match(r"^\s+(\|\||#)", rest)):
            found = i
            break
    if found is None:
        missing.append(cmd)
    else:
        at = found + 1
if len(wanted) < 20:
    sys.exit("check_tour: only %d commands found in the README's tour" % len(wanted))
if missing:
    sys.exit("check_tour: not in %s in the README's order:\n  " % script + "\n  ".join(missing))
print("check_tour: %d README commands, in order, in %s" % (len(wanted), script))
