#!/usr/bin/env python3
"""The metric names a Grafana dashboard's PromQL uses, checked against /metrics.

  dashboard_metrics.py DASHBOARD.json                 prints the names, one a line
  dashboard_metrics.py DASHBOARD.json --metrics FILE  exits 1 naming every one that
                                                      no sample in FILE (Prometheus
                                                      text exposition) has

A dashboard that names a metric the server does not export shows an empty panel and
no error, so the check is a test (tests/server/dashboard_test.cc). PromQL is not
parsed in full: what is left of an expression once strings, label matchers, ranges,
grouping clauses and Grafana variables are taken out is names, numbers, operators
and function calls, and a name not followed by "(" and not a keyword is a metric.
"""
import argparse
import json
import re
import sys

KEYWORDS = {"and", "or", "unless", "bool", "offset", "by", "without", "on",
            "ignoring", "group_left", "group_right", "inf", "nan", "atan2"}

STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"|\'(?:[^\'\\]|\\.)*\'|`[^`]*`')
MATCHERS = re.compile(r"\{[^}]*\}")
RANGES = re.compile(r"\[[^\]]*\]")
GROUPING = re.compile(
    r"\b(?:by|without|on|ignoring|group_left|group_right)\s*\([^)]*\)")
VARIABLES = re.compile(r"\$\{[^}]*\}|\$\w+")
OFFSETS = re.compile(r"\boffset\s+-?\w+")
NAME = re.compile(r"(?<![\w:.])([A-Za-z_:][\w:]*)(?![\w:])(?!\s*\()")
LABEL_VALUES = re.compile(r"^\s*label_values\s*\(\s*([^,)]*)")


def expressions(node):
    """Every PromQL string of the dashboard: panel targets and variable queries."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "expr" and isinstance(value, str):
                yield value
            elif key == "query" and isinstance(value, str) and "(" in value:
                yield value
            else:
                yield from expressions(value)
    elif isinstance(node, list):
        for value in node:
            yield from expressions(value)


def metric_names(expr):
    # Grafana's label_values(METRIC, LABEL) is not PromQL: only METRIC is a metric.
    m = LABEL_VALUES.match(expr)
    if m:
        expr = m.group(1)
    for pattern in (STRINGS, MATCHERS, RANGES, GROUPING, VARIABLES, OFFSETS):
        expr = pattern.sub(" ", expr)
    return {n for n in NAME.findall(expr) if n.lower() not in KEYWORDS}


def exported_names(text):
    names = set()
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            names.add(re.split(r"[{\s]", line, maxsplit=1)[0])
    return names


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dashboard")
    parser.add_argument("--metrics", help="a /metrics text to check against")
    args = parser.parse_args()
    with open(args.dashboard) as f:
        dashboard = json.load(f)
    used = set()
    for expr in expressions(dashboard):
        used |= metric_names(expr)
    if not used:
        print(f"{args.dashboard}: no metric names in any expression", file=sys.stderr)
        return 1
    if not args.metrics:
        print("\n".join(sorted(used)))
        return 0
    with open(args.metrics) as f:
        exported = exported_names(f.read())
    missing = sorted(used - exported)
    for name in missing:
        print(f"{args.dashboard}: {name} is not in {args.metrics}", file=sys.stderr)
    print(f"{len(used)} metric names used, {len(missing)} not exported")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
