#!/usr/bin/env python3
"""Markdown table of a Google Benchmark JSON file written with repetitions, the aggregates
median/min/max (bench_common.hpp adds min and max): median time, spread, the main counters.

  bench/summarise.py build/bench-results/first-DATE.json [more.json ...]
"""
import json
import sys
from collections import OrderedDict

COUNTERS = [("s/pair", "ns/pair", 1e9), ("s/touch", "ns/touch", 1e9), ("discs/s", "Mdisc/s", 1e-6),
            ("pairs/s", "Mpair/s", 1e-6)]


def main():
    for path in sys.argv[1:]:
        data = json.load(open(path))
        ctx = data["context"]
        print(f"### {path}\n")
        print(f"{ctx.get('mdem_compiler', '?')}; {ctx.get('mdem_cxx_flags', '').strip()}; "
              f"{ctx.get('mdem_touching_contacts', '?')} touching of {ctx.get('mdem_candidate_pairs', '?')} "
              f"candidate pairs\n")
        rows = OrderedDict()
        for b in data["benchmarks"]:
            if b.get("run_type") != "aggregate":
                continue
            rows.setdefault(b["run_name"], {})[b["aggregate_name"]] = b
        head = "| benchmark | median [us] | min-max [us] | cv | " + " | ".join(c[1] for c in COUNTERS) + \
               " | other cpu |"
        print(head)
        print("|" + "---|" * (head.count("|") - 1))
        for name, agg in sorted(rows.items()):
            med, lo, hi, cv = agg.get("median"), agg.get("min"), agg.get("max"), agg.get("cv")
            if med is None:
                continue
            unit = {"us": 1.0, "ns": 1e-3, "ms": 1e3, "s": 1e6}[med.get("time_unit", "us")]
            t = med["real_time"] * unit
            spread = f"{lo['real_time'] * unit:.1f}-{hi['real_time'] * unit:.1f}" if lo and hi else ""
            cvs = f"{100 * cv['real_time']:.0f}%" if cv else ""
            cells = []
            for key, _, scale in COUNTERS:
                v = med.get(key)
                cells.append(f"{v * scale:.2f}" if isinstance(v, (int, float)) else "")
            short = name.replace("/real_time", "").replace("/iterations:1000", "")
            print(f"| {short} | {t:.1f} | {spread} | {cvs} | " + " | ".join(cells) +
                  f" | {med.get('other_cpu', '')} |")
        print()


if __name__ == "__main__":
    main()
