#!/usr/bin/env python3
"""Compares two `sightline eval` output folders, timings aside: compare_outputs.py A B

Every file but results.json and report.md must be byte-identical; those two must be identical
once their timings are taken out (results.json: every key named "seconds", "all_seconds" or
ending in "_s"; report.md: every number followed by a time unit). Exit 0 when they match, else 1
with the first difference.
"""
import json
import pathlib
import re
import sys

TIME = re.compile(r"[0-9][0-9.e+-]* ?(?:h|min|s|ms|µs|us|ns)\b")


def strip_timings(value):
    if isinstance(value, dict):
        return {k: strip_timings(v) for k, v in value.items()
                if k not in ("seconds", "all_seconds") and not k.endswith("_s")}
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def normalised(path):
    if path.name == "results.json":
        return json.dumps(strip_timings(json.loads(path.read_text())), indent=1, sort_keys=True)
    if path.name == "report.md":
        return TIME.sub("<time>", path.read_text())
    return path.read_bytes()


def main(a, b):
    a, b = pathlib.Path(a), pathlib.Path(b)
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    if files_a != files_b:
        print(f"different files: {sorted(set(files_a) ^ set(files_b))}")
        return 1
    if not files_a:
        print(f"{a}: no files")
        return 1
    for f in files_a:
        x, y = normalised(a / f), normalised(b / f)
        if x != y:
            print(f"{f}: differs (timings aside)")
            if isinstance(x, str):
                for i, (p, q) in enumerate(zip(x.splitlines(), y.splitlines())):
                    if p != q:
                        print(f"  line {i + 1}:\n  < {p}\n  > {q}")
                        break
            return 1
    print(f"{len(files_a)} files identical (timings aside)")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
