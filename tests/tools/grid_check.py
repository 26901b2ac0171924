#!/usr/bin/env python3
"""Holds a tools/sweep results.csv to bounds per group of jobs, for the shell tests that
run a grid (test_variants_complete.sh, test_curved.sh): prints one line per job that did
not complete or broke a bound, then "rows N" (the number of jobs read).

Usage: grid_check.py RESULTS.csv BOUNDS.json
BOUNDS.json: {"group": [columns naming a job's group], "tag": [columns naming a job],
              "require": {column: value every job must have},
              "bounds": {"GROUP VALUES joined by blanks": {metric: upper bound}}}
A job completes when job_status is ok, why is completed and every "require" holds; a
job whose group has no bounds is reported."""
import csv
import json
import sys


def main():
    rows = list(csv.DictReader(open(sys.argv[1], encoding="utf-8")))
    spec = json.load(open(sys.argv[2], encoding="utf-8"))
    for r in rows:
        tag = " ".join(r[c] for c in spec["tag"])
        group = " ".join(r[c] for c in spec["group"])
        done = r["job_status"] == "ok" and r["why"] == "completed"
        if not done or any(r[k] != v for k, v in spec.get("require", {}).items()):
            print("not completed: %s: %s" % (tag, r["why"]))
            continue
        if group not in spec["bounds"]:
            print("%s: no bounds for group %s" % (tag, group))
            continue
        for key, b in spec["bounds"][group].items():
            if not float(r[key]) <= b:
                print("%s: %s = %s > %g" % (tag, key, r[key], b))
    print("rows", len(rows))


if __name__ == "__main__":
    main()
